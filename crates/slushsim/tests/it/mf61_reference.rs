//! An MF 6.1 evaluator written from the published equations (Pacejka,
//! *Tire and Vehicle Dynamics*, 3rd ed., section 4.3.2, eqs. 4.E1–4.E78,
//! camber and turn slip zero, λ = 1), independent of `slushsim::tire`: it
//! reads the property file's text with its own few lines of parsing and
//! shares no code with the library. The tests hold the library to it.

use std::collections::HashMap;

/// The `KEY = number` pairs of a `.tir` text (keys upper case).
pub struct RefTire {
    p: HashMap<String, f64>,
}

impl RefTire {
    pub fn parse(text: &str) -> RefTire {
        let mut p = HashMap::new();
        for line in text.lines() {
            let l = line.trim();
            if l.is_empty() || l.starts_with('$') || l.starts_with('!') || l.starts_with('[') {
                continue;
            }
            if let Some((k, v)) = l.split_once('=') {
                let v = v.split('$').next().unwrap().trim();
                if let Ok(x) = v.parse::<f64>() {
                    p.insert(k.trim().to_uppercase(), x);
                }
            }
        }
        RefTire { p }
    }

    fn g(&self, k: &str) -> f64 {
        *self
            .p
            .get(k)
            .unwrap_or_else(|| panic!("the file has no {k}"))
    }

    /// (F_x, F_y, M_z) at κ, α [rad], F_z [N].
    pub fn eval(&self, kappa: f64, alpha: f64, fz: f64) -> (f64, f64, f64) {
        let q = |k: &str| self.g(k);
        let sign = |x: f64| if x < 0.0 { -1.0 } else { 1.0 };
        let eps = 1e-6;
        let fz0 = q("FNOMIN");
        let r0 = q("UNLOADED_RADIUS");
        let dfz = fz / fz0 - 1.0;
        let dpi = q("INFLPRES") / q("NOMPRES") - 1.0;
        let a = alpha.tan();
        let mf_sin = |b: f64, c: f64, d: f64, e: f64, x: f64| {
            d * (c * (b * x - e * (b * x - (b * x).atan())).atan()).sin()
        };
        let mf_cos = |b: f64, c: f64, e: f64, x: f64| {
            (c * (b * x - e * (b * x - (b * x).atan())).atan()).cos()
        };

        // pure longitudinal slip, 4.E9–4.E18
        let kx = kappa + q("PHX1") + q("PHX2") * dfz;
        let mux = (q("PDX1") + q("PDX2") * dfz) * (1.0 + q("PPX3") * dpi + q("PPX4") * dpi.powi(2));
        let d_x = mux * fz;
        let c_x = q("PCX1");
        let kxk = fz
            * (q("PKX1") + q("PKX2") * dfz)
            * (q("PKX3") * dfz).exp()
            * (1.0 + q("PPX1") * dpi + q("PPX2") * dpi.powi(2));
        let b_x = kxk / (c_x * d_x + eps * sign(d_x));
        let e_x = f64::min(
            (q("PEX1") + q("PEX2") * dfz + q("PEX3") * dfz.powi(2)) * (1.0 - q("PEX4") * sign(kx)),
            1.0,
        );
        let fx0 = mf_sin(b_x, c_x, d_x, e_x, kx) + fz * (q("PVX1") + q("PVX2") * dfz);

        // pure lateral slip, 4.E19–4.E29
        let shy = q("PHY1") + q("PHY2") * dfz;
        let svy = fz * (q("PVY1") + q("PVY2") * dfz);
        let ay = a + shy;
        let muy = (q("PDY1") + q("PDY2") * dfz) * (1.0 + q("PPY3") * dpi + q("PPY4") * dpi.powi(2));
        let d_y = muy * fz;
        let c_y = q("PCY1");
        let kya = q("PKY1")
            * fz0
            * (1.0 + q("PPY1") * dpi)
            * (q("PKY4") * (fz / (q("PKY2") * fz0 * (1.0 + q("PPY2") * dpi))).atan()).sin();
        let b_y = kya / (c_y * d_y + eps * sign(d_y));
        let e_y = f64::min(
            (q("PEY1") + q("PEY2") * dfz) * (1.0 - q("PEY3") * sign(ay)),
            1.0,
        );
        let fy0 = mf_sin(b_y, c_y, d_y, e_y, ay) + svy;

        // combined slip, 4.E50–4.E67
        let bxa = q("RBX1") * (q("RBX2") * kappa).atan().cos();
        let (cxa, exa, shxa) = (
            q("RCX1"),
            f64::min(q("REX1") + q("REX2") * dfz, 1.0),
            q("RHX1"),
        );
        let gxa = mf_cos(bxa, cxa, exa, a + shxa) / mf_cos(bxa, cxa, exa, shxa);
        let fx = gxa * fx0;
        let byk = q("RBY1") * (q("RBY2") * (a - q("RBY3"))).atan().cos();
        let (cyk, eyk) = (q("RCY1"), f64::min(q("REY1") + q("REY2") * dfz, 1.0));
        let shyk = q("RHY1") + q("RHY2") * dfz;
        let gyk = mf_cos(byk, cyk, eyk, kappa + shyk) / mf_cos(byk, cyk, eyk, shyk);
        let dvyk = muy * fz * (q("RVY1") + q("RVY2") * dfz) * (q("RVY4") * a).atan().cos();
        let svyk = dvyk * (q("RVY5") * (q("RVY6") * kappa).atan()).sin();
        let fy = gyk * fy0 + svyk;

        // aligning moment, 4.E31–4.E47 and 4.E71–4.E78
        let kya_p = kya + eps * sign(kya);
        let at = a + q("QHZ1") + q("QHZ2") * dfz;
        let ar = a + shy + svy / kya_p;
        let b_t = q("QBZ1") + q("QBZ2") * dfz + q("QBZ3") * dfz.powi(2);
        let c_t = q("QCZ1");
        let d_t = fz * r0 / fz0 * (q("QDZ1") + q("QDZ2") * dfz) * (1.0 - q("PPZ1") * dpi);
        let e_t = f64::min(
            (q("QEZ1") + q("QEZ2") * dfz + q("QEZ3") * dfz.powi(2))
                * (1.0 + q("QEZ4") * 2.0 / std::f64::consts::PI * (b_t * c_t * at).atan()),
            1.0,
        );
        let b_r = q("QBZ9") + q("QBZ10") * b_y * c_y;
        let d_r = fz * r0 * (q("QDZ6") + q("QDZ7") * dfz) * alpha.cos();
        let ratio = kxk / kya_p * kappa;
        let at_eq = sign(at) * (at * at + ratio * ratio).sqrt();
        let ar_eq = sign(ar) * (ar * ar + ratio * ratio).sqrt();
        let t = d_t * mf_cos(b_t, c_t, e_t, at_eq) * alpha.cos();
        let mzr = d_r * (b_r * ar_eq).atan().cos();
        let s = r0 * (q("SSZ1") + q("SSZ2") * fy / fz0);
        let mz = -t * (fy - svyk) + mzr + s * fx;
        (fx, fy, mz)
    }
}
