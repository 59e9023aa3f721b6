"""The package as installed: version, typing files, stubs that match the
extension, docstrings, and the example script."""

from __future__ import annotations

import ast
import runpy
import sys
from pathlib import Path

import pytest

import slushsim
from slushsim import _slushsim

ROOT = Path(__file__).resolve().parents[2]


def test_version_is_the_crates():
    # the extension crate takes the workspace's version, as the library and the CLI do
    assert 'version.workspace = true' in (ROOT / "python" / "Cargo.toml").read_text()
    cargo = (ROOT / "Cargo.toml").read_text()
    workspace = cargo.split("[workspace.package]", 1)[1].split("\n[", 1)[0]
    assert f'version = "{slushsim.__version__}"' in workspace


def test_typing_files_are_installed():
    pkg = Path(slushsim.__file__).parent
    assert (pkg / "py.typed").exists()
    assert (pkg / "_slushsim.pyi").exists()


def test_the_stubs_declare_what_the_extension_has():
    stub = ast.parse((Path(slushsim.__file__).parent / "_slushsim.pyi").read_text())
    declared = {}
    for node in stub.body:
        if isinstance(node, ast.ClassDef):
            declared[node.name] = {n.name for n in node.body if isinstance(n, ast.FunctionDef)}
        elif isinstance(node, ast.FunctionDef):
            declared[node.name] = None
        elif isinstance(node, ast.AnnAssign):
            declared[node.target.id] = None
    public = {n for n in dir(_slushsim) if not n.startswith("__") or n == "__version__"}
    assert set(declared) == public
    for cls, methods in declared.items():
        if methods:
            for m in methods:
                assert hasattr(getattr(_slushsim, cls), m), f"{cls}.{m}"
            runtime = {
                m for m in vars(getattr(_slushsim, cls)) if not m.startswith("__")
            }
            assert runtime <= methods, f"{cls}: not in the stub: {runtime - methods}"


def test_the_public_api_is_documented():
    for name in slushsim.__all__:
        obj = getattr(slushsim, name)
        if name != "__version__":
            assert obj.__doc__ and len(obj.__doc__) > 20, name
    for cls in (slushsim.Scenario, slushsim.RunResult, slushsim.Measurement, slushsim.Analysis):
        for attr, v in vars(cls).items():
            if not attr.startswith("_") and (callable(v) or isinstance(v, property)):
                assert v.__doc__, f"{cls.__name__}.{attr}"
    assert issubclass(slushsim.ScenarioError, ValueError)
    assert issubclass(slushsim.MeasurementError, ValueError)
    assert issubclass(slushsim.RunError, RuntimeError)


def test_the_example_plots_from_the_arrays(tmp_path: Path, monkeypatch, capsys):
    pytest.importorskip("matplotlib")
    out = tmp_path / "ref.png"
    monkeypatch.setattr(sys, "argv", ["plot_reference.py", str(out)])
    runpy.run_path(str(ROOT / "python" / "examples" / "plot_reference.py"), run_name="__main__")
    assert out.stat().st_size > 10_000
    assert "reference: peak F_T/F_n 0.29" in capsys.readouterr().out
