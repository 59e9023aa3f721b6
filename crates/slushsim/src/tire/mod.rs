//! The Magic Formula 6.1 tire (docs/model.md §19; Pacejka, *Tire and
//! Vehicle Dynamics*, 3rd ed., section 4.3.2): its coefficients
//! ([`coefficients`]), its equations ([`formula`]), the `.tir` property
//! file that carries it into a vehicle simulation ([`file`](mod@file)) and its fit to
//! steady-state points of F_x, F_y and M_z over load, slip and slip angle
//! ([`fit`]).
//!
//! No I/O: the file functions take and return text.
//!
//! ```
//! use slushsim::tire::{evaluate, Mf61};
//! let mut t = Mf61::neutral(4000.0, 0.3, 13.3);
//! let c = &mut t.coefficients;
//! (c.PCX1, c.PDX1, c.PKX1) = (1.6, 0.3, 6.0);
//! // F_x = D sin(C atan(B κ)) with D = 0.3·4000 N, B = 6/(1.6·0.3)
//! let f = evaluate(&t, 0.05, 0.0, 4000.0).unwrap();
//! let want = 1200.0 * (1.6 * (12.5f64 * 0.05).atan()).sin();
//! assert!((f.fx - want).abs() < 1e-6);
//! assert!(evaluate(&t, 0.05, 0.0, -1.0).is_err());
//! ```

pub mod coefficients;
pub mod error;
pub mod file;
pub mod fit;
pub mod formula;
pub mod measured;
mod point;
pub mod solve;

pub use coefficients::{Coefficients, Info, Mf61, Section};
pub use error::{ConditionError, GroupEvalError, TirError, TireFitError};
pub use file::{Channel, Header, Ranges, ReadTire, Residual, TireFile, read_tir, write_tir};
pub use fit::{FitOptions, Mf61Fit, fit_mf61};
pub use formula::Forces;
pub use point::TirePoint;

/// Largest |slip angle| of a condition \[rad\]: 60° (beyond it tan α, the
/// slip of eq. 4.E3, grows without bound and no tire test goes there).
pub(crate) const MAX_SLIP_ANGLE: f64 = std::f64::consts::FRAC_PI_3;

/// Checks a steady condition: κ finite, |α| ≤ 60°, F_z finite and > 0.
pub fn check_condition(kappa: f64, alpha: f64, fz: f64) -> Result<(), ConditionError> {
    let bad = |what, value, valid| Err(ConditionError::Bad { what, value, valid });
    if !kappa.is_finite() {
        return bad("kappa", kappa, "a finite longitudinal slip");
    }
    if !(alpha.is_finite() && alpha.abs() <= MAX_SLIP_ANGLE) {
        return bad(
            "alpha",
            alpha,
            "a finite slip angle within ±60° (±1.0472 rad)",
        );
    }
    if !(fz.is_finite() && fz > 0.0) {
        return bad("F_z", fz, "a finite wheel load > 0 N");
    }
    Ok(())
}

/// The forces of `tire` at slip κ [-], slip angle α \[rad\] and load F_z
/// \[N\] (the equations of [`formula`]), or why the condition is refused
/// ([`check_condition`]).
pub fn evaluate(tire: &Mf61, kappa: f64, alpha: f64, fz: f64) -> Result<Forces, ConditionError> {
    check_condition(kappa, alpha, fz)?;
    Ok(tire.forces_unchecked(kappa, alpha, fz))
}
