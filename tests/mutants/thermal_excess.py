#!/usr/bin/env python3
"""The measurements behind the tolerances of
`model::thermal::tests::excess_matches_an_independent_fixed_point_iteration`
and behind the mutation verdicts on `Thermal::ice_and_excess`
(README.md, "Mutation testing").

It ports `Thermal::ice_and_excess` (crates/slushsim/src/model/thermal.rs, the
defaults φ0 = 0.02, ε = 1e-6) to Python, operation for operation, with the
mutants of its ln(1 + u) series (line 223, by column) and of the u-form's stop
(line 248) switchable. The port gave the Rust function's bits at all 825
potentials of a temporary Rust probe (x from 1e-14 geometrically, and 400
around melt-out); Python's floats and libm are the same IEEE doubles.

It prints, per regime of c = φ0 − x over the test's 876 potentials, the
relative error of the code's excess and of the test's float fixed point
against a 40-digit mpmath solution, then for each mutant the points where
the test's tolerance rejects it, and the potentials of a dense sweep where
the mutant changes φ or the excess at all, and by how much.

usage: python3 tests/mutants/thermal_excess.py   (needs mpmath)
"""
import math

import mpmath

PHI0, EPS = 0.020, 1e-6
# line 223: u * (1.0 - u * (0.5 - u * (1.0 / 3.0 - 0.25 * u))), the columns
# of its operators
SERIES_OPS = {23: "*", 30: "-", 34: "*", 41: "-", 45: "*", 52: "/", 58: "-", 65: "*"}


def apply(op, a, b):
    if op == "/":
        return a / b if b != 0 else (math.copysign(math.inf, a) if a != 0 else math.nan)
    return {"*": a * b, "+": a + b, "-": a - b, "%": math.fmod(a, b)}[op]


def series(u, mutant):
    op = dict(SERIES_OPS)
    if mutant and mutant[0] != 248:
        op[mutant[0]] = mutant[1]
    t65 = apply(op[65], 0.25, u)
    t52 = apply(op[52], 1.0, 3.0)
    t45 = apply(op[45], u, apply(op[58], t52, t65))
    return apply(op[23], u, apply(op[30], 1.0, apply(op[34], u, apply(op[41], 0.5, t45))))


def ice_and_excess(x, mutant=None):
    if x <= 0.0:
        return (PHI0, x)
    c = PHI0 - x
    if c >= 100.0 * EPS:
        delta = -EPS * math.log1p(-x / PHI0)
        u = delta / c
        g = EPS * (series(u, mutant) if u < 1e-3 else math.log1p(u))
        for _ in range(50):
            phi = c + delta
            step = g / (1.0 + EPS / phi)
            delta -= step
            if abs(step) <= 1e-9 * phi:
                break
            g = delta + EPS * math.log1p((delta - x) / PHI0)
        return (c + delta, delta)
    if c < -800.0 * EPS:
        return (0.0, x - PHI0)
    l0 = math.log(PHI0)
    u = min(l0, l0 + c / EPS)
    for _ in range(200):
        e = math.exp(u)
        du = (e + EPS * (u - l0) - c) / (e + EPS)
        u -= du
        scale = max(abs(u), 1.0)
        tol = 1e-15 / scale if mutant == (248, "/") else 1e-15 * scale
        if abs(du) <= tol:
            break
    phi = math.exp(u)
    return (phi, x - (PHI0 - phi))


def truth(x):
    """δ = −ε ln(1 + (δ − x)/φ0) to 40 digits (a contraction by ε/φ)."""
    mpmath.mp.dps = 40
    X, P, E = mpmath.mpf(x), mpmath.mpf(PHI0), mpmath.mpf(EPS)
    d = mpmath.mpf(0)
    for _ in range(60):
        d = -E * mpmath.log1p((d - X) / P)
    return d


def fixed_point(x):
    """The test's reference: the same iteration in doubles."""
    want = 0.0
    for _ in range(100):
        want = -EPS * math.log1p((want - x) / PHI0)
    return want


def test_points():
    xs = [1e-16]
    while xs[-1] < 0.019:
        xs.append(1.05 * xs[-1])
    edge = PHI0 - 100.0 * EPS
    return xs + [0.019 + (edge - 0.019) * k / 200.0 for k in range(201)]


def regime(x):
    c = PHI0 - x
    return "c >= 1000 eps" if c >= 1000 * EPS else ("c >= 100 eps" if c >= 100 * EPS else "c < 100 eps")


# the test's relative tolerance in each regime
TOLERANCE = {"c >= 1000 eps": 2e-15, "c >= 100 eps": 8e-15, "c < 100 eps": 1e-12}


def tolerance(x):
    return TOLERANCE[regime(x)]


def main():
    xs = test_points()
    errors = {}
    for x in xs:
        t = truth(x)
        code = float(abs(mpmath.mpf(ice_and_excess(x)[1]) - t) / t)
        fixed = float(abs(mpmath.mpf(fixed_point(x)) - t) / t)
        e = errors.setdefault(regime(x), [0, 0.0, 0.0])
        e[0] += 1
        e[1], e[2] = max(e[1], code), max(e[2], fixed)
    print(f"{len(xs)} potentials; relative error of the excess against 40 digits:")
    for r, (n, code, fixed) in errors.items():
        print(f"  {r:14} {n:4} points: code {code:.2e}, float fixed point {fixed:.2e}")
    sweep = xs + [PHI0 * k / 20000 for k in range(1, 20000)]
    sweep += [PHI0 + (j - 500) * 2.0 * EPS for j in range(900)]  # around melt-out
    mutants = [(col, new) for col, old in SERIES_OPS.items()
               for new in {"*": "+/", "-": "+/", "/": "*%"}[old]] + [(248, "/")]
    want = {x: fixed_point(x) for x in xs}
    print("mutant: points of the test it fails (worst |error|/tolerance); sweep points it changes")
    for m in [None] + mutants:
        # each point's error as a fraction of the test's tolerance there
        ratios = [abs(ice_and_excess(x, m)[1] - want[x]) / (tolerance(x) * want[x]) for x in xs]
        worst, fails = max(ratios), sum(r > 1.0 for r in ratios)
        changed, moved = 0, 0.0
        for x in sweep:
            a, b = ice_and_excess(x), ice_and_excess(x, m)
            if a != b:
                changed += 1
                moved = max(moved, *(abs(p - q) / abs(p) for p, q in zip(a, b) if p != 0))
        name = "unmutated" if m is None else f"{m[0]}: {m[1]}"
        print(f"  {name:10} fails at {fails:3} ({worst:.3g}); changes {changed} of {len(sweep)}"
              f" sweep points, by up to {moved:.2g} relative (φ or excess)")


if __name__ == "__main__":
    main()
