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
pub const EPSILON: f64 = 1e-6;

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

impl Mf61 {
    /// The forces at slip κ [-], slip angle α \[rad\] and load F_z \[N\],
    /// unchecked: the caller ensures `F_z > 0`, `|α| < π/2`, finite inputs
    /// ([`super::evaluate`] checks them).
    pub fn forces_unchecked(&self, kappa: f64, alpha: f64, fz: f64) -> Forces {
        let c = &self.coefficients;
        let fz0 = self.fnomin; // F'_z0 = λ_Fz0 F_z0, λ = 1 (4.E1)
        let r0 = self.unloaded_radius;
        let dfz = (fz - fz0) / fz0; // (4.E2a)
        let dpi = (self.inflpres - self.nompres) / self.nompres; // (4.E2b)
        let alpha_s = alpha.tan(); // α* (4.E3), V_cx > 0
        let cos_a = alpha.cos(); // cos'(α) = V_cx / V_c (4.E6)

        // --- pure longitudinal slip (4.E9–4.E18)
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
        let kappa_x = kappa + shx; // (4.E10)
        let ex =
            ((c.PEX1 + c.PEX2 * dfz + c.PEX3 * dfz * dfz) * (1.0 - c.PEX4 * sgn(kappa_x))).min(1.0); // (4.E14)
        let fx0 = sine_form(bx, cx, dx, ex, kappa_x) + svx; // (4.E9)

        // --- pure lateral slip (4.E19–4.E30), γ = 0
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
        let alpha_y = alpha_s + shy; // (4.E20)
        let ey = ((c.PEY1 + c.PEY2 * dfz) * (1.0 - c.PEY3 * sgn(alpha_y))).min(1.0); // (4.E24)
        let fy0 = sine_form(by, cy, dy, ey, alpha_y) + svy; // (4.E19)

        // --- combined slip, longitudinal (4.E50–4.E57)
        let bxa = c.RBX1 * (c.RBX2 * kappa).atan().cos(); // (4.E54)
        let cxa = c.RCX1; // (4.E55)
        let exa = (c.REX1 + c.REX2 * dfz).min(1.0); // (4.E56)
        let shxa = c.RHX1; // (4.E57)
        let alpha_sx = alpha_s + shxa; // (4.E53)
        let gxa0 = cosine_form(bxa, cxa, exa, shxa); // (4.E52)
        let gxa = cosine_form(bxa, cxa, exa, alpha_sx) / gxa0; // (4.E51)
        let fx = gxa * fx0; // (4.E50)

        // --- combined slip, lateral (4.E58–4.E67)
        let dvyk = muy * fz * (c.RVY1 + c.RVY2 * dfz) * (c.RVY4 * alpha_s).atan().cos(); // (4.E67)
        let svyk = dvyk * (c.RVY5 * (c.RVY6 * kappa).atan()).sin(); // (4.E66)
        let shyk = c.RHY1 + c.RHY2 * dfz; // (4.E65)
        let eyk = (c.REY1 + c.REY2 * dfz).min(1.0); // (4.E64)
        let cyk = c.RCY1; // (4.E63)
        let byk = c.RBY1 * (c.RBY2 * (alpha_s - c.RBY3)).atan().cos(); // (4.E62)
        let kappa_s = kappa + shyk; // (4.E61)
        let gyk0 = cosine_form(byk, cyk, eyk, shyk); // (4.E60)
        let gyk = cosine_form(byk, cyk, eyk, kappa_s) / gyk0; // (4.E59)
        let fy = gyk * fy0 + svyk; // (4.E58)

        // --- aligning moment (4.E31–4.E49 pure, 4.E71–4.E78 combined)
        let kya_p = kya + EPSILON * sgn(kya); // K'_yα (4.E39)
        let sht = c.QHZ1 + c.QHZ2 * dfz; // (4.E35)
        let alpha_t = alpha_s + sht; // (4.E34)
        let bt = c.QBZ1 + c.QBZ2 * dfz + c.QBZ3 * dfz * dfz; // (4.E40)
        let ct = c.QCZ1; // (4.E41)
        let dt = fz * (r0 / fz0) * (c.QDZ1 + c.QDZ2 * dfz) * (1.0 - c.PPZ1 * dpi); // (4.E42, 4.E43)
        let et = ((c.QEZ1 + c.QEZ2 * dfz + c.QEZ3 * dfz * dfz)
            * (1.0 + c.QEZ4 * std::f64::consts::FRAC_2_PI * (bt * ct * alpha_t).atan()))
        .min(1.0); // (4.E44)
        let shf = shy + svy / kya_p; // (4.E38)
        let alpha_r = alpha_s + shf; // (4.E37)
        let br = c.QBZ9 + c.QBZ10 * by * cy; // (4.E45)
        let cr = 1.0; // ζ_7 (4.E46)
        let dr = fz * r0 * (c.QDZ6 + c.QDZ7 * dfz) * cos_a; // (4.E47)
        // equivalent slip angles of combined slip (4.E77, 4.E78)
        let k2 = (kxk / kya_p).powi(2) * kappa * kappa;
        let alpha_t_eq = (alpha_t * alpha_t + k2).sqrt() * sgn(alpha_t);
        let alpha_r_eq = (alpha_r * alpha_r + k2).sqrt() * sgn(alpha_r);
        let trail = dt * cosine_form(bt, ct, et, alpha_t_eq) * cos_a; // (4.E73), t_0 (4.E33) at κ = 0
        let mzr = dr * (cr * (br * alpha_r_eq).atan()).cos(); // (4.E75), M_zr0 (4.E36) at κ = 0
        let s = r0 * (c.SSZ1 + c.SSZ2 * fy / fz0); // (4.E76)
        let fy_p = fy - svyk; // F'_y (4.E74)
        let mz = -trail * fy_p + mzr + s * fx; // (4.E71, 4.E72)

        Forces {
            fx,
            fy,
            mz,
            fx0,
            fy0,
            trail,
            mzr,
            kxk,
            kya,
            gxa,
            gyk,
            svyk,
        }
    }
}
