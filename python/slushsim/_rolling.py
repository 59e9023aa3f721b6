"""Rolling runs and the model's mu_bar(S_x), as ``slushsim run`` with
``contact.mode = "rolling"`` (docs/model.md §17)."""

from __future__ import annotations

import io
import os
from collections.abc import Sequence
from typing import TYPE_CHECKING, Any, Optional, Union

import numpy as np

from . import _html, _slushsim, _warnings
from ._scenario import Scenario

if TYPE_CHECKING:  # pragma: no cover
    import pandas

    from ._measure import Measurement

PathLike = Union[str, "os.PathLike[str]"]


def _table(text: str) -> tuple:
    """(header, float64 array of shape (rows, columns)) of a numeric CSV."""
    lines = text.splitlines()
    head = lines[0].split(",")
    data = np.array([[float(x) if x else np.nan for x in l.split(",")] for l in lines[1:]])
    return head, data.reshape(len(lines) - 1, len(head))


class RollingResult:
    """The outcome of :func:`rolling`: one row per simulated passage and the
    recorded passages' time series, with the files ``slushsim run`` writes.

    ``r["mu_bar"]``, ``r["S_x"]``: columns of passages.csv (float64 arrays,
    one value per passage; names and units as the file, docs/guide/python.md);
    ``r.slip`` and ``r.mu_bar``: the model's mu_bar(S_x) curve;
    ``r.summary``: summary.json as a dict (peak, slip stiffness, the Magic
    Formula fit, the comparison with a driving measurement);
    ``r.passage(k)``: passage_K.csv of a recorded passage; ``r.tir``: the
    fit as mu_bar.tir; ``r.warnings``: the run's warnings (also raised as
    :class:`RunWarning`).

    A planar run (a slip angle) has ``alpha`` [deg], ``mu_bar_y`` [-],
    ``M_z_bar`` [m] and ``trail`` [m] after the 1D columns, whose
    ``mu_bar`` is then mu_bar_x; ``summary["lateral"]``: peak mu_bar_y and
    the cornering stiffness at alpha -> 0 per unit load [1/rad].
    """

    def __init__(self, inner: Any) -> None:
        self._inner = inner
        self._columns, self._data = _table(inner.passages_csv)
        self.warnings = _warnings.emit(_warnings.RunWarning, self.summary["warnings"])

    @property
    def summary(self) -> dict:
        """summary.json as a dict."""
        return self._inner.summary

    @property
    def columns(self) -> list:
        """The columns of passages.csv, in file order."""
        return list(self._columns)

    def __len__(self) -> int:
        """Number of simulated passages."""
        return self._data.shape[0]

    def __getitem__(self, name: str) -> np.ndarray:
        """A column of passages.csv as float64 (a new array)."""
        try:
            j = self._columns.index(name)
        except ValueError:
            raise KeyError(f"no column `{name}` in passages.csv (columns: {', '.join(self._columns)})") from None
        return self._data[:, j].copy()

    @property
    def slip(self) -> np.ndarray:
        """Slip S_x at each passage's start [-]."""
        return self["S_x"]

    @property
    def mu_bar(self) -> np.ndarray:
        """Mean force coefficient of each passage, mu_bar = int F_T / int F_n [-]."""
        return self["mu_bar"]

    @property
    def recorded(self) -> list:
        """Revolution indices of the recorded passages (passage_K.csv)."""
        return [k for k, _ in self._inner.series]

    def passage(self, k: int) -> dict:
        """passage_K.csv of recorded passage ``k``: column name -> float64 array."""
        for kk, text in self._inner.series:
            if kk == k:
                head, data = _table(text)
                return {h: data[:, j].copy() for j, h in enumerate(head)}
        raise KeyError(f"passage {k} was not recorded (recorded: {self.recorded}; rolling(passages=[...]))")

    @property
    def tir(self) -> Optional[str]:
        """mu_bar.tir: the Magic Formula fit of mu_bar(S_x) (None when it failed)."""
        return self._inner.tir

    def to_numpy(self) -> np.ndarray:
        """passages.csv as one float64 array (passages, columns)."""
        return self._data.copy()

    def to_pandas(self) -> "pandas.DataFrame":
        """passages.csv as a DataFrame."""
        import pandas as pd

        return pd.read_csv(io.StringIO(self._inner.passages_csv))

    def to_csv(self) -> str:
        """passages.csv's text (the bytes ``slushsim run`` writes)."""
        return self._inner.passages_csv

    def figures(self) -> list:
        """The figures as (name, title, PNG bytes)."""
        return self._inner.figures()

    def save(self, dir: PathLike, *, figures: bool = True) -> None:
        """Writes what ``slushsim run --out DIR`` writes for a rolling run:
        passages.csv, passage_K.csv, summary.json, mu_bar.tir, figures/."""
        self._inner.save(os.fspath(dir), figures)

    def _repr_html_(self) -> str:
        s = self.summary
        rows = [
            ("passages", f"{len(self)} of {s['revolutions']} revolutions"),
            ("peak mu_bar", s["mu_bar_peak"]),
            ("at S_x", s["mu_bar_peak_slip"]),
            ("slip stiffness near S_x = 0", s["slip_stiffness"]),
            ("largest relative energy residual", s["max_relative_residual"]),
            ("solve wall time [s]", s["solve_wall_s"]),
        ]
        figs = {n: png for n, _, png in self.figures()}
        return _html.page(
            "slushsim rolling run", rows, figs.get("rolling_mu_slip"), "mu_bar(S_x)", self.warnings
        )

    def __repr__(self) -> str:
        s = self.summary
        return (
            f"<slushsim.RollingResult {len(self)} passages, peak mu_bar {s['mu_bar_peak']:.4f} "
            f"at S_x = {s['mu_bar_peak_slip']:.4f}>"
        )


def rolling(
    scenario: Optional[Scenario] = None,
    *,
    passages: Optional[Sequence[int]] = None,
    duration: Optional[float] = None,
    rtol: Optional[float] = None,
    atol: Optional[float] = None,
    drive: Union["Measurement", PathLike, None] = None,
    cutoff_hz: Optional[float] = None,
) -> RollingResult:
    """Runs the rolling contact of a scenario (default: the reference), as
    ``slushsim run --contact rolling`` does: one passage through the contact
    patch per wheel revolution, each from fresh slush, and the model's
    mu_bar(S_x) curve with its Magic Formula fit.

    ``passages`` are the revolution indices to record as time series
    (``--passages``; default first, nearest the mu_bar peak, last).
    ``rtol``/``atol`` override ``solver.rtol``/``solver.atol``; left unset,
    the rolling contact's own defaults hold (rtol 1e-7, atol 1e-9: half the
    steps of the continuous defaults, every mu_bar within 1.5e-5 of a
    tight run). ``drive`` is a :class:`Measurement` or CSV path: the run is
    driven by it and compared with it (``summary["measurement"]``).

    Raises :class:`ScenarioError` for a bad scenario or passage index,
    :class:`RunError` when a passage's integration fails.
    """
    from ._measure import Measurement
    from ._run import reference_or_copy

    sc = reference_or_copy(scenario)
    over = {k: v for k, v in {"solver.rtol": rtol, "solver.atol": atol}.items() if v is not None}
    over["contact.mode"] = "rolling"
    sc.set(over)
    measurement = None
    if isinstance(drive, Measurement):
        measurement = drive._inner
    elif drive is not None:
        sc["measurement"] = {"file": os.fspath(drive)}
        sc.base_dir = None
    if cutoff_hz is not None and measurement is None:
        sc["measurement.cutoff_hz"] = cutoff_hz
    inner = _slushsim.rolling_run(
        sc._inner,
        sc.name,
        sc.base_dir,
        measurement,
        cutoff_hz,
        duration,
        None if passages is None else [int(k) for k in passages],
    )
    return RollingResult(inner)


def steady_rolling(
    scenario: Optional[Scenario] = None,
    *,
    wheel_load: float = 4000.0,
    slip: float = 0.0,
    slip_angle: float = 0.0,
    tolerance: Optional[float] = None,
    min_passages: Optional[int] = None,
    max_passages: Optional[int] = None,
) -> dict:
    """Steady rolling at one operating point (the virtual tire test's step).

    Holds the wheel load F_z [N], the longitudinal slip kappa [-] and the
    slip angle alpha [deg] constant and runs the scenario's rolling contact
    passage by passage until the passage means change by less than
    ``tolerance`` (default 1e-4) from one passage to the next (at least
    ``min_passages``, default 2; at most ``max_passages``, default 50).
    Returns the library's result as a dict: ``mu_bar_x``, ``mu_bar_y``,
    ``aligning_moment`` (M_z/F_z [m] about the patch centre, ISO 8855),
    ``trail`` [m], ``passages``, ``steady``, ``change``, ``last`` (the last
    passage in full). The column follows the scenario's height profile: a
    constant height settles at the second passage.
    """
    from ._run import reference_or_copy

    sc = reference_or_copy(scenario)
    return _slushsim.steady_rolling(
        sc._inner, wheel_load, slip, slip_angle, tolerance, min_passages, max_passages
    )


__all__ = ["RollingResult", "rolling", "steady_rolling"]
