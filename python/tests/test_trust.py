"""What a notebook user can trust: warnings raised as Python warnings of the
package's own categories and kept on the results, calibrate's complete
docstring (made from the library's defaults), an interrupted calibration
that returns at once and says what was kept."""

from __future__ import annotations

import json
import os
import signal
import threading
import time
import warnings
from pathlib import Path

import pytest

import slushsim
from slushsim import _calibrate

SHORT = """
[run]
duration = 3.0
[drive]
slip = { kind = "ramp", from = 0.0, to = 0.3, t_start = 0.0, t_end = 3.0 }
"""


def test_a_runs_warning_is_a_run_warning_and_on_the_result(slushsim_cli, tmp_path: Path):
    sc = slushsim.reference_scenario()
    sc.set({"run.duration": 1.0, "drive.wheel_load": {"kind": "table", "t": [0.0, 0.5], "values": [4000, 4000]}})
    with pytest.warns(slushsim.RunWarning) as got:
        r = slushsim.run(sc, output_interval=0.01)
    assert [str(w.message) for w in got] == r.summary["warnings"] != []
    assert [str(w) for w in r.warnings] == r.summary["warnings"]
    assert issubclass(slushsim.RunWarning, slushsim.SlushsimWarning)
    # the text the command line prints as `slushsim: warning: ...`
    p = tmp_path / "s.toml"
    p.write_text(sc.to_toml())
    err = slushsim_cli("run", p, "--no-figures", "-q", "--out", tmp_path / "o").stderr
    assert f"slushsim: warning: {r.summary['warnings'][0]}" in err
    # a user can make them errors
    with warnings.catch_warnings():
        warnings.simplefilter("error", slushsim.SlushsimWarning)
        with pytest.raises(slushsim.RunWarning):
            slushsim.run(sc, output_interval=0.01)


@pytest.fixture(scope="module")
def twin(tmp_path_factory, slushsim_cli):
    d = tmp_path_factory.mktemp("twin")
    sc = d / "twin.toml"
    sc.write_text(SHORT)
    csv = d / "twin.csv"
    slushsim_cli("measure", "synth", "--from-model", sc, "--rate", "200", "--out", csv)
    return sc, csv


def test_a_calibrations_warnings_are_calibration_warnings_and_on_the_result(twin):
    sc, csv = twin
    # bounds below the truth (0.32): the fit ends at its upper bound
    with pytest.warns(slushsim.CalibrationWarning) as got:
        c = slushsim.calibrate(
            slushsim.Scenario.from_toml(sc), drive=csv, cutoff_hz=20.0,
            fit=["friction.mu_v0=0.2:0.28:0.25"], starts=2,
        )
    want = [w["message"] for w in c.result["warnings"]]
    assert "at_bound" in [w["kind"] for w in c.result["warnings"]]
    assert [str(w.message) for w in got] == want
    assert [w.kind for w in c.warnings] == [w["kind"] for w in c.result["warnings"]]
    assert c.warnings[0].parameters == tuple(c.result["warnings"][0]["parameters"])
    html = c._repr_html_()
    assert "Warnings" in html and "friction.mu_v0" in html and "data:image/png;base64," in html


def test_calibrate_doc_names_every_option_with_the_librarys_default():
    doc = slushsim.calibrate.__doc__
    defaults = json.loads(slushsim._slushsim.CALIBRATION_DEFAULTS)
    # every option of the library is described (a new option fails here)
    assert set(defaults) == set(_calibrate.OPTION_DOCS)
    for k, v in defaults.items():
        if k != "parameters":
            d = "unset" if v is None else repr(v)
            assert f"``{k}`` [{d}]" in doc, k
    for word in ("bootstrap", "compared", "profile", "CalibrationWarning", "KeyboardInterrupt"):
        assert word in doc


def test_an_interrupted_calibration_returns_at_once_and_says_nothing_was_kept(twin):
    sc, csv = twin
    # a calibration far longer than the timer (a bootstrap of 200 refits), and
    # the timer cancelled if it returns first: a SIGINT must not outlive the
    # test (a faster engine once let it land in pytest's own clean-up)
    t = threading.Timer(0.8, lambda: os.kill(os.getpid(), signal.SIGINT))
    t.start()
    t0 = time.monotonic()
    try:
        with pytest.raises(KeyboardInterrupt) as e:
            slushsim.calibrate(
                slushsim.Scenario.from_toml(sc), drive=csv, cutoff_hz=20.0,
                fit=["friction.mu_v0=0.2:0.5", "viscosity.mu0=50:500:log"], starts=8,
                bootstrap=200,
            )
    finally:
        t.cancel()
    took = time.monotonic() - t0
    t.join()
    assert took < 3.0, took
    msg = str(e.value)
    assert "calibrate interrupted after" in msg and "nothing was kept" in msg, msg
    assert "call calibrate again to start it over" in msg, msg


def test_the_readme_install_line_names_the_pandas_extra():
    readme = (Path(__file__).resolve().parents[2] / "README.md").read_text()
    assert 'pip install "./python[pandas]"' in readme


def test_imprecise_sobol_indices_are_a_study_warning_and_on_the_result(tmp_path: Path, slushsim_cli):
    plan = {
        "run": {"duration": 0.5, "output_interval": 0.05},
        "design": {"kind": "sobol", "n": 8, "seed": 3},
        "analysis": {"bootstrap": 50},
        "parameter": [
            {"key": "drive.drum_speed", "from": 8.0, "to": 20.0},
            {"key": "friction.mu_v0", "from": 0.25, "to": 0.40},
        ],
    }
    with pytest.warns(slushsim.StudyWarning) as got:
        s = slushsim.run_study(plan, tmp_path / "s", figures=False)
    assert issubclass(slushsim.StudyWarning, slushsim.SlushsimWarning)
    msgs = [str(w.message) for w in got]
    assert msgs == s.info["warnings"] == s.sensitivity["warnings"]
    assert "too imprecise to rank the parameters at n = 8 base samples" in msgs[0]
    assert [str(w) for w in s.warnings] == msgs
    # the command line prints the same warning for the same study
    toml = tmp_path / "plan.toml"
    toml.write_text(
        '[run]\nduration = 0.5\noutput_interval = 0.05\n'
        '[design]\nkind = "sobol"\nn = 8\nseed = 3\n[analysis]\nbootstrap = 50\n'
        '[[parameter]]\nkey = "drive.drum_speed"\nfrom = 8.0\nto = 20.0\n'
        '[[parameter]]\nkey = "friction.mu_v0"\nfrom = 0.25\nto = 0.40\n'
    )
    err = slushsim_cli("study", toml, "--no-figures", "--out", tmp_path / "c").stderr
    assert f"slushsim: warning: {msgs[0]}" in err
