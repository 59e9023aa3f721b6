"""The planar model (slip angle and combined slip, docs/model.md section 18)
from Python: the lateral columns and summary of a run, the rolling passages
with mu_bar_y, M_z_bar and the trail, steady rolling at one operating point,
and a measured slip angle; each the library's numbers, equal to the command
line's."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

import slushsim
from slushsim import ScenarioError


def cornering(duration: float = 4.0) -> slushsim.Scenario:
    sc = slushsim.reference_scenario()
    sc["run.duration"] = duration
    sc["run.output_interval"] = 0.01
    sc["drive.slip"] = 0.0
    sc["drive.slip_angle"] = {"kind": "ramp", "from": 0.0, "to": 4.0}
    return sc


def test_a_slip_angle_runs_the_planar_model_with_its_lateral_columns_and_summary():
    r = slushsim.run(cornering())
    for c in ["alpha", "F_y", "mu_y", "dv_y", "deflection_y", "v_9_y", "v_b_y", "q_b_y"]:
        assert c in r.columns, c
    assert r["alpha"][-1] == pytest.approx(4.0)
    # ISO 8855: alpha > 0 gives F_y < 0
    assert np.all(r["F_y"][r["alpha"] > 0.5] < 0)
    lat = r.summary["lateral"]
    assert lat["peak_mu_y"] < -0.05
    assert lat["cornering_stiffness"] < 0
    np.testing.assert_array_equal(r["mu_y"], r["F_y"] / r["F_n"])


def test_at_zero_slip_angle_the_planar_model_is_the_1d_model_to_the_bit():
    sc = slushsim.reference_scenario()
    sc["run.duration"] = 1.0
    sc["run.output_interval"] = 0.01
    one = slushsim.run(sc)
    sc["drive.planar"] = True
    two = slushsim.run(sc)
    assert "lateral" not in one.summary and two.summary["lateral"]["peak_mu_y"] == 0.0
    for c in one.columns:
        np.testing.assert_array_equal(one[c], two[c], err_msg=c)
    assert np.all(two["F_y"] == 0.0)


def test_rolling_passages_are_those_of_the_command_line(tmp_path: Path, slushsim_cli):
    sc = slushsim.reference_scenario()
    sc["run.duration"] = 1.5
    sc["column.height_final"] = 0.04
    sc["drive.slip"] = 0.0
    sc["drive.slip_angle"] = {"kind": "ramp", "from": -6.0, "to": 6.0}
    r = slushsim.rolling(sc)
    assert len(r) == 11  # revolutions of 0.141 s in 1.5 s
    for c in ["alpha", "mu_bar_y", "M_z_bar", "trail"]:
        assert c in r.columns, c
    a, muy = r["alpha"], r["mu_bar_y"]
    assert np.all(muy[a > 0.5] < 0) and np.all(muy[a < -0.5] > 0)
    np.testing.assert_allclose(r["trail"], -r["M_z_bar"] / muy)
    assert r.summary["lateral"]["cornering_stiffness"] < 0
    p = tmp_path / "roll.toml"
    sc["contact.mode"] = "rolling"
    p.write_text(sc.to_toml())
    slushsim_cli("run", p, "--out", tmp_path / "out", "--no-figures", "-q")
    assert r.to_csv() == (tmp_path / "out" / "passages.csv").read_text()
    cli = json.loads((tmp_path / "out" / "summary.json").read_text())
    assert cli["lateral"] == r.summary["lateral"]


def test_steady_rolling_gives_model_md_s_reference_passage():
    sc = slushsim.reference_scenario()
    sc["column.height_final"] = 0.04
    s = slushsim.steady_rolling(sc, wheel_load=4000.0, slip=0.0, slip_angle=4.0)
    assert s["steady"] and s["passages"] == 2
    # docs/model.md §18: mu_bar_y = -0.0501, mu_bar_x = 0.1096, trail ~ -5.0 mm
    assert s["mu_bar_y"] == pytest.approx(-0.0501, abs=5e-5)
    assert s["mu_bar_x"] == pytest.approx(0.1096, abs=5e-5)
    assert s["trail"] == pytest.approx(-5.0e-3, abs=5e-5)
    with pytest.raises(ScenarioError, match="slip_angle"):
        slushsim.steady_rolling(sc, slip_angle=95.0)


def test_a_measured_slip_angle_drives_the_planar_model():
    n = 201
    t = np.linspace(0.0, 1.0, n)
    v = 13.0
    m = slushsim.Measurement.from_arrays(
        t=t,
        F_z=np.full(n, 4000.0),
        F_x=np.full(n, 400.0),
        V_T=np.full(n, v),
        V_dr=np.full(n, v),
        alpha=np.linspace(0.0, 3.0, n),
        F_y=np.linspace(0.0, -600.0, n),
        name="cornering test",
    )
    assert set(m.channels()) >= {"alpha", "F_y"}
    r = slushsim.run(drive=m, duration=0.5)
    assert "F_y" in r.columns
    assert r["alpha"][-1] == pytest.approx(1.5)
