"""Rolling contact (MODEL.md section 17) and steady rolling at one operating
point (docs/model.md section 18), as NumPy arrays and dicts."""

from __future__ import annotations

from collections.abc import Iterator
from typing import TYPE_CHECKING, Any, Optional

import numpy as np

from . import _slushsim
from ._run import reference_or_copy
from ._scenario import Scenario

if TYPE_CHECKING:  # pragma: no cover
    import pandas


class RollingResult:
    """The outcome of :func:`rolling`: one row per passage, and the summary.

    ``result["mu_bar"]``, ``result["mu_bar_y"]``, ``result["trail"]``: the
    columns of ``passages.csv`` as float64 NumPy arrays, one value per
    passage (NaN where the file's cell is empty); ``result.columns`` lists
    them in file order. A planar run (a slip angle) has ``alpha`` [deg],
    ``mu_bar_y`` [-], ``M_z_bar`` [m] and ``trail`` [m] after the 1D
    columns, whose ``mu_bar`` is then mu_bar_x. ``result.summary`` is the
    rolling ``summary.json`` as a dict (its ``lateral`` entry: peak mu_bar_y
    and the cornering stiffness at alpha -> 0 per unit load [1/rad]).
    """

    def __init__(self, inner: Any) -> None:
        self._inner = inner

    @property
    def columns(self) -> list:
        """Column names, in the order of passages.csv."""
        return self._inner.columns

    def __getitem__(self, name: str) -> np.ndarray:
        return self._inner.column(name)

    def __contains__(self, name: object) -> bool:
        return name in self._inner.columns

    def __iter__(self) -> Iterator[str]:
        return iter(self._inner.columns)

    def __len__(self) -> int:
        """Number of passages (rows of passages.csv)."""
        return len(self._inner)

    @property
    def summary(self) -> dict:
        """The rolling summary.json as a dict (same keys and values)."""
        return self._inner.summary

    def to_csv(self) -> str:
        """passages.csv as text (the bytes ``slushsim run`` writes without a measurement)."""
        return self._inner.to_csv()

    def to_pandas(self) -> "pandas.DataFrame":
        """The passages as a DataFrame with the columns of passages.csv."""
        import pandas as pd

        return pd.DataFrame({c: self[c] for c in self.columns})

    def __repr__(self) -> str:
        s = self.summary
        return (
            f"<slushsim.RollingResult {len(self)} passages, peak mu_bar "
            f"{s['mu_bar_peak']:.4f} at S_x = {s['mu_bar_peak_slip']:.4f}>"
        )


def rolling(
    scenario: Optional[Scenario] = None,
    *,
    duration: Optional[float] = None,
) -> RollingResult:
    """Runs a scenario (default: the reference) in rolling contact.

    Whatever its ``contact.mode``: one passage per wheel revolution
    (MODEL.md section 17), as ``slushsim run`` runs ``contact.mode =
    "rolling"`` (a ``[measurement]`` in the scenario drives it; the
    comparison with it is the command line's). ``duration`` overrides
    ``run.duration`` [s]. The solve releases the GIL.

    Raises :class:`ScenarioError` for a bad scenario and :class:`RunError`
    when a passage cannot be integrated.
    """
    sc = reference_or_copy(scenario)
    return RollingResult(_slushsim.rolling_run(sc._inner, sc.name, sc.base_dir, duration))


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
    sc = reference_or_copy(scenario)
    return _slushsim.steady_rolling(
        sc._inner, wheel_load, slip, slip_angle, tolerance, min_passages, max_passages
    )


__all__ = ["RollingResult", "rolling", "steady_rolling"]
