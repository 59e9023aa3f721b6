"""SciPy baseline for the speed goal of the engine (README, "Speed").

An independent NumPy implementation of MODEL.md sections 2-6 on the reference
scenario (section 11), solved with scipy.integrate.solve_ivp(method="LSODA",
rtol=1e-8, atol=1e-10). It prints the solve's wall time (best of --repeat) and,
when a slushsim results directory is given, the largest relative difference of
the layer velocities against slushsim's timeseries.csv at the 1 ms samples.

    pip install numpy scipy
    python3 bench/scipy_lsoda.py [--results results] [--repeat 3]

Not part of the test suite (CI installs no Python packages).
"""
import argparse
import csv
import math
import time

import numpy as np
from scipy.integrate import solve_ivp

N = 9
A = 1.0e-4
H0, H1, T_END = 0.040, 0.020, 14.0
RHO = 850.0
MU0, A_VISC, B_VISC, P0 = 200.0, 5000.0, 0.5, 1e5
C_LAYER = 0.04
MB, KE, CE = 0.88e-3, 19e3, 2.0
F_N = 4000.0 * A / 0.0191
R_DYN = 0.30
V_DR = 48 / 3.6
MV0, MV1, GV, MP0, MP1, GP, EPS = 0.32, 0.20, 0.5, 1.0, 0.8, 2e-6, 1e-3


def drive(t):
    s = 0.30 * min(t, T_END) / T_END
    h = H0 + (H1 - H0) * min(t, T_END) / T_END
    hdot = (H1 - H0) / T_END if t < T_END else 0.0
    return V_DR * (1 + s), h, hdot


def rhs(t, y):
    # y = [q_1..q_N, d, v_1..v_N, v_b], d = q_b - x_T
    vt, h, hdot = drive(t)
    v = y[N + 1:2 * N + 1]
    vb = y[2 * N + 1]
    d = y[N]
    dh = h / N
    m = RHO * A * dh
    mdot = RHO * A * hdot / N
    lower = np.concatenate(([V_DR], v[:-1]))
    delta = np.full(N, dh)
    delta[0] = 0.5 * dh
    rate = (v - lower) / delta
    inertial = np.abs(rate) * math.sqrt(m / P0)
    force = A * (MU0 + A_VISC * inertial ** B_VISC) * rate
    acc = -force.copy()
    acc[:-1] += force[1:]
    dv = vb - v[-1]
    mu_f = (MV1 + (MV0 - MV1) * math.exp(-GV * abs(dv))) * (MP1 + (MP0 - MP1) * math.exp(-GP * F_N / A))
    phi = F_N * mu_f * math.tanh(dv / EPS)
    acc[-1] += phi
    acc = (acc - C_LAYER * v - mdot * v) / m
    omega = vt / R_DYN
    cf = MB * omega ** 2 * R_DYN * d / math.sqrt(R_DYN ** 2 + d ** 2)
    ab = (-KE * d - CE * (vb - vt) - phi + cf) / MB
    return np.concatenate((v, [vb - vt], acc, [ab]))


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--results", help="slushsim results directory to compare with")
    ap.add_argument("--repeat", type=int, default=3)
    a = ap.parse_args()
    y0 = np.zeros(2 * N + 2)
    y0[N + 1:] = V_DR
    t_eval = np.arange(14001) * 1e-3
    best = math.inf
    for _ in range(a.repeat):
        t0 = time.perf_counter()
        sol = solve_ivp(rhs, (0.0, T_END), y0, method="LSODA", rtol=1e-8, atol=1e-10, t_eval=t_eval)
        best = min(best, time.perf_counter() - t0)
    print(f"scipy LSODA rtol 1e-8: best {best:.3f} s of {a.repeat}, {sol.nfev} rhs evals, "
          f"{sol.njev} Jacobians, status {sol.status}")
    if a.results:
        with open(f"{a.results}/timeseries.csv") as f:
            rows = list(csv.DictReader(f))
        worst = 0.0
        for k, r in enumerate(rows):
            for i in range(N):
                ref = float(r[f"v_{i + 1}"])
                worst = max(worst, abs(sol.y[N + 1 + i, k] - ref) / ref)
        print(f"max relative difference of v_i against {a.results}/timeseries.csv: {worst:.2e}")


if __name__ == "__main__":
    main()
