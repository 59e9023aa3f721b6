//! Melting and liquid water (docs/model.md §16): per-layer ice mass
//! fraction `φ_i` and temperature `T_i` with latent heat.
//!
//! ```text
//! φ̇_i = −Q_i/(L_f m_i)·H(φ_i) + max(ṁ_i, 0)/m_i·(φ0 − φ_i)
//! Ṫ_i =  Q_i (1 − H(φ_i))/(m_i c_w) − max(ṁ_i, 0)/m_i·T_i
//! H(φ) = φ/(φ + ε_φ)
//! ```
//!
//! Slush that leaves the column (`ṁ_i < 0`) leaves at the layer's own
//! composition and temperature, which changes neither; slush that enters is
//! fresh (`φ0`, 0 °C). The `−max(ṁ,0)/m·T` term is that mixing for the
//! temperature, which the specification leaves implicit (docs/model.md §16,
//! docs/decisions.md).
//!
//! **Exact one-way solution.** With `ṁ_i ≤ 0` over the whole run the two
//! equations depend on time only through the *melt potential*
//! `X_i = ∫ Q_i/(L_f m_i) dt` (a quadrature of the run): `φ̇ = −Ẋ·H(φ)` is
//! separable, `φ + ε ln(φ/φ0) = φ0 − X`, and since `H dX = −dφ`,
//! `c_w T = L_f (X − (φ0 − φ))`. So the one-way model (`coupling = "none"`)
//! adds no state to the stiff system and leaves the mechanics bit for bit as
//! they were; when the column can gain mass, or with the `viscosity`
//! coupling, `φ_i` and `T_i` are states of the stiff system instead.
//!
//! Viscosity coupling: `μ_j = μ_w + (μ0 + a I_j^b − μ_w)·(φ_j/φ0)^n_φ` with
//! `φ_j` the ice fraction of the layer above interface j.

use serde::{Deserialize, Serialize};

use super::error::ParamError;

/// Latent heat of fusion of ice L_f [J/kg].
pub const LATENT_HEAT: f64 = 333.55e3;
/// A layer has melted out when its ice fraction is below this share of φ0.
pub(crate) const MELT_OUT_SHARE: f64 = 1e-6;

/// Whether melting acts back on the mechanics.
#[derive(Debug, Clone, Copy, Serialize, Deserialize, PartialEq, Eq, Default)]
#[serde(rename_all = "snake_case")]
pub enum ThermalCoupling {
    /// One-way: the mechanics of docs/model.md §2–7, melting follows.
    #[default]
    None,
    /// The viscosity tends to that of water as the ice melts.
    Viscosity,
}

/// `[thermal]`: ice, water and latent heat (docs/model.md §16).
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(default, deny_unknown_fields)]
pub struct ThermalParams {
    /// Initial (and fresh-slush) ice mass fraction φ0 [-], in [0, 1]
    /// (default: 0.020 = 2.2 kg ice of 112.2 kg, the paper's mix).
    pub ice_fraction: f64,
    /// `none` (default) or `viscosity`.
    pub coupling: ThermalCoupling,
    /// Exponent n_φ of the viscosity coupling [-] (default: 1.0, assumed).
    pub viscosity_exponent: f64,
    /// Latent heat of fusion L_f [J/kg] (default: 333.55e3).
    pub latent_heat: f64,
    /// Specific heat capacity of water c_w [J/(kg·K)] (default: 4186).
    pub water_heat_capacity: f64,
    /// Dynamic viscosity of water at 0 °C μ_w [Pa·s] (default: 1.79e-3).
    pub water_viscosity: f64,
    /// Width ε_φ of the switch H(φ) = φ/(φ + ε_φ) [-] (default: 1e-6).
    pub switch_width: f64,
}

impl Default for ThermalParams {
    fn default() -> Self {
        ThermalParams {
            ice_fraction: 0.020,
            coupling: ThermalCoupling::None,
            viscosity_exponent: 1.0,
            latent_heat: LATENT_HEAT,
            water_heat_capacity: 4186.0,
            water_viscosity: 1.79e-3,
            switch_width: 1e-6,
        }
    }
}

impl ThermalParams {
    /// Range checks, naming the scenario key.
    pub fn validate(&self) -> Result<(), ParamError> {
        let phi = self.ice_fraction;
        if !(phi.is_finite() && (0.0..=1.0).contains(&phi)) {
            return Err(ParamError::new(
                "thermal.ice_fraction",
                phi,
                "must be an ice mass fraction in [0, 1] (-)",
            ));
        }
        for (key, v, unit) in [
            ("thermal.viscosity_exponent", self.viscosity_exponent, "-"),
            ("thermal.latent_heat", self.latent_heat, "J/kg"),
            (
                "thermal.water_heat_capacity",
                self.water_heat_capacity,
                "J/(kg·K); a heat capacity cannot be negative or zero",
            ),
            ("thermal.water_viscosity", self.water_viscosity, "Pa·s"),
            ("thermal.switch_width", self.switch_width, "-"),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return Err(ParamError::new(
                    key,
                    v,
                    format!("must be a finite number > 0 ({unit})"),
                ));
            }
        }
        Ok(())
    }
}

/// The compiled thermal law.
#[derive(Debug, Clone, Copy)]
pub struct Thermal {
    /// φ0 [-].
    pub phi0: f64,
    /// L_f [J/kg].
    pub latent: f64,
    /// c_w [J/(kg·K)].
    pub cw: f64,
    /// μ_w [Pa·s].
    pub mu_w: f64,
    /// n_φ [-].
    pub exponent: f64,
    /// ε_φ [-].
    pub eps: f64,
    /// Whether the viscosity depends on φ.
    pub coupled: bool,
}

impl Thermal {
    /// The melting model of the parameters `p`.
    pub fn new(p: &ThermalParams) -> Self {
        Thermal {
            phi0: p.ice_fraction,
            latent: p.latent_heat,
            cw: p.water_heat_capacity,
            mu_w: p.water_viscosity,
            exponent: p.viscosity_exponent,
            eps: p.switch_width,
            coupled: p.coupling == ThermalCoupling::Viscosity,
        }
    }

    /// The switch `H(φ) = φ/(φ + ε_φ)` (0 for φ ≤ 0) and `dH/dφ`.
    #[inline]
    pub(crate) fn switch(&self, phi: f64) -> (f64, f64) {
        if phi <= 0.0 {
            return (0.0, 0.0);
        }
        let d = phi + self.eps;
        (phi / d, self.eps / (d * d))
    }

    /// Weight `(φ/φ0)^n_φ` of the slush part of the viscosity and its
    /// derivative in φ (the viscosity coupling). Without ice (φ0 = 0) the
    /// layer is water from the start: weight 0.
    #[inline]
    pub(crate) fn viscosity_weight(&self, phi: f64) -> (f64, f64) {
        if self.phi0 <= 0.0 || phi <= 0.0 {
            return (0.0, 0.0);
        }
        let r = phi / self.phi0;
        if self.exponent == 1.0 {
            (r, 1.0 / self.phi0)
        } else {
            let w = r.powf(self.exponent);
            (w, self.exponent * w / phi)
        }
    }

    /// Ice fraction for melt potential `x = ∫ Q/(L_f m) dt` [-] of the exact
    /// one-way solution: the root of `φ + ε ln(φ/φ0) = φ0 − x`
    /// (see [`Thermal::ice_and_excess`]).
    pub fn ice_from_potential(&self, x: f64) -> f64 {
        self.ice_and_excess(x).0
    }

    /// The ice fraction `φ` of [`Thermal::ice_from_potential`] and the
    /// excess `x − (φ0 − φ)` [-] of the potential over the latent heat taken
    /// (`c_w T = L_f·excess`, see [`Thermal::temperature_from_excess`]).
    ///
    /// With `c = φ0 − x`, three regimes (the run evaluates this for every
    /// layer at every quadrature node and sample, so the cheap ones matter):
    ///
    /// - `c ≥ 100 ε` (ice left, the switch `H` ≈ 1): `φ = c + δ`,
    ///   `δ = ε ln(φ0/φ)`; Newton in `φ` on `G(φ) = φ − c + ε ln(φ/φ0)`,
    ///   concave and increasing, from `φ_1 = c + ε ln(φ0/c)`, which lies right
    ///   of the root (`φ > c`), to `|Δφ| ≤ 1e-9 φ` (the step after that is
    ///   below 1e-18 φ: quadratic convergence with `|G''/2G'| ≤ ε/2φ²`). Two
    ///   logarithms in the usual case, and the excess `δ` comes without the
    ///   cancellation of `x − (φ0 − φ)`.
    /// - `c < −800 ε` (melted out): `φ = φ0 e^{(c − φ)/ε}` underflows to 0.
    /// - otherwise Newton in `u = ln φ`: `G(u) = e^u + ε(u − ln φ0) − c` is
    ///   increasing and convex, so Newton from a point right of the root
    ///   converges monotonically; `min(ln φ0, ln φ0 + c/ε)` is one (`e^u ≥ 0`
    ///   and `u ≤ ln φ0` bound the root from above).
    pub fn ice_and_excess(&self, x: f64) -> (f64, f64) {
        if self.phi0 <= 0.0 {
            return (0.0, x);
        }
        if x <= 0.0 {
            return (self.phi0, x);
        }
        let c = self.phi0 - x;
        let eps = self.eps;
        if c >= 100.0 * eps {
            // δ_1 = ε ln(φ0/c) ≥ 0; G(φ_1) = ε ln(φ_1/c) = ε ln(1 + δ_1/c).
            // Logarithms of ratios near 1 through ln_1p of the difference
            // (φ/φ0 − 1 = (δ − x)/φ0), which x gives exactly: at small x the
            // excess δ ≈ ε x/φ0 keeps its digits (a temperature of 1e-10 °C
            // has all of them, where x − (φ0 − φ) kept none).
            let mut delta = -eps * (-x / self.phi0).ln_1p();
            // u = δ_1/c = (ε/c) ln(φ0/c): the Newton step is ≈ ε u, a share
            // ε/c < 4e-4 of δ while u < 1e-3, so ln(1 + u) to a relative
            // 2e-13 (four terms, error u⁴/5) gives δ and φ to the last bit
            let u = delta / c;
            let mut g = eps
                * if u < 1e-3 {
                    u * (1.0 - u * (0.5 - u * (1.0 / 3.0 - 0.25 * u)))
                } else {
                    u.ln_1p()
                };
            for _ in 0..50 {
                let phi = c + delta;
                let step = g / (1.0 + eps / phi);
                delta -= step;
                if step.abs() <= 1e-9 * phi {
                    break;
                }
                g = delta + eps * ((delta - x) / self.phi0).ln_1p();
            }
            return (c + delta, delta);
        }
        if c < -800.0 * eps {
            return (0.0, x - self.phi0);
        }
        let l0 = self.phi0.ln();
        let mut u = l0.min(l0 + c / eps);
        for _ in 0..200 {
            let e = u.exp();
            let g = e + eps * (u - l0) - c;
            let du = g / (e + eps);
            u -= du;
            if du.abs() <= 1e-15 * u.abs().max(1.0) {
                break;
            }
        }
        let phi = u.exp();
        (phi, x - (self.phi0 - phi))
    }

    /// Temperature \[°C\] for the excess of [`Thermal::ice_and_excess`]:
    /// `T = L_f·excess / c_w`, never below 0 °C.
    #[inline]
    pub fn temperature_from_excess(&self, excess: f64) -> f64 {
        (self.latent / self.cw * excess).max(0.0)
    }

    /// The melt progress `ψ = φ + ε ln(φ/φ0)`, which falls at the rate
    /// `Q/(L_f m)` whatever φ is: smooth in time where φ itself decays
    /// exponentially, so melt-out instants are interpolated in it.
    pub fn progress(&self, phi: f64) -> f64 {
        if self.phi0 <= 0.0 {
            return 0.0;
        }
        let p = phi.max(1e-300);
        p + self.eps * (p / self.phi0).ln()
    }

    /// The ice fraction at which a layer counts as melted out [-].
    pub fn melt_out_fraction(&self) -> f64 {
        MELT_OUT_SHARE * self.phi0
    }
}

/// Melt-out instants \[s\] of every layer from the sampled melt progress
/// ψ_i ([`Thermal::progress`]; `φ0 − X_i` in the exact one-way solution):
/// the first sample at or below the progress of
/// [`Thermal::melt_out_fraction`], the instant interpolated linearly in ψ
/// between it and the sample before (`None`: the layer still holds ice at
/// the end, or never had any).
pub fn melt_out_times(law: &Thermal, t: &[f64], progress: &[Vec<f64>]) -> Vec<Option<f64>> {
    let target = law.progress(law.melt_out_fraction());
    progress
        .iter()
        .map(|psi| {
            if law.phi0 <= 0.0 {
                return None;
            }
            let k = psi.iter().position(|&p| p <= target)?;
            if k == 0 {
                return Some(t[0]);
            }
            let (a, b) = (psi[k - 1], psi[k]);
            let s = if a > b {
                ((a - target) / (a - b)).clamp(0.0, 1.0)
            } else {
                1.0
            };
            Some(t[k - 1] + s * (t[k] - t[k - 1]))
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn law() -> Thermal {
        Thermal::new(&ThermalParams::default())
    }

    #[test]
    fn exact_solution_solves_the_separable_equation() {
        let l = law();
        for x in [0.0, 1e-6, 0.005, 0.0199, 0.02, 0.020_01, 0.021, 0.5, 10.0] {
            let phi = l.ice_from_potential(x);
            assert!((0.0..=l.phi0).contains(&phi), "{x}: {phi}");
            if phi > 1e-280 {
                let lhs = phi + l.eps * (phi / l.phi0).ln();
                assert!((lhs - (l.phi0 - x)).abs() < 1e-15, "{x}: {lhs}");
            }
        }
        // dφ/dx = −H(φ): compare a difference quotient
        for x in [0.01, 0.0199, 0.02, 0.020_005] {
            let h = 1e-9;
            let fd = (l.ice_from_potential(x + h) - l.ice_from_potential(x - h)) / (2.0 * h);
            let phi = l.ice_from_potential(x);
            assert!((fd + l.switch(phi).0).abs() < 1e-5, "{x}: {fd}");
        }
    }

    #[test]
    fn excess_keeps_its_digits_at_small_potentials() {
        let l = law();
        // φ = φ0 − x + δ, δ = −ε ln(φ/φ0) = −ε ln(1 − (x − δ)/φ0):
        // δ = ε x/(φ0 + ε) + ε x²/(2 φ0²) to a relative 1e-11 for x <= 1e-9
        for x in [1e-14, 1e-12, 1e-10, 1e-9] {
            let (phi, excess) = l.ice_and_excess(x);
            let series = l.eps * x / (l.phi0 + l.eps) + l.eps * x * x / (2.0 * l.phi0 * l.phi0);
            assert!(
                (excess - series).abs() <= 1e-11 * series,
                "{x}: {excess} vs {series}"
            );
            assert!((phi - (l.phi0 - x + series)).abs() <= 1e-16, "{x}: {phi}");
            let t = l.temperature_from_excess(excess);
            assert!(
                (t - l.latent / l.cw * series).abs() <= 1e-11 * t,
                "{x}: {t}"
            );
        }
    }

    #[test]
    fn the_three_regimes_of_the_root_meet() {
        let l = law();
        // c = φ0 − x at the switch to the φ-space Newton (100 ε) and to
        // "melted out" (−800 ε): the neighbours on either side agree
        for c in [100.0 * l.eps, -800.0 * l.eps] {
            let x = l.phi0 - c;
            let (below, above) = (x * (1.0 - 1e-13), x * (1.0 + 1e-13));
            let (pa, ea) = l.ice_and_excess(below);
            let (pb, eb) = l.ice_and_excess(above);
            assert!(
                (pa - pb).abs() <= 1e-9 * pa.max(1e-300) || pa.max(pb) < 1e-300,
                "{c}: {pa} {pb}"
            );
            assert!((ea - eb).abs() <= 1e-9 * ea.abs(), "{c}: {ea} {eb}");
        }
        // melted out: nothing left, the potential above φ0 is all sensible heat
        let (p, e) = l.ice_and_excess(0.5);
        assert_eq!(p, 0.0);
        assert!((e - (0.5 - l.phi0)).abs() < 1e-16);
    }

    #[test]
    fn heat_goes_to_latent_then_sensible() {
        let l = law();
        // before melt-out almost nothing warms; afterwards c_w T = L_f (x − φ0)
        let temperature = |x: f64| l.temperature_from_excess(l.ice_and_excess(x).1);
        // at x = 0.01, φ = 0.01 + δ with δ = ε ln(φ0/φ) = 1e-6·(ln 2 − 6.93e-5)
        // = 6.93078e-7, so T = (333 550/4186) K·δ = 5.5226e-5 °C
        let t = temperature(0.01);
        assert!((t - 5.5226e-5).abs() < 1e-9, "{t}");
        let x = 0.03;
        let t = temperature(x);
        assert!((t - l.latent / l.cw * (x - l.phi0)).abs() < 1e-9, "{t}");
    }

    #[test]
    fn out_of_range_values_are_named() {
        let mut p = ThermalParams {
            ice_fraction: 1.2,
            ..ThermalParams::default()
        };
        assert_eq!(p.validate().unwrap_err().key, "thermal.ice_fraction");
        p.ice_fraction = -0.1;
        assert_eq!(p.validate().unwrap_err().key, "thermal.ice_fraction");
        p.ice_fraction = 0.02;
        p.water_heat_capacity = -4186.0;
        let e = p.validate().unwrap_err();
        assert_eq!(e.key, "thermal.water_heat_capacity");
        assert!(e.to_string().contains("heat capacity"), "{e}");
    }

    /// The viscosity weight (φ/φ0)^n_φ and its derivative n_φ (φ/φ0)^n_φ/φ
    /// by hand, at φ = φ0/4: n_φ = 1 gives (1/4, 1/φ0), n_φ = 1.5 gives
    /// (1/8, 1.5 · (1/8)/φ), n_φ = 2 gives (1/16, 2 · (1/16)/φ); no ice, 0.
    #[test]
    fn viscosity_weight_by_hand() {
        for (n, w, dw_times_phi) in [
            (1.0, 0.25, 0.25),
            (1.5, 0.125, 0.1875),
            (2.0, 0.0625, 0.125),
        ] {
            let l = Thermal::new(&ThermalParams {
                viscosity_exponent: n,
                ..ThermalParams::default()
            });
            let phi = 0.25 * l.phi0;
            let (got_w, got_dw) = l.viscosity_weight(phi);
            assert!((got_w - w).abs() <= 1e-15, "n = {n}: weight {got_w} vs {w}");
            let want_dw = dw_times_phi / phi;
            assert!(
                (got_dw - want_dw).abs() <= 1e-13 * want_dw,
                "n = {n}: {got_dw} vs {want_dw}"
            );
            assert_eq!(l.viscosity_weight(0.0), (0.0, 0.0));
        }
    }

    /// The excess δ = φ − (φ0 − x) against plain fixed-point iteration of
    /// δ = −ε ln(1 + (δ − x)/φ0), a contraction by ε/φ < 4e-4 (no Newton, no
    /// series), over x from 1e-16 to φ0 − 100 ε (the excess sets the
    /// temperature, c_w T = L_f δ). The tolerances are relative, per regime
    /// of c = φ0 − x, from errors measured against a 40-digit mpmath solution
    /// over these 876 points (code / fixed point; tests/mutants/
    /// thermal_excess.py): c ≥ 1000 ε 5.4e-16 / 3.9e-16, so 2e-15;
    /// 100 ε ≤ c < 1000 ε 2.6e-15 / 3.5e-15, so 8e-15;
    /// c < 100 ε (the last point, where c rounds below 100 ε: the u = ln φ
    /// form, whose x − (φ0 − φ) loses the digits of x's last place) 3.1e-13,
    /// so 1e-12. Each ln(1 + u) series term of the first Newton residual
    /// shows: with a wrong u² or u³ coefficient the excess is off by 1e-14 to
    /// 4e-14 at c ≈ 8000 ε (the Newton loop then stops one step earlier or
    /// later), with a wrong first term by 3.4e-13 at x = 1e-14; an inexact
    /// first residual was off by 1.5e-9, a Newton slope at c − δ for c + δ by
    /// 4.6e-12 near the edge.
    #[test]
    fn excess_matches_an_independent_fixed_point_iteration() {
        let l = law();
        // geometric from 1e-16 to 0.019, then linear up to the form's edge
        // c = 100 ε
        let edge = l.phi0 - 100.0 * l.eps;
        let mut xs = vec![1e-16];
        while xs[xs.len() - 1] < 0.019 {
            xs.push(1.05 * xs[xs.len() - 1]);
        }
        xs.extend((0..=200).map(|k| 0.019 + (edge - 0.019) * k as f64 / 200.0));
        assert_eq!(xs.len(), 876);
        for x in xs {
            let mut want = 0.0;
            for _ in 0..100 {
                want = -l.eps * ((want - x) / l.phi0).ln_1p();
            }
            let c = l.phi0 - x;
            let tol = if c >= 1000.0 * l.eps {
                2e-15
            } else if c >= 100.0 * l.eps {
                8e-15
            } else {
                1e-12
            };
            let (phi, got) = l.ice_and_excess(x);
            assert!(
                (got - want).abs() <= tol * want,
                "x = {x:e}: excess {got:e} vs fixed point {want:e}"
            );
            assert!(
                (phi - (l.phi0 - x + want)).abs() <= 1e-15,
                "x = {x:e}: φ = {phi}"
            );
        }
    }

    #[test]
    fn ice_fraction_matches_an_independent_bisection() {
        // the root of f(φ) = φ + ε ln(φ/φ0) − (φ0 − x), increasing in φ,
        // by plain bisection in u = ln φ over [ln 1e-300, ln φ0] (no Newton,
        // no regimes): independent of `ice_and_excess`
        let l = law();
        let root = |x: f64| {
            let f = |u: f64| u.exp() + l.eps * (u - l.phi0.ln()) - (l.phi0 - x);
            let (mut lo, mut hi) = ((1e-300f64).ln(), l.phi0.ln());
            if f(lo) >= 0.0 {
                return 0.0; // below the smallest normal number: melted out
            }
            for _ in 0..200 {
                let mid = 0.5 * (lo + hi);
                if f(mid) < 0.0 { lo = mid } else { hi = mid }
            }
            (0.5 * (lo + hi)).exp()
        };
        assert_eq!(l.ice_from_potential(0.0), l.phi0);
        // c = φ0 − x across the regimes: far from melt-out, near 100 ε and
        // 10 ε (the two Newton forms), at melt-out, past it
        for x in [
            1e-6,
            0.005,
            0.0199,
            0.02 - 150e-6,
            0.02 - 10e-6,
            0.02,
            0.020_3,
            0.021,
        ] {
            let (want, got) = (root(x), l.ice_from_potential(x));
            assert!(
                (got - want).abs() <= 1e-12 * want + 1e-300,
                "x = {x}: {got} vs bisection {want}"
            );
            if x < 0.02 {
                assert!(got > 0.0, "x = {x}: ice remains before melt-out");
            }
        }
    }

    #[test]
    fn zero_is_out_of_range_for_every_positive_parameter() {
        let keys = [
            "thermal.viscosity_exponent",
            "thermal.latent_heat",
            "thermal.water_heat_capacity",
            "thermal.water_viscosity",
            "thermal.switch_width",
        ];
        for key in keys {
            let mut p = ThermalParams::default();
            match key {
                "thermal.viscosity_exponent" => p.viscosity_exponent = 0.0,
                "thermal.latent_heat" => p.latent_heat = 0.0,
                "thermal.water_heat_capacity" => p.water_heat_capacity = 0.0,
                "thermal.water_viscosity" => p.water_viscosity = 0.0,
                _ => p.switch_width = 0.0,
            }
            let e = p.validate().unwrap_err();
            assert_eq!(e.key, key);
            assert!(e.to_string().contains("> 0"), "{e}");
        }
        // the edges of the ice fraction are valid
        for phi in [0.0, 1.0] {
            let p = ThermalParams {
                ice_fraction: phi,
                ..ThermalParams::default()
            };
            assert!(p.validate().is_ok(), "{phi}");
        }
    }

    #[test]
    fn melt_out_is_interpolated_in_the_progress() {
        let l = law();
        // progress falling linearly at rate 1/s: ψ(t) = φ0 − t
        let t: Vec<f64> = (0..=30).map(|k| k as f64 * 1e-3).collect();
        let psi: Vec<f64> = t.iter().map(|&s| l.phi0 - s).collect();
        let m = melt_out_times(&l, &t, &[psi, vec![l.phi0; t.len()]]);
        let exact = l.phi0 - l.progress(l.melt_out_fraction());
        assert!((m[0].unwrap() - exact).abs() < 1e-12, "{m:?} {exact}");
        assert_eq!(m[1], None);
    }
}
