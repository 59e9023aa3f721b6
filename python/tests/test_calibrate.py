"""Calibration, equal to `slushsim calibrate`."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

import slushsim


SHORT = """
[run]
duration = 3.0
[drive]
slip = { kind = "ramp", from = 0.0, to = 0.3, t_start = 0.0, t_end = 3.0 }
"""


def test_calibration_equals_slushsim_calibrate_and_finds_the_truth(tmp_path: Path, slushsim_cli):
    sc = tmp_path / "twin.toml"
    sc.write_text(SHORT)
    csv = tmp_path / "twin.csv"
    slushsim_cli("measure", "synth", "--from-model", sc, "--rate", "200", "--out", csv)
    slushsim_cli(
        "calibrate", sc, "--drive", csv, "--cutoff", "20",
        "--fit", "friction.mu_v0=0.2:0.5:0.3", "--starts", "2", "--out", tmp_path / "cli", "-q",
    )
    c = slushsim.calibrate(
        slushsim.Scenario.from_toml(sc), drive=csv, cutoff_hz=20.0,
        fit=["friction.mu_v0=0.2:0.5:0.3"], starts=2,
    )
    cli = json.loads((tmp_path / "cli" / "calibration.json").read_text())
    mine = c.result
    for d in (cli, mine):
        d.pop("wall_s")
    assert mine == cli
    (p,) = c.parameters
    assert p["key"] == "friction.mu_v0"
    assert p["value"] == pytest.approx(0.32, rel=0.01)  # the twin's truth
    assert p["ci95"][0] < p["value"] < p["ci95"][1]
    assert c.correlation.shape == (1, 1) and c.correlation[0, 0] == pytest.approx(1.0)
    assert c.fitted["friction.mu_v0"] == p["value"]
    # fitted.toml from the library function the command line uses
    assert slushsim.Scenario.from_toml(c.fitted_toml())["friction.mu_v0"] == p["value"]
    s = c.series
    assert s["t"].shape == s["measured"].shape == s["fitted"].shape
    c.save(tmp_path / "py")
    assert (tmp_path / "py" / "report.html").exists()
    saved = (tmp_path / "py" / "fitted.toml").read_text()
    assert saved == c.fitted_toml()
    assert slushsim.Scenario.from_toml(saved)["friction.mu_v0"] == p["value"]
    cli_figs = sorted(p.name for p in (tmp_path / "cli" / "figures").iterdir())
    assert sorted(p.name for p in (tmp_path / "py" / "figures").iterdir()) == cli_figs
    # the same with a Measurement object and the dict form of fit
    m = slushsim.Measurement.from_csv(csv)
    c2 = slushsim.calibrate(
        slushsim.Scenario.from_toml(sc), drive=m, cutoff_hz=20.0,
        fit={"friction.mu_v0": (0.2, 0.5, 0.3)}, starts=2,
    )
    assert c2.values == c.values


def test_bad_calibrations_raise_python_errors(tmp_path: Path):
    with pytest.raises(slushsim.ScenarioError, match="no measurement to fit"):
        slushsim.calibrate(fit=["friction.mu_v0=0.2:0.5"])
    m = slushsim.synthetic_measurement()
    with pytest.raises(slushsim.ScenarioError, match="expected two bounds LOWER:UPPER"):
        slushsim.calibrate(drive=m, fit=["friction.mu_v0=0.5"])


def test_the_default_calibration_is_the_command_lines_default(tmp_path: Path, slushsim_cli):
    """No option given on either side: the same defaults (drive conditioning,
    global phase, drive draws, tolerances, window) give the same numbers."""
    sc = tmp_path / "twin.toml"
    sc.write_text(SHORT)
    csv = tmp_path / "twin.csv"
    slushsim_cli("measure", "synth", "--from-model", sc, "--rate", "200", "--seed", "4", "--out", csv)
    fit = "friction.mu_v0=0.2:0.5"
    slushsim_cli("calibrate", sc, "--drive", csv, "--fit", fit, "--out", tmp_path / "cli", "-q")
    c = slushsim.calibrate(slushsim.Scenario.from_toml(sc), drive=csv, fit=[fit])
    cli = json.loads((tmp_path / "cli" / "calibration.json").read_text())
    mine = c.result
    for d in (cli, mine):
        d.pop("wall_s")
    assert mine == cli
    (p,) = c.parameters
    assert p["ci95"][0] < 0.32 < p["ci95"][1]  # the twin's truth, by default
