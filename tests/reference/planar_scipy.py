"""Expected values for tests/it/planar_scipy.rs: the planar model (slip angle
and combined slip, docs/model.md §18) integrated
independently with SciPy.

A NumPy implementation written from the equations of docs/model.md §18
(not from slushsim's code): every velocity, deflection and force a vector
in the contact plane, isotropic friction F_T = F_n mu_f(|dv|, p) tanh(|dv|/eps)
dv/|dv|, the viscous interfaces F_j = A mu(I_j) gdot_j with I_j from
|gdot_j|, the sub-block with K = diag(k_e, k_y), C = diag(c_e, c_y) and the
centrifugal term along x, the drum surface at V_dr (cos a, sin a), the belt at
(V_T, 0), V_T = V_dr cos a (1 + kappa). Reference parameters of
docs/model.md §11 (paper column, ground-referenced layer damping) unless a case says
otherwise. Integrated with scipy.integrate.solve_ivp(method="Radau",
rtol=1e-10, atol=1e-12), the heat and the passage integrals as extra states.

Cases:

- CONT: the continuous run for 2 s at a = 4 deg with the reference slip ramp
  (kappa 0 -> 0.30 over 14 s, height 40 -> 20 mm over 14 s, so the run's
  first 2 s of the 14 s reference), k_y = 12 kN/m, c_y = 1.5 N s/m: state
  vectors at t = 0.5, 1.0, 1.5, 2.0 s, F_x, F_y, the cumulative frictional
  heat (all interfaces and the contact) and the contact heat;
- PASSAGE_A4: one rolling passage (section 17: entry state, column of 40 mm
  frozen, parabolic load) at a = 4 deg, kappa = 0: mu_bar_x, mu_bar_y, M_z_bar
  and the trail (docs/model.md §18 prints -0.0501, 0.1096 and -5.0 mm);
- PASSAGE_COMBINED: one rolling passage at a = -6 deg, kappa = 0.15,
  k_y = 12 kN/m, drum-referenced layer damping.

Regenerate (needs `pip install numpy scipy`, not needed by the tests; about
a minute):

    python3 tests/reference/planar_scipy.py > crates/slushsim/tests/it/planar_scipy_values.rs
"""
import math

import numpy as np
import scipy
from scipy.integrate import solve_ivp

N = 9
AREA = 1.0e-4
PRINT_AREA = 0.0191
RHO = 850.0
H0, H1, T_H = 0.040, 0.020, 14.0
MU0, A_VISC, B_VISC, P0 = 200.0, 5000.0, 0.5, 1e5
C_LAYER = 0.04
MB, KE, CE = 0.88e-3, 19e3, 2.0
R_DYN = 0.30
V_DR = 48 / 3.6
L_C = PRINT_AREA / 0.16
F_MEAN = 4000.0 * AREA / PRINT_AREA
MV0, MV1, GV, MP0, MP1, GP, EPS = 0.32, 0.20, 0.5, 1.0, 0.8, 2e-6, 1e-3


class Planar:
    """The planar right-hand side; y = [v (N x 2), v_b (2), d (2), extras]."""

    def __init__(self, alpha_deg, kappa, ky=KE, cy=CE, damping="ground",
                 rolling=None):
        a = math.radians(alpha_deg)
        self.drum = V_DR * np.array([math.cos(a), math.sin(a)])
        self.kappa = kappa  # a function of t
        self.cos_a = math.cos(a)
        self.K = np.array([KE, ky])
        self.C = np.array([CE, cy])
        self.vref = self.drum if damping == "drum" else np.zeros(2)
        # rolling: (t_c, frozen height) or None (continuous)
        self.rolling = rolling

    def tire_speed(self, t):
        return V_DR * self.cos_a * (1.0 + self.kappa(t))

    def column(self, t):
        if self.rolling is not None:
            return self.rolling[1], 0.0
        if t < T_H:
            return H0 + (H1 - H0) * t / T_H, (H1 - H0) / T_H
        return H1, 0.0

    def load(self, t):
        if self.rolling is None:
            return F_MEAN
        tc = self.rolling[0]
        xi = 2.0 * t / tc - 1.0
        return max(F_MEAN * 1.5 * (1.0 - xi * xi), 0.0)

    def forces(self, t, y):
        v = y[:2 * N].reshape(N, 2)
        vb = y[2 * N:2 * N + 2]
        d = y[2 * N + 2:2 * N + 4]
        h, hdot = self.column(t)
        dh = h / N
        m = RHO * AREA * dh
        mdot = RHO * AREA * hdot / N
        lower = np.vstack((self.drum, v[:-1]))
        delta = np.full(N, dh)
        delta[0] = 0.5 * dh
        jump = v - lower
        rate = jump / delta[:, None]
        speed = np.linalg.norm(rate, axis=1)
        mu = MU0 + A_VISC * (speed * math.sqrt(m / P0)) ** B_VISC
        f = AREA * mu[:, None] * rate
        fn = self.load(t)
        p = fn / AREA
        dv = vb - v[-1]
        u = np.linalg.norm(dv)
        mu_f = (MV1 + (MV0 - MV1) * math.exp(-GV * u)) * (
            MP1 + (MP0 - MP1) * math.exp(-GP * p))
        ft = fn * mu_f * (math.tanh(u / EPS) / u if u > 0 else 1.0 / EPS) * dv
        vt = self.tire_speed(t)
        belt = np.array([vt, 0.0])
        omega = vt / R_DYN
        cf = MB * omega ** 2 * R_DYN * d[0] / math.sqrt(R_DYN ** 2 + d[0] ** 2)
        return dict(v=v, vb=vb, d=d, m=m, mdot=mdot, jump=jump, f=f, fn=fn,
                    dv=dv, ft=ft, belt=belt, cf=cf)

    def rhs(self, t, y):
        q = self.forces(t, y)
        v, f = q["v"], q["f"]
        acc = -f.copy()
        acc[:-1] += f[1:]
        acc[-1] += q["ft"]
        acc = (acc - C_LAYER * (v - self.vref) - q["mdot"] * v) / q["m"]
        rel = q["vb"] - q["belt"]
        ab = (-self.K * q["d"] - self.C * rel - q["ft"] + np.array([q["cf"], 0.0])) / MB
        heat = np.sum(f * q["jump"]) + np.dot(q["ft"], q["dv"])
        extra = [heat, np.dot(q["ft"], q["dv"])]
        if self.rolling is not None:
            tc = self.rolling[0]
            xp = 0.5 * L_C * (1.0 - 2.0 * t / tc)
            mz = xp * q["ft"][1] + q["d"][1] * q["ft"][0]
            extra += [q["ft"][0], q["ft"][1], mz, q["fn"]]
        return np.concatenate((acc.ravel(), ab, rel, extra))

    def entry(self, t, extras):
        y = np.concatenate((np.tile(self.drum, N), [self.tire_speed(t), 0.0],
                            [0.0, 0.0], np.zeros(extras)))
        return y


def solve(model, t_end, y0, t_eval=None):
    sol = solve_ivp(model.rhs, (0.0, t_end), y0, method="Radau", rtol=1e-10,
                    atol=1e-12, t_eval=t_eval, dense_output=False)
    assert sol.success, sol.message
    return sol


def arr(name, xs):
    body = ", ".join(repr(float(x)) for x in xs)
    print(f"pub const {name}: [f64; {len(xs)}] = [{body}];")


def continuous():
    model = Planar(4.0, lambda t: 0.30 * min(t / 14.0, 1.0), ky=12e3, cy=1.5)
    times = [0.5, 1.0, 1.5, 2.0]
    sol = solve(model, 2.0, model.entry(0.0, 2), t_eval=times)
    print("\n// CONT: alpha = 4 deg, kappa ramp 0 -> 0.3 over 14 s, k_y = 12e3, c_y = 1.5;")
    print("// at CONT_T: v_1, v_9, v_b (x, y), d (x, y), F_x, F_y, heat, contact heat")
    arr("CONT_T", times)
    cols = {k: [] for k in ["V1X", "V1Y", "V9X", "V9Y", "VBX", "VBY", "DX", "DY",
                            "FX", "FY", "HEAT", "CONTACT_HEAT"]}
    for k, t in enumerate(times):
        y = sol.y[:, k]
        q = model.forces(t, y)
        for name, val in [("V1X", y[0]), ("V1Y", y[1]), ("V9X", y[16]),
                          ("V9Y", y[17]), ("VBX", y[18]), ("VBY", y[19]),
                          ("DX", y[20]), ("DY", y[21]), ("FX", q["ft"][0]),
                          ("FY", q["ft"][1]), ("HEAT", y[22]),
                          ("CONTACT_HEAT", y[23])]:
            cols[name].append(val)
    for name, vals in cols.items():
        arr(f"CONT_{name}", vals)


def passage(tag, alpha, kappa, ky=KE, damping="ground"):
    vt = V_DR * math.cos(math.radians(alpha)) * (1.0 + kappa)
    tc = L_C / vt
    model = Planar(alpha, lambda t: kappa, ky=ky, damping=damping,
                   rolling=(tc, H0))
    sol = solve(model, tc, model.entry(0.0, 6))
    ix, iy, imz, ifn = sol.y[-4:, -1]
    mux, muy, mz = ix / ifn, iy / ifn, imz / ifn
    print(f"\n// {tag}: alpha = {alpha} deg, kappa = {kappa}, k_y = {ky}, {damping} damping:")
    print("// mu_bar_x, mu_bar_y, M_z_bar [m], trail [m]")
    arr(tag, [mux, muy, mz, -mz / muy])


def main():
    print("// Generated by tests/reference/planar_scipy.py (SciPy "
          f"{scipy.__version__}, NumPy {np.__version__}); do not edit.")
    continuous()
    passage("PASSAGE_A4", 4.0, 0.0)
    passage("PASSAGE_COMBINED", -6.0, 0.15, ky=12e3, damping="drum")


if __name__ == "__main__":
    main()
