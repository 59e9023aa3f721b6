"""The virtual tire test from Python, against the files `slushsim tire-test`
writes for the same scenario."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

import slushsim

SMALL = """[tire_test]
loads = [0.75, 1.0]
kappa = [-0.2, -0.1, -0.05, 0.0, 0.05, 0.1, 0.2]
alpha = [-8.0, -4.0, -2.0, 2.0, 4.0, 8.0]
combined_alpha = [4.0]
combined_kappa = [-0.2, -0.1, -0.05, 0.05, 0.1, 0.2]
"""


def test_the_tire_test_writes_the_files_of_the_command_line(tmp_path: Path, slushsim_cli):
    p = tmp_path / "t.toml"
    p.write_text(SMALL)
    slushsim_cli("tire-test", p, "-q", "--no-figures", "--out", tmp_path / "cli")
    with pytest.warns(slushsim.RunWarning):
        t = slushsim.tire_test(slushsim.Scenario.from_toml(p), tmp_path / "py", figures=False)
    cli = tmp_path / "cli"
    assert t.to_csv() == (cli / "tire_test.csv").read_text()
    assert t.tir == (cli / "tire.tir").read_text()
    want = json.loads((cli / "tire_test.json").read_text())
    want.pop("run_wall_total_s")
    got = dict(t.result)
    got.pop("run_wall_total_s")
    assert got == want
    assert len(t) == 38 and t.result["passages"] == 76
    table = np.genfromtxt(cli / "tire_test.csv", delimiter=",", names=True, dtype=None, encoding="utf-8")
    assert np.array_equal(t["mu_bar_x"], table["mu_bar_x"])
    assert t.columns[:4] == ["index", "sweep", "load_factor", "F_z"]
    with pytest.raises(KeyError, match="no numeric column `sweep`"):
        t["sweep"]


def test_bad_matrices_are_the_command_lines_messages(tmp_path: Path, slushsim_cli):
    p = tmp_path / "bad.toml"
    p.write_text("[tire_test]\nalpha = [4.0, 65.0]\n")
    msg = slushsim_cli.error("tire-test", p, "--out", tmp_path / "cli")
    with pytest.raises(slushsim.ScenarioError) as e:
        slushsim.tire_test(slushsim.Scenario.from_toml(p), tmp_path / "py")
    assert str(e.value) == msg
    assert not (tmp_path / "py").exists()
    with pytest.raises(slushsim.ScenarioError, match="FITTYP = 62"):
        q = tmp_path / "mf62.tir"
        q.write_text("[MODEL]\nFITTYP = 62\n")
        slushsim.tire_test(slushsim.Scenario.from_toml(p.with_name("bad.toml")), tmp_path / "py2", compare=q)
