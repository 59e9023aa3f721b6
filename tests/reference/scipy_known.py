"""Expected values for tests/it/scipy_values.rs, computed with SciPy.

SciPy's own routines on fixed inputs, as independent references for the
hand-written numerics of slushsim:

- PCHIP (`scipy.interpolate.PchipInterpolator`) on a non-uniform table with a
  flat end segment, a flat interior segment, an extremum and a clipped end
  slope: value, derivative and integral from 0 (src/model/signal.rs);
- `scipy.signal.butter(2, fc/(fs/2))` + `filtfilt` at fc/fs = 0.025 and 0.2,
  with SciPy's default padding (padlen = 3*max(len(a), len(b)) = 9), 18 samples
  (slushsim's default) and a long padding of 60 (src/measure/filter.rs);
- `scipy.optimize.least_squares` fits of the Magic Formula (with the E term;
  without and with the shifts) to a fixed data set, the lowest minimum over a
  grid of starts, with standard errors from
  s^2 (J^T J)^-1, s^2 = SSR/(n - p) (src/measure/fit.rs).

Regenerate (needs `pip install numpy scipy`, not needed by the tests):

    python3 tests/reference/scipy_known.py > crates/slushsim/tests/it/scipy_values.rs

The inputs are formulas of the sample index, repeated in the Rust tests.
"""
import math

import numpy as np
import scipy
from scipy.interpolate import PchipInterpolator
from scipy.optimize import least_squares
from scipy.signal import butter, filtfilt


def arr(name, xs):
    body = ", ".join(repr(float(x)) for x in xs)
    print(f"pub const {name}: [f64; {len(xs)}] = [{body}];")


def pchip_case(tag, t, v):
    p = PchipInterpolator(t, v)
    x = np.concatenate((np.linspace(t[0] + 0.05, t[-1] - 0.05, 28), t[1:-1]))
    print(f"\n// PchipInterpolator({tag}_T, {tag}_V): value, derivative, integrate(0, x)")
    arr(f"{tag}_T", t)
    arr(f"{tag}_V", v)
    arr(f"{tag}_X", x)
    arr(f"{tag}_VALUE", p(x))
    arr(f"{tag}_DERIVATIVE", p.derivative()(x))
    arr(f"{tag}_INTEGRAL", [p.integrate(0.0, xi) for xi in x])


def pchip():
    # flat first segment (end slope 0), flat interior segment, extrema, and a
    # right end slope clipped to 3 times the last secant (1.2)
    pchip_case("PCHIP", [0.0, 0.4, 1.0, 1.3, 2.5, 3.0, 4.2, 5.0, 5.5],
               [1.0, 1.0, 1.8, 2.6, 2.9, 2.2, 2.2, 0.2, 0.4])
    # monotone: both end slopes from the unclipped three-point formula
    pchip_case("PCHIP2", [0.0, 0.5, 0.7, 2.0, 2.2], [0.0, 1.0, 1.5, 1.7, 3.0])
    # the first two secants of each end have opposite signs: at the left the
    # three-point slope (1.75) is within 3 times the secant (1) and is kept,
    # at the right (-4.93) it is not and is clipped to 3 times the secant (-0.6)
    pchip_case("PCHIP3", [0.0, 1.0, 2.0, 2.5, 2.7, 4.7], [0.0, 1.0, 0.5, 0.9, 1.9, 1.5])


FILTER_N = 80
FILTER_FS = 100.0


def filter_input():
    k = np.arange(FILTER_N)
    return np.sin(0.21 * k) + 0.4 * np.cos(0.93 * k + 0.3) + 0.02 * k + 0.5 * (k >= 40)


def filters():
    x = filter_input()
    print("\n// butter(2, fc/(fs/2)) + filtfilt, fs = 100 Hz, input x_k = sin(0.21k)")
    print("// + 0.4 cos(0.93k + 0.3) + 0.02k + 0.5 [k >= 40], k = 0..79")
    for fc in (2.5, 20.0):
        b, a = butter(2, fc / (FILTER_FS / 2))
        tag = f"FC{int(fc * 10)}"
        arr(f"FILTFILT_{tag}_DEFAULT", filtfilt(b, a, x))
        arr(f"FILTFILT_{tag}_PAD18", filtfilt(b, a, x, padlen=18))
        arr(f"FILTFILT_{tag}_PAD60", filtfilt(b, a, x, padlen=60))


def mf(p, s):
    b, c, d, e = p[:4]
    sh, sv = (p[4], p[5]) if len(p) == 6 else (0.0, 0.0)
    bx = b * (s + sh)
    return d * np.sin(c * np.arctan(bx - e * (bx - np.arctan(bx)))) + sv


FIT_N = 61


def fit_data(shifts):
    k = np.arange(FIT_N)
    s = 0.005 * k
    noise = 0.003 * np.sin(17.3 * k) + 0.002 * np.cos(5.1 * k)
    truth = [11.0, 1.6, 0.32, 0.6] + ([0.004, 0.01] if shifts else [])
    return s, mf(truth, s) + noise


# Starts of the fit: the data have local minima (without shifts one at rms
# 0.0024317 next to the lowest, 0.0024285), so the reference is the lowest
# minimum over this grid, a property of the data, not of one start.
FIT_STARTS = [[b, c, 0.3, e] for b in (5.0, 10.0, 15.0, 20.0)
              for c in (1.2, 1.6, 2.0) for e in (0.0, -1.0, 0.5)]


def fit(shifts):
    s, mu = fit_data(shifts)
    runs = []
    for x0 in FIT_STARTS:
        x0 = x0 + ([0.0, 0.0] if shifts else [])
        r = least_squares(lambda p: mf(p, s) - mu, x0, method="lm", jac="3-point",
                          xtol=1e-15, ftol=1e-15, gtol=1e-15, max_nfev=100000)
        if r.status > 0:
            runs.append(r)
    r = min(runs, key=lambda r: float(np.sum(r.fun ** 2)))
    n, p = len(s), len(r.x)
    ssr = float(np.sum(r.fun ** 2))
    cov = np.linalg.inv(r.jac.T @ r.jac) * ssr / (n - p)
    tag = "SHIFTS" if shifts else "PLAIN"
    print(f"\n// least_squares(method='lm') fit, {'B, C, D, E, S_h, S_v' if shifts else 'B, C, D, E'};"
          f" the lowest of {len(FIT_STARTS)} starts; status {r.status}, nfev {r.nfev}")
    arr(f"FIT_{tag}_X", r.x)
    arr(f"FIT_{tag}_SE", np.sqrt(np.diag(cov)))
    print(f"pub const FIT_{tag}_RMS: f64 = {math.sqrt(ssr / n)!r};")


def main():
    print("// Generated by tests/reference/scipy_known.py with NumPy "
          f"{np.__version__}, SciPy {scipy.__version__}; do not edit.")
    print("// Regenerate: python3 tests/reference/scipy_known.py > crates/slushsim/tests/it/scipy_values.rs")
    print(f"pub const FILTER_N: usize = {FILTER_N};")
    print(f"pub const FILTER_FS: f64 = {FILTER_FS!r};")
    print(f"pub const FIT_N: usize = {FIT_N};")
    pchip()
    filters()
    fit(False)
    fit(True)


if __name__ == "__main__":
    main()
