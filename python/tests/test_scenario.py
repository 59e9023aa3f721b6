"""The scenario: dict-like reading and writing, TOML round trips, and the
command line's validation and messages raised as ScenarioError."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

import slushsim
from slushsim import Scenario, ScenarioError


def test_reference_reads_like_a_nested_dict_with_model_md_values():
    sc = slushsim.reference_scenario()
    assert sc["column"]["layers"] == 9
    assert sc["sub_block"]["mass"] == 0.00088
    assert sc["sub_block.stiffness"] == 19000.0
    assert sc["run"]["duration"] == 14.0
    assert sc["solver"]["method"] == "rodas4"
    assert sc["drive"]["drum_speed"] == {"kind": "constant", "value": 13.333333333333332}
    assert set(sc) >= {"run", "solver", "column", "friction", "drive", "initial"}
    assert "measurement" not in sc
    with pytest.raises(KeyError):
        sc["friction"]["nosuch"]
    assert isinstance(sc.to_dict()["friction"], dict)


def test_writes_go_through_sections_and_key_paths():
    sc = slushsim.reference_scenario()
    sc["friction"]["mu_v0"] = 0.35
    assert sc["friction.mu_v0"] == 0.35
    sc["column.layers"] = np.int64(12)  # NumPy scalars are numbers
    assert sc["column"]["layers"] == 12
    sc["drive"]["slip"] = {"kind": "ramp", "from": 0.0, "to": 0.2}
    sc["drive"]["slip"]["to"] = 0.25
    # t_start takes its default 0; t_end (unset) is the end of the run
    assert sc["drive.slip"] == {"kind": "ramp", "from": 0.0, "to": 0.25, "t_start": 0.0}
    sc["drive.drum_speed"] = 20.0  # a bare number is a constant signal
    assert sc["drive"]["drum_speed"] == {"kind": "constant", "value": 20.0}
    sc["run"] = {"duration": 1.0}  # a section takes a dict of its keys
    assert sc["run"] == {"duration": 1.0, "output_interval": 0.001}
    sc["drive"]["wheel_load"] = {"kind": "table", "t": np.array([0.0, 1.0]), "values": [3900, 4100]}
    assert sc["drive.wheel_load.values"] == [3900, 4100]
    # the other sections are untouched
    assert sc["viscosity"] == slushsim.reference_scenario()["viscosity"]


def test_optional_keys_are_removed_with_del_or_none():
    sc = slushsim.reference_scenario()
    sc["drive.slip"] = 0.1
    del sc["drive"]["slip"]
    assert "slip" not in sc["drive"]
    sc["drive.tire_speed"] = 14.0
    sc.validate()  # exactly one of slip and tire_speed
    sc["measurement"] = {"file": "x.csv"}
    sc["measurement"] = None
    assert "measurement" not in sc
    with pytest.raises(ScenarioError, match="drive.nosuch"):
        del sc["drive.nosuch"]


def test_copies_are_independent_and_compare_by_value():
    a = slushsim.reference_scenario()
    b = a.copy()
    b["friction.mu_v0"] = 0.4
    assert a["friction.mu_v0"] == 0.32
    assert a != b
    b["friction.mu_v0"] = 0.32
    assert a == b
    assert a == a.to_dict()


def test_toml_round_trips_from_text_and_file(tmp_path: Path):
    sc = slushsim.reference_scenario()
    sc["friction.mu_v0"] = 0.31
    sc["column.height_profile"] = "exponential"
    back = Scenario.from_toml(sc.to_toml())
    assert back == sc
    p = tmp_path / "s.toml"
    p.write_text(sc.to_toml())
    assert Scenario.from_toml(p) == sc
    assert Scenario.from_toml(str(p)).name == str(p)
    # the commented template `slushsim scenario` prints is the reference
    # (its drive signals are written out; the reference leaves them to the defaults)
    template = Scenario.from_toml(slushsim.reference_toml()).to_dict()
    reference = slushsim.reference_scenario().to_dict()
    template.pop("drive"), reference.pop("drive")
    assert template == reference
    part = Scenario.from_toml("[sub_block]\nmass = 0.001\n")
    assert part["sub_block.mass"] == 0.001 and part["sub_block.stiffness"] == 19000.0


def test_reference_toml_is_what_the_cli_prints(slushsim_cli):
    assert slushsim_cli("scenario").stdout == slushsim.reference_toml()


@pytest.mark.parametrize(
    "key, value, words",
    [
        ("friction.mu_v00", 0.3, ["friction.mu_v00", "unknown field `mu_v00`", "mu_v0"]),
        ("column.layers", "nine", ["column.layers", "invalid type", "nine"]),
        ("nosuch.key", 1.0, ["nosuch", "expected one of", "friction"]),
        ("solver.method", "euler", ["solver.method", "euler", "rodas4"]),
        ("friction", 0.3, ["friction", "dict"]),
    ],
)
def test_unknown_keys_and_wrong_types_raise_scenario_error_naming_the_key(key, value, words):
    sc = slushsim.reference_scenario()
    with pytest.raises(ScenarioError) as e:
        sc[key] = value
    assert isinstance(e.value, ValueError)
    for w in words:
        assert w in str(e.value), str(e.value)
    assert sc == slushsim.reference_scenario()  # a failed write changes nothing


def test_a_value_python_cannot_write_to_toml_is_a_type_error_naming_the_key():
    sc = slushsim.reference_scenario()
    with pytest.raises(TypeError, match="column.layers"):
        sc["column.layers"] = object()


@pytest.mark.parametrize(
    "toml_text",
    [
        "[sub_block]\nmas = 1.0\n",  # unknown key
        "[column]\nlayers = \"nine\"\n",  # wrong type
        "[friction\nmu_v0 = 1\n",  # malformed
        "[drive]\ndrum_speed = { kind = \"sine\", value = 1.0 }\n",  # unknown signal kind
    ],
)
def test_file_errors_are_the_cli_messages(tmp_path: Path, slushsim_cli, toml_text):
    p = tmp_path / "bad.toml"
    p.write_text(toml_text)
    cli_message = slushsim_cli.error("run", p, "--out", tmp_path / "out")
    with pytest.raises(ScenarioError) as e:
        Scenario.from_toml(p)
    assert str(e.value) == cli_message
    assert not (tmp_path / "out").exists()


RANGE_ERRORS = [
    ("sub_block.mass", -0.001, "-0.001"),
    ("run.duration", math.nan, "nan"),
    ("column.layers", 0, "0"),
    ("solver.rtol", -1.0, "-1.0"),
    ("run.output_interval", 1e-12, "1e-12"),
    ("friction.epsilon_v", 0.0, "0.0"),
]


@pytest.mark.parametrize("key, value, text", RANGE_ERRORS)
def test_range_errors_raise_at_assignment_with_the_cli_message(tmp_path: Path, slushsim_cli, key, value, text):
    # one rule: a value out of range raises at assignment, as a typo does
    sc = slushsim.reference_scenario()
    with pytest.raises(ScenarioError) as e:
        sc[key] = value
    assert sc == slushsim.reference_scenario()  # the old value is kept
    section, name = key.split(".")
    p = tmp_path / "bad.toml"
    p.write_text(f"[{section}]\n{name} = {text}\n")
    cli_message = slushsim_cli.error("run", p, "--out", tmp_path / "out", "--no-figures")
    # the same message but for the scenario's name
    assert str(e.value).split(": ", 1)[1] == cli_message.split(": ", 1)[1]
    assert key in str(e.value)
    # a file read as it is (no assignment) raises when it is validated or run
    from_file = Scenario.from_toml(p)
    with pytest.raises(ScenarioError) as e:
        from_file.validate()
    assert str(e.value) == cli_message
    with pytest.raises(ScenarioError) as e:
        slushsim.run(from_file)
    assert str(e.value) == cli_message


def test_keys_that_depend_on_each_other_are_set_together():
    sc = slushsim.reference_scenario()
    with pytest.raises(ScenarioError) as e:
        sc["column.height_profile"] = "table"  # needs column.height_table
    assert "column.height_table" in str(e.value) and "scenario.set({...})" in str(e.value)
    assert sc["column.height_profile"] == "linear"
    sc.set({"column.height_profile": "table", "column.height_table": {"t": [0.0, 14.0], "h": [0.04, 0.02]}})
    assert sc["column.height_profile"] == "table"
    sc.validate()
    # density_initial above density_max: raised at assignment, set both together
    with pytest.raises(ScenarioError, match="column.density_initial"):
        sc["column.density_initial"] = 1000.0
    sc.set({"column.density_max": 1100.0, "column.density_initial": 1000.0})
    sc.validate()


def test_solver_tolerances_read_as_the_value_in_force_when_unset(slushsim_cli, tmp_path):
    sc = slushsim.reference_scenario()
    assert not sc.is_set("solver.rtol") and "rtol" not in sc["solver"]
    # the continuous contact's defaults, as the resolved record has them
    assert (sc["solver"]["rtol"], sc["solver.atol"]) == (1e-8, 1e-10)
    sc["contact.mode"] = "rolling"
    assert (sc["solver.rtol"], sc["solver.atol"]) == (1e-7, 1e-9)
    sc["solver.rtol"] = 3e-9
    assert sc.is_set("solver.rtol") and sc["solver.rtol"] == 3e-9
    # unset again: the mode's default holds, in the file too
    sc["solver.rtol"] = None
    assert not sc.is_set("solver.rtol") and sc["solver.rtol"] == 1e-7
    assert "rtol" not in Scenario.from_toml(sc.to_toml()).to_dict()["solver"]
    # and in the run's record: what the command line records for the same file
    p = tmp_path / "r.toml"
    p.write_text('[contact]\nmode = "rolling"\n[run]\nduration = 1.0\n')
    slushsim_cli("run", p, "--no-figures", "-q", "--out", tmp_path / "cli")
    import json

    cli = json.loads((tmp_path / "cli" / "summary.json").read_text())["scenario"]["solver"]
    r = slushsim.rolling(Scenario.from_toml(p))
    assert r.summary["scenario"]["solver"]["rtol"] == cli["rtol"] == 1e-7
    assert r.summary["scenario"]["solver"]["atol"] == cli["atol"] == 1e-9
