//! The melting part of the model (docs/model.md §16, law in
//! [`super::thermal`]): the ice-fraction and temperature rows of the
//! right-hand side and the Jacobian when they are states of the stiff
//! system, their quadrature integrands, and the thermal state of a sample.

use super::{Inputs, Model, Observation, QuadLayout};

/// Heat flow of one layer and its derivatives in the states it depends on.
struct LayerHeat {
    /// Q_i \[W\].
    q: f64,
    /// ∂Q_i/∂v_{i−1} \[N\] (0 for layer 1: below it is the drum).
    d_lower: f64,
    /// ∂Q_i/∂v_i \[N\].
    d_self: f64,
    /// ∂Q_i/∂φ_i \[W\] (the viscosity coupling).
    d_phi: f64,
    /// ∂Q_N/∂v_b \[N\] (top layer only).
    d_block: f64,
}

/// What a sample reports of the melting.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub(crate) struct MeltTotals {
    /// Ice melted since t = 0, `Σ m_i(0) φ_i(0) − Σ m_i φ_i + ∫ ice exchanged` \[kg\].
    pub melted_mass: f64,
    /// Sensible heat carried out of the column by the slush that left \[J\].
    pub heat_out: f64,
}

impl Model {
    /// Q_i with its derivatives: `P_{i−1}` of the interface below (and `P_T`
    /// at the top), `∂P/∂Δv = F + Δv·∂F/∂Δv`.
    fn layer_heat(&self, i: usize, y: &[f64], inp: &Inputs) -> LayerHeat {
        let (dv, delta) = self.interface(i, y, inp);
        let (s, dfdphi) = self.shear(i, dv, delta, y, inp);
        let dp = s.force + s.slope * dv;
        let mut h = LayerHeat {
            q: s.force * dv,
            d_lower: if i > 0 { -dp } else { 0.0 },
            d_self: dp,
            d_phi: dfdphi * dv,
            d_block: 0.0,
        };
        if i + 1 == self.n {
            let dvt = y[self.ivb()] - y[self.iv(i)];
            let c = self.friction.contact(dvt, inp.load, inp.pressure);
            let dpt = c.force + c.slope * dvt;
            h.q += c.force * dvt;
            h.d_self -= dpt;
            h.d_block = dpt;
        }
        h
    }

    /// `φ̇_i` and `Ṫ_i` into `dydt` (thermal states only).
    pub(super) fn thermal_rhs(&self, y: &[f64], inp: &Inputs, dydt: &mut [f64]) {
        let th = &self.thermal;
        let (m, mdot) = (inp.column.layer_mass, inp.column.layer_mass_rate);
        let inflow = mdot.max(0.0) / m;
        for i in 0..self.n {
            let q = self.layer_heat(i, y, inp).q;
            let (phi, temp) = (y[self.iphi(i)], y[self.itemp(i)]);
            let (h, _) = th.switch(phi);
            dydt[self.iphi(i)] = -q * h / (th.latent * m) + inflow * (th.phi0 - phi);
            dydt[self.itemp(i)] = q * (1.0 - h) / (m * th.cw) - inflow * temp;
        }
    }

    /// The φ_i and T_i rows of the Jacobian (thermal states only).
    pub(super) fn thermal_jacobian(&self, y: &[f64], inp: &Inputs, jac: &mut [f64]) {
        let th = &self.thermal;
        let dim = self.dim();
        let (m, mdot) = (inp.column.layer_mass, inp.column.layer_mass_rate);
        let inflow = mdot.max(0.0) / m;
        let (a, ct) = (1.0 / (th.latent * m), 1.0 / (m * th.cw));
        let top = self.n - 1;
        for i in 0..self.n {
            let lh = self.layer_heat(i, y, inp);
            let (p, tt, v) = (self.iphi(i), self.itemp(i), self.iv(i));
            let (h, dh) = th.switch(y[p]);
            // φ̇ = −a Q H(φ) + inflow (φ0 − φ)
            let rp = p * dim;
            jac[rp + v] = -a * h * lh.d_self;
            jac[rp + p] = -a * (lh.q * dh + h * lh.d_phi) - inflow;
            // Ṫ = c Q (1 − H(φ)) − inflow T
            let rt = tt * dim;
            jac[rt + v] = ct * (1.0 - h) * lh.d_self;
            jac[rt + p] = ct * (-lh.q * dh + (1.0 - h) * lh.d_phi);
            jac[rt + tt] = -inflow;
            if i > 0 {
                let vl = self.iv(i - 1);
                jac[rp + vl] = -a * h * lh.d_lower;
                jac[rt + vl] = ct * (1.0 - h) * lh.d_lower;
            }
            if i == top {
                let vb = self.ivb();
                jac[rp + vb] = -a * h * lh.d_block;
                jac[rt + vb] = ct * (1.0 - h) * lh.d_block;
            }
        }
    }

    /// The melting integrands of [`QuadLayout`]: melt potentials always; ice
    /// exchange and heat out from the states when φ_i, T_i are states.
    pub(super) fn thermal_integrands(&self, y: &[f64], obs: &Observation, g: &mut [f64]) {
        let l = self.quad_layout();
        let th = &self.thermal;
        let c = &obs.inputs.column;
        for i in 0..self.n {
            g[l.potential(i)] = obs.heat[i] / (th.latent * c.layer_mass);
        }
        g[l.ice_exchange()] = 0.0;
        g[l.heat_out()] = 0.0;
        if self.thermal_states {
            let (mut phi, mut temp) = (0.0, 0.0);
            for i in 0..self.n {
                phi += y[self.iphi(i)];
                temp += y[self.itemp(i)];
            }
            self.exchange_integrands(c.layer_mass_rate, phi, temp, g, &l);
        }
    }

    fn exchange_integrands(&self, mdot: f64, phi: f64, temp: f64, g: &mut [f64], l: &QuadLayout) {
        let th = &self.thermal;
        let n = self.n as f64;
        g[l.ice_exchange()] = th.phi0 * mdot.max(0.0) * n + phi * mdot.min(0.0);
        g[l.heat_out()] = -mdot.min(0.0) * th.cw * temp;
    }

    /// Ice exchange and heat-out integrands of the exact one-way solution,
    /// from the melt potentials X_i at a time where the layer mass changes at
    /// `layer_mass_rate` ṁ_i \[kg/s\] (no thermal states; the run driver
    /// interpolates X_i to the quadrature nodes). Both vanish where ṁ_i = 0,
    /// and the ice fractions are then not needed.
    pub fn exact_thermal_integrands(&self, layer_mass_rate: f64, potential: &[f64], g: &mut [f64]) {
        let l = self.quad_layout();
        let th = &self.thermal;
        let (mut phi, mut temp) = (0.0, 0.0);
        if layer_mass_rate != 0.0 {
            for &x in potential {
                let (p, excess) = th.ice_and_excess(x);
                phi += p;
                temp += th.temperature_from_excess(excess);
            }
        }
        self.exchange_integrands(layer_mass_rate, phi, temp, g, &l);
    }

    /// Ice fraction `ice[i]` [-], temperature `temp[i]` \[°C\] and melt
    /// progress `progress[i]` [-] of every layer at a sample `(y, quad)`
    /// where the layer mass is `layer_mass` m_i \[kg\], with the melted mass
    /// and the heat carried out.
    pub(crate) fn thermal_sample(
        &self,
        layer_mass: f64,
        y: &[f64],
        quad: &[f64],
        ice: &mut [f64],
        temp: &mut [f64],
        progress: &mut [f64],
    ) -> MeltTotals {
        let l = self.quad_layout();
        let th = &self.thermal;
        for i in 0..self.n {
            if self.thermal_states {
                ice[i] = y[self.iphi(i)];
                temp[i] = y[self.itemp(i)];
                progress[i] = th.progress(ice[i]);
            } else {
                let x = quad[l.potential(i)];
                let (p, excess) = th.ice_and_excess(x);
                ice[i] = p;
                temp[i] = th.temperature_from_excess(excess);
                progress[i] = th.phi0 - x;
            }
        }
        let ice_now: f64 = ice.iter().sum::<f64>() * layer_mass;
        MeltTotals {
            melted_mass: self.n as f64 * self.layer_mass0 * th.phi0 - ice_now
                + quad[l.ice_exchange()],
            heat_out: quad[l.heat_out()],
        }
    }
}
