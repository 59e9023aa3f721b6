//! What a tire fit is fitted to: one steady condition and its measured
//! forces. Its own file, below both the fit (fit.rs) and the least-squares
//! groups (solve.rs), which each read it.

use serde::{Deserialize, Serialize};

/// One steady condition and what was measured there (ISO signs).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct TirePoint {
    /// Wheel load F_z \[N\] (> 0).
    pub fz: f64,
    /// Longitudinal slip κ [-].
    pub kappa: f64,
    /// Slip angle α \[rad\] (|α| ≤ 60°).
    pub alpha: f64,
    /// Longitudinal force F_x \[N\], if measured.
    pub fx: Option<f64>,
    /// Lateral force F_y \[N\], if measured.
    pub fy: Option<f64>,
    /// Aligning moment M_z \[N·m\], if measured.
    pub mz: Option<f64>,
}
