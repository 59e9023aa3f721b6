//! The MF 6.1 equations (Pacejka, *Tire and Vehicle Dynamics*, 3rd ed.,
//! section 4.3.2, eqs. 4.E1–4.E78; docs/model.md §19) with camber and turn
//! slip zero (γ = 0, every ζ = 1) and every scaling factor λ = 1, at a
//! forward speed (`V_cx > 0`, so `sgn(V_cx) = 1` and `cos'(α) = V_cx/V_c =
//! cos α`). Signs as in ISO 8855 and MF 6.1 files: `F_x > 0` in traction
//! (κ > 0), `F_y < 0` for α > 0 when `PKY1 < 0`, `M_z > 0` (aligning) then.
//!
//! Inputs: longitudinal slip κ [-], slip angle α \[rad\], wheel load F_z \[N\].
//! Normalised load and pressure (eq. 4.E2a, 4.E2b):
//!
//! ```text
//! dfz = (F_z − F_z0)/F_z0,   dp_i = (p_i − p_i0)/p_i0,   α* = tan α   (4.E3)
//! ```
//!
//! with `F_z0 = FNOMIN`, `p_i = INFLPRES`, `p_i0 = NOMPRES`. The factors
//! `E ≤ 1` of the book are enforced as MF 6.1 tools do, by limiting E to 1
//! (a larger E bends the curve back, a cusp). `sgn(0) = +1` (as the
//! reference implementation MFeval; where it matters, x = 0 multiplies it).
//! `ε = 1e-6` keeps the B factors finite when C·D = 0 (a tire with no
//! lateral coefficients then has `B_y = 0` and no lateral force).

use super::coefficients::Mf61;

/// The small numbers ε_x, ε_y, ε_K of eqs. 4.E16, 4.E26, 4.E39 \[N\].
pub(crate) const EPSILON: f64 = 1e-6;

/// Forces and moment of one steady condition, with the intermediate
/// quantities a fit or a report needs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Forces {
    /// Longitudinal force F_x \[N\] (combined slip, eq. 4.E50).
    pub fx: f64,
    /// Lateral force F_y \[N\] (combined slip, eq. 4.E58).
    pub fy: f64,
    /// Aligning moment M_z \[N·m\] (combined slip, eq. 4.E71).
    pub mz: f64,
    /// Pure-slip longitudinal force F_x0(κ) \[N\] (eq. 4.E9).
    pub fx0: f64,
    /// Pure-slip lateral force F_y0(α) \[N\] (eq. 4.E19).
    pub fy0: f64,
    /// Pneumatic trail t \[m\] (eq. 4.E73; t_0 of eq. 4.E33 at κ = 0).
    pub trail: f64,
    /// Residual moment M_zr \[N·m\] (eq. 4.E75).
    pub mzr: f64,
    /// Longitudinal slip stiffness K_xκ \[N\] (eq. 4.E15).
    pub kxk: f64,
    /// Cornering stiffness K_yα \[N/rad\] (eq. 4.E25).
    pub kya: f64,
    /// Combined-slip weight G_xα of F_x [-] (eq. 4.E51).
    pub gxa: f64,
    /// Combined-slip weight G_yκ of F_y [-] (eq. 4.E59).
    pub gyk: f64,
    /// κ-induced side force S_Vyκ \[N\] (eq. 4.E66).
    pub svyk: f64,
}

/// `sgn(x)` with `sgn(0) = +1`.
fn sgn(x: f64) -> f64 {
    if x >= 0.0 { 1.0 } else { -1.0 }
}

/// The Magic Formula's sine form `D sin(C atan(Bx − E(Bx − atan Bx)))`.
fn sine_form(b: f64, c: f64, d: f64, e: f64, x: f64) -> f64 {
    let bx = b * x;
    d * (c * (bx - e * (bx - bx.atan())).atan()).sin()
}

/// The cosine form `cos(C atan(Bx − E(Bx − atan Bx)))` of the weights and
/// the trail.
fn cosine_form(b: f64, c: f64, e: f64, x: f64) -> f64 {
    let bx = b * x;
    (c * (bx - e * (bx - bx.atan())).atan()).cos()
}

/// What one condition gives every stage, whatever the coefficients: the
/// slip, the normalised load and pressure (4.E2a, 4.E2b, 4.E3, 4.E6).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct Slip {
    /// κ [-].
    kappa: f64,
    /// α* = tan α [-] (4.E3, V_cx > 0).
    alpha_s: f64,
    /// cos'(α) = V_cx / V_c = cos α [-] (4.E6).
    cos_a: f64,
    /// F_z \[N\].
    fz: f64,
    /// dfz = (F_z − F_z0)/F_z0 [-] (4.E2a).
    dfz: f64,
    /// dp_i = (p_i − p_i0)/p_i0 [-] (4.E2b).
    dpi: f64,
}

/// The pure longitudinal stage (4.E9–4.E18).
#[derive(Debug, Clone, Copy, PartialEq)]
struct PureLongitudinal {
    /// F_x0 \[N\] (4.E9).
    fx0: f64,
    /// K_xκ \[N\] (4.E15).
    kxk: f64,
}

/// The pure lateral stage (4.E19–4.E30), γ = 0.
#[derive(Debug, Clone, Copy, PartialEq)]
struct PureLateral {
    /// F_y0 \[N\] (4.E19).
    fy0: f64,
    /// μ_y [-] (4.E23).
    muy: f64,
    /// K_yα \[N/rad\] (4.E25).
    kya: f64,
    /// B_y [-] (4.E26), C_y [-] (4.E21).
    by: f64,
    cy: f64,
    /// S_Hy [-] (4.E27), S_Vy \[N\] (4.E29).
    shy: f64,
    svy: f64,
}

/// The combined-slip weight of F_x (4.E51–4.E57): it depends on the
/// condition and the R·X coefficients only.
#[derive(Debug, Clone, Copy, PartialEq)]
struct CombinedX {
    /// G_xα [-] (4.E51).
    gxa: f64,
}

/// The combined-slip weight of F_y (4.E59–4.E65): it depends on the
/// condition and the RBY, RCY, REY, RHY coefficients only.
#[derive(Debug, Clone, Copy, PartialEq)]
struct CombinedY {
    /// G_yκ [-] (4.E59).
    gyk: f64,
}

/// The factors of the κ-induced side force S_Vyκ = μ_y F_z · `load` ·
/// `alpha` · `kappa` (4.E66, 4.E67) that do not depend on the pure
/// lateral stage, each with its own coefficients.
#[derive(Debug, Clone, Copy, PartialEq)]
struct SideForce {
    /// RVY1 + RVY2·dfz [-] (4.E67).
    load: f64,
    /// cos(atan(RVY4·α*)) [-] (4.E67).
    alpha: f64,
    /// sin(RVY5·atan(RVY6·κ)) [-] (4.E66).
    kappa: f64,
}

/// The aligning stage (4.E31–4.E49 pure, 4.E71–4.E78 combined).
#[derive(Debug, Clone, Copy, PartialEq)]
struct Aligning {
    /// M_z \[N·m\] (4.E71), t \[m\] (4.E73), M_zr \[N·m\] (4.E75).
    mz: f64,
    trail: f64,
    mzr: f64,
}

/// Which stages of the equations a change of coefficients reaches.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub(super) struct Stages {
    pub longitudinal: bool,
    pub lateral: bool,
    pub combined_x: bool,
    pub combined_y: bool,
    /// The factors of S_Vyκ: RVY1, RVY2 (load), RVY4 (α), RVY5, RVY6 (κ).
    pub side_load: bool,
    pub side_alpha: bool,
    pub side_kappa: bool,
    pub aligning: bool,
}

impl Stages {
    /// Every stage.
    pub(crate) const ALL: Stages = Stages {
        longitudinal: true,
        lateral: true,
        combined_x: true,
        combined_y: true,
        side_load: true,
        side_alpha: true,
        side_kappa: true,
        aligning: true,
    };

    /// The stage whose equations read the coefficient `name`, or every
    /// stage for a name this function does not know (a safe answer).
    pub fn of(name: &str) -> Stages {
        let only = |f: fn(&mut Stages)| {
            let mut s = Stages::default();
            f(&mut s);
            s
        };
        let head = name.get(..3).unwrap_or("");
        match head {
            "PCX" | "PDX" | "PEX" | "PKX" | "PHX" | "PVX" | "PPX" => {
                only(|s| s.longitudinal = true)
            }
            "PCY" | "PDY" | "PEY" | "PKY" | "PHY" | "PVY" | "PPY" => only(|s| s.lateral = true),
            "RBX" | "RCX" | "REX" | "RHX" => only(|s| s.combined_x = true),
            "RBY" | "RCY" | "REY" | "RHY" => only(|s| s.combined_y = true),
            "RVY" => match name {
                "RVY1" | "RVY2" => only(|s| s.side_load = true),
                "RVY4" => only(|s| s.side_alpha = true),
                "RVY5" | "RVY6" => only(|s| s.side_kappa = true),
                _ => Stages::ALL,
            },
            "QBZ" | "QCZ" | "QDZ" | "QEZ" | "QHZ" | "SSZ" | "PPZ" => only(|s| s.aligning = true),
            _ => Stages::ALL,
        }
    }

    /// The stages of either.
    pub fn or(self, o: Stages) -> Stages {
        Stages {
            longitudinal: self.longitudinal || o.longitudinal,
            lateral: self.lateral || o.lateral,
            combined_x: self.combined_x || o.combined_x,
            combined_y: self.combined_y || o.combined_y,
            side_load: self.side_load || o.side_load,
            side_alpha: self.side_alpha || o.side_alpha,
            side_kappa: self.side_kappa || o.side_kappa,
            aligning: self.aligning || o.aligning,
        }
    }
}

/// Every stage's outcome at one condition: what [`Mf61::refresh`] keeps of
/// the stages a fit does not change.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct Parts {
    slip: Slip,
    long: PureLongitudinal,
    lat: PureLateral,
    cx: CombinedX,
    cy: CombinedY,
    side: SideForce,
    /// S_Vyκ \[N\] (4.E66).
    svyk: f64,
    /// F_x \[N\] (4.E50), F_y \[N\] (4.E58).
    fx: f64,
    fy: f64,
    al: Aligning,
}

impl Parts {
    /// F_x \[N\].
    pub fn fx(&self) -> f64 {
        self.fx
    }
    /// F_y \[N\].
    pub fn fy(&self) -> f64 {
        self.fy
    }
    /// M_z \[N·m\] (current only when the aligning stage was refreshed
    /// after the others).
    pub fn mz(&self) -> f64 {
        self.al.mz
    }
    fn forces(&self) -> Forces {
        Forces {
            fx: self.fx,
            fy: self.fy,
            mz: self.al.mz,
            fx0: self.long.fx0,
            fy0: self.lat.fy0,
            trail: self.al.trail,
            mzr: self.al.mzr,
            kxk: self.long.kxk,
            kya: self.lat.kya,
            gxa: self.cx.gxa,
            gyk: self.cy.gyk,
            svyk: self.svyk,
        }
    }
}

impl Mf61 {
    /// The forces at slip κ [-], slip angle α \[rad\] and load F_z \[N\],
    /// unchecked: the caller ensures `F_z > 0`, `|α| < π/2`, finite inputs
    /// ([`super::evaluate`] checks them).
    pub fn forces_unchecked(&self, kappa: f64, alpha: f64, fz: f64) -> Forces {
        self.parts(kappa, alpha, fz).forces()
    }

    /// Every stage at one condition (unchecked, as [`Self::forces_unchecked`]).
    pub(super) fn parts(&self, kappa: f64, alpha: f64, fz: f64) -> Parts {
        let slip = self.slip(kappa, alpha, fz);
        let long = self.pure_longitudinal(&slip);
        let lat = self.pure_lateral(&slip);
        let cx = self.combined_x(&slip);
        let cy = self.combined_y(&slip);
        let side = SideForce {
            load: self.side_load(&slip),
            alpha: self.side_alpha(&slip),
            kappa: self.side_kappa(&slip),
        };
        let (svyk, fx, fy) = combine(&slip, &long, &lat, &cx, &cy, &side);
        let al = self.aligning(&slip, &long, &lat, svyk, fx, fy);
        Parts {
            slip,
            long,
            lat,
            cx,
            cy,
            side,
            svyk,
            fx,
            fy,
            al,
        }
    }

    /// Recomputes the stages `stages` of `p` with this tire's coefficients
    /// (the others kept: the caller knows they are unchanged), then F_x,
    /// F_y and, if `stages.aligning`, M_z. Gives the same numbers, to the
    /// bit, as [`Self::parts`] of this tire when the stages kept are this
    /// tire's.
    pub(super) fn refresh(&self, p: &mut Parts, stages: Stages) {
        let s = &p.slip;
        if stages.longitudinal {
            p.long = self.pure_longitudinal(s);
        }
        if stages.lateral {
            p.lat = self.pure_lateral(s);
        }
        if stages.combined_x {
            p.cx = self.combined_x(s);
        }
        if stages.combined_y {
            p.cy = self.combined_y(s);
        }
        if stages.side_load {
            p.side.load = self.side_load(s);
        }
        if stages.side_alpha {
            p.side.alpha = self.side_alpha(s);
        }
        if stages.side_kappa {
            p.side.kappa = self.side_kappa(s);
        }
        (p.svyk, p.fx, p.fy) = combine(s, &p.long, &p.lat, &p.cx, &p.cy, &p.side);
        if stages.aligning {
            p.al = self.aligning(s, &p.long, &p.lat, p.svyk, p.fx, p.fy);
        }
    }

    fn slip(&self, kappa: f64, alpha: f64, fz: f64) -> Slip {
        let fz0 = self.fnomin; // F'_z0 = λ_Fz0 F_z0, λ = 1 (4.E1)
        Slip {
            kappa,
            alpha_s: alpha.tan(),
            cos_a: alpha.cos(),
            fz,
            dfz: (fz - fz0) / fz0,
            dpi: (self.inflpres - self.nompres) / self.nompres,
        }
    }

    /// Pure longitudinal slip (4.E9–4.E18).
    fn pure_longitudinal(&self, s: &Slip) -> PureLongitudinal {
        let c = &self.coefficients;
        let (fz, dfz, dpi) = (s.fz, s.dfz, s.dpi);
        let cx = c.PCX1; // (4.E11)
        let mux = (c.PDX1 + c.PDX2 * dfz) * (1.0 + c.PPX3 * dpi + c.PPX4 * dpi * dpi); // (4.E13)
        let dx = mux * fz; // (4.E12)
        let kxk = fz
            * (c.PKX1 + c.PKX2 * dfz)
            * (c.PKX3 * dfz).exp()
            * (1.0 + c.PPX1 * dpi + c.PPX2 * dpi * dpi); // (4.E15)
        let bx = kxk / (cx * dx + EPSILON * sgn(dx)); // (4.E16)
        let shx = c.PHX1 + c.PHX2 * dfz; // (4.E17)
        let svx = fz * (c.PVX1 + c.PVX2 * dfz); // (4.E18)
        let kappa_x = s.kappa + shx; // (4.E10)
        let ex =
            ((c.PEX1 + c.PEX2 * dfz + c.PEX3 * dfz * dfz) * (1.0 - c.PEX4 * sgn(kappa_x))).min(1.0); // (4.E14)
        let fx0 = sine_form(bx, cx, dx, ex, kappa_x) + svx; // (4.E9)
        PureLongitudinal { fx0, kxk }
    }

    /// Pure lateral slip (4.E19–4.E30), γ = 0.
    fn pure_lateral(&self, s: &Slip) -> PureLateral {
        let c = &self.coefficients;
        let fz0 = self.fnomin;
        let (fz, dfz, dpi) = (s.fz, s.dfz, s.dpi);
        let cy = c.PCY1; // (4.E21)
        let muy = (c.PDY1 + c.PDY2 * dfz) * (1.0 + c.PPY3 * dpi + c.PPY4 * dpi * dpi); // (4.E23)
        let dy = muy * fz; // (4.E22)
        let kya = c.PKY1
            * fz0
            * (1.0 + c.PPY1 * dpi)
            * (c.PKY4 * (fz / fz0 / (c.PKY2 * (1.0 + c.PPY2 * dpi))).atan()).sin(); // (4.E25)
        let by = kya / (cy * dy + EPSILON * sgn(dy)); // (4.E26)
        let shy = c.PHY1 + c.PHY2 * dfz; // (4.E27)
        let svy = fz * (c.PVY1 + c.PVY2 * dfz); // (4.E29)
        let alpha_y = s.alpha_s + shy; // (4.E20)
        let ey = ((c.PEY1 + c.PEY2 * dfz) * (1.0 - c.PEY3 * sgn(alpha_y))).min(1.0); // (4.E24)
        let fy0 = sine_form(by, cy, dy, ey, alpha_y) + svy; // (4.E19)
        PureLateral {
            fy0,
            muy,
            kya,
            by,
            cy,
            shy,
            svy,
        }
    }

    /// The combined-slip weight of F_x (4.E51–4.E57).
    fn combined_x(&self, s: &Slip) -> CombinedX {
        let c = &self.coefficients;
        let bxa = c.RBX1 * (c.RBX2 * s.kappa).atan().cos(); // (4.E54)
        let cxa = c.RCX1; // (4.E55)
        let exa = (c.REX1 + c.REX2 * s.dfz).min(1.0); // (4.E56)
        let shxa = c.RHX1; // (4.E57)
        let alpha_sx = s.alpha_s + shxa; // (4.E53)
        let gxa0 = cosine_form(bxa, cxa, exa, shxa); // (4.E52)
        let gxa = cosine_form(bxa, cxa, exa, alpha_sx) / gxa0; // (4.E51)
        CombinedX { gxa }
    }

    /// The combined-slip weight of F_y (4.E59–4.E65).
    fn combined_y(&self, s: &Slip) -> CombinedY {
        let c = &self.coefficients;
        let dfz = s.dfz;
        let shyk = c.RHY1 + c.RHY2 * dfz; // (4.E65)
        let eyk = (c.REY1 + c.REY2 * dfz).min(1.0); // (4.E64)
        let cyk = c.RCY1; // (4.E63)
        let byk = c.RBY1 * (c.RBY2 * (s.alpha_s - c.RBY3)).atan().cos(); // (4.E62)
        let kappa_s = s.kappa + shyk; // (4.E61)
        let gyk0 = cosine_form(byk, cyk, eyk, shyk); // (4.E60)
        let gyk = cosine_form(byk, cyk, eyk, kappa_s) / gyk0; // (4.E59)
        CombinedY { gyk }
    }

    /// The load factor of S_Vyκ, `RVY1 + RVY2·dfz` (4.E67).
    fn side_load(&self, s: &Slip) -> f64 {
        self.coefficients.RVY1 + self.coefficients.RVY2 * s.dfz
    }

    /// The slip-angle factor of S_Vyκ, `cos(atan(RVY4·α*))` (4.E67).
    fn side_alpha(&self, s: &Slip) -> f64 {
        (self.coefficients.RVY4 * s.alpha_s).atan().cos()
    }

    /// The slip factor of S_Vyκ, `sin(RVY5·atan(RVY6·κ))` (4.E66).
    fn side_kappa(&self, s: &Slip) -> f64 {
        let c = &self.coefficients;
        (c.RVY5 * (c.RVY6 * s.kappa).atan()).sin()
    }

    /// The aligning moment (4.E31–4.E49 pure, 4.E71–4.E78 combined) from
    /// the other stages and F_x, F_y, S_Vyκ.
    fn aligning(
        &self,
        s: &Slip,
        long: &PureLongitudinal,
        lat: &PureLateral,
        svyk: f64,
        fx: f64,
        fy: f64,
    ) -> Aligning {
        let c = &self.coefficients;
        let fz0 = self.fnomin;
        let r0 = self.unloaded_radius;
        let (fz, dfz, dpi, alpha_s, cos_a) = (s.fz, s.dfz, s.dpi, s.alpha_s, s.cos_a);
        let (kya, kxk) = (lat.kya, long.kxk);
        let kya_p = kya + EPSILON * sgn(kya); // K'_yα (4.E39)
        let sht = c.QHZ1 + c.QHZ2 * dfz; // (4.E35)
        let alpha_t = alpha_s + sht; // (4.E34)
        let bt = c.QBZ1 + c.QBZ2 * dfz + c.QBZ3 * dfz * dfz; // (4.E40)
        let ct = c.QCZ1; // (4.E41)
        let dt = fz * (r0 / fz0) * (c.QDZ1 + c.QDZ2 * dfz) * (1.0 - c.PPZ1 * dpi); // (4.E42, 4.E43)
        let et = ((c.QEZ1 + c.QEZ2 * dfz + c.QEZ3 * dfz * dfz)
            * (1.0 + c.QEZ4 * std::f64::consts::FRAC_2_PI * (bt * ct * alpha_t).atan()))
        .min(1.0); // (4.E44)
        let shf = lat.shy + lat.svy / kya_p; // (4.E38)
        let alpha_r = alpha_s + shf; // (4.E37)
        let br = c.QBZ9 + c.QBZ10 * lat.by * lat.cy; // (4.E45)
        let cr = 1.0; // ζ_7 (4.E46)
        let dr = fz * r0 * (c.QDZ6 + c.QDZ7 * dfz) * cos_a; // (4.E47)
        // equivalent slip angles of combined slip (4.E77, 4.E78)
        let k2 = (kxk / kya_p).powi(2) * s.kappa * s.kappa;
        let alpha_t_eq = (alpha_t * alpha_t + k2).sqrt() * sgn(alpha_t);
        let alpha_r_eq = (alpha_r * alpha_r + k2).sqrt() * sgn(alpha_r);
        let trail = dt * cosine_form(bt, ct, et, alpha_t_eq) * cos_a; // (4.E73), t_0 (4.E33) at κ = 0
        let mzr = dr * (cr * (br * alpha_r_eq).atan()).cos(); // (4.E75), M_zr0 (4.E36) at κ = 0
        let ss = r0 * (c.SSZ1 + c.SSZ2 * fy / fz0); // (4.E76)
        let fy_p = fy - svyk; // F'_y (4.E74)
        let mz = -trail * fy_p + mzr + ss * fx; // (4.E71, 4.E72)
        Aligning { mz, trail, mzr }
    }
}

/// F_x (4.E50), S_Vyκ (4.E66, 4.E67) and F_y (4.E58) from the stages.
fn combine(
    s: &Slip,
    long: &PureLongitudinal,
    lat: &PureLateral,
    cx: &CombinedX,
    cy: &CombinedY,
    side: &SideForce,
) -> (f64, f64, f64) {
    let fx = cx.gxa * long.fx0; // (4.E50)
    let dvyk = lat.muy * s.fz * side.load * side.alpha; // (4.E67)
    let svyk = dvyk * side.kappa; // (4.E66)
    let fy = cy.gyk * lat.fy0 + svyk; // (4.E58)
    (svyk, fx, fy)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::tire::Coefficients;

    /// A tire with every used coefficient away from neutral and the
    /// pressure off nominal, so that each term acts.
    fn tire() -> Mf61 {
        let mut t = Mf61::neutral(4000.0, 0.31, 13.3);
        t.inflpres = 1.1 * t.nompres;
        for (k, i) in Coefficients::INFO.iter().enumerate() {
            if i.used && i.section != crate::tire::Section::Scaling {
                *t.coefficients.get_mut(i.name).unwrap() = i.neutral + 0.05 + 0.001 * k as f64;
            }
        }
        // the curvature factors well below their limit of 1
        let c = &mut t.coefficients;
        (c.PEX1, c.PEY1, c.QEZ1, c.REX1, c.REY1) = (-0.5, -0.5, -0.5, -0.5, -0.5);
        c.PKY1 = -15.0;
        t
    }

    const CONDITIONS: [(f64, f64, f64); 4] = [
        (0.1, 0.05, 3000.0),
        (-0.2, -0.1, 5000.0),
        (0.03, 0.2, 4000.0),
        (0.0, 0.0, 4500.0),
    ];

    /// Refreshing the stage a coefficient enters gives the forces of the
    /// changed tire to the bit, and the change is seen (so a coefficient
    /// put in the wrong stage fails here).
    #[test]
    fn a_coefficients_stage_carries_all_of_its_effect() {
        let base = tire();
        for i in Coefficients::INFO.iter().filter(|i| i.used) {
            let mut t = base.clone();
            *t.coefficients.get_mut(i.name).unwrap() *= 1.3;
            let mut stages = Stages::of(i.name);
            stages.aligning = true;
            let mut seen = false;
            for (kappa, alpha, fz) in CONDITIONS {
                let mut p = base.parts(kappa, alpha, fz);
                t.refresh(&mut p, stages);
                let want = t.forces_unchecked(kappa, alpha, fz);
                assert_eq!(p.forces(), want, "{} at {kappa}, {alpha}, {fz}", i.name);
                seen |= want != base.forces_unchecked(kappa, alpha, fz);
            }
            assert!(
                seen || i.section == crate::tire::Section::Scaling,
                "{} has no effect",
                i.name
            );
        }
    }

    #[test]
    fn the_stages_of_a_coefficient() {
        assert_eq!(
            Stages::of("PKX2"),
            Stages {
                longitudinal: true,
                ..Stages::default()
            }
        );
        assert_eq!(
            Stages::of("RVY4"),
            Stages {
                side_alpha: true,
                ..Stages::default()
            }
        );
        assert_eq!(Stages::of("LMUX"), Stages::ALL);
    }
}
