"""Studies (parameter sweeps, Sobol' sensitivity), as ``slushsim study``."""

from __future__ import annotations

import os
from collections.abc import Mapping
from typing import TYPE_CHECKING, Any, Optional, Union

import numpy as np

from . import _slushsim
from ._scenario import _is_path

if TYPE_CHECKING:  # pragma: no cover
    import pandas

PathLike = Union[str, "os.PathLike[str]"]


class Study:
    """A finished study directory: runs.csv, study.json, sensitivity.json.

    ``study.info`` is study.json as a dict, ``study.sensitivity`` the Sobol'
    indices (sensitivity.json, None for other designs), ``study.to_pandas()``
    runs.csv as a DataFrame, ``study[name]`` one of its columns as numbers.
    """

    def __init__(self, inner: Any) -> None:
        self._inner = inner

    @property
    def dir(self) -> str:
        """The study directory."""
        return os.fspath(self._inner.dir)

    @property
    def info(self) -> dict:
        """study.json as a dict."""
        return self._inner.info

    @property
    def sensitivity(self) -> Optional[dict]:
        """sensitivity.json as a dict (Sobol' designs), else None."""
        return self._inner.sensitivity

    @property
    def columns(self) -> list:
        """The columns of runs.csv, in file order."""
        return self._inner.header

    def __len__(self) -> int:
        return len(self._inner)

    def __getitem__(self, name: str) -> np.ndarray:
        """A column of runs.csv as float64 (NaN for failed runs and empty cells)."""
        return self._inner.column(name)

    def parameter(self, j: int) -> np.ndarray:
        """Parameter ``j`` (in the plan's order) of every run, as numbers."""
        return self._inner.parameter(j)

    def to_pandas(self) -> "pandas.DataFrame":
        """runs.csv as a DataFrame (the file the command line writes)."""
        import pandas as pd

        return pd.read_csv(os.path.join(self.dir, "runs.csv"), comment="#")

    def __repr__(self) -> str:
        i = self.info
        return f"<slushsim.Study {self.dir}: {i['points']} points, {i['ok']} ok, {i['failed']} failed>"


def run_study(
    plan: Union[Mapping[str, Any], PathLike],
    out: PathLike = "study",
    *,
    threads: Optional[int] = None,
    figures: bool = True,
) -> Study:
    """Runs a study as ``slushsim study PLAN --out OUT`` and returns it.

    ``plan`` is a study file (a path), its TOML text, or a dict of its
    tables (``slushsim study template`` prints a commented example). The runs
    go in parallel (``threads``, default one per core) with the GIL
    released; an interrupted study resumes from ``OUT/runs.csv``.
    """
    if isinstance(plan, Mapping):
        source, base, body = "(dict)", ".", dict(plan)
    elif _is_path(plan):
        path = os.fspath(plan)
        with open(path, encoding="utf-8") as f:
            body = f.read()
        source, base = path, os.path.dirname(path) or "."
    else:
        source, base, body = "(text)", ".", plan
    return Study(_slushsim.run_study(body, source, base, os.fspath(out), threads, figures))


def load_study(dir: PathLike) -> Study:
    """Reads a finished study directory."""
    return Study(_slushsim.load_study(os.fspath(dir)))


def study_template() -> str:
    """The commented example study file ``slushsim study template`` prints."""
    return _slushsim.STUDY_TEMPLATE


__all__ = ["Study", "load_study", "run_study", "study_template"]
