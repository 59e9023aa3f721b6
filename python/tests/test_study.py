"""Studies and calibration, equal to `slushsim study` and `slushsim calibrate`."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

import slushsim

PLAN = {
    "run": {"duration": 0.5, "output_interval": 0.05},
    "design": {"kind": "sobol", "n": 4, "seed": 3},
    "analysis": {"bootstrap": 20},
    "parameter": [
        {"key": "drive.drum_speed", "from": 8.0, "to": 20.0},
        {"key": "friction.mu_v0", "distribution": "normal", "mean": 0.32, "sd": 0.03},
    ],
}

PLAN_TOML = """
[run]
duration = 0.5
output_interval = 0.05
[design]
kind = "sobol"
n = 4
seed = 3
[analysis]
bootstrap = 20
[[parameter]]
key = "drive.drum_speed"
from = 8.0
to = 20.0
[[parameter]]
key = "friction.mu_v0"
distribution = "normal"
mean = 0.32
sd = 0.03
"""


def without_wall(path: Path) -> list:
    """runs.csv rows without the measured wall-time column."""
    lines = [l.split(",") for l in path.read_text().splitlines() if not l.startswith("#")]
    w = lines[0].index("wall_s")
    return [l[:w] + l[w + 1 :] for l in lines]


def test_a_study_equals_slushsim_study(tmp_path: Path, slushsim_cli):
    plan = tmp_path / "plan.toml"
    plan.write_text(PLAN_TOML)
    slushsim_cli("study", plan, "--out", tmp_path / "cli", "-q")
    s = slushsim.run_study(PLAN, tmp_path / "py", threads=2)
    assert len(s) == 4 * (2 + 2)
    assert without_wall(tmp_path / "py" / "runs.csv") == without_wall(tmp_path / "cli" / "runs.csv")
    cli_sens = json.loads((tmp_path / "cli" / "sensitivity.json").read_text())
    assert s.sensitivity == cli_sens
    assert [m["metric"] for m in s.sensitivity["metrics"]]
    info = s.info
    assert info["points"] == 16 and info["failed"] == 0
    assert info["parameters"] == ["drive.drum_speed", "friction.mu_v0"]
    df = s.to_pandas()
    assert list(df.columns) == s.columns and len(df) == 16
    peak = s["peak_force_coefficient"]
    assert peak.dtype == np.float64 and peak.shape == (16,) and np.isfinite(peak).all()
    assert s.parameter(0).min() >= 8.0 and s.parameter(0).max() <= 20.0
    cli_figs = sorted(p.name for p in (tmp_path / "cli" / "figures").iterdir())
    assert sorted(p.name for p in (tmp_path / "py" / "figures").iterdir()) == cli_figs
    # the same study from the file and from its text
    again = slushsim.run_study(plan, tmp_path / "file", figures=False)
    assert without_wall(tmp_path / "file" / "runs.csv") == without_wall(tmp_path / "cli" / "runs.csv")
    assert slushsim.load_study(tmp_path / "file").info["points"] == again.info["points"]


def test_a_bad_study_is_a_scenario_error_with_the_cli_message(tmp_path: Path, slushsim_cli):
    plan = tmp_path / "bad.toml"
    plan.write_text('[design]\nkind = "grid"\n[colum]\nlayers = 3\n')
    msg = slushsim_cli.error("study", plan, "--out", tmp_path / "o")
    with pytest.raises(slushsim.ScenarioError) as e:
        slushsim.run_study(plan, tmp_path / "p")
    assert str(e.value) == msg
    assert "colum" in msg
    assert "[design]" in slushsim.study_template()


def test_a_study_none_of_whose_points_can_run_is_refused_and_one_whose_runs_all_fail_is_kept(
    tmp_path: Path, slushsim_cli
):
    grid = {"design": {"kind": "grid"}, "parameter": [{"key": "friction.mu_v0", "values": [0.3, 0.35]}]}
    # a base setting out of range that no parameter changes: refused before it runs
    bad = dict(grid, run={"duration": 0.01}, solver={"rtol": 0.5})
    with pytest.raises(slushsim.ScenarioError) as e:
        slushsim.run_study(bad, tmp_path / "bad")
    assert "solver.rtol: none of the 2 design points can run" in str(e.value)
    assert not (tmp_path / "bad").exists()
    # every run fails while it runs: the study is complete and loads again
    fails = dict(grid, run={"duration": 0.01}, solver={"max_steps": 1})
    with pytest.warns(slushsim.StudyWarning, match="2 of 2 runs failed"):
        s = slushsim.run_study(fails, tmp_path / "fails", figures=False)
    assert (s.info["ok"], s.info["failed"]) == (0, 2)
    assert s.info["run_wall_mean_s"] is None
    assert "no run finished" in s._repr_html_()
    assert slushsim.load_study(tmp_path / "fails").info["failed"] == 2
