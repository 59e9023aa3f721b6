"""The virtual tire test and its MF 6.1 file, as ``slushsim tire-test``
(docs/model.md §19)."""

from __future__ import annotations

import io
import os
from pathlib import Path
from typing import TYPE_CHECKING, Optional, Union

import numpy as np

from . import _slushsim, _warnings
from ._scenario import Scenario

if TYPE_CHECKING:  # pragma: no cover
    import pandas

PathLike = Union[str, "os.PathLike[str]"]


class TireTestResult:
    """A finished virtual tire test in its directory.

    ``t.result``: tire_test.json as a dict (the conditions, the fit with the
    coefficients fitted and those left neutral, the residual per channel and
    load, ``warnings`` and ``cautions``); ``t.tir``: tire.tir's text (None
    without a fit); ``t["mu_bar_x"]``: a column of tire_test.csv as float64
    (names and units as the file); ``t.warnings``: also raised as
    :class:`RunWarning`.
    """

    def __init__(self, result: dict, dir: Path) -> None:
        self.result = result
        self.dir = dir
        self.warnings = _warnings.emit(_warnings.RunWarning, result["warnings"])

    @property
    def tir(self) -> Optional[str]:
        """tire.tir's text (None when the fit failed: ``result["fit_error"]``)."""
        p = self.dir / "tire.tir"
        return p.read_text() if self.result["fit"] is not None and p.is_file() else None

    def to_csv(self) -> str:
        """tire_test.csv's text."""
        return (self.dir / "tire_test.csv").read_text()

    @property
    def columns(self) -> list:
        """The columns of tire_test.csv, in file order."""
        return self.to_csv().splitlines()[0].split(",")

    def __len__(self) -> int:
        """Number of conditions."""
        return len(self.result["conditions"])

    def __getitem__(self, name: str) -> np.ndarray:
        """A numeric column of tire_test.csv as float64 (NaN where empty)."""
        cols = self.columns
        if name not in cols or name in ("sweep", "status", "error"):
            raise KeyError(f"no numeric column `{name}` in tire_test.csv (columns: {', '.join(cols)})")
        j = cols.index(name)
        rows = [l.split(",") for l in self.to_csv().splitlines()[1:]]
        return np.array([float(r[j]) if r[j] else np.nan for r in rows])

    def to_pandas(self) -> "pandas.DataFrame":
        """tire_test.csv as a DataFrame."""
        import pandas as pd

        return pd.read_csv(io.StringIO(self.to_csv()))

    def __repr__(self) -> str:
        fit = self.result["fit"]
        what = f"{len(fit['fitted'])} coefficients fitted" if fit else "no fit"
        return f"<slushsim.TireTestResult {len(self)} conditions, {self.result['passages']} passages, {what}>"


def tire_test(
    scenario: Optional[Scenario] = None,
    out: PathLike = "tire_test",
    *,
    shard: Optional[tuple] = None,
    threads: Optional[int] = None,
    figures: bool = True,
    compare: Optional[PathLike] = None,
    merge: bool = False,
) -> Optional[TireTestResult]:
    """Runs the virtual tire test of a scenario (default: the reference) over
    its ``[tire_test]`` matrix into ``out``, as ``slushsim tire-test`` does:
    the same library function, directory and files (tire.tir, tire_test.csv,
    tire_test.json, figures/, report.html). The directory resumes an
    interrupted test. ``shard = (K, N)`` runs only shard K of N and returns
    None; ``merge=True`` merges the shards, then fits and writes.
    ``compare`` is an MF 6.1 file drawn beside the fit.

    Raises :class:`ScenarioError` for a bad matrix or scenario (a matrix
    with no condition, a load factor <= 0, a slip angle beyond +-60 deg) or a
    ``compare`` file that is not MF 6.1, :class:`RunError` when the runs
    fail; nothing is written then.
    """
    from ._run import reference_or_copy

    sc = reference_or_copy(scenario)
    r = _slushsim.tire_test_run(
        sc._inner,
        sc.name,
        os.fspath(out),
        None if shard is None else (int(shard[0]), int(shard[1])),
        threads,
        figures,
        None if compare is None else os.fspath(compare),
        merge,
    )
    return None if r is None else TireTestResult(r, Path(out))


__all__ = ["TireTestResult", "tire_test"]
