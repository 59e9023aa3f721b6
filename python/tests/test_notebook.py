"""The example notebook python/examples/slushsim_tour.ipynb runs, and gives
the numbers it shows: its code cells are executed in order in one namespace
(as a kernel would, with a non-interactive Matplotlib backend; no Jupyter
needed) and the values they leave behind are checked."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

import slushsim

NOTEBOOK = Path(__file__).resolve().parents[1] / "examples" / "slushsim_tour.ipynb"


def load() -> dict:
    nb = json.loads(NOTEBOOK.read_text(encoding="utf-8"))
    # the nbformat 4 structure Jupyter reads
    assert nb["nbformat"] == 4 and nb["nbformat_minor"] >= 5
    assert nb["metadata"]["kernelspec"]["language"] == "python"
    ids = [c["id"] for c in nb["cells"]]
    assert len(set(ids)) == len(ids)
    for c in nb["cells"]:
        assert c["cell_type"] in ("markdown", "code")
        assert isinstance(c["source"], list) and all(isinstance(l, str) for l in c["source"])
        if c["cell_type"] == "code":
            assert c["outputs"] == [] and c["execution_count"] is None  # committed unexecuted
    return nb


@pytest.fixture(scope="module")
def ns(tmp_path_factory) -> dict:
    """The namespace after running every code cell in order."""
    matplotlib = pytest.importorskip("matplotlib")
    pytest.importorskip("pandas")
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    import tempfile

    env: dict = {"__name__": "__main__"}
    saved, tempfile.tempdir = tempfile.tempdir, str(tmp_path_factory.mktemp("notebook"))
    try:  # the notebook's study directory goes below pytest's temporary directory
        for i, c in enumerate(load()["cells"]):
            if c["cell_type"] == "code":
                exec(compile("".join(c["source"]), f"{NOTEBOOK.name}[{i}]", "exec"), env)
    finally:
        tempfile.tempdir = saved
    env["figures"] = [plt.figure(n) for n in plt.get_fignums()]
    yield env
    plt.close("all")


def test_the_notebook_is_valid_nbformat_4_with_markdown_and_code():
    nb = load()
    kinds = [c["cell_type"] for c in nb["cells"]]
    assert kinds.count("code") >= 5 and kinds.count("markdown") >= 5


def test_the_reference_run_and_its_plots(ns):
    r, s = ns["r"], ns["s"]
    assert s["peak_force_coefficient"] == pytest.approx(0.2978, abs=5e-4)  # docs/model.md §13
    assert all(c["pass"] for c in r.claims)
    v = ns["velocities"]
    assert v.dtype == np.float64 and v.shape == (ns["layers"], len(r))
    # the plotted line is the array itself
    fig = ns["figures"][0]
    line = fig.axes[0].lines[0]
    assert np.array_equal(line.get_ydata(), r["mu_T"])
    assert len(fig.axes[1].lines) == ns["layers"] + 2
    assert len(ns["figures"]) == 3


def test_the_measurement_from_arrays_gives_back_its_magic_formula(ns):
    c = ns["coef"]
    for k, want in (("b", 12.0), ("c", 1.6), ("d", 0.30), ("e", 0.5)):
        assert c[k] == pytest.approx(want, rel=1e-3), k
    assert ns["fit"]["rms"] < 1e-6
    m = ns["m"]
    assert len(m) == 4001 and m.source == "notebook drum test"


def test_the_driven_run_follows_the_arrays_and_compares(ns):
    d, cmp = ns["d"], ns["cmp"]
    assert d.t[-1] == pytest.approx(4.0)
    assert np.allclose(d["V_dr"], 13.333333333333332)
    assert cmp["file"] == "notebook drum test"
    assert cmp["compared_samples"] > 300
    assert 0.0 < cmp["rms_difference"] < 0.3
    # the same run as without the notebook
    again = slushsim.run(slushsim.reference_scenario(), drive=ns["m"], output_interval=0.01)
    assert np.array_equal(again["mu_T"], d["mu_T"])


def test_the_study_rises_with_mu_v0(ns):
    runs = ns["runs"]
    assert list(runs["friction.mu_v0"]) == [0.28, 0.32, 0.36]
    assert (runs["status"] == "ok").all()
    peaks = runs["peak_force_coefficient"].to_numpy()
    assert np.all(np.diff(peaks) > 0), peaks
