"""Runs: arrays, pandas, summary and claims, and results equal bit for bit
to the command line's on the same scenario."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

import slushsim
from slushsim import RunError, ScenarioError


@pytest.fixture(scope="module")
def short(tmp_path_factory) -> Path:
    """A 2 s reference run as a scenario file."""
    d = tmp_path_factory.mktemp("short")
    sc = slushsim.reference_scenario()
    sc["run.duration"] = 2.0
    sc["drive.slip"] = {"kind": "ramp", "from": 0.0, "to": 0.3, "t_start": 0.0, "t_end": 2.0}
    p = d / "short.toml"
    p.write_text(sc.to_toml())
    return p


def read_summary_without_wall_time(path: Path) -> tuple[dict, str]:
    """summary.json as a dict and as text, the solve's wall time taken out
    (the one number that differs between two runs of the same scenario)."""
    text = path.read_text()
    d = json.loads(text)
    wall = d.pop("solve_wall_s")
    assert wall > 0
    lines = [l for l in text.splitlines() if not l.lstrip().startswith('"solve_wall_s"')]
    return d, "\n".join(lines)


def test_columns_are_float64_arrays_of_one_shape_named_as_timeseries_csv():
    r = slushsim.run(output_interval=0.1)
    assert len(r) == 141
    assert r.columns[:3] == ["t", "v_1", "v_2"]
    assert r.columns[-1] != "mu_x_measured" and "P_T" in r.columns and "mu_T" in r.columns
    for c in r.columns:
        a = r[c]
        assert isinstance(a, np.ndarray) and a.dtype == np.float64 and a.shape == (141,), c
    np.testing.assert_allclose(r.t, np.arange(141) * 0.1, rtol=0, atol=1e-12)
    assert r.t[0] == 0.0 and r.t[-1] == 14.0
    assert r["V_dr"][0] == pytest.approx(13.333333333333332)
    a = r["v_9"]
    a[0] = -1.0  # a copy: the result is not changed
    assert r["v_9"][0] != -1.0
    assert r.to_numpy().shape == (141, len(r.columns))
    with pytest.raises(KeyError, match="v_10"):
        r["v_10"]
    assert "F_T" in r and "nosuch" not in r


def test_summary_and_claims_have_summary_json_keys_and_the_papers_claims():
    r = slushsim.run(output_interval=0.01)
    s = r.summary
    # the keys and their order are summary.json's (test_results_equal_the_cli_bit_for_bit)
    assert list(s)[:3] == ["slushsim_version", "scenario", "peak_force_coefficient"]
    for key in ["peak_time", "peak_slip", "heat_per_layer", "energy_budget", "solver", "samples", "claims"]:
        assert key in s, key
    assert s["samples"] == len(r) == 1401
    # the peak is at least the largest sample and within one interval of it
    assert s["peak_force_coefficient"] >= r["mu_T"].max()
    assert s["peak_force_coefficient"] == pytest.approx(r["mu_T"].max(), rel=1e-3)
    assert abs(s["peak_time"] - r.t[np.argmax(r["mu_T"])]) <= 0.01
    assert abs(s["energy_budget"]["relative_residual"]) < 1e-6
    assert [c["id"] for c in r.claims] == ["C1", "C2", "C3", "C4"]
    assert r.passed and all(c["pass"] for c in r.claims)
    assert r.claims == s["claims"]


def test_to_pandas_has_the_columns_of_timeseries_csv():
    pd = pytest.importorskip("pandas")
    r = slushsim.run(output_interval=0.5)
    df = r.to_pandas()
    assert isinstance(df, pd.DataFrame)
    assert list(df.columns) == r.columns
    assert df.shape == (29, len(r.columns))
    assert (df.dtypes == np.float64).all()
    np.testing.assert_array_equal(df["F_T"].to_numpy(), r["F_T"])


def test_results_equal_the_cli_bit_for_bit(tmp_path: Path, slushsim_cli, short: Path):
    slushsim_cli("run", short, "--out", tmp_path / "cli", "-q")
    r = slushsim.run(slushsim.Scenario.from_toml(short))
    r.save(tmp_path / "py")
    cli_csv = (tmp_path / "cli" / "timeseries.csv").read_bytes()
    assert (tmp_path / "py" / "timeseries.csv").read_bytes() == cli_csv
    assert r.to_csv().encode() == cli_csv
    cli_sum, cli_text = read_summary_without_wall_time(tmp_path / "cli" / "summary.json")
    py_sum, py_text = read_summary_without_wall_time(tmp_path / "py" / "summary.json")
    assert py_text == cli_text
    assert py_sum == cli_sum
    py_dict = r.summary
    py_dict.pop("solve_wall_s")
    assert py_dict == cli_sum
    # the arrays are the numbers in the file (shortest round-trip decimals)
    header, *rows = cli_csv.decode().splitlines()
    table = np.array([[float(x) for x in row.split(",")] for row in rows])
    assert header.split(",") == r.columns
    for j, c in enumerate(r.columns):
        assert np.array_equal(r[c], table[:, j]), c
    # the same figures, byte for byte
    cli_figs = sorted(p.name for p in (tmp_path / "cli" / "figures").iterdir())
    py_figs = sorted(p.name for p in (tmp_path / "py" / "figures").iterdir())
    assert py_figs == cli_figs and len(cli_figs) >= 16
    for name in cli_figs:
        a = (tmp_path / "cli" / "figures" / name).read_bytes()
        assert (tmp_path / "py" / "figures" / name).read_bytes() == a, name


def test_overrides_are_the_cli_options(tmp_path: Path, slushsim_cli, short: Path):
    slushsim_cli(
        "run", short, "--out", tmp_path / "cli", "-q", "--no-figures",
        "--method", "dopri5", "--rtol", "1e-6", "--atol", "1e-8", "--duration", "0.01",
    )
    r = slushsim.run(
        slushsim.Scenario.from_toml(short), method="dopri5", rtol=1e-6, atol=1e-8, duration=0.01
    )
    r.save(tmp_path / "py", figures=False)
    assert not (tmp_path / "py" / "figures").exists()
    cli_csv = (tmp_path / "cli" / "timeseries.csv").read_bytes()
    assert (tmp_path / "py" / "timeseries.csv").read_bytes() == cli_csv
    assert r.summary["solver"]["name"] == "dopri5"
    assert r.summary["solver"]["rtol"] == 1e-6


def test_figures_writes_the_cli_figures(tmp_path: Path, slushsim_cli, short: Path):
    slushsim_cli("run", short, "--out", tmp_path / "cli", "-q", "--layers", "2,9", "--instants", "0.5,1.5")
    r = slushsim.run(slushsim.Scenario.from_toml(short))
    k = r.figures(tmp_path / "py", layers=[2, 9], instants=[0.5, 1.5])
    assert 2 * k == len(list((tmp_path / "cli" / "figures").iterdir()))
    for p in sorted((tmp_path / "cli" / "figures").iterdir()):
        assert (tmp_path / "py" / "figures" / p.name).read_bytes() == p.read_bytes(), p.name


def test_an_unstable_rk4_step_is_a_run_error_with_the_cli_message(tmp_path: Path, slushsim_cli, short: Path):
    msg = slushsim_cli.error("run", short, "--out", tmp_path / "o", "--method", "rk4", "--dt", "1e-5")
    with pytest.raises(RunError) as e:
        slushsim.run(slushsim.Scenario.from_toml(short), method="rk4", dt=1e-5)
    assert str(e.value) == msg
    assert "1.179e-7" in msg
    assert isinstance(e.value, RuntimeError)


def test_bad_overrides_raise_scenario_error():
    with pytest.raises(ScenarioError, match="solver.method"):
        slushsim.run(method="euler")
    with pytest.raises(ScenarioError, match="run.output_interval"):
        slushsim.run(output_interval=-1.0)
    with pytest.raises(ScenarioError, match="need.? a measurement"):
        slushsim.run(cutoff_hz=20.0)
    with pytest.raises(TypeError):
        slushsim.run({"run": {"duration": 1.0}})  # type: ignore[arg-type]


def test_a_rolling_scenario_is_refused_not_run_as_the_continuous_contact():
    # run() integrates the continuous contact: a rolling scenario gave that
    # contact's results before; now a ScenarioError names the mode and the way
    sc = slushsim.Scenario()
    sc["contact.mode"] = "rolling"
    sc["run.duration"] = 0.5
    with pytest.raises(ScenarioError, match='contact.mode = "rolling": run\\(\\) runs the continuous') as e:
        slushsim.run(sc)
    assert "slushsim.rolling() runs the rolling contact" in str(e.value)
    sc["contact.mode"] = "continuous"
    assert slushsim.run(sc).summary["peak_force_coefficient"] != 0.0


def test_save_into_a_file_is_an_os_error_and_writes_nothing(tmp_path: Path):
    r = slushsim.run(duration=0.01)
    f = tmp_path / "afile"
    f.write_text("x")
    with pytest.raises(OSError, match="not a directory"):
        r.save(f)
    assert f.read_text() == "x"


@pytest.mark.parametrize(
    "key, value",
    [
        ("column.layers", 1),
        ("column.layers", 2),
        ("column.height_profile", "table"),
        ("drive.wheel_load", {"kind": "table", "t": [0.0], "values": []}),
        ("drive.drum_speed", {"kind": "table", "t": [1.0, 0.0], "values": [1.0, 2.0]}),
        ("solver.max_steps", 3),
        ("solver.max_step", 0.0),
        ("initial.deflection", 1e300),
        ("run.output_interval", 100.0),
    ],
)
def test_odd_inputs_give_python_errors_or_results_never_a_panic(key, value):
    sc = slushsim.reference_scenario()
    sc["run.duration"] = 0.05
    try:
        sc[key] = value
        r = slushsim.run(sc)
    except (ValueError, RuntimeError, TypeError) as e:
        assert str(e)
    except BaseException as e:  # pyo3's PanicException derives from BaseException
        pytest.fail(f"{type(e).__name__}: {e}")
    else:
        assert len(r) >= 2 and np.isfinite(r.t).all()
