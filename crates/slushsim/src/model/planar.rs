//! The planar model: slip angle and combined slip (docs/model.md §18).
//!
//! Every velocity, deflection and force of sections 2–9 is a vector in the
//! contact plane, in the model frame (x the drum's direction at α = 0, y to
//! its left, z up):
//!
//! ```text
//! m_i v̇_i = −F_{i−1} + F_i − c_i (v_i − v_ref) − ṁ_i v_i          (F_N := F_T)
//! m_b v̇_b = −K d − C (v_b − V_belt) − F_T + m_b ω_T² R_dyn sin γ · e_w
//! ḋ = v_b − V_belt,   tan γ = (d·e_w)/R_dyn
//! F_j = A μ(I_j) γ̇_j,  γ̇_j = (v_j − v_{j−1})/δ_j,  I_j from |γ̇_j|
//! F_T = F_n μ_f(|Δv|, p) s(|Δv|) Δv/|Δv|,  Δv = v_b − v_N
//! ```
//!
//! with the drum surface at `V_dr (cos α, sin α)` and the belt at
//! `V_belt = V_T e_w`, `e_w = (1, 0)` the wheel's heading, `K = diag(k_e, k_y)`
//! and `C = diag(c_e, c_y)` in the wheel frame. The components of `F_T` are
//! the tire's F_x and F_y in ISO 8855 (`F_y < 0` for `α > 0`).
//!
//! [`Model::rotate_frame`] turns the whole bench (drum, belt, the wheel
//! frame of `K`, `C` and the centrifugal term) by an angle ψ: the planar
//! equations are isotropic, so the results turn with it; the rotation test
//! checks this. Then `e_w = (cos ψ, sin ψ)`, `K = R diag(k_e, k_y) Rᵀ`.
//!
//! Every scalar product of sections 8–9 becomes a dot product (`P_j = F_j·Δv_j`,
//! `P_T = F_T·Δv`, `U = ½ dᵀK d`, …), and the energy budget closes as in 1D.
//!
//! **Bit for bit the 1D model on the x axis.** Where every y component is
//! zero (α = 0, no rotation), each x component is computed with the 1D
//! model's operations in the 1D model's order: `|(x, 0)|` is `|x|`
//! ([`super::laws::norm2`]), the isotropic laws' xx derivative is the 1D slope
//! ([`super::laws::isotropic_block`]), and the solver's error norm takes
//! each vector as one entry ([`Model::planar_error_norm`]). The test
//! `planar_at_zero_slip_angle_is_the_1d_model_to_the_bit` runs both.

use super::laws::{PlanarContact, PlanarShear};
use super::{DampingReference, Inputs, Model, Observation, Powers, QuadLayout};

/// The lateral part of an observation of the planar model (the x parts are
/// where the 1D model keeps its scalars: [`Observation::shear`],
/// [`Observation::contact`]).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct LateralObservation {
    /// y component of each interface force F_j,y \[N\] (j = 0: drum).
    pub shear_force: Vec<f64>,
    /// y component of each interface shear rate γ̇_j,y [1/s].
    pub shear_rate: Vec<f64>,
    /// Lateral contact force F_T,y \[N\] (the tire's F_y, ISO 8855).
    pub contact_force: f64,
    /// Slip velocity Δv = v_b − v_N, x and y [m/s].
    pub slip_velocity: [f64; 2],
    /// Slip speed |Δv| [m/s].
    pub slip_speed: f64,
    /// Friction coefficient μ_f(|Δv|, p) [-], the radius of the friction circle.
    pub friction_coefficient: f64,
}

/// Forces on the sub-block besides the friction, for the rhs and the budget.
struct Block {
    /// `(K d)` x and y \[N\] (as the 1D model forms `k_e d`).
    spring: [f64; 2],
    /// `C (v_b − V_belt)` \[N\].
    damper: [f64; 2],
    /// `v_b − V_belt` [m/s].
    rel: [f64; 2],
    /// Centrifugal force vector \[N\] and `d|cf|/d(d·e_w)` \[N/m\].
    cf: [f64; 2],
    dcf: f64,
}

impl Model {
    /// Velocity jump vector and thickness across interface j.
    #[inline]
    fn planar_interface(&self, j: usize, y: &[f64], inp: &Inputs) -> (f64, f64, f64) {
        let l = &self.layout;
        let dh = inp.column.layer_thickness;
        if j == 0 {
            (
                y[l.iv(0)] - inp.drum_velocity[0],
                y[l.ivy(0)] - inp.drum_velocity[1],
                0.5 * dh,
            )
        } else {
            (
                y[l.iv(j)] - y[l.iv(j - 1)],
                y[l.ivy(j)] - y[l.ivy(j - 1)],
                dh,
            )
        }
    }

    /// Shear at interface j, and `∂F_j/∂φ_j` \[N\] (the viscosity coupling).
    #[inline]
    fn planar_shear(
        &self,
        j: usize,
        (dvx, dvy, delta): (f64, f64, f64),
        y: &[f64],
        inp: &Inputs,
    ) -> (PlanarShear, [f64; 2]) {
        if !self.thermal.coupled {
            return (
                self.viscous
                    .shear_planar(dvx, dvy, delta, inp.inertia_scale),
                [0.0, 0.0],
            );
        }
        let (w, dw) = self.thermal.viscosity_weight(y[self.layout.iphi(j)]);
        let (s, dfdw) = self.viscous.shear_planar_weighted(
            dvx,
            dvy,
            delta,
            inp.inertia_scale,
            w,
            self.thermal.mu_w,
        );
        (s, [dfdw[0] * dw, dfdw[1] * dw])
    }

    /// The tire–slush contact at `y`.
    #[inline]
    fn planar_contact(&self, y: &[f64], inp: &Inputs) -> PlanarContact {
        let l = &self.layout;
        let top = self.n - 1;
        self.friction.contact_planar(
            y[l.ivb()] - y[l.iv(top)],
            y[l.ivby()] - y[l.ivy(top)],
            inp.load,
            inp.pressure,
        )
    }

    /// Damping reference velocity vector (ground or drum).
    #[inline]
    fn planar_damping_reference(&self, inp: &Inputs) -> [f64; 2] {
        match self.params.layer_damping.reference {
            DampingReference::Ground => [0.0, 0.0],
            DampingReference::Drum => inp.drum_velocity,
        }
    }

    /// Spring, damper and centrifugal force on the sub-block.
    #[inline]
    fn planar_block(&self, y: &[f64], inp: &Inputs) -> Block {
        let l = &self.layout;
        let (dx, dy) = (y[l.id()], y[l.idy()]);
        let rel = [
            y[l.ivb()] - inp.belt_velocity[0],
            y[l.ivby()] - inp.belt_velocity[1],
        ];
        let [kxx, kxy, kyy] = self.stiffness_matrix;
        let [cxx, cxy, cyy] = self.damping_matrix;
        let (spring, damper) = if self.cross_terms {
            (
                [kxx * dx + kxy * dy, kxy * dx + kyy * dy],
                [cxx * rel[0] + cxy * rel[1], cxy * rel[0] + cyy * rel[1]],
            )
        } else {
            ([kxx * dx, kyy * dy], [cxx * rel[0], cyy * rel[1]])
        };
        let [ex, ey] = self.heading;
        // d·e_w, exactly d_x when the frame is not rotated
        let along = if ey == 0.0 {
            dx * ex
        } else {
            dx * ex + dy * ey
        };
        let (cf, dcf) = self.centrifugal(inp, along);
        Block {
            spring,
            damper,
            rel,
            cf: [cf * ex, cf * ey],
            dcf,
        }
    }

    /// [`Model::rhs`] of the planar model.
    pub(super) fn rhs_planar(&self, inp: &Inputs, y: &[f64], dydt: &mut [f64]) {
        let l = self.layout;
        let n = self.n;
        for i in 0..n {
            dydt[l.iv(i)] = 0.0;
            dydt[l.ivy(i)] = 0.0;
        }
        let coupled = self.thermal.coupled;
        for j in 0..n {
            let jump = self.planar_interface(j, y, inp);
            // the force alone (no derivatives) where φ does not enter
            let f = if coupled {
                self.planar_shear(j, jump, y, inp).0.force
            } else {
                let (dvx, dvy, delta) = jump;
                self.viscous
                    .force_planar(dvx, dvy, delta, inp.inertia_scale)
            };
            dydt[l.iv(j)] -= f[0];
            dydt[l.ivy(j)] -= f[1];
            if j > 0 {
                dydt[l.iv(j - 1)] += f[0];
                dydt[l.ivy(j - 1)] += f[1];
            }
        }
        let top = n - 1;
        let contact = self.planar_contact(y, inp);
        dydt[l.iv(top)] += contact.force[0];
        dydt[l.ivy(top)] += contact.force[1];
        let c = inp.layer_damping;
        let vref = self.planar_damping_reference(inp);
        let (m, mdot) = (inp.column.layer_mass, inp.column.layer_mass_rate);
        for i in 0..n {
            for (k, r) in [(l.iv(i), vref[0]), (l.ivy(i), vref[1])] {
                let v = y[k];
                dydt[k] = (dydt[k] - c * (v - r) - mdot * v) / m;
            }
        }
        let b = self.planar_block(y, inp);
        dydt[l.id()] = b.rel[0];
        dydt[l.idy()] = b.rel[1];
        let mb = self.params.sub_block.mass;
        for (k, a) in [(l.ivb(), 0), (l.ivby(), 1)] {
            dydt[k] = (-b.spring[a] - b.damper[a] - contact.force[a] + b.cf[a]) / mb;
        }
        if l.thermal {
            self.thermal_rhs_planar(y, inp, dydt);
        }
    }

    /// [`Model::jacobian`] of the planar model (the band is zeroed by the caller).
    pub(super) fn jacobian_planar(&self, inp: &Inputs, y: &[f64], jac: &mut [f64]) {
        let l = self.layout;
        let n = self.n;
        let dim = l.dim();
        let at = |r: usize, c: usize| r * dim + c;
        let (ivb, ivby, id, idy) = (l.ivb(), l.ivby(), l.id(), l.idy());
        jac[at(id, ivb)] = 1.0;
        jac[at(idy, ivby)] = 1.0;
        let (m, mdot) = (inp.column.layer_mass, inp.column.layer_mass_rate);
        let c = inp.layer_damping;
        // −B/m on (upper, upper) and (lower, lower), +B/m across, for each
        // of the block's four entries (xx first: the 1D model's order)
        let add = |jac: &mut [f64], r: [usize; 2], c: [usize; 2], b: [f64; 3], sign: f64| {
            let [xx, xy, yy] = b;
            if sign > 0.0 {
                jac[at(r[0], c[0])] += xx;
                jac[at(r[0], c[1])] += xy;
                jac[at(r[1], c[0])] += xy;
                jac[at(r[1], c[1])] += yy;
            } else {
                jac[at(r[0], c[0])] -= xx;
                jac[at(r[0], c[1])] -= xy;
                jac[at(r[1], c[0])] -= xy;
                jac[at(r[1], c[1])] -= yy;
            }
        };
        for j in 0..n {
            let (s, dfdphi) = self.planar_shear(j, self.planar_interface(j, y, inp), y, inp);
            let bl = s.block();
            let k = [bl[0] / m, bl[1] / m, bl[2] / m];
            let vj = [l.iv(j), l.ivy(j)];
            add(jac, vj, vj, k, -1.0);
            if j > 0 {
                let vl = [l.iv(j - 1), l.ivy(j - 1)];
                add(jac, vj, vl, k, 1.0);
                add(jac, vl, vl, k, -1.0);
                add(jac, vl, vj, k, 1.0);
            }
            if self.thermal.coupled {
                let pj = l.iphi(j);
                for a in 0..2 {
                    jac[at(vj[a], pj)] -= dfdphi[a] / m;
                    if j > 0 {
                        let vl = [l.iv(j - 1), l.ivy(j - 1)];
                        jac[at(vl[a], pj)] += dfdphi[a] / m;
                    }
                }
            }
        }
        for i in 0..n {
            for k in [l.iv(i), l.ivy(i)] {
                jac[at(k, k)] -= (c + mdot) / m;
            }
        }
        let top = [l.iv(n - 1), l.ivy(n - 1)];
        let vb = [ivb, ivby];
        let cb = self.planar_contact(y, inp).block();
        add(jac, top, top, [cb[0] / m, cb[1] / m, cb[2] / m], -1.0);
        add(jac, top, vb, [cb[0] / m, cb[1] / m, cb[2] / m], 1.0);
        let sb = &self.params.sub_block;
        let mb = sb.mass;
        let b = self.planar_block(y, inp);
        let [kxx, kxy, kyy] = self.stiffness_matrix;
        let [cxx, cxy, cyy] = self.damping_matrix;
        let [ex, ey] = self.heading;
        let dcf = b.dcf;
        // ∂(cf e_w)/∂d = dcf e_w e_wᵀ
        jac[at(ivb, id)] = (-kxx + dcf * ex * ex) / mb;
        jac[at(ivb, idy)] = (-kxy + dcf * ex * ey) / mb;
        jac[at(ivby, id)] = (-kxy + dcf * ex * ey) / mb;
        jac[at(ivby, idy)] = (-kyy + dcf * ey * ey) / mb;
        jac[at(ivb, ivb)] = (-cxx - cb[0]) / mb;
        jac[at(ivb, ivby)] = (-cxy - cb[1]) / mb;
        jac[at(ivby, ivb)] = (-cxy - cb[1]) / mb;
        jac[at(ivby, ivby)] = (-cyy - cb[2]) / mb;
        jac[at(ivb, top[0])] = cb[0] / mb;
        jac[at(ivb, top[1])] = cb[1] / mb;
        jac[at(ivby, top[0])] = cb[1] / mb;
        jac[at(ivby, top[1])] = cb[2] / mb;
        if l.thermal {
            self.thermal_jacobian_planar(y, inp, jac);
        }
    }

    /// [`Model::observe`] of the planar model.
    pub(super) fn observe_planar(&self, inp: Inputs, y: &[f64], obs: &mut Observation) {
        let l = self.layout;
        let n = self.n;
        obs.inputs = inp;
        let inp = &inp;
        let mut viscous_heat = 0.0;
        for j in 0..n {
            let (dvx, dvy, delta) = self.planar_interface(j, y, inp);
            let s = self.planar_shear(j, (dvx, dvy, delta), y, inp).0;
            obs.shear[j] = super::laws::Shear {
                rate: s.rate[0],
                viscosity: s.viscosity,
                force: s.force[0],
                slope: s.along,
            };
            obs.lateral.shear_force[j] = s.force[1];
            obs.lateral.shear_rate[j] = s.rate[1];
            // P_j = F_j·Δv_j ≥ 0
            obs.interface_heat[j] = s.force[0] * dvx + s.force[1] * dvy;
            obs.heat[j] = obs.interface_heat[j];
            viscous_heat += obs.heat[j];
        }
        let top = n - 1;
        let dv = [y[l.ivb()] - y[l.iv(top)], y[l.ivby()] - y[l.ivy(top)]];
        let c = self
            .friction
            .contact_planar(dv[0], dv[1], inp.load, inp.pressure);
        obs.contact = super::laws::Contact {
            magnitude: c.magnitude,
            force: c.force[0],
            slope: c.along,
        };
        obs.contact_heat = c.force[0] * dv[0] + c.force[1] * dv[1];
        obs.heat[top] += obs.contact_heat;
        obs.lateral.contact_force = c.force[1];
        obs.lateral.slip_velocity = dv;
        obs.lateral.slip_speed = c.speed;
        obs.lateral.friction_coefficient = c.magnitude / inp.load;
        let b = self.planar_block(y, inp);
        let cd = inp.layer_damping;
        let vref = self.planar_damping_reference(inp);
        let (mut layer_damping, mut mass_change) = (0.0, 0.0);
        let mdot = inp.column.layer_mass_rate;
        for i in 0..n {
            let (vx, vy) = (y[l.iv(i)], y[l.ivy(i)]);
            layer_damping += cd * (vx - vref[0]) * vx + cd * (vy - vref[1]) * vy;
            mass_change += 0.5 * mdot * vx * vx + 0.5 * mdot * vy * vy;
        }
        let [cxx, cxy, cyy] = self.damping_matrix;
        let [rx, ry] = b.rel;
        let damper_power = if self.cross_terms {
            cxx * rx * rx + 2.0 * cxy * rx * ry + cyy * ry * ry
        } else {
            cxx * rx * rx + cyy * ry * ry
        };
        let belt = inp.belt_velocity;
        let (vbx, vby) = (y[l.ivb()], y[l.ivby()]);
        obs.power = Powers {
            drum: -obs.shear[0].force * inp.drum_velocity[0]
                - obs.lateral.shear_force[0] * inp.drum_velocity[1],
            carcass: -(b.spring[0] + b.damper[0]) * belt[0] - (b.spring[1] + b.damper[1]) * belt[1],
            centrifugal: b.cf[0] * vbx + b.cf[1] * vby,
            friction_heat: viscous_heat + obs.contact_heat,
            sub_block_damping: damper_power,
            layer_damping,
            mass_change,
        };
    }

    /// The planar entries of the quadrature vector (see [`QuadLayout`]).
    pub(super) fn integrands_planar(&self, y: &[f64], obs: &Observation, g: &mut [f64]) {
        let q = self.quad_layout();
        for i in 0..self.n {
            g[q.position_y(i)] = y[self.layout.ivy(i)];
        }
        g[q.tire_position_y()] = obs.inputs.belt_velocity[1];
    }

    /// K + U \[J\] of the planar model.
    pub(super) fn mechanical_energy_planar(&self, m: f64, y: &[f64]) -> f64 {
        let l = &self.layout;
        let sb = &self.params.sub_block;
        let mut k = 0.0;
        for i in 0..self.n {
            k += 0.5 * m * y[l.iv(i)].powi(2) + 0.5 * m * y[l.ivy(i)].powi(2);
        }
        k += 0.5 * sb.mass * y[l.ivb()].powi(2) + 0.5 * sb.mass * y[l.ivby()].powi(2);
        let [kxx, kxy, kyy] = self.stiffness_matrix;
        let (dx, dy) = (y[l.id()], y[l.idy()]);
        if self.cross_terms {
            k + (0.5 * kxx * dx.powi(2) + kxy * dx * dy + 0.5 * kyy * dy.powi(2))
        } else {
            k + (0.5 * kxx * dx.powi(2) + 0.5 * kyy * dy.powi(2))
        }
    }

    /// The solver's error norm with each planar vector one entry (see
    /// [`crate::solver::OdeSystem::error_norm`]): `e = |e_vec| / (atol +
    /// rtol·max(|y0_vec|, |y1_vec|))`, the RMS over the bodies. It does not
    /// depend on the frame (a rotated run steps as the unrotated one), and
    /// where every y component is zero it is the 1D model's norm to the bit.
    pub fn planar_error_norm(
        &self,
        err: &[f64],
        y0: &[f64],
        y1: &[f64],
        rtol: f64,
        atol: f64,
    ) -> f64 {
        let l = &self.layout;
        let mut s = 0.0;
        let mut count = 0usize;
        let mut k = 0;
        let dim = l.dim();
        while k < dim {
            if l.is_vector_start(k) {
                let e = super::laws::norm2(err[k], err[k + 1]);
                let a = super::laws::norm2(y0[k], y0[k + 1]);
                let b = super::laws::norm2(y1[k], y1[k + 1]);
                let x = e / (atol + rtol * a.max(b));
                s += x * x;
                k += 2;
            } else {
                let x = err[k] / (atol + rtol * y0[k].abs().max(y1[k].abs()));
                s += x * x;
                k += 1;
            }
            count += 1;
        }
        let r = (s / count as f64).sqrt();
        if r.is_nan() { f64::INFINITY } else { r }
    }

    /// The initial state of the planar model: layers at the drum velocity
    /// vector (`initial.layer_velocity` along the drum's direction), the
    /// sub-block at the belt velocity (`initial.sub_block_velocity` along
    /// the wheel heading), deflection `initial.deflection` along the heading.
    pub(super) fn initial_state_planar(&self, inp: &Inputs) -> Vec<f64> {
        let l = &self.layout;
        let ini = &self.params.initial;
        let mut y = vec![0.0; l.dim()];
        let drum = match ini.layer_velocity {
            None => inp.drum_velocity,
            Some(v) => {
                let dir = [
                    inp.drum_velocity[0] / inp.drum_speed,
                    inp.drum_velocity[1] / inp.drum_speed,
                ];
                [v * dir[0], v * dir[1]]
            }
        };
        for i in 0..self.n {
            y[l.iv(i)] = drum[0];
            y[l.ivy(i)] = drum[1];
        }
        let [ex, ey] = self.heading;
        let vb = match ini.sub_block_velocity {
            None => inp.belt_velocity,
            Some(v) => [v * ex, v * ey],
        };
        y[l.ivb()] = vb[0];
        y[l.ivby()] = vb[1];
        y[l.id()] = ini.deflection * ex;
        y[l.idy()] = ini.deflection * ey;
        if l.thermal {
            for i in 0..self.n {
                y[l.iphi(i)] = self.thermal.phi0;
                y[l.itemp(i)] = 0.0;
            }
        }
        y
    }

    /// Heat flow of layer i with its derivatives (the planar [`LayerHeat`]):
    /// `∂P/∂Δv = F + B Δv` for a law with derivative block B.
    fn layer_heat_planar(&self, i: usize, y: &[f64], inp: &Inputs) -> LayerHeatPlanar {
        let (dvx, dvy, delta) = self.planar_interface(i, y, inp);
        let (s, dfdphi) = self.planar_shear(i, (dvx, dvy, delta), y, inp);
        let b = s.block();
        let g = [
            s.force[0] + b[0] * dvx + b[1] * dvy,
            s.force[1] + b[1] * dvx + b[2] * dvy,
        ];
        let mut h = LayerHeatPlanar {
            q: s.force[0] * dvx + s.force[1] * dvy,
            d_lower: if i > 0 { [-g[0], -g[1]] } else { [0.0, 0.0] },
            d_self: g,
            d_phi: dfdphi[0] * dvx + dfdphi[1] * dvy,
            d_block: [0.0, 0.0],
        };
        if i + 1 == self.n {
            let l = &self.layout;
            let dv = [y[l.ivb()] - y[l.iv(i)], y[l.ivby()] - y[l.ivy(i)]];
            let c = self
                .friction
                .contact_planar(dv[0], dv[1], inp.load, inp.pressure);
            let cb = c.block();
            let gt = [
                c.force[0] + cb[0] * dv[0] + cb[1] * dv[1],
                c.force[1] + cb[1] * dv[0] + cb[2] * dv[1],
            ];
            h.q += c.force[0] * dv[0] + c.force[1] * dv[1];
            h.d_self = [h.d_self[0] - gt[0], h.d_self[1] - gt[1]];
            h.d_block = gt;
        }
        h
    }

    /// `φ̇_i` and `Ṫ_i` (docs/model.md §16) of the planar model.
    fn thermal_rhs_planar(&self, y: &[f64], inp: &Inputs, dydt: &mut [f64]) {
        let th = &self.thermal;
        let l = &self.layout;
        let (m, mdot) = (inp.column.layer_mass, inp.column.layer_mass_rate);
        let inflow = mdot.max(0.0) / m;
        for i in 0..self.n {
            let q = self.layer_heat_planar(i, y, inp).q;
            let (phi, temp) = (y[l.iphi(i)], y[l.itemp(i)]);
            let (h, _) = th.switch(phi);
            dydt[l.iphi(i)] = -q * h / (th.latent * m) + inflow * (th.phi0 - phi);
            dydt[l.itemp(i)] = q * (1.0 - h) / (m * th.cw) - inflow * temp;
        }
    }

    /// The φ_i and T_i rows of the planar Jacobian.
    fn thermal_jacobian_planar(&self, y: &[f64], inp: &Inputs, jac: &mut [f64]) {
        let th = &self.thermal;
        let l = self.layout;
        let dim = l.dim();
        let (m, mdot) = (inp.column.layer_mass, inp.column.layer_mass_rate);
        let inflow = mdot.max(0.0) / m;
        let (a, ct) = (1.0 / (th.latent * m), 1.0 / (m * th.cw));
        for i in 0..self.n {
            let lh = self.layer_heat_planar(i, y, inp);
            let (p, tt) = (l.iphi(i), l.itemp(i));
            let (h, dh) = th.switch(y[p]);
            let (rp, rt) = (p * dim, tt * dim);
            let cols = [
                Some(([l.iv(i), l.ivy(i)], lh.d_self)),
                (i > 0).then(|| ([l.iv(i - 1), l.ivy(i - 1)], lh.d_lower)),
                (i + 1 == self.n).then(|| ([l.ivb(), l.ivby()], lh.d_block)),
            ];
            for (c, d) in cols.into_iter().flatten() {
                for k in 0..2 {
                    jac[rp + c[k]] = -a * h * d[k];
                    jac[rt + c[k]] = ct * (1.0 - h) * d[k];
                }
            }
            jac[rp + p] = -a * (lh.q * dh + h * lh.d_phi) - inflow;
            jac[rt + p] = ct * (-lh.q * dh + (1.0 - h) * lh.d_phi);
            jac[rt + tt] = -inflow;
        }
    }
}

/// Heat flow of one layer and its derivatives (planar).
struct LayerHeatPlanar {
    /// Q_i \[W\].
    q: f64,
    /// ∂Q_i/∂v_{i−1} \[N\] (0 for layer 1).
    d_lower: [f64; 2],
    /// ∂Q_i/∂v_i \[N\].
    d_self: [f64; 2],
    /// ∂Q_i/∂φ_i \[W\].
    d_phi: f64,
    /// ∂Q_N/∂v_b \[N\] (top layer only).
    d_block: [f64; 2],
}

impl QuadLayout {
    /// Lateral displacement q_iy = ∫ v_iy dt of layer i (0-based) \[m\]
    /// (planar only).
    pub fn position_y(&self, i: usize) -> usize {
        3 * self.layers + 10 + i
    }
    /// y of the belt, `∫ V_belt,y dt` \[m\] (planar only; 0 unless the frame is rotated).
    pub fn tire_position_y(&self) -> usize {
        4 * self.layers + 10
    }
}
