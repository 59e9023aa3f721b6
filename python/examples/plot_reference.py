"""The reference run and a variant, plotted with Matplotlib from the arrays.

    pip install ./python matplotlib
    python python/examples/plot_reference.py [OUT.png]

Runs the reference scenario (docs/model.md §11) and the same test with a
lower static friction (mu_v0 = 0.28), and draws the paper's Fig. 4 (force
coefficient over time) and Fig. 6 (velocities of the top layers with drum
and tire speed) from `result.t` and `result["..."]`, and mu over slip.
"""

from __future__ import annotations

import sys

import matplotlib

matplotlib.use("Agg")  # files, no display needed
import matplotlib.pyplot as plt

import slushsim


def main(out: str = "reference.png") -> None:
    ref = slushsim.reference_scenario()
    low = ref.copy()
    low["friction"]["mu_v0"] = 0.28
    runs = {
        "reference": slushsim.run(ref, output_interval=0.01),
        "mu_v0 = 0.28": slushsim.run(low, output_interval=0.01),
    }

    fig, (a, b, c) = plt.subplots(1, 3, figsize=(15, 4.5), constrained_layout=True)
    for label, r in runs.items():
        a.plot(r.t, r["mu_T"], label=label)
        s = r.summary
        a.plot(s["peak_time"], s["peak_force_coefficient"], "o", color=a.lines[-1].get_color())
        c.plot(r["S_x"], r["mu_T"], label=label)
    a.set(xlabel="t [s]", ylabel="F_T / F_n [-]", title="Force coefficient (paper Fig. 4)")
    a.legend()

    r = runs["reference"]
    n = sum(1 for col in r.columns if col.startswith("v_") and col[2:].isdigit())
    for col in (f"v_{n - 1}", f"v_{n}", "v_b", "V_dr", "V_T"):
        b.plot(r.t, r[col], label=col, lw=1)
    b.set(xlabel="t [s]", ylabel="velocity [m/s]", title="Top layers and sub-block (paper Fig. 6)")
    b.legend()

    c.set(xlabel="S_x [-]", ylabel="F_T / F_n [-]", title="Force coefficient over slip")
    c.legend()
    fig.savefig(out, dpi=100)
    for label, r in runs.items():
        s = r.summary
        verdicts = " ".join(f"{x['id']}:{'pass' if x['pass'] else 'FAIL'}" for x in r.claims)
        print(
            f"{label}: peak F_T/F_n {s['peak_force_coefficient']:.4f} at t = {s['peak_time']:.2f} s, "
            f"{verdicts}"
        )
    print(f"wrote {out}")


if __name__ == "__main__":
    main(*sys.argv[1:2])
