"""Reference values for the drive conditioning's GCV smoothing spline
(crates/slushsim/src/measure/smooth.rs, test
`agrees_with_scipy_make_smoothing_spline`), from SciPy's
`scipy.interpolate.make_smoothing_spline`: the penalised cubic smoothing
spline, every sample a knot, λ chosen by GCV. Run:

    python tests/reference/smoothing_spline_scipy.py

(SciPy >= 1.10; the recorded values are from SciPy 1.17.1.) The data are
deterministic, no random numbers: a smooth signal plus a fixed
pseudo-noise, so that the Rust test rebuilds them exactly.
"""

import numpy as np
import scipy.interpolate._bsplines as bs
from scipy.interpolate import make_smoothing_spline

chosen = []
_gcv = bs._compute_optimal_gcv_parameter


def _record(*args, **kw):
    lam = _gcv(*args, **kw)
    chosen.append(lam)
    return lam


bs._compute_optimal_gcv_parameter = _record


def data(n):
    t = np.arange(n) * 0.01
    # pseudo-noise: a fixed scrambled sequence in [-0.1, 0.1]
    k = np.arange(n)
    e = (((k * 7919) % 101) / 100.0 - 0.5) * 0.2
    y = np.sin(1.3 * t) + 0.5 * t + e
    return t, y


for n in (60, 300):
    t, y = data(n)
    s = make_smoothing_spline(t, y)
    print(f"n = {n}: lambda = {chosen[-1]:.15e}")
    for x in (0.0, 0.123, t[n // 2], t[-1] * 0.9, t[-1]):
        print(f"  ({x:.6f}, {float(s(x)):.15e}, {float(s.derivative()(x)):.15e}),")
