"""Shared fixtures: the `slushsim` command line built from this checkout,
to compare the Python package with it byte for byte."""

from __future__ import annotations

import os
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="session")
def cli() -> Path:
    """Path of the release `slushsim` binary (built if missing or stale;
    `SLUSHSIM_BIN` names another)."""
    env = os.environ.get("SLUSHSIM_BIN")
    if env:
        return Path(env)
    subprocess.run(
        ["cargo", "build", "--release", "--locked", "--quiet", "--bin", "slushsim"],
        cwd=ROOT,
        check=True,
    )
    return ROOT / "target" / "release" / "slushsim"


class Cli:
    def __init__(self, exe: Path) -> None:
        self.exe = exe

    def __call__(self, *args: str, cwd: Path | None = None, ok: bool = True):
        p = subprocess.run(
            [str(self.exe), *map(str, args)], cwd=cwd, capture_output=True, text=True
        )
        if ok:
            assert p.returncode == 0, p.stderr
        return p

    def error(self, *args: str, cwd: Path | None = None) -> str:
        """The one message the command line prints for a failing command."""
        p = self(*args, cwd=cwd, ok=False)
        assert p.returncode == 2, (p.returncode, p.stdout, p.stderr)
        msg = p.stderr.strip()
        assert msg.startswith("slushsim: error: "), msg
        return msg[len("slushsim: error: ") :]


@pytest.fixture(scope="session")
def slushsim_cli(cli: Path) -> Cli:
    return Cli(cli)
