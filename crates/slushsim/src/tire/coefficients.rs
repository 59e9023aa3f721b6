//! The coefficient set of an MF 6.1 tire property file (Pacejka, *Tire and
//! Vehicle Dynamics*, 3rd ed., section 4.3.2; docs/model.md §19) and the
//! operating data it is nominal at.
//!
//! Every coefficient of the file's six coefficient sections is a field, named
//! as in the file (`PCX1`, …) so that the equations of [`super::formula`]
//! read like the book's. Each has a *neutral* value: the one that removes its
//! term (0 for a coefficient, 1 for a scaling factor λ), except the two whose
//! zero is singular (`PKY2`, a divisor, and `PKY4`, the exponent-like factor
//! of the cornering stiffness's load curve: see [`NEUTRAL_PKY`]). A
//! coefficient that the data do not determine keeps its neutral value.

use serde::{Deserialize, Serialize};

/// A section of the property file holding coefficients.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum Section {
    /// `[SCALING_COEFFICIENTS]`: the λ scaling factors.
    Scaling,
    /// `[LONGITUDINAL_COEFFICIENTS]`: the longitudinal force F_x (`PCX1`, `PDX1`, …).
    Longitudinal,
    /// `[OVERTURNING_COEFFICIENTS]`: the overturning moment M_x.
    Overturning,
    /// `[LATERAL_COEFFICIENTS]`: the lateral force F_y.
    Lateral,
    /// `[ROLLING_COEFFICIENTS]`: the rolling resistance moment M_y.
    Rolling,
    /// `[ALIGNING_COEFFICIENTS]`: the aligning moment M_z.
    Aligning,
}

impl Section {
    /// The section's name in the file, without brackets.
    pub fn name(self) -> &'static str {
        match self {
            Section::Scaling => "SCALING_COEFFICIENTS",
            Section::Longitudinal => "LONGITUDINAL_COEFFICIENTS",
            Section::Overturning => "OVERTURNING_COEFFICIENTS",
            Section::Lateral => "LATERAL_COEFFICIENTS",
            Section::Rolling => "ROLLING_COEFFICIENTS",
            Section::Aligning => "ALIGNING_COEFFICIENTS",
        }
    }

    /// All sections in file order.
    pub(crate) const ALL: [Section; 6] = [
        Section::Scaling,
        Section::Longitudinal,
        Section::Overturning,
        Section::Lateral,
        Section::Rolling,
        Section::Aligning,
    ];
}

/// One coefficient's entry in [`Coefficients::INFO`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Info {
    /// Name in the file (upper case), e.g. `PCX1`.
    pub name: &'static str,
    /// Section that holds it.
    pub section: Section,
    /// Neutral value: the one that removes its term.
    pub neutral: f64,
    /// Whether the evaluator of this crate uses it (camber, turn slip and
    /// the overturning and rolling moments are outside the model: camber is
    /// zero, so their coefficients have no effect here and are written at
    /// their neutral values).
    pub used: bool,
    /// What it is, with its unit.
    pub what: &'static str,
}

/// `PKY2 = 1`, `PKY4 = 2` when the lateral load dependence is not
/// determined. With them the cornering stiffness (eq. 4.E25)
/// `K_yα = PKY1·F_z0·sin(PKY4·atan(F_z/(PKY2·F_z0)))` is `PKY1·F_z0` at the
/// nominal load and flat there (the maximum of `sin(2·atan x)` is at x = 1):
/// the MF 5.2 form (where the 2 was fixed) with its peak at the nominal
/// load. `PKY2 = 0` would divide by zero.
pub const NEUTRAL_PKY: (f64, f64) = (1.0, 2.0);

macro_rules! coefficients {
    ($( $section:ident { $( $name:ident = $neutral:expr, $used:expr, $what:literal; )* } )*) => {
        /// The coefficients of an MF 6.1 property file (see the module doc).
        // each field's doc is its description in the .tir file, whose units
        // in brackets ("[rad]") are not intra-doc links
        #[allow(non_snake_case, rustdoc::broken_intra_doc_links)]
        #[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
        pub struct Coefficients {
            $( $( #[doc = $what] pub $name: f64, )* )*
        }

        impl Coefficients {
            /// Every coefficient, in file order.
            pub const INFO: &'static [Info] = &[
                $( $( Info {
                    name: stringify!($name),
                    section: Section::$section,
                    neutral: $neutral,
                    used: $used,
                    what: $what,
                }, )* )*
            ];

            /// All coefficients at their neutral values.
            pub fn neutral() -> Self {
                Coefficients { $( $( $name: $neutral, )* )* }
            }

            /// The coefficient named `name` (upper case), if there is one.
            pub fn get(&self, name: &str) -> Option<f64> {
                match name {
                    $( $( stringify!($name) => Some(self.$name), )* )*
                    _ => None,
                }
            }

            /// A mutable reference to the coefficient named `name`.
            pub fn get_mut(&mut self, name: &str) -> Option<&mut f64> {
                match name {
                    $( $( stringify!($name) => Some(&mut self.$name), )* )*
                    _ => None,
                }
            }
        }
    };
}

coefficients! {
    Scaling {
        LFZO = 1.0, true, "Scale factor of the nominal load F_z0 [-] (must be 1 here).";
        LCX = 1.0, true, "Scale factor of C_x [-].";
        LMUX = 1.0, true, "Scale factor of the peak friction mu_x [-].";
        LEX = 1.0, true, "Scale factor of E_x [-].";
        LKX = 1.0, true, "Scale factor of the slip stiffness K_xk [-].";
        LHX = 1.0, true, "Scale factor of S_Hx [-].";
        LVX = 1.0, true, "Scale factor of S_Vx [-].";
        LCY = 1.0, true, "Scale factor of C_y [-].";
        LMUY = 1.0, true, "Scale factor of the peak friction mu_y [-].";
        LEY = 1.0, true, "Scale factor of E_y [-].";
        LKY = 1.0, true, "Scale factor of the cornering stiffness K_ya [-].";
        LKYC = 1.0, true, "Scale factor of the camber stiffness [-].";
        LKZC = 1.0, true, "Scale factor of the camber moment stiffness [-].";
        LHY = 1.0, true, "Scale factor of S_Hy [-].";
        LVY = 1.0, true, "Scale factor of S_Vy [-].";
        LTR = 1.0, true, "Scale factor of the pneumatic trail peak [-].";
        LRES = 1.0, true, "Scale factor of the residual moment offset [-].";
        LXAL = 1.0, true, "Scale factor of the alpha influence on F_x [-].";
        LYKA = 1.0, true, "Scale factor of the kappa influence on F_y [-].";
        LVYKA = 1.0, true, "Scale factor of the kappa-induced side force S_Vyk [-].";
        LS = 1.0, true, "Scale factor of the moment arm of F_x [-].";
        LMX = 1.0, true, "Scale factor of the overturning moment [-].";
        LVMX = 1.0, true, "Scale factor of the overturning moment offset [-].";
        LMY = 1.0, true, "Scale factor of the rolling resistance moment [-].";
        LMP = 1.0, true, "Scale factor of the parking moment [-].";
    }
    Longitudinal {
        PCX1 = 0.0, true, "Shape factor C_x [-] (eq. 4.E11).";
        PDX1 = 0.0, true, "Peak friction mu_x at the nominal load [-] (eq. 4.E13).";
        PDX2 = 0.0, true, "Variation of mu_x with the load, per dfz [-] (eq. 4.E13).";
        PDX3 = 0.0, false, "Variation of mu_x with camber squared [1/rad^2].";
        PEX1 = 0.0, true, "Curvature factor E_x at the nominal load [-] (eq. 4.E14).";
        PEX2 = 0.0, true, "Variation of E_x with the load, per dfz [-] (eq. 4.E14).";
        PEX3 = 0.0, true, "Variation of E_x with the load, per dfz^2 [-] (eq. 4.E14).";
        PEX4 = 0.0, true, "Asymmetry of E_x between traction and braking [-] (eq. 4.E14).";
        PKX1 = 0.0, true, "Slip stiffness K_xk/F_z at the nominal load [-] (eq. 4.E15).";
        PKX2 = 0.0, true, "Variation of K_xk/F_z with the load, per dfz [-] (eq. 4.E15).";
        PKX3 = 0.0, true, "Exponent of K_xk/F_z with the load, per dfz [-] (eq. 4.E15).";
        PHX1 = 0.0, true, "Horizontal shift S_Hx at the nominal load [-] (eq. 4.E17).";
        PHX2 = 0.0, true, "Variation of S_Hx with the load, per dfz [-] (eq. 4.E17).";
        PVX1 = 0.0, true, "Vertical shift S_Vx/F_z at the nominal load [-] (eq. 4.E18).";
        PVX2 = 0.0, true, "Variation of S_Vx/F_z with the load, per dfz [-] (eq. 4.E18).";
        PPX1 = 0.0, true, "Variation of K_xk with the inflation pressure, per dp_i [-] (eq. 4.E15).";
        PPX2 = 0.0, true, "Variation of K_xk with the inflation pressure, per dp_i^2 [-] (eq. 4.E15).";
        PPX3 = 0.0, true, "Variation of mu_x with the inflation pressure, per dp_i [-] (eq. 4.E13).";
        PPX4 = 0.0, true, "Variation of mu_x with the inflation pressure, per dp_i^2 [-] (eq. 4.E13).";
        RBX1 = 0.0, true, "Slope factor of the combined-slip reduction G_xa [-] (eq. 4.E54).";
        RBX2 = 0.0, true, "Variation of that slope with kappa [-] (eq. 4.E54).";
        RBX3 = 0.0, false, "Variation of that slope with camber squared [1/rad^2].";
        RCX1 = 0.0, true, "Shape factor of G_xa [-] (eq. 4.E55).";
        REX1 = 0.0, true, "Curvature factor of G_xa [-] (eq. 4.E56).";
        REX2 = 0.0, true, "Variation of that curvature with the load, per dfz [-] (eq. 4.E56).";
        RHX1 = 0.0, true, "Horizontal shift of G_xa [-] (eq. 4.E57).";
    }
    Overturning {
        QSX1 = 0.0, false, "Overturning moment offset [-].";
        QSX2 = 0.0, false, "Camber-induced overturning moment [-].";
        QSX3 = 0.0, false, "Overturning moment from the lateral force [-].";
        QSX4 = 0.0, false, "Mixed load, lateral force and camber on M_x [-].";
        QSX5 = 0.0, false, "Load effect on M_x with lateral force and camber [-].";
        QSX6 = 0.0, false, "B-factor of the load with M_x [-].";
        QSX7 = 0.0, false, "Camber with load on M_x [-].";
        QSX8 = 0.0, false, "Lateral force with load on M_x [-].";
        QSX9 = 0.0, false, "B-factor of the lateral force with load on M_x [-].";
        QSX10 = 0.0, false, "Vertical force with camber on M_x [-].";
        QSX11 = 0.0, false, "B-factor of the vertical force with camber on M_x [-].";
        QSX12 = 0.0, false, "Camber squared induced overturning moment [-].";
        QSX13 = 0.0, false, "Lateral force induced overturning moment [-].";
        QSX14 = 0.0, false, "Lateral force induced overturning moment with camber [-].";
        PPMX1 = 0.0, false, "Influence of the inflation pressure on M_x [-].";
    }
    Lateral {
        PCY1 = 0.0, true, "Shape factor C_y [-] (eq. 4.E21).";
        PDY1 = 0.0, true, "Peak friction mu_y at the nominal load [-] (eq. 4.E23).";
        PDY2 = 0.0, true, "Variation of mu_y with the load, per dfz [-] (eq. 4.E23).";
        PDY3 = 0.0, false, "Variation of mu_y with camber squared [1/rad^2].";
        PEY1 = 0.0, true, "Curvature factor E_y at the nominal load [-] (eq. 4.E24).";
        PEY2 = 0.0, true, "Variation of E_y with the load, per dfz [-] (eq. 4.E24).";
        PEY3 = 0.0, true, "Asymmetry of E_y in the slip angle's sign [-] (eq. 4.E24).";
        PEY4 = 0.0, false, "Variation of E_y's asymmetry with camber [1/rad].";
        PEY5 = 0.0, false, "Variation of E_y with camber squared [1/rad^2].";
        PKY1 = 0.0, true, "Cornering stiffness K_ya/F_z0, its maximum over the load [-] (eq. 4.E25; < 0 in ISO signs).";
        PKY2 = NEUTRAL_PKY.0, true, "Load at which K_ya peaks, per F_z0 (with PKY4 = 2) [-] (eq. 4.E25).";
        PKY3 = 0.0, false, "Variation of K_ya with camber [1/rad].";
        PKY4 = NEUTRAL_PKY.1, true, "Curvature of K_ya over the load [-] (eq. 4.E25).";
        PKY5 = 0.0, false, "Peak load of K_ya with camber squared [1/rad^2].";
        PKY6 = 0.0, false, "Camber stiffness K_yg/F_z [1/rad].";
        PKY7 = 0.0, false, "Variation of the camber stiffness with the load [1/rad].";
        PHY1 = 0.0, true, "Horizontal shift S_Hy at the nominal load [rad] (eq. 4.E27).";
        PHY2 = 0.0, true, "Variation of S_Hy with the load, per dfz [rad] (eq. 4.E27).";
        PVY1 = 0.0, true, "Vertical shift S_Vy/F_z at the nominal load [-] (eq. 4.E29).";
        PVY2 = 0.0, true, "Variation of S_Vy/F_z with the load, per dfz [-] (eq. 4.E29).";
        PVY3 = 0.0, false, "Variation of S_Vy/F_z with camber [1/rad].";
        PVY4 = 0.0, false, "Variation of S_Vy/F_z with camber and load [1/rad].";
        PPY1 = 0.0, true, "Variation of K_ya's maximum with the inflation pressure [-] (eq. 4.E25).";
        PPY2 = 0.0, true, "Variation of K_ya's peak load with the inflation pressure [-] (eq. 4.E25).";
        PPY3 = 0.0, true, "Variation of mu_y with the inflation pressure, per dp_i [-] (eq. 4.E23).";
        PPY4 = 0.0, true, "Variation of mu_y with the inflation pressure, per dp_i^2 [-] (eq. 4.E23).";
        PPY5 = 0.0, false, "Variation of the camber stiffness with the inflation pressure [-].";
        RBY1 = 0.0, true, "Slope factor of the combined-slip reduction G_yk [-] (eq. 4.E62).";
        RBY2 = 0.0, true, "Variation of that slope with alpha [-] (eq. 4.E62).";
        RBY3 = 0.0, true, "Shift of alpha in that slope [rad] (eq. 4.E62).";
        RBY4 = 0.0, false, "Variation of that slope with camber squared [1/rad^2].";
        RCY1 = 0.0, true, "Shape factor of G_yk [-] (eq. 4.E63).";
        REY1 = 0.0, true, "Curvature factor of G_yk [-] (eq. 4.E64).";
        REY2 = 0.0, true, "Variation of that curvature with the load, per dfz [-] (eq. 4.E64).";
        RHY1 = 0.0, true, "Horizontal shift of G_yk [-] (eq. 4.E65).";
        RHY2 = 0.0, true, "Variation of that shift with the load, per dfz [-] (eq. 4.E65).";
        RVY1 = 0.0, true, "Kappa-induced side force S_Vyk/(mu_y F_z) at the nominal load [-] (eq. 4.E67).";
        RVY2 = 0.0, true, "Variation of S_Vyk/(mu_y F_z) with the load, per dfz [-] (eq. 4.E67).";
        RVY3 = 0.0, false, "Variation of S_Vyk/(mu_y F_z) with camber [1/rad].";
        RVY4 = 0.0, true, "Variation of S_Vyk with alpha [-] (eq. 4.E67).";
        RVY5 = 0.0, true, "Variation of S_Vyk with kappa: shape [-] (eq. 4.E66).";
        RVY6 = 0.0, true, "Variation of S_Vyk with kappa: slope [-] (eq. 4.E66).";
    }
    Rolling {
        QSY1 = 0.0, false, "Rolling resistance moment coefficient [-].";
        QSY2 = 0.0, false, "Rolling resistance moment from F_x [-].";
        QSY3 = 0.0, false, "Rolling resistance moment from the speed [-].";
        QSY4 = 0.0, false, "Rolling resistance moment from the speed^4 [-].";
        QSY5 = 0.0, false, "Rolling resistance moment from camber squared [-].";
        QSY6 = 0.0, false, "Rolling resistance moment from camber squared and load [-].";
        QSY7 = 0.0, false, "Load exponent of the rolling resistance moment [-].";
        QSY8 = 0.0, false, "Pressure exponent of the rolling resistance moment [-].";
    }
    Aligning {
        QBZ1 = 0.0, true, "Trail slope factor B_t at the nominal load [-] (eq. 4.E40).";
        QBZ2 = 0.0, true, "Variation of B_t with the load, per dfz [-] (eq. 4.E40).";
        QBZ3 = 0.0, true, "Variation of B_t with the load, per dfz^2 [-] (eq. 4.E40).";
        QBZ4 = 0.0, false, "Variation of B_t with camber [1/rad].";
        QBZ5 = 0.0, false, "Variation of B_t with |camber| [1/rad].";
        QBZ9 = 0.0, true, "Slope factor B_r of the residual moment [-] (eq. 4.E45).";
        QBZ10 = 0.0, true, "Slope factor B_r of the residual moment per B_y C_y [-] (eq. 4.E45).";
        QCZ1 = 0.0, true, "Shape factor C_t of the trail [-] (eq. 4.E41).";
        QDZ1 = 0.0, true, "Peak trail D_t/R_0 at the nominal load [-] (eq. 4.E42).";
        QDZ2 = 0.0, true, "Variation of the peak trail with the load, per dfz [-] (eq. 4.E42).";
        QDZ3 = 0.0, false, "Variation of the peak trail with camber [1/rad].";
        QDZ4 = 0.0, false, "Variation of the peak trail with camber squared [1/rad^2].";
        QDZ6 = 0.0, true, "Peak residual moment D_r/(F_z R_0) at the nominal load [-] (eq. 4.E47).";
        QDZ7 = 0.0, true, "Variation of the peak residual moment with the load, per dfz [-] (eq. 4.E47).";
        QDZ8 = 0.0, false, "Variation of the peak residual moment with camber [1/rad].";
        QDZ9 = 0.0, false, "Variation of the peak residual moment with camber and load [1/rad].";
        QDZ10 = 0.0, false, "Variation of the peak residual moment with camber squared [1/rad^2].";
        QDZ11 = 0.0, false, "Variation of the peak residual moment with camber squared and load [1/rad^2].";
        QEZ1 = 0.0, true, "Trail curvature E_t at the nominal load [-] (eq. 4.E44).";
        QEZ2 = 0.0, true, "Variation of E_t with the load, per dfz [-] (eq. 4.E44).";
        QEZ3 = 0.0, true, "Variation of E_t with the load, per dfz^2 [-] (eq. 4.E44).";
        QEZ4 = 0.0, true, "Variation of E_t with the sign-like atan(B_t C_t alpha_t) [-] (eq. 4.E44).";
        QEZ5 = 0.0, false, "Variation of E_t with camber [1/rad].";
        QHZ1 = 0.0, true, "Trail slip-angle shift S_Ht at the nominal load [rad] (eq. 4.E35).";
        QHZ2 = 0.0, true, "Variation of S_Ht with the load, per dfz [rad] (eq. 4.E35).";
        QHZ3 = 0.0, false, "Variation of S_Ht with camber [-].";
        QHZ4 = 0.0, false, "Variation of S_Ht with camber and load [-].";
        PPZ1 = 0.0, true, "Variation of the peak trail with the inflation pressure [-] (eq. 4.E42).";
        PPZ2 = 0.0, false, "Variation of the camber residual moment with the inflation pressure [-].";
        SSZ1 = 0.0, true, "Moment arm s/R_0 of F_x [-] (eq. 4.E76).";
        SSZ2 = 0.0, true, "Variation of s/R_0 with F_y/F_z0 [-] (eq. 4.E76).";
        SSZ3 = 0.0, false, "Variation of s/R_0 with camber [1/rad].";
        SSZ4 = 0.0, false, "Variation of s/R_0 with camber and load [1/rad].";
    }
}

impl Coefficients {
    /// The entry of `name` in [`Self::INFO`].
    pub fn info(name: &str) -> Option<&'static Info> {
        Self::INFO.iter().find(|i| i.name == name)
    }
}

/// Default inflation pressure of the file when the source does not give one
/// \[Pa\]: the paper's drum test, 2.2 bar (docs/model.md §10). The model
/// has no pressure dependence, so every `PP*` coefficient is 0 and the value
/// has no effect; MF 6.1 tools need it to be > 0.
pub const DEFAULT_PRESSURE_PA: f64 = 2.2e5;

/// An MF 6.1 tire: its coefficients and the operating data they are
/// nominal at (the `[MODEL]`, `[DIMENSION]`, `[OPERATING_CONDITIONS]` and
/// `[VERTICAL]` values the equations use).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Mf61 {
    /// Nominal wheel load F_z0 = `FNOMIN` \[N\] (> 0).
    pub fnomin: f64,
    /// Unloaded radius R_0 = `UNLOADED_RADIUS` \[m\] (> 0): the length of
    /// the aligning moment's trail and residual moment (eq. 4.E42, 4.E47).
    pub unloaded_radius: f64,
    /// Reference speed `LONGVL` [m/s] (> 0): the speed of the fitted data.
    pub longvl: f64,
    /// Nominal inflation pressure `NOMPRES` \[Pa\] (> 0).
    pub nompres: f64,
    /// Inflation pressure of the operating condition `INFLPRES` \[Pa\] (> 0).
    pub inflpres: f64,
    /// The coefficients.
    pub coefficients: Coefficients,
}

impl Mf61 {
    /// A tire at load `fnomin` \[N\], radius `unloaded_radius` \[m\] and speed
    /// `longvl` [m/s] with every coefficient neutral (no force) and the
    /// pressure [`DEFAULT_PRESSURE_PA`].
    pub fn neutral(fnomin: f64, unloaded_radius: f64, longvl: f64) -> Self {
        Mf61 {
            fnomin,
            unloaded_radius,
            longvl,
            nompres: DEFAULT_PRESSURE_PA,
            inflpres: DEFAULT_PRESSURE_PA,
            coefficients: Coefficients::neutral(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_are_unique_and_get_agrees_with_the_table() {
        let mut c = Coefficients::neutral();
        for (k, i) in Coefficients::INFO.iter().enumerate() {
            assert!(
                Coefficients::INFO[..k].iter().all(|j| j.name != i.name),
                "{} twice",
                i.name
            );
            assert_eq!(c.get(i.name), Some(i.neutral), "{}", i.name);
            *c.get_mut(i.name).unwrap() = k as f64 + 0.5;
        }
        for (k, i) in Coefficients::INFO.iter().enumerate() {
            assert_eq!(c.get(i.name), Some(k as f64 + 0.5), "{}", i.name);
        }
        assert_eq!(c.get("PCX9"), None);
        assert_eq!(Coefficients::info("PKY4").unwrap().neutral, 2.0);
        // every scaling factor is neutral at 1, every coefficient but PKY2/4 at 0
        for i in Coefficients::INFO {
            let want = match (i.section, i.name) {
                (Section::Scaling, _) => 1.0,
                (_, "PKY2") => 1.0,
                (_, "PKY4") => 2.0,
                _ => 0.0,
            };
            assert_eq!(i.neutral, want, "{}", i.name);
        }
    }
}
