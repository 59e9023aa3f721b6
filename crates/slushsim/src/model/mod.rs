//! The sub-block – slush layers – drum model (docs/model.md §1–9).
//!
//! Integrated state (docs/model.md §1, two changes): `y = [v_1..v_N, v_b, d]`,
//! N + 2 values, in this order because every body then couples only to its
//! neighbours and the Jacobian is tridiagonal (the implicit solver factorises
//! it in O(N)), with
//!
//! - `d = q_b − x_T`, the sub-block deflection, in place of `q_b`. Why: `q_b`
//!   and `x_T = ∫V_T dt` both grow to ≈ 190 m in the reference run while their
//!   difference, the only thing the forces see, is ≈ 1e-4 m. Integrating `q_b`
//!   would make a tolerance relative to 190 m swamp the deflection and cancel
//!   ten digits in `k_e (q_b − x_T)`; `ḋ = v_b − V_T` has neither problem.
//! - the layer displacements `q_i` and `x_T` integrated as quadratures
//!   (`q_i = ∫ v_i dt`, like the heat) instead of as ODE states. They do not
//!   enter any force, so their rows and columns of the 2N + 2 Jacobian are
//!   trivial (`∂q̇_i/∂v_i = 1`, zero columns): carrying them through the LU of
//!   every implicit step would triple its cost for no information. They are
//!   reported at every sample all the same, and `q_b = d + x_T`.
//!
//! With the viscosity coupling of melting, or a column that can gain mass,
//! the ice fraction φ_i and temperature T_i of every layer join the state as
//! `[T_1, φ_1, v_1, …, T_N, φ_N, v_N, v_b, d]` (band (3, 3), see
//! [`thermal`]); otherwise melting is the exact one-way solution from the
//! melt potentials, a quadrature, and the state above is unchanged.
//! `column.formulation = "consistent"` (docs/model.md §15) sets
//! `c_i = c_h·Δh(t)` and the granular inertial number in [`Model::inputs`].
//!
//! Equations of motion (eq. 4, 7, 8, 9, 10 as repaired in docs/model.md §6):
//!
//! ```text
//! m_i v̇_i = −F_{i−1} + F_i − c (v_i − v_ref) − ṁ_i v_i     (F_N := Φ(v_b − v_N))
//! m_b v̇_b = −k_e d − c_e (v_b − V_T) − Φ(v_b − v_N) + m_b ω_T² R_dyn sin γ
//! tan γ = d / R_dyn
//! ```

pub mod column;
pub mod contact;
mod error;
pub mod laws;
pub mod layout;
mod melting;
pub mod params;
pub mod planar;
pub mod signal;
pub mod thermal;

pub use contact::{ContactMode, ContactParams, PassageWindow, PressureDistribution};
pub use layout::StateLayout;
pub use params::*;
pub use planar::LateralObservation;
pub use signal::{Signal, SignalError};
pub use thermal::{ThermalCoupling, ThermalParams};

use column::{Column, ColumnState};
use laws::{Contact, Friction, Shear, Viscous};
use thermal::Thermal;

/// Tire drive: speed given directly or through slip on the drum speed.
#[derive(Debug, Clone)]
enum Tire {
    Speed(Signal),
    Slip(Signal),
}

/// Load: wheel load scaled to the sub-block, or the sub-block load itself.
#[derive(Debug, Clone)]
enum Load {
    Wheel(Signal),
    SubBlock(Signal),
}

/// Everything time-dependent the right-hand side needs at one `t`.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Inputs {
    /// Drum speed V_dr [m/s].
    pub drum_speed: f64,
    /// Tire speed V_T [m/s].
    pub tire_speed: f64,
    /// Slip S_x = (V_T − V_dr)/V_dr [-]; in the planar model
    /// κ = (V_T − V_dr cos α)/(V_dr cos α) (docs/model.md §18).
    pub slip: f64,
    /// Slip angle α \[rad\] (0 in the 1D model).
    pub slip_angle: f64,
    /// Drum surface velocity in the model frame [m/s]: `V_dr (cos α, sin α)`
    /// (`(V_dr, 0)` in the 1D model).
    pub drum_velocity: [f64; 2],
    /// Belt (tire carcass) velocity in the model frame [m/s]: `(V_T, 0)`.
    pub belt_velocity: [f64; 2],
    /// Sub-block load F_n \[N\].
    pub load: f64,
    /// Wheel load F_z \[N\] (F_n·A_print/A when the sub-block load is given).
    pub wheel_load: f64,
    /// Dynamic radius R_dyn \[m\].
    pub radius: f64,
    /// Tire angular velocity ω_T = V_T/R_dyn [rad/s].
    pub omega: f64,
    /// Contact pressure p = F_n/A \[Pa\].
    pub pressure: f64,
    /// Factor turning |γ̇| into the inertial number I.
    pub inertia_scale: f64,
    /// Damping coefficient of every layer c_i [N·s/m]: `layer_damping.coefficient`
    /// (paper column) or `c_h·Δh(t)` (consistent column, docs/model.md §15).
    pub layer_damping: f64,
    /// Column height, density, masses.
    pub column: ColumnState,
}

/// Instantaneous forces and powers at one state (docs/model.md §4, 5, 8, 9).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Observation {
    /// The time-dependent inputs at this state's time.
    pub inputs: Inputs,
    /// Interfaces j = 0..N−1 (0 = drum–layer 1).
    pub shear: Vec<Shear>,
    /// Tire–slush contact.
    pub contact: Contact,
    /// Heat flow of each layer Q_i \[W\] (section 8).
    pub heat: Vec<f64>,
    /// Heat dissipated at each viscous interface P_j \[W\] (j = 0: drum).
    pub interface_heat: Vec<f64>,
    /// Tire contact heat P_T \[W\].
    pub contact_heat: f64,
    /// Budget powers \[W\], section 9.
    pub power: Powers,
    /// The y components of the planar model (empty in the 1D model).
    pub lateral: LateralObservation,
}

/// The power terms of the energy budget \[W\] (docs/model.md §9).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Powers {
    /// P_drum = −F_0·V_dr.
    pub drum: f64,
    /// P_carcass = −[k_e d + c_e (v_b − V_T)]·V_T.
    pub carcass: f64,
    /// P_cf = m_b ω_T² R_dyn sin γ · v_b.
    pub centrifugal: f64,
    /// Σ_j P_j + P_T, all frictional heat.
    pub friction_heat: f64,
    /// P_ce = c_e (v_b − V_T)².
    pub sub_block_damping: f64,
    /// W_damp = Σ c (v_i − v_ref)·v_i.
    pub layer_damping: f64,
    /// W_mass = Σ ½ ṁ_i v_i².
    pub mass_change: f64,
}

impl Powers {
    /// Right-hand side of `d(K + U)/dt` \[W\].
    pub fn net(&self) -> f64 {
        self.drum + self.carcass + self.centrifugal
            - self.friction_heat
            - self.sub_block_damping
            - self.layer_damping
            - self.mass_change
    }
}

/// Layout of the quadrature vector integrated along the state
/// (cumulative heat per layer, layer displacements, budget integrals, tire
/// position).
#[derive(Debug, Clone, Copy)]
pub struct QuadLayout {
    /// Number of slush layers N.
    pub layers: usize,
    /// Whether the planar entries ([`QuadLayout::position_y`],
    /// [`QuadLayout::tire_position_y`]) follow.
    pub planar: bool,
}

impl QuadLayout {
    /// Cumulative heat E_i of layer i (0-based) \[J\].
    pub fn heat(&self, i: usize) -> usize {
        i
    }
    /// Displacement q_i of layer i (0-based) \[m\].
    pub fn position(&self, i: usize) -> usize {
        self.layers + i
    }
    /// Index of W_drum = ∫ P_drum dt \[J\] among the budget integrals.
    pub const DRUM: usize = 0;
    /// Index of W_carcass = ∫ P_carcass dt \[J\].
    pub const CARCASS: usize = 1;
    /// Index of W_centrifugal = ∫ P_cf dt \[J\].
    pub const CENTRIFUGAL: usize = 2;
    /// Index of W_sub_block_damping = ∫ P_ce dt \[J\].
    pub const SUB_BLOCK_DAMPING: usize = 3;
    /// Index of W_layer_damping = ∫ W_damp dt \[J\].
    pub const LAYER_DAMPING: usize = 4;
    /// Index of W_mass_change = ∫ W_mass dt \[J\].
    pub const MASS_CHANGE: usize = 5;
    /// ∫ (|P_drum| + |P_carcass| + |P_cf|) dt: gross energy exchanged at the boundaries.
    pub const GROSS_INPUT: usize = 6;
    /// x_T = ∫ V_T dt.
    pub const TIRE_POSITION: usize = 7;
    /// Index of a budget integral.
    pub fn budget(&self, k: usize) -> usize {
        2 * self.layers + k
    }
    /// Melt potential X_i = ∫ Q_i/(L_f m_i) dt of layer i (0-based) [-]
    /// (docs/model.md §16; see [`thermal`]).
    pub fn potential(&self, i: usize) -> usize {
        2 * self.layers + 8 + i
    }
    /// Ice carried into the column minus ice carried out,
    /// `∫ Σ_i (φ0 max(ṁ_i, 0) + φ_i min(ṁ_i, 0)) dt` \[kg\].
    pub fn ice_exchange(&self) -> usize {
        3 * self.layers + 8
    }
    /// Sensible heat carried out by the slush that leaves,
    /// `−∫ Σ_i min(ṁ_i, 0) c_w T_i dt` \[J\].
    pub fn heat_out(&self) -> usize {
        3 * self.layers + 9
    }
    /// Length of the quadrature vector.
    pub fn len(&self) -> usize {
        if self.planar {
            4 * self.layers + 11
        } else {
            3 * self.layers + 10
        }
    }
    /// Always false: the vector holds at least the budget integrals.
    pub fn is_empty(&self) -> bool {
        false
    }
}

/// The compiled model: validated parameters and drive signals.
#[derive(Debug, Clone)]
pub struct Model {
    params: ModelParams,
    n: usize,
    column: Column,
    viscous: Viscous,
    friction: Friction,
    drum: Signal,
    tire: Tire,
    load: Load,
    radius: Signal,
    /// Rolling contact: the passage the inputs describe (docs/model.md §17).
    passage: Option<PassageWindow>,
    thermal: Thermal,
    /// Whether φ_i and T_i are states of the stiff system (viscosity
    /// coupling, or a column that can gain mass) rather than the exact
    /// one-way solution from the melt potentials.
    thermal_states: bool,
    /// Layer mass of the profile at t = 0 m_i(0) \[kg\] (the melted mass
    /// counts from it).
    layer_mass0: f64,
    /// Where each quantity sits in the state.
    layout: StateLayout,
    /// Slip angle α \[deg\] (`None`: the 1D model, or α = 0 throughout).
    slip_angle: Option<Signal>,
    /// Wheel heading e_w in the model frame (`(1, 0)` unless
    /// [`Model::rotate_frame`] turned it).
    heading: [f64; 2],
    /// `K = R diag(k_e, k_y) Rᵀ` as `[xx, xy, yy]` [N/m] (planar model).
    stiffness_matrix: [f64; 3],
    /// `C = R diag(c_e, c_y) Rᵀ` as `[xx, xy, yy]` [N·s/m] (planar model).
    damping_matrix: [f64; 3],
    /// Whether K or C have off-diagonal entries (a rotated anisotropic block).
    cross_terms: bool,
}

fn compile(spec: &SignalSpec, key: &str, duration: f64) -> Result<Signal, ParamError> {
    let wrap = |e: SignalError| ParamError::new(key, "(signal)", e.to_string());
    match spec {
        SignalSpec::Constant { value } => {
            if value.is_finite() {
                Ok(Signal::Constant(*value))
            } else {
                Err(ParamError::new(
                    format!("{key}.value"),
                    value,
                    "must be a finite number",
                ))
            }
        }
        SignalSpec::Ramp {
            from,
            to,
            t_start,
            t_end,
        } => Signal::ramp(*from, *to, *t_start, t_end.unwrap_or(duration)).map_err(wrap),
        SignalSpec::Table { t, values } => Signal::table(t.clone(), values.clone()).map_err(wrap),
        SignalSpec::Spline {
            t,
            values,
            curvatures,
        } => signal::KnotSpline::new(t.clone(), values.clone(), curvatures.clone())
            .map(Signal::Spline)
            .map_err(wrap),
    }
}

/// Checks that a signal stays inside `(lo, ∞)` over the run.
fn check_min(s: &Signal, key: &str, duration: f64, lo: f64, what: &str) -> Result<(), ParamError> {
    let (min, _) = s.range(0.0, duration);
    if min.is_finite() && min > lo {
        Ok(())
    } else {
        Err(ParamError::new(
            key,
            min,
            format!("{what} (smallest value over the run shown)"),
        ))
    }
}

/// The load signal of the drive: the sub-block's F_n or the wheel's F_z \[N\]
/// (4000 N when neither is given), each checked to stay > 0.
fn compile_load(d: &DriveParams, duration: f64) -> Result<Load, ParamError> {
    Ok(match (&d.sub_block_load, &d.wheel_load) {
        (Some(f), _) => {
            let s = compile(f, "drive.sub_block_load", duration)?;
            check_min(
                &s,
                "drive.sub_block_load",
                duration,
                0.0,
                "load must stay > 0 N",
            )?;
            Load::SubBlock(s)
        }
        (None, Some(f)) => {
            let s = compile(f, "drive.wheel_load", duration)?;
            check_min(
                &s,
                "drive.wheel_load",
                duration,
                0.0,
                "load must stay > 0 N",
            )?;
            Load::Wheel(s)
        }
        (None, None) => Load::Wheel(Signal::Constant(4000.0)),
    })
}

/// The slip angle α \[deg\] of the drive, if given, checked to stay within
/// ±90° over the run.
fn compile_slip_angle(d: &DriveParams, duration: f64) -> Result<Option<Signal>, ParamError> {
    Ok(match &d.slip_angle {
        None => None,
        Some(spec) => {
            let s = compile(spec, "drive.slip_angle", duration)?;
            let (lo, hi) = s.range(0.0, duration);
            if !(lo > -90.0 && hi < 90.0) {
                return Err(ParamError::new(
                    "drive.slip_angle",
                    if lo <= -90.0 { lo } else { hi },
                    "must stay within -90 .. 90 deg (the drum must move forward: cos α > 0; \
                     the extreme value over the run shown)",
                ));
            }
            Some(s)
        }
    })
}

impl Model {
    /// Validates `params` and compiles the drive for a run of `duration` \[s\].
    ///
    /// # Example
    /// ```
    /// use slushsim::model::{Model, ModelParams};
    /// let model = Model::new(ModelParams::default(), 14.0).unwrap();
    /// assert_eq!(model.layers(), 9);
    /// ```
    pub fn new(params: ModelParams, duration: f64) -> Result<Self, ParamError> {
        if !(duration.is_finite() && duration > 0.0) {
            return Err(ParamError::new(
                "run.duration",
                duration,
                "must be a finite number > 0 (s)",
            ));
        }
        params.validate()?;
        let area = params.sub_block.contact_area;
        let column = Column::new(&params.column, area, duration)?;
        let d = &params.drive;
        let drum = compile(&d.drum_speed, "drive.drum_speed", duration)?;
        check_min(
            &drum,
            "drive.drum_speed",
            duration,
            0.0,
            "drum speed must stay > 0 m/s",
        )?;
        let tire = match (&d.tire_speed, &d.slip) {
            (Some(v), _) => Tire::Speed(compile(v, "drive.tire_speed", duration)?),
            (None, Some(s)) => Tire::Slip(compile(s, "drive.slip", duration)?),
            (None, None) => Tire::Slip(Signal::ramp(0.0, 0.30, 0.0, duration).expect("valid")),
        };
        let load = compile_load(d, duration)?;
        let radius = compile(&d.dynamic_radius, "drive.dynamic_radius", duration)?;
        check_min(
            &radius,
            "drive.dynamic_radius",
            duration,
            0.0,
            "radius must stay > 0 m",
        )?;
        let slip_angle = compile_slip_angle(d, duration)?;
        let planar = d.planar
            || slip_angle.as_ref().is_some_and(|s| {
                let (lo, hi) = s.range(0.0, duration);
                lo != 0.0 || hi != 0.0
            });
        let v = &params.viscosity;
        let thermal = Thermal::new(&params.thermal);
        let thermal_states = thermal.coupled || !column.never_gains_mass();
        let layer_mass0 = column.at(0.0).layer_mass;
        let layout = StateLayout::new(params.column.layers, thermal_states, planar);
        let sb = &params.sub_block;
        let mut m = Model {
            thermal,
            thermal_states,
            layer_mass0,
            layout,
            slip_angle: if planar { slip_angle } else { None },
            heading: [1.0, 0.0],
            stiffness_matrix: [sb.stiffness, 0.0, sb.lateral_stiffness()],
            damping_matrix: [sb.damping, 0.0, sb.lateral_damping()],
            cross_terms: false,
            n: params.column.layers,
            viscous: Viscous {
                mu0: v.mu0,
                a: v.a,
                b: v.b,
                area,
            },
            friction: Friction::new(&params.friction),
            column,
            drum,
            tire,
            load,
            radius,
            params,
            passage: None,
        };
        // a constant load: one contact pressure for the whole run
        let load_signal = match &m.load {
            Load::Wheel(s) | Load::SubBlock(s) => s,
        };
        if matches!(load_signal, Signal::Constant(_)) {
            let p = m.contact_pressure(0.0);
            m.friction.fix_pressure(p);
        }
        Ok(m)
    }

    /// Parameters as validated.
    pub fn params(&self) -> &ModelParams {
        &self.params
    }

    /// Number of layers N.
    pub fn layers(&self) -> usize {
        self.n
    }

    /// State dimension: N + 2, 3N + 2 with thermal states; 2N + 4 and
    /// 4N + 4 in the planar model ([`StateLayout`]).
    pub fn dim(&self) -> usize {
        self.layout.dim()
    }

    /// Where each quantity sits in the state.
    pub fn layout(&self) -> &StateLayout {
        &self.layout
    }

    /// Whether this is the planar model (docs/model.md §18): a slip angle
    /// that is not zero throughout, or `drive.planar = true`.
    pub fn is_planar(&self) -> bool {
        self.layout.planar
    }

    /// Index of the deflection d (d_x in the planar model).
    pub fn id(&self) -> usize {
        self.layout.id()
    }
    /// Index of v_i (0-based layer i; v_ix in the planar model). With
    /// thermal states each layer is the block `[T_i, φ_i, v_i]`, so that
    /// every coupling stays within three places of the diagonal (see
    /// [`Model::bandwidth`]).
    #[inline]
    pub fn iv(&self, i: usize) -> usize {
        self.layout.iv(i)
    }
    /// Index of v_b (v_bx in the planar model).
    #[inline]
    pub fn ivb(&self) -> usize {
        self.layout.ivb()
    }
    /// Index of the ice fraction φ_i (thermal states only).
    #[inline]
    pub fn iphi(&self, i: usize) -> usize {
        self.layout.iphi(i)
    }
    /// Index of the temperature T_i (thermal states only).
    #[inline]
    pub fn itemp(&self, i: usize) -> usize {
        self.layout.itemp(i)
    }
    /// Whether φ_i, T_i are states of the stiff system.
    pub fn has_thermal_states(&self) -> bool {
        self.thermal_states
    }
    /// The melting law in use.
    pub fn thermal(&self) -> &Thermal {
        &self.thermal
    }

    /// Sub- and super-diagonals of the Jacobian: `(1, 1)` for
    /// `[v_1..v_N, v_b, d]`; `(3, 3)` for `[T_1, φ_1, v_1, …, v_b, d]`
    /// (T_i and φ_i see v_{i−1}, v_i and, at the top, v_b; v_i sees
    /// v_{i±1}, φ_i and φ_{i+1}).
    pub fn bandwidth(&self) -> (usize, usize) {
        self.layout.bandwidth()
    }

    /// Quadrature layout.
    pub fn quad_layout(&self) -> QuadLayout {
        QuadLayout {
            layers: self.n,
            planar: self.layout.planar,
        }
    }

    /// Turns the whole bench, drum, belt and the wheel frame of the
    /// sub-block's stiffness, damping and centrifugal term, by `angle`
    /// \[rad\] about z, and makes the model planar. The planar equations are
    /// isotropic, so every result turns with it (the rotation test of
    /// docs/model.md §18); a library tool, not a scenario key.
    pub fn rotate_frame(&mut self, angle: f64) {
        let (s, c) = angle.sin_cos();
        self.heading = [c, s];
        self.layout = self.layout.with_planar(true);
        if self.slip_angle.is_none() {
            self.slip_angle = Some(Signal::Constant(0.0));
        }
        let sb = &self.params.sub_block;
        let turn = |a: f64, b: f64| {
            [
                a * c * c + b * s * s,
                (a - b) * c * s,
                a * s * s + b * c * c,
            ]
        };
        self.stiffness_matrix = turn(sb.stiffness, sb.lateral_stiffness());
        self.damping_matrix = turn(sb.damping, sb.lateral_damping());
        self.cross_terms = self.stiffness_matrix[1] != 0.0 || self.damping_matrix[1] != 0.0;
    }

    /// Sets (or clears) the rolling-contact passage window: inside it the
    /// load is shaped by the pressure distribution and the column is frozen
    /// at the passage start (docs/model.md §17; [`contact`]).
    pub fn set_passage(&mut self, window: Option<PassageWindow>) {
        self.passage = window;
    }

    /// The passage window, if rolling contact is set.
    pub fn passage(&self) -> Option<&PassageWindow> {
        self.passage.as_ref()
    }

    /// The column at `t` \[s\]: the profile's, or the passage's frozen one.
    #[inline]
    pub fn column_at(&self, t: f64) -> column::ColumnState {
        match &self.passage {
            Some(w) => w.column,
            None => self.column.at(t),
        }
    }

    /// Sub-block load F_n \[N\] (shaped by the passage window, if any) and
    /// wheel load F_z \[N\] at time `t` \[s\].
    #[inline]
    fn loads(&self, t: f64) -> (f64, f64) {
        let sb = &self.params.sub_block;
        let (load, wheel_load) = match &self.load {
            Load::Wheel(s) => {
                let fz = s.value(t);
                (fz * sb.contact_area / sb.print_area, fz)
            }
            Load::SubBlock(s) => {
                let f = s.value(t);
                (f, f * sb.print_area / sb.contact_area)
            }
        };
        let load = match &self.passage {
            Some(w) => load * w.load_factor(t),
            None => load,
        };
        (load, wheel_load)
    }

    /// The force coefficient F_T/F_n [-] at `(t, y)`, as
    /// [`crate::claims::force_coefficient`] of [`Model::observe`] gives it
    /// (the same operations, so the same bits), without the rest of the
    /// observation: the drive's load and the contact law only.
    #[inline]
    pub fn force_coefficient_at(&self, t: f64, y: &[f64]) -> f64 {
        let (load, _) = self.loads(t);
        let pressure = load / self.params.sub_block.contact_area;
        let l = &self.layout;
        let top = self.n - 1;
        let dv = y[l.ivb()] - y[l.iv(top)];
        if l.planar {
            let dvy = y[l.ivby()] - y[l.ivy(top)];
            return self.friction.contact_planar(dv, dvy, load, pressure).force[0] / load;
        }
        self.friction.contact(dv, load, pressure).force / load
    }

    /// Times inside `(t0, t1)` where a drive signal (drum speed, tire speed
    /// or slip, load, dynamic radius) is not C² ([`Signal::breakpoints`]):
    /// sorted, without duplicates. The integrators end steps there.
    pub fn drive_breakpoints(&self, t0: f64, t1: f64) -> Vec<f64> {
        let tire = match &self.tire {
            Tire::Speed(s) | Tire::Slip(s) => s,
        };
        let load = match &self.load {
            Load::Wheel(s) | Load::SubBlock(s) => s,
        };
        let mut b: Vec<f64> = [&self.drum, tire, load, &self.radius]
            .iter()
            .flat_map(|s| s.breakpoints(t0, t1))
            .collect();
        b.sort_by(f64::total_cmp);
        b.dedup();
        b
    }

    /// Drive and column at time `t` \[s\].
    #[inline]
    pub fn inputs(&self, t: f64) -> Inputs {
        let drum_speed = self.drum.value(t);
        let alpha = match &self.slip_angle {
            Some(s) => s.value(t).to_radians(),
            None => 0.0,
        };
        let planar = self.layout.planar;
        let [ex, ey] = self.heading;
        // (sin α, cos α) once per evaluation
        let (sa, ca) = if planar { alpha.sin_cos() } else { (0.0, 1.0) };
        // V_dr cos α: the drum's speed along the wheel plane (V_dr in 1D)
        let forward = if planar { drum_speed * ca } else { drum_speed };
        let tire_speed = match &self.tire {
            Tire::Speed(s) => s.value(t),
            Tire::Slip(s) => forward * (1.0 + s.value(t)),
        };
        let sb = &self.params.sub_block;
        let (load, wheel_load) = self.loads(t);
        let radius = self.radius.value(t);
        let column = self.column_at(t);
        let pressure = load / sb.contact_area;
        let v = &self.params.viscosity;
        let consistent = self.params.column.formulation == Formulation::Consistent;
        let inertial_number = if consistent {
            InertialNumber::Granular
        } else {
            v.inertial_number
        };
        let layer_damping = if consistent {
            self.params.layer_damping.per_height * column.layer_thickness
        } else {
            self.params.layer_damping.coefficient
        };
        let inertia_scale = match inertial_number {
            InertialNumber::Paper => (column.layer_mass / v.reference_pressure).sqrt(),
            InertialNumber::Granular => {
                let p = match v.confining_pressure {
                    ConfiningPressure::Reference => v.reference_pressure,
                    ConfiningPressure::Contact => pressure,
                };
                v.grain_diameter * (v.grain_density / p).sqrt()
            }
        };
        let (drum_velocity, belt_velocity) = if planar {
            // the drum at α to the wheel heading ψ: angle α + ψ
            let (s, c) = if ey == 0.0 {
                (sa, ca)
            } else {
                (alpha + ey.atan2(ex)).sin_cos()
            };
            (
                [drum_speed * c, drum_speed * s],
                [tire_speed * ex, tire_speed * ey],
            )
        } else {
            ([drum_speed, 0.0], [tire_speed, 0.0])
        };
        Inputs {
            drum_speed,
            tire_speed,
            slip: (tire_speed - forward) / forward,
            slip_angle: alpha,
            drum_velocity,
            belt_velocity,
            load,
            wheel_load,
            radius,
            omega: tire_speed / radius,
            pressure,
            inertia_scale,
            layer_damping,
            column,
        }
    }

    fn damping_reference(&self, inp: &Inputs) -> f64 {
        match self.params.layer_damping.reference {
            DampingReference::Ground => 0.0,
            DampingReference::Drum => inp.drum_speed,
        }
    }

    /// Centrifugal force m_b ω² R sin γ and its derivative in d.
    #[inline]
    fn centrifugal(&self, inp: &Inputs, d: f64) -> (f64, f64) {
        if !self.params.sub_block.centrifugal {
            return (0.0, 0.0);
        }
        let r = inp.radius;
        let w = self.params.sub_block.mass * inp.omega * inp.omega * r;
        let root = (r * r + d * d).sqrt();
        // sin γ = d/√(R² + d²) from tan γ = d/R; d(sin γ)/dd = R²/(R² + d²)^{3/2}
        (w * d / root, w * r * r / (root * root * root))
    }

    /// Initial state of docs/model.md §6 (or as set in [`InitialParams`]).
    pub fn initial_state(&self) -> Vec<f64> {
        let inp = self.inputs(0.0);
        if self.layout.planar {
            return self.initial_state_planar(&inp);
        }
        let mut y = vec![0.0; self.dim()];
        let vl = self.params.initial.layer_velocity.unwrap_or(inp.drum_speed);
        for i in 0..self.n {
            y[self.iv(i)] = vl;
        }
        y[self.id()] = self.params.initial.deflection;
        y[self.ivb()] = self
            .params
            .initial
            .sub_block_velocity
            .unwrap_or(inp.tire_speed);
        if self.thermal_states {
            for i in 0..self.n {
                y[self.iphi(i)] = self.thermal.phi0;
                y[self.itemp(i)] = 0.0;
            }
        }
        y
    }

    /// Velocity jump and thickness across interface j.
    #[inline(always)]
    fn interface(&self, j: usize, y: &[f64], inp: &Inputs) -> (f64, f64) {
        let dh = inp.column.layer_thickness;
        if j == 0 {
            (y[self.iv(0)] - inp.drum_speed, 0.5 * dh)
        } else {
            (y[self.iv(j)] - y[self.iv(j - 1)], dh)
        }
    }

    /// Shear at interface j with velocity jump `dv` across `delta`, and
    /// `∂F_j/∂φ_j` \[N\] (nonzero only with the viscosity coupling; φ_j is the
    /// ice fraction of the layer above the interface).
    #[inline(always)]
    fn shear(&self, j: usize, dv: f64, delta: f64, y: &[f64], inp: &Inputs) -> (Shear, f64) {
        if !self.thermal.coupled {
            return (self.viscous.shear(dv, delta, inp.inertia_scale), 0.0);
        }
        let (w, dw) = self.thermal.viscosity_weight(y[self.iphi(j)]);
        let (s, dfdw) =
            self.viscous
                .shear_weighted(dv, delta, inp.inertia_scale, w, self.thermal.mu_w);
        (s, dfdw * dw)
    }

    /// Right-hand side `dydt = f(t, y)`, in place and allocation-free.
    pub fn rhs(&self, t: f64, y: &[f64], dydt: &mut [f64]) {
        let inp = self.inputs(t);
        if self.layout.planar {
            return self.rhs_planar(&inp, y, dydt);
        }
        if !self.thermal_states {
            return self.rhs_mechanical(&inp, y, dydt);
        }
        let n = self.n;
        let (ivb, id) = (self.ivb(), self.id());
        for i in 0..n {
            dydt[self.iv(i)] = 0.0;
        }
        dydt[id] = y[ivb] - inp.tire_speed;
        for j in 0..n {
            let (dv, delta) = self.interface(j, y, &inp);
            let f = self.shear(j, dv, delta, y, &inp).0.force;
            dydt[self.iv(j)] -= f;
            if j > 0 {
                dydt[self.iv(j - 1)] += f;
            }
        }
        let top = self.iv(n - 1);
        let contact = self
            .friction
            .contact(y[ivb] - y[top], inp.load, inp.pressure);
        dydt[top] += contact.force;
        let c = inp.layer_damping;
        let vref = self.damping_reference(&inp);
        let (m, mdot) = (inp.column.layer_mass, inp.column.layer_mass_rate);
        for i in 0..n {
            let k = self.iv(i);
            let v = y[k];
            dydt[k] = (dydt[k] - c * (v - vref) - mdot * v) / m;
        }
        let sb = &self.params.sub_block;
        let d = y[id];
        let (cf, _) = self.centrifugal(&inp, d);
        dydt[ivb] = (-sb.stiffness * d - sb.damping * (y[ivb] - inp.tire_speed) - contact.force
            + cf)
            / sb.mass;
        if self.thermal_states {
            self.thermal_rhs(y, &inp, dydt);
        }
    }

    /// [`Model::rhs`] of the state `[v_1..v_N, v_b, d]` (no thermal
    /// states): the same operations in the same order, in one pass over the
    /// interfaces, each layer finished as soon as the force above it is known.
    fn rhs_mechanical(&self, inp: &Inputs, y: &[f64], dydt: &mut [f64]) {
        let shear = |_, dv, delta| (self.viscous.force(dv, delta, inp.inertia_scale), 0.0);
        let contact = |dv| self.friction.contact(dv, inp.load, inp.pressure);
        self.mechanical_pass::<false>(inp, y, dydt, &mut [], shear, contact);
    }

    /// [`Model::rhs`] and [`Model::jacobian`] at one `(t, y)`, the values
    /// of the two calls to the bit, computed in one pass where the state is
    /// `[v_1..v_N, v_b, d]`: the inputs, the shear of every interface and the
    /// contact once, for both (the implicit integrators need both at every
    /// step's start).
    pub fn rhs_and_jacobian(&self, t: f64, y: &[f64], dydt: &mut [f64], jac: &mut [f64]) {
        if self.layout.planar || self.thermal_states {
            self.rhs(t, y, dydt);
            self.jacobian(t, y, jac);
            return;
        }
        let inp = self.inputs(t);
        let shear = |_, dv, delta| {
            let s = self.viscous.shear(dv, delta, inp.inertia_scale);
            (s.force, s.slope)
        };
        let contact = |dv| self.friction.contact(dv, inp.load, inp.pressure);
        self.mechanical_pass::<true>(&inp, y, dydt, jac, shear, contact);
    }

    /// [`Model::observe`], [`Model::rhs`] and [`Model::jacobian`] at one
    /// `(t, y)`, the values of the three calls to the bit: where the state
    /// is `[v_1..v_N, v_b, d]`, the right-hand side and the Jacobian are
    /// assembled from the observation's shears and contact (each interface's
    /// law evaluated once for all three). The run driver observes every
    /// step's end, where the next step of an implicit method starts
    /// ([`crate::solver::Stepper::start_from`]).
    pub fn observe_rhs_jacobian(
        &self,
        t: f64,
        y: &[f64],
        obs: &mut Observation,
        dydt: &mut [f64],
        jac: &mut [f64],
    ) {
        self.observe(t, y, obs);
        if self.layout.planar || self.thermal_states {
            self.rhs_and_jacobian(t, y, dydt, jac);
            return;
        }
        let obs = &*obs;
        let shear = |j: usize, _, _| (obs.shear[j].force, obs.shear[j].slope);
        self.mechanical_pass::<true>(&obs.inputs, y, dydt, jac, shear, |_| obs.contact);
    }

    /// The one pass over the mechanical state `[v_1..v_N, v_b, d]`: `dydt`,
    /// and with `JAC` the band of the Jacobian (kl = ku = 1, zeroed first as
    /// [`Model::jacobian`] does; without `JAC`, `jac` is not touched). The
    /// right-hand side takes the same operations either way (the shear's
    /// force is the same expression with or without its slope), so
    /// [`Model::rhs`] and [`Model::rhs_and_jacobian`] agree to the bit.
    ///
    /// `shear(j, Δv, δ)` gives the force \[N\] and slope \[N·s/m\] of
    /// interface j (0 at the drum) with velocity jump Δv across δ;
    /// `contact(Δv)` the contact's.
    #[inline(always)]
    fn mechanical_pass<const JAC: bool>(
        &self,
        inp: &Inputs,
        y: &[f64],
        dydt: &mut [f64],
        jac: &mut [f64],
        shear: impl Fn(usize, f64, f64) -> (f64, f64),
        contact: impl FnOnce(f64) -> Contact,
    ) {
        let n = self.n;
        let dim = n + 2;
        let (ivb, id) = (n, n + 1);
        let (y, dydt) = (&y[..dim], &mut dydt[..dim]);
        let jac = if JAC { &mut jac[..dim * dim] } else { jac };
        let at = |r: usize, c: usize| r * dim + c;
        if JAC {
            for r in 0..dim {
                let row = &mut jac[r * dim..(r + 1) * dim];
                row[r.saturating_sub(1)..=(r + 1).min(dim - 1)].fill(0.0);
            }
            jac[at(id, ivb)] = 1.0;
        }
        let dh = inp.column.layer_thickness;
        let c = inp.layer_damping;
        let vref = self.damping_reference(inp);
        let (m, mdot) = (inp.column.layer_mass, inp.column.layer_mass_rate);
        let finish = |sum: f64, v: f64| (sum - c * (v - vref) - mdot * v) / m;
        // Σ of the forces on layer j − 1 so far: −F_{j−1} (+ F_j below)
        let mut below = 0.0;
        for j in 0..n {
            let (dv, delta) = if j == 0 {
                (y[0] - inp.drum_speed, 0.5 * dh)
            } else {
                (y[j] - y[j - 1], dh)
            };
            let (f, slope) = shear(j, dv, delta);
            if JAC {
                // −F_j on the upper layer j, +F_j on the lower layer j−1
                let k = slope / m;
                let vl = j.saturating_sub(1);
                jac[at(j, j)] -= k;
                if j > 0 {
                    jac[at(j, vl)] += k;
                    jac[at(vl, vl)] -= k;
                    jac[at(vl, j)] += k;
                }
            }
            if j > 0 {
                dydt[j - 1] = finish(below + f, y[j - 1]);
            }
            below = 0.0 - f;
        }
        if JAC {
            for i in 0..n {
                jac[at(i, i)] -= (c + mdot) / m;
            }
        }
        let top = n - 1;
        let contact = contact(y[ivb] - y[top]);
        dydt[top] = finish(below + contact.force, y[top]);
        dydt[id] = y[ivb] - inp.tire_speed;
        let sb = &self.params.sub_block;
        let d = y[id];
        let (cf, dcf) = self.centrifugal(inp, d);
        dydt[ivb] = (-sb.stiffness * d - sb.damping * (y[ivb] - inp.tire_speed) - contact.force
            + cf)
            / sb.mass;
        if JAC {
            let slope = contact.slope;
            jac[at(top, top)] -= slope / m;
            jac[at(top, ivb)] += slope / m;
            jac[at(ivb, id)] = (-sb.stiffness + dcf) / sb.mass;
            jac[at(ivb, ivb)] = (-sb.damping - slope) / sb.mass;
            jac[at(ivb, top)] = slope / sb.mass;
        }
    }

    /// Contact pressure p = F_n/A \[Pa\] at `t` \[s\], as [`Model::inputs`] gives it.
    #[inline]
    pub fn contact_pressure(&self, t: f64) -> f64 {
        self.loads(t).0 / self.params.sub_block.contact_area
    }

    /// Analytic Jacobian `∂f/∂y`, row-major `dim × dim`, written in place.
    /// Only the band ([`Model::bandwidth`]) is written; the entries outside
    /// it are zero and left as the caller's buffer holds them (zeros), so a
    /// step costs O(N), not O(N²).
    pub fn jacobian(&self, t: f64, y: &[f64], jac: &mut [f64]) {
        let inp = self.inputs(t);
        let n = self.n;
        let dim = self.dim();
        let (kl, ku) = self.bandwidth();
        for r in 0..dim {
            let row = &mut jac[r * dim..(r + 1) * dim];
            row[r.saturating_sub(kl)..=(r + ku).min(dim - 1)].fill(0.0);
        }
        if self.layout.planar {
            return self.jacobian_planar(&inp, y, jac);
        }
        let (ivb, id) = (self.ivb(), self.id());
        let at = |r: usize, c: usize| r * dim + c;
        jac[at(id, ivb)] = 1.0;
        let (m, mdot) = (inp.column.layer_mass, inp.column.layer_mass_rate);
        let c = inp.layer_damping;
        for j in 0..n {
            let (dv, delta) = self.interface(j, y, &inp);
            let (s, dfdphi) = self.shear(j, dv, delta, y, &inp);
            let k = s.slope / m;
            // −F_j on the upper layer j, +F_j on the lower layer j−1
            let (vj, vl) = (self.iv(j), self.iv(j.saturating_sub(1)));
            jac[at(vj, vj)] -= k;
            if j > 0 {
                jac[at(vj, vl)] += k;
                jac[at(vl, vl)] -= k;
                jac[at(vl, vj)] += k;
            }
            if self.thermal.coupled {
                let pj = self.iphi(j);
                jac[at(vj, pj)] -= dfdphi / m;
                if j > 0 {
                    jac[at(vl, pj)] += dfdphi / m;
                }
            }
        }
        for i in 0..n {
            let k = self.iv(i);
            jac[at(k, k)] -= (c + mdot) / m;
        }
        let top = self.iv(n - 1);
        let slope = self
            .friction
            .contact(y[ivb] - y[top], inp.load, inp.pressure)
            .slope;
        jac[at(top, top)] -= slope / m;
        jac[at(top, ivb)] += slope / m;
        let sb = &self.params.sub_block;
        let (_, dcf) = self.centrifugal(&inp, y[id]);
        jac[at(ivb, id)] = (-sb.stiffness + dcf) / sb.mass;
        jac[at(ivb, ivb)] = (-sb.damping - slope) / sb.mass;
        jac[at(ivb, top)] = slope / sb.mass;
        if self.thermal_states {
            self.thermal_jacobian(y, &inp, jac);
        }
    }

    /// A fresh observation buffer sized for this model.
    pub fn new_observation(&self) -> Observation {
        let lateral = if self.layout.planar {
            LateralObservation {
                shear_force: vec![0.0; self.n],
                shear_rate: vec![0.0; self.n],
                ..LateralObservation::default()
            }
        } else {
            LateralObservation::default()
        };
        Observation {
            shear: vec![Shear::default(); self.n],
            heat: vec![0.0; self.n],
            interface_heat: vec![0.0; self.n],
            lateral,
            ..Observation::default()
        }
    }

    /// Forces, heat flows and budget powers at `(t, y)`.
    pub fn observe(&self, t: f64, y: &[f64], obs: &mut Observation) {
        let inp = self.inputs(t);
        if self.layout.planar {
            return self.observe_planar(inp, y, obs);
        }
        let n = self.n;
        obs.inputs = inp;
        let mut viscous_heat = 0.0;
        for j in 0..n {
            let (dv, delta) = self.interface(j, y, &inp);
            let s = self.shear(j, dv, delta, y, &inp).0;
            obs.shear[j] = s;
            // P_j = F_j·γ̇_j·δ_j = F_j·Δv_j ≥ 0
            obs.interface_heat[j] = s.force * dv;
            obs.heat[j] = obs.interface_heat[j];
            viscous_heat += obs.heat[j];
        }
        let (ivb, id) = (self.ivb(), self.id());
        let dv_t = y[ivb] - y[self.iv(n - 1)];
        obs.contact = self.friction.contact(dv_t, inp.load, inp.pressure);
        obs.contact_heat = obs.contact.force * dv_t;
        obs.heat[n - 1] += obs.contact_heat;
        let sb = &self.params.sub_block;
        let (cf, _) = self.centrifugal(&inp, y[id]);
        let rel = y[ivb] - inp.tire_speed;
        let c = inp.layer_damping;
        let vref = self.damping_reference(&inp);
        let mut layer_damping = 0.0;
        let mut mass_change = 0.0;
        for i in 0..n {
            let v = y[self.iv(i)];
            layer_damping += c * (v - vref) * v;
            mass_change += 0.5 * inp.column.layer_mass_rate * v * v;
        }
        obs.power = Powers {
            drum: -obs.shear[0].force * inp.drum_speed,
            carcass: -(sb.stiffness * y[id] + sb.damping * rel) * inp.tire_speed,
            centrifugal: cf * y[ivb],
            friction_heat: viscous_heat + obs.contact_heat,
            sub_block_damping: sb.damping * rel * rel,
            layer_damping,
            mass_change,
        };
    }

    /// Integrands of the quadrature vector (see [`QuadLayout`]) at state `y`
    /// with its observation `obs`. Without thermal states the ice exchange
    /// and heat-out entries need the melt potentials at the same time and
    /// are filled by [`Model::exact_thermal_integrands`].
    pub fn integrands(&self, y: &[f64], obs: &Observation, g: &mut [f64]) {
        let q = self.quad_layout();
        g[..self.n].copy_from_slice(&obs.heat);
        for i in 0..self.n {
            g[q.position(i)] = y[self.iv(i)];
        }
        let p = &obs.power;
        g[q.budget(QuadLayout::DRUM)] = p.drum;
        g[q.budget(QuadLayout::CARCASS)] = p.carcass;
        g[q.budget(QuadLayout::CENTRIFUGAL)] = p.centrifugal;
        g[q.budget(QuadLayout::SUB_BLOCK_DAMPING)] = p.sub_block_damping;
        g[q.budget(QuadLayout::LAYER_DAMPING)] = p.layer_damping;
        g[q.budget(QuadLayout::MASS_CHANGE)] = p.mass_change;
        g[q.budget(QuadLayout::GROSS_INPUT)] = p.drum.abs() + p.carcass.abs() + p.centrifugal.abs();
        g[q.budget(QuadLayout::TIRE_POSITION)] = obs.inputs.tire_speed;
        if self.layout.planar {
            g[q.budget(QuadLayout::TIRE_POSITION)] = obs.inputs.belt_velocity[0];
            self.integrands_planar(y, obs, g);
        }
        self.thermal_integrands(y, obs, g);
    }

    /// Mechanical energy K + U \[J\] at `(t, y)` (docs/model.md §9).
    pub fn mechanical_energy(&self, t: f64, y: &[f64]) -> f64 {
        self.mechanical_energy_with(self.column_at(t).layer_mass, y)
    }

    /// [`Model::mechanical_energy`] with the layer mass m_i \[kg\] at the
    /// time of `y` given (`inputs(t).column.layer_mass`, when at hand).
    pub fn mechanical_energy_with(&self, layer_mass: f64, y: &[f64]) -> f64 {
        if self.layout.planar {
            return self.mechanical_energy_planar(layer_mass, y);
        }
        let m = layer_mass;
        let sb = &self.params.sub_block;
        let mut k = 0.0;
        for i in 0..self.n {
            k += 0.5 * m * y[self.iv(i)].powi(2);
        }
        k += 0.5 * sb.mass * y[self.ivb()].powi(2);
        k + 0.5 * sb.stiffness * y[self.id()].powi(2)
    }

    /// Estimated spectral radius of the Jacobian [1/s], for explicit step limits.
    ///
    /// Power iteration on `J`, bounded above by the Gershgorin radius; the
    /// dominant eigenvalues of this model are real and negative (contact and
    /// viscous damping), for which power iteration converges.
    pub fn spectral_radius(&self, t: f64, y: &[f64]) -> f64 {
        let dim = self.dim();
        let mut jac = vec![0.0; dim * dim];
        self.jacobian(t, y, &mut jac);
        crate::solver::linalg::spectral_radius(&jac, dim)
    }
}

#[cfg(test)]
mod planar_tests;
#[cfg(test)]
mod tests;
