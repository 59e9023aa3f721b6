"""Rolling runs and the convergence study from Python, against the files the
command line writes for the same scenario."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

import slushsim


def without_walls(d):
    """A summary or convergence record without its measured wall times."""
    if isinstance(d, dict):
        return {k: without_walls(v) for k, v in d.items() if not k.endswith("wall_s")}
    if isinstance(d, list):
        return [without_walls(v) for v in d]
    return d


def test_a_rolling_run_writes_the_files_of_slushsim_run(tmp_path: Path, slushsim_cli):
    p = tmp_path / "r.toml"
    p.write_text('[contact]\nmode = "rolling"\n[run]\nduration = 2.0\n')
    slushsim_cli("run", p, "--passages", "0,5", "-q", "--out", tmp_path / "cli")
    r = slushsim.rolling(slushsim.Scenario.from_toml(p), passages=[5, 0])
    cli = tmp_path / "cli"
    assert r.to_csv() == (cli / "passages.csv").read_text()
    assert r.tir == (cli / "mu_bar.tir").read_text()
    assert without_walls(r.summary) == without_walls(json.loads((cli / "summary.json").read_text()))
    assert r.recorded == [0, 5]
    # the arrays are the file's numbers
    table = np.loadtxt(cli / "passages.csv", delimiter=",", skiprows=1)
    assert np.array_equal(r.to_numpy(), table)
    assert np.array_equal(r.mu_bar, table[:, r.columns.index("mu_bar")])
    assert len(r) == table.shape[0] == r.summary["passages"]
    p5 = np.loadtxt(cli / "passage_5.csv", delimiter=",", skiprows=1)
    assert np.array_equal(r.passage(5)["F_T"], p5[:, 3])
    df = r.to_pandas()
    assert list(df.columns) == r.columns and df["mu_bar"].max() == r.summary["mu_bar_peak"]
    # save() writes the same set
    r.save(tmp_path / "py")
    for f in ["passages.csv", "passage_0.csv", "passage_5.csv", "mu_bar.tir", "figures/rolling_mu_slip.png"]:
        assert (tmp_path / "py" / f).is_file(), f
    assert (tmp_path / "py" / "passage_5.csv").read_bytes() == (cli / "passage_5.csv").read_bytes()
    names = sorted(x.name for x in (tmp_path / "py" / "figures").iterdir())
    assert names == sorted(x.name for x in (cli / "figures").iterdir())
    with pytest.raises(KeyError, match="passage 3 was not recorded"):
        r.passage(3)


def test_a_bad_passage_is_the_cli_message(tmp_path: Path, slushsim_cli):
    msg = slushsim_cli.error("run", "--contact", "rolling", "--duration", "1", "--passages", "99", "--out", tmp_path / "o")
    with pytest.raises(slushsim.ScenarioError) as e:
        slushsim.rolling(duration=1.0, passages=[99])
    # the library's message, to which the command line adds its flag
    assert msg == f"{e.value} (--passages)"


def test_the_rolling_default_tolerance_is_unset_and_an_override_is_recorded(tmp_path: Path):
    r = slushsim.rolling(duration=1.0)
    assert r.summary["scenario"]["solver"]["rtol"] == 1e-7
    tight = slushsim.rolling(duration=1.0, rtol=1e-9, atol=1e-11)
    assert tight.summary["scenario"]["solver"]["rtol"] == 1e-9
    # rtol 1e-7 keeps every mu_bar within 1.5e-5 of a tight run (docs/decisions.md)
    assert np.max(np.abs(r.mu_bar - tight.mu_bar)) < 1.5e-5


def test_the_convergence_study_is_slushsim_convergence(tmp_path: Path, slushsim_cli):
    slushsim_cli("convergence", "--layers", "3,6,12", "--set", "run.duration=2", "-q", "--no-figures", "--out", tmp_path / "cli")
    sc = slushsim.reference_scenario()
    sc["run.duration"] = 2.0
    c = slushsim.convergence(sc, layers=[3, 6, 12])
    cli = tmp_path / "cli"
    assert c.to_csv() == (cli / "convergence.csv").read_text()
    assert without_walls(c.result) == without_walls(json.loads((cli / "convergence.json").read_text()))
    assert c.layers == [3, 6, 12]
    pf = [m for m in c.result["metrics"] if m["metric"] == "peak_force_coefficient"][0]
    assert np.array_equal(c.values("peak_force_coefficient"), np.array(pf["values"]))
    assert c.verdict == c.result["verdict"] and isinstance(c.converges, bool)
    n = c.save(tmp_path / "py")
    assert n > 0 and (tmp_path / "py" / "convergence.csv").read_text() == c.to_csv()
    with pytest.raises(slushsim.ScenarioError, match="layer list"):
        slushsim.convergence(layers=[6, 3])


def test_results_render_in_a_notebook_with_summary_and_main_figure():
    r = slushsim.run(duration=0.5, output_interval=0.01)
    html = r._repr_html_()
    assert "<img src='data:image/png;base64," in html and "peak F_T/F_n" in html
    assert f"{r.summary['peak_force_coefficient']:.6g}" in html
    roll = slushsim.rolling(duration=1.0)
    html = roll._repr_html_()
    assert "<img src='data:image/png;base64," in html and "peak mu_bar" in html
    assert f"{roll.summary['mu_bar_peak']:.6g}" in html
    conv = slushsim.convergence(layers=[3, 6, 12])
    assert "<img src='data:image/png;base64," in conv._repr_html_()
