"""Independent check of the rolling-contact passages (docs/model.md §17).

A NumPy implementation of one passage of the sub-block - slush layers - drum
model (sections 2-6, reference parameters of section 11) from the entry state
of section 17 (deflection 0, v_b = V_T, every layer at V_dr, column height h0
frozen), at constant slip, with uniform or parabolic load, solved with
scipy.integrate.solve_ivp(method="Radau", rtol=1e-10, atol=1e-12). The mean
force coefficient mu_bar = int F_T dtau / int F_n dtau is integrated as two
extra states. It prints mu_bar at the slips of section 17's table for three
layer-damping variants; slushsim's values are in docs/decisions.md and in the
tests of src/rolling/tests.rs.

    pip install numpy scipy
    python3 bench/rolling_passage.py

Not part of the test suite (CI installs no Python packages).
"""
import math

import numpy as np
from scipy.integrate import solve_ivp

N = 9
A = 1.0e-4
H = 0.040
RHO = 850.0
MU0, A_VISC, B_VISC, P0 = 200.0, 5000.0, 0.5, 1e5
C_LAYER = 0.04
MB, KE, CE = 0.88e-3, 19e3, 2.0
F_MEAN = 4000.0 * A / 0.0191
R_DYN = 0.30
V_DR = 48 / 3.6
L_C = 0.0191 / 0.16
MV0, MV1, GV, MP0, MP1, GP, EPS = 0.32, 0.20, 0.5, 1.0, 0.8, 2e-6, 1e-3


def passage(slip, damping, parabolic):
    """mu_bar of one passage; damping is None, "ground" or "drum"."""
    vt = V_DR * (1 + slip)
    tc = L_C / vt
    c = 0.0 if damping is None else C_LAYER
    vref = V_DR if damping == "drum" else 0.0
    dh = H / N
    m = RHO * A * dh
    delta = np.full(N, dh)
    delta[0] = 0.5 * dh
    omega = vt / R_DYN

    def load(t):
        if not parabolic:
            return F_MEAN
        xi = 2 * t / tc - 1
        return max(F_MEAN * 1.5 * (1 - xi * xi), 0.0)

    def rhs(t, y):
        # y = [v_1..v_N, v_b, d, int Phi, int F_n]
        v = y[:N]
        vb, d = y[N], y[N + 1]
        fn = load(t)
        lower = np.concatenate(([V_DR], v[:-1]))
        rate = (v - lower) / delta
        force = A * (MU0 + A_VISC * (np.abs(rate) * math.sqrt(m / P0)) ** B_VISC) * rate
        acc = -force.copy()
        acc[:-1] += force[1:]
        dv = vb - v[-1]
        mu_f = (MV1 + (MV0 - MV1) * math.exp(-GV * abs(dv))) * (
            MP1 + (MP0 - MP1) * math.exp(-GP * fn / A))
        phi = fn * mu_f * math.tanh(dv / EPS)
        acc[-1] += phi
        acc = (acc - c * (v - vref)) / m
        cf = MB * omega ** 2 * R_DYN * d / math.sqrt(R_DYN ** 2 + d ** 2)
        ab = (-KE * d - CE * (vb - vt) - phi + cf) / MB
        return np.concatenate((acc, [ab, vb - vt, phi, fn]))

    y0 = np.concatenate((np.full(N, V_DR), [vt, 0.0, 0.0, 0.0]))
    sol = solve_ivp(rhs, (0.0, tc), y0, method="Radau", rtol=1e-10, atol=1e-12)
    return sol.y[-2, -1] / sol.y[-1, -1]


def main():
    slips = [0.0, 0.002, 0.01, 0.05, 0.1, 0.2, 0.3]
    print("S_x    " + "  ".join(f"{s:>8}" for s in slips))
    for label, damping, parabolic in [
        ("uniform, no layer damping", None, False),
        ("uniform, ground damping", "ground", False),
        ("uniform, drum damping", "drum", False),
        ("parabolic, no layer damping", None, True),
        ("parabolic, ground damping", "ground", True),
    ]:
        vals = [passage(s, damping, parabolic) for s in slips]
        print("  ".join(f"{v:8.5f}" for v in vals) + f"   {label}")


if __name__ == "__main__":
    main()
