//! Constitutive laws: slush viscosity (eq. 1–2, docs/model.md §3) and the
//! tire–slush friction law (eq. 11 restored, docs/model.md §5), each with
//! the exact derivative the stiff integrator's Jacobian needs.

use super::params::{FrictionParams, PressureFactorArgument, SignLaw};

/// Viscous interface law `F = A·μ(I)·γ̇`, `μ = μ0 + a·I^b`, `I = |γ̇|·scale`.
#[derive(Debug, Clone, Copy)]
pub struct Viscous {
    /// μ0 [Pa·s].
    pub mu0: f64,
    /// a [Pa·s per unit of I^b].
    pub a: f64,
    /// b [-], > 0.
    pub b: f64,
    /// Contact area A \[m²\].
    pub area: f64,
}

/// What one interface transmits.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Shear {
    /// Shear rate γ̇ [1/s].
    pub rate: f64,
    /// Viscosity μ [Pa·s].
    pub viscosity: f64,
    /// Force F = τ·A \[N\] (positive when the upper body is faster).
    pub force: f64,
    /// ∂F/∂(v_upper − v_lower) [N·s/m].
    pub slope: f64,
}

impl Viscous {
    /// Shear across an interface of thickness `delta` \[m\] with velocity jump
    /// `dv = v_upper − v_lower` [m/s]; `scale` turns |γ̇| into I.
    ///
    /// `∂F/∂γ̇ = A·(μ0 + (1 + b)·a·I^b)`: finite at `γ̇ = 0` for every `b > 0`,
    /// although `dμ/dγ̇` itself is not when `b < 1`.
    #[inline]
    pub fn shear(&self, dv: f64, delta: f64, scale: f64) -> Shear {
        let rate = dv / delta;
        let i = rate.abs() * scale;
        // b = 0.5 is the reference: sqrt is several times cheaper than powf.
        let ib = if self.b == 0.5 {
            i.sqrt()
        } else {
            i.powf(self.b)
        };
        let viscosity = self.mu0 + self.a * ib;
        Shear {
            rate,
            viscosity,
            force: self.area * viscosity * rate,
            slope: self.area * (self.mu0 + (1.0 + self.b) * self.a * ib) / delta,
        }
    }
}

impl Viscous {
    /// The force of [`Viscous::shear`] alone \[N\] (the same operations, so
    /// the same bits), for the right-hand side, which needs no slope.
    #[inline]
    pub fn force(&self, dv: f64, delta: f64, scale: f64) -> f64 {
        let rate = dv / delta;
        let i = rate.abs() * scale;
        let ib = if self.b == 0.5 {
            i.sqrt()
        } else {
            i.powf(self.b)
        };
        let viscosity = self.mu0 + self.a * ib;
        self.area * viscosity * rate
    }

    /// [`Viscous::shear`] with the slush part of the viscosity weighted by
    /// `w` and the rest water: `μ = μ_w + w·(μ0 + a·I^b − μ_w)` (docs/model.md
    /// §16, viscosity coupling). Also returns `∂F/∂w` \[N\].
    #[inline]
    pub(crate) fn shear_weighted(
        &self,
        dv: f64,
        delta: f64,
        scale: f64,
        w: f64,
        mu_w: f64,
    ) -> (Shear, f64) {
        let rate = dv / delta;
        let i = rate.abs() * scale;
        let ib = if self.b == 0.5 {
            i.sqrt()
        } else {
            i.powf(self.b)
        };
        let slush = self.mu0 + self.a * ib;
        let viscosity = mu_w + w * (slush - mu_w);
        let shear = Shear {
            rate,
            viscosity,
            force: self.area * viscosity * rate,
            slope: self.area * (mu_w + w * (self.mu0 - mu_w + (1.0 + self.b) * self.a * ib))
                / delta,
        };
        (shear, self.area * rate * (slush - mu_w))
    }
}

/// The regularised friction force `Φ(Δv) = F_n·μ_f(Δv, p)·s(Δv)` and its slope.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Contact {
    /// Friction force magnitude F_T = F_n·μ_f \[N\].
    pub magnitude: f64,
    /// Transmitted force Φ = F_T·s(Δv) \[N\]: acts +Φ on layer N, −Φ on the sub-block.
    pub force: f64,
    /// dΦ/dΔv [N·s/m].
    pub slope: f64,
}

/// Friction law with the load-dependent parts evaluated once per time.
#[derive(Debug, Clone)]
pub struct Friction {
    p: FrictionParams,
    /// A contact pressure \[Pa\] and its pressure factor [-], computed once:
    /// under a constant load every evaluation has that pressure, and the
    /// factor `μ_p1 + (μ_p0 − μ_p1)·exp(−γ_p p)` is then one exponential a
    /// run instead of one per right-hand side (the same value, so the same
    /// bits). Any other pressure computes its own.
    fixed: Option<(f64, f64)>,
}

impl Friction {
    /// The friction law of the parameters `p`.
    pub fn new(p: &FrictionParams) -> Self {
        Friction {
            p: p.clone(),
            fixed: None,
        }
    }

    /// Computes the pressure factor at `pressure` \[Pa\] once, for the
    /// evaluations at that pressure (a constant load); any other pressure
    /// is evaluated as before.
    pub(crate) fn fix_pressure(&mut self, pressure: f64) {
        self.fixed = None;
        let factor = self.pressure_factor(0.0, pressure).0;
        self.fixed = Some((pressure, factor));
    }

    /// Velocity factor `μ_v1 + (μ_v0 − μ_v1)·exp(−γ_v|Δv|)` and its derivative.
    #[inline]
    fn velocity_factor(&self, dv: f64) -> (f64, f64) {
        let e = (-self.p.gamma_v * dv.abs()).exp();
        let span = self.p.mu_v0 - self.p.mu_v1;
        (
            self.p.mu_v1 + span * e,
            -self.p.gamma_v * dv.signum() * span * e,
        )
    }

    /// Pressure factor and its derivative in Δv, for contact pressure `p` \[Pa\].
    #[inline]
    fn pressure_factor(&self, dv: f64, pressure: f64) -> (f64, f64) {
        let span = self.p.mu_p0 - self.p.mu_p1;
        match self.p.pressure_factor_argument {
            PressureFactorArgument::Pressure => match self.fixed {
                Some((p, factor)) if p == pressure => (factor, 0.0),
                _ => (
                    self.p.mu_p1 + span * (-self.p.gamma_p * pressure).exp(),
                    0.0,
                ),
            },
            PressureFactorArgument::SlipVelocity => {
                let e = (-self.p.gamma_p * dv.abs()).exp();
                (
                    self.p.mu_p1 + span * e,
                    -self.p.gamma_p * dv.signum() * span * e,
                )
            }
        }
    }

    /// Regularised sign `s(Δv)` and `ds/dΔv`.
    #[inline]
    pub fn sign(&self, dv: f64) -> (f64, f64) {
        let x = dv / self.p.epsilon_v;
        match self.p.sign {
            SignLaw::Tanh => {
                let s = x.tanh();
                (s, (1.0 - s * s) / self.p.epsilon_v)
            }
            SignLaw::Linear => {
                if x.abs() < 1.0 {
                    (x, 1.0 / self.p.epsilon_v)
                } else {
                    (x.signum(), 0.0)
                }
            }
        }
    }

    /// Friction coefficient μ_f(Δv, p) [-].
    pub fn coefficient(&self, dv: f64, pressure: f64) -> f64 {
        self.velocity_factor(dv).0 * self.pressure_factor(dv, pressure).0
    }

    /// Contact force for slip velocity `dv = v_b − v_N` [m/s], load `f_n` \[N\]
    /// and contact pressure `pressure` \[Pa\].
    #[inline]
    pub fn contact(&self, dv: f64, f_n: f64, pressure: f64) -> Contact {
        let (fv, dfv) = self.velocity_factor(dv);
        let (fp, dfp) = self.pressure_factor(dv, pressure);
        let (s, ds) = self.sign(dv);
        let magnitude = f_n * fv * fp;
        Contact {
            magnitude,
            force: magnitude * s,
            slope: f_n * ((dfv * fp + fv * dfp) * s + fv * fp * ds),
        }
    }
}

/// `|(x, y)|`, exactly `|x|` when `y = 0` (and `|y|` when `x = 0`), so
/// that the planar model with every y component zero computes the 1D
/// model's numbers to the bit (docs/model.md §18).
#[inline]
pub fn norm2(x: f64, y: f64) -> f64 {
    if y == 0.0 {
        x.abs()
    } else if x == 0.0 {
        y.abs()
    } else {
        (x * x + y * y).sqrt()
    }
}

/// The unit vector of `(x, y)`; `(1, 0)` for the zero vector (any direction
/// serves there: the laws below are isotropic at zero relative velocity).
#[inline]
fn direction(x: f64, y: f64) -> [f64; 2] {
    let u = norm2(x, y);
    if u > 0.0 { [x / u, y / u] } else { [1.0, 0.0] }
}

/// The symmetric 2×2 derivative `along·n nᵀ + across·(I − n nᵀ)` of an
/// isotropic vector law `F = φ(|Δv|) Δv/|Δv|` as `[xx, xy, yy]`: `along`
/// is `dφ/d|Δv|` (the 1D slope), `across` is `φ/|Δv|`. With `n = (±1, 0)`
/// the xx entry is `along` to the bit.
#[inline]
pub fn isotropic_block(along: f64, across: f64, n: [f64; 2]) -> [f64; 3] {
    let [x, y] = n;
    [
        along * x * x + across * y * y,
        (along - across) * x * y,
        along * y * y + across * x * x,
    ]
}

/// What one interface transmits in the planar model (docs/model.md §18):
/// the force `F = A μ(I) γ̇` along the shear-rate vector, `I` from `|γ̇|`.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub(crate) struct PlanarShear {
    /// Shear-rate vector γ̇ = Δv/δ [1/s].
    pub rate: [f64; 2],
    /// Viscosity μ [Pa·s].
    pub viscosity: f64,
    /// Force vector F = A μ γ̇ \[N\] (acts −F on the upper body, +F on the lower).
    pub force: [f64; 2],
    /// `∂|F|/∂|Δv|` along the relative velocity (the 1D slope) [N·s/m].
    pub along: f64,
    /// `|F|/|Δv| = A μ/δ` across it [N·s/m].
    pub across: f64,
    /// Unit vector of Δv [-].
    pub dir: [f64; 2],
}

impl PlanarShear {
    /// `∂F/∂Δv` as `[xx, xy, yy]` [N·s/m].
    #[inline]
    pub fn block(&self) -> [f64; 3] {
        isotropic_block(self.along, self.across, self.dir)
    }
}

impl Viscous {
    /// [`Viscous::shear`] for the velocity jump vector `(dvx, dvy)` [m/s]:
    /// the same operations on the x component when `dvy = 0`.
    #[inline]
    pub(crate) fn shear_planar(&self, dvx: f64, dvy: f64, delta: f64, scale: f64) -> PlanarShear {
        let (rx, ry) = (dvx / delta, dvy / delta);
        let i = norm2(rx, ry) * scale;
        let ib = if self.b == 0.5 {
            i.sqrt()
        } else {
            i.powf(self.b)
        };
        let viscosity = self.mu0 + self.a * ib;
        let av = self.area * viscosity;
        PlanarShear {
            rate: [rx, ry],
            viscosity,
            force: [av * rx, av * ry],
            along: self.area * (self.mu0 + (1.0 + self.b) * self.a * ib) / delta,
            across: av / delta,
            dir: direction(dvx, dvy),
        }
    }

    /// The force of [`Viscous::shear_planar`] alone \[N\] (the same
    /// operations, so the same bits), for the right-hand side.
    #[inline]
    pub(crate) fn force_planar(&self, dvx: f64, dvy: f64, delta: f64, scale: f64) -> [f64; 2] {
        let (rx, ry) = (dvx / delta, dvy / delta);
        let i = norm2(rx, ry) * scale;
        let ib = if self.b == 0.5 {
            i.sqrt()
        } else {
            i.powf(self.b)
        };
        let av = self.area * (self.mu0 + self.a * ib);
        [av * rx, av * ry]
    }

    /// [`Viscous::shear_weighted`] for a velocity jump vector; also returns
    /// `∂F/∂w` \[N\] (a vector along γ̇).
    #[inline]
    pub(crate) fn shear_planar_weighted(
        &self,
        dvx: f64,
        dvy: f64,
        delta: f64,
        scale: f64,
        w: f64,
        mu_w: f64,
    ) -> (PlanarShear, [f64; 2]) {
        let (rx, ry) = (dvx / delta, dvy / delta);
        let i = norm2(rx, ry) * scale;
        let ib = if self.b == 0.5 {
            i.sqrt()
        } else {
            i.powf(self.b)
        };
        let slush = self.mu0 + self.a * ib;
        let viscosity = mu_w + w * (slush - mu_w);
        let av = self.area * viscosity;
        let shear = PlanarShear {
            rate: [rx, ry],
            viscosity,
            force: [av * rx, av * ry],
            along: self.area * (mu_w + w * (self.mu0 - mu_w + (1.0 + self.b) * self.a * ib))
                / delta,
            across: av / delta,
            dir: direction(dvx, dvy),
        };
        let dfdw = [
            self.area * rx * (slush - mu_w),
            self.area * ry * (slush - mu_w),
        ];
        (shear, dfdw)
    }
}

/// The isotropic friction of the planar model (docs/model.md §18):
/// `F_T = F_n μ_f(|Δv|, p) s(|Δv|) Δv/|Δv|`, `s(u)/u` continued by its limit
/// at `u = 0`.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub(crate) struct PlanarContact {
    /// F_n μ_f \[N\].
    pub magnitude: f64,
    /// Transmitted force vector \[N\]: acts +F on layer N, −F on the sub-block.
    pub force: [f64; 2],
    /// Slip speed |Δv| [m/s].
    pub speed: f64,
    /// `d(F_n μ_f s)/d|Δv|` (the 1D slope at |Δv|) [N·s/m].
    pub along: f64,
    /// `F_n μ_f s(|Δv|)/|Δv|` [N·s/m] (its limit at |Δv| = 0).
    pub across: f64,
    /// Unit vector of Δv [-].
    pub dir: [f64; 2],
}

impl PlanarContact {
    /// `∂F/∂Δv` as `[xx, xy, yy]` [N·s/m].
    #[inline]
    pub fn block(&self) -> [f64; 3] {
        isotropic_block(self.along, self.across, self.dir)
    }
}

impl Friction {
    /// The contact force for the slip velocity vector `(dvx, dvy)` [m/s]:
    /// [`Friction::contact`] at `|Δv|`, turned into the direction of Δv.
    /// With `dvy = 0` the x component is [`Friction::contact`]'s force to
    /// the bit (the law is odd in Δv: `s(−u) = −s(u)`).
    #[inline]
    pub(crate) fn contact_planar(
        &self,
        dvx: f64,
        dvy: f64,
        f_n: f64,
        pressure: f64,
    ) -> PlanarContact {
        let u = norm2(dvx, dvy);
        let c = self.contact(u, f_n, pressure);
        if u > 0.0 {
            let dir = [dvx / u, dvy / u];
            PlanarContact {
                magnitude: c.magnitude,
                force: [c.force * dir[0], c.force * dir[1]],
                speed: u,
                along: c.slope,
                across: c.force / u,
                dir,
            }
        } else {
            // s(u)/u → s'(0) and dΦ/du → F_n μ_f(0) s'(0): the two coincide
            PlanarContact {
                magnitude: c.magnitude,
                force: [0.0, 0.0],
                speed: 0.0,
                along: c.slope,
                across: c.slope,
                dir: [1.0, 0.0],
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn viscosity_is_mu0_at_rest_and_slope_matches_difference() {
        let law = Viscous {
            mu0: 200.0,
            a: 5000.0,
            b: 0.5,
            area: 1e-4,
        };
        let s = law.shear(0.0, 0.004, 6e-5);
        assert_eq!(s.viscosity, 200.0);
        assert_eq!(s.force, 0.0);
        for b in [0.3, 0.5, 1.0, 1.7] {
            let law = Viscous { b, ..law };
            for dv in [-2.0f64, -0.01, 0.3, 4.0] {
                let h = 1e-6 * dv.abs();
                let fd = (law.shear(dv + h, 0.004, 6e-5).force
                    - law.shear(dv - h, 0.004, 6e-5).force)
                    / (2.0 * h);
                let an = law.shear(dv, 0.004, 6e-5).slope;
                assert!(
                    (fd - an).abs() <= 1e-6 * an.abs(),
                    "b={b} dv={dv}: {fd} vs {an}"
                );
            }
        }
    }

    /// The viscosity coupling of melting (docs/model.md §16) by hand, at a
    /// water viscosity large enough (50 Pa·s against μ0 = 200 Pa·s) that
    /// every term shows: γ̇ = 0.3/0.004 = 75 1/s, I = 75·6e-5 = 4.5e-3,
    /// μ_slush = 200 + 5000·√I = 535.410 197 Pa·s,
    /// μ = 50 + 0.25·(535.410 197 − 50) = 171.352 549 Pa·s,
    /// F = 1e-4·171.352 549·75 = 1.285 144 12 N, ∂F/∂w = 1e-4·75·485.410 197
    /// = 3.640 576 47 N, ∂F/∂Δv = 1e-4·(50 + 0.25·(150 + 1.5·5000·√I))/0.004
    /// = 5.331 970 59 N·s/m. At w = 1 it is the slush law (both forms of the
    /// exponent), at w = 0 water alone.
    #[test]
    fn weighted_viscosity_by_hand() {
        let close = |got: f64, want: f64, what: &str| {
            assert!(
                (got - want).abs() <= 1e-12 * want.abs(),
                "{what}: {got} vs {want}"
            );
        };
        let law = Viscous {
            mu0: 200.0,
            a: 5000.0,
            b: 0.5,
            area: 1e-4,
        };
        let (s, dfdw) = law.shear_weighted(0.3, 0.004, 6e-5, 0.25, 50.0);
        close(s.rate, 75.0, "rate");
        close(s.viscosity, 171.352_549_156_242_1, "viscosity");
        close(s.force, 1.285_144_118_671_815_8, "force");
        close(dfdw, 3.640_576_474_687_263_5, "dF/dw");
        close(s.slope, 5.331_970_593_359_08, "dF/ddv");
        for b in [0.5, 1.3] {
            let law = Viscous { b, ..law };
            let (one, _) = law.shear_weighted(0.3, 0.004, 6e-5, 1.0, 50.0);
            let plain = law.shear(0.3, 0.004, 6e-5);
            close(one.viscosity, plain.viscosity, "w = 1 viscosity");
            close(one.force, plain.force, "w = 1 force");
            close(one.slope, plain.slope, "w = 1 slope");
            let (zero, _) = law.shear_weighted(-0.3, 0.004, 6e-5, 0.0, 50.0);
            close(zero.viscosity, 50.0, "w = 0 viscosity");
            close(zero.force, -1e-4 * 50.0 * 75.0, "w = 0 force");
            close(zero.slope, 1e-4 * 50.0 / 0.004, "w = 0 slope");
        }
    }

    #[test]
    fn friction_peaks_at_static_value_and_decays_with_slip() {
        let f = Friction::new(&FrictionParams::default());
        let p = 20.94 / 1e-4;
        let stat = f.coefficient(0.0, p);
        // 0.32 * (0.8 + 0.2 exp(-0.419))
        assert!((stat - 0.32 * (0.8 + 0.2 * (-2e-6f64 * p).exp())).abs() < 1e-12);
        assert!(f.coefficient(5.0, p) < f.coefficient(1.0, p));
        assert!(f.coefficient(1.0, p) < stat);
        // sign law: odd and saturating
        let c = f.contact(0.1, 20.0, p);
        let m = f.contact(-0.1, 20.0, p);
        assert!((c.force + m.force).abs() < 1e-12);
        assert!(c.force > 0.99 * c.magnitude);
    }

    #[test]
    fn friction_slope_matches_difference_for_every_option() {
        for sign in [SignLaw::Tanh, SignLaw::Linear] {
            for arg in [
                PressureFactorArgument::Pressure,
                PressureFactorArgument::SlipVelocity,
            ] {
                let f = Friction::new(&FrictionParams {
                    sign,
                    pressure_factor_argument: arg,
                    gamma_p: if arg == PressureFactorArgument::Pressure {
                        2e-6
                    } else {
                        0.7
                    },
                    ..FrictionParams::default()
                });
                for dv in [-3.0, -4e-4, 3e-4, 0.002, 2.5] {
                    let h = 1e-9;
                    let fd = (f.contact(dv + h, 21.0, 2e5).force
                        - f.contact(dv - h, 21.0, 2e5).force)
                        / (2.0 * h);
                    let an = f.contact(dv, 21.0, 2e5).slope;
                    assert!(
                        (fd - an).abs() <= 1e-5 * an.abs().max(1.0),
                        "{sign:?} {arg:?} {dv}: {fd} vs {an}"
                    );
                }
            }
        }
    }

    /// The planar laws reduce to the 1D laws on the x axis to the bit, are
    /// isotropic (a rotated Δv gives the rotated force), and their 2×2
    /// derivative blocks match central differences.
    #[test]
    fn planar_laws_are_the_1d_laws_turned_and_their_blocks_match_differences() {
        let law = Viscous {
            mu0: 200.0,
            a: 5000.0,
            b: 0.5,
            area: 1e-4,
        };
        let f = Friction::new(&FrictionParams::default());
        for dv in [-2.0, -3e-4, 0.0, 4e-4, 0.3] {
            let s1 = law.shear(dv, 0.004, 6e-5);
            let s2 = law.shear_planar(dv, 0.0, 0.004, 6e-5);
            assert_eq!(s2.force[0].to_bits(), s1.force.to_bits(), "{dv}");
            assert_eq!(s2.force[1], 0.0);
            assert_eq!(s2.block()[0].to_bits(), s1.slope.to_bits(), "{dv}");
            let c1 = f.contact(dv, 21.0, 2e5);
            let c2 = f.contact_planar(dv, 0.0, 21.0, 2e5);
            assert_eq!(c2.force[0], c1.force, "{dv}");
            assert_eq!(c2.block()[0].to_bits(), c1.slope.to_bits(), "{dv}");
        }
        // isotropy: Δv turned by θ gives F turned by θ, the same magnitude
        let th: f64 = 0.7;
        let (c, s) = (th.cos(), th.sin());
        for dv in [-0.8, 2e-4, 1.5] {
            let a = f.contact_planar(dv, 0.0, 21.0, 2e5);
            let b = f.contact_planar(dv * c, dv * s, 21.0, 2e5);
            assert!((b.force[0] - a.force[0] * c).abs() < 1e-14 * a.magnitude);
            assert!((b.force[1] - a.force[0] * s).abs() < 1e-14 * a.magnitude);
            let a = law.shear_planar(dv, 0.0, 0.004, 6e-5);
            let b = law.shear_planar(dv * c, dv * s, 0.004, 6e-5);
            let m = a.force[0].abs();
            assert!((b.force[0] - a.force[0] * c).abs() < 1e-13 * m, "{dv}");
            assert!((b.force[1] - a.force[0] * s).abs() < 1e-13 * m, "{dv}");
        }
        // blocks against central differences, off the axes
        let fd = |g: &dyn Fn(f64, f64) -> [f64; 2], x: f64, y: f64| {
            let h = 1e-7 * x.abs().max(y.abs());
            let (px, mx) = (g(x + h, y), g(x - h, y));
            let (py, my) = (g(x, y + h), g(x, y - h));
            [
                (px[0] - mx[0]) / (2.0 * h),
                (py[0] - my[0]) / (2.0 * h),
                (px[1] - mx[1]) / (2.0 * h),
                (py[1] - my[1]) / (2.0 * h),
            ]
        };
        for (x, y) in [(0.3, -0.2), (-2e-3, 1.2e-3), (1.5, 0.9)] {
            let g = |x: f64, y: f64| f.contact_planar(x, y, 21.0, 2e5).force;
            let d = fd(&g, x, y);
            let b = f.contact_planar(x, y, 21.0, 2e5).block();
            for (got, want) in [(b[0], d[0]), (b[1], d[1]), (b[1], d[2]), (b[2], d[3])] {
                assert!(
                    (got - want).abs() <= 1e-5 * b[0].abs().max(b[2].abs()),
                    "contact {x} {y}: {got} vs {want}"
                );
            }
            let g = |x: f64, y: f64| law.shear_planar(x, y, 0.004, 6e-5).force;
            let d = fd(&g, x, y);
            let b = law.shear_planar(x, y, 0.004, 6e-5).block();
            for (got, want) in [(b[0], d[0]), (b[1], d[1]), (b[1], d[2]), (b[2], d[3])] {
                assert!(
                    (got - want).abs() <= 1e-6 * b[0].abs().max(b[2].abs()),
                    "shear {x} {y}: {got} vs {want}"
                );
            }
        }
        // at Δv = 0 the contact's block is F_n μ_f(0)/ε_v in every direction
        let z = f.contact_planar(0.0, 0.0, 21.0, 2e5);
        let want = 21.0 * f.coefficient(0.0, 2e5) / 1e-3;
        assert!((z.along - want).abs() < 1e-9 * want && z.across == z.along);
        assert_eq!(z.force, [0.0, 0.0]);
    }
}
