"""Running a scenario, and its result as NumPy arrays, pandas and files."""

from __future__ import annotations

import os
from collections.abc import Iterator, Sequence
from typing import TYPE_CHECKING, Any, Optional, Union

import numpy as np

from . import _html, _slushsim, _warnings
from ._scenario import Scenario

if TYPE_CHECKING:  # pragma: no cover
    import pandas

    from ._measure import Measurement

PathLike = Union[str, "os.PathLike[str]"]


class RunResult:
    """The outcome of :func:`run`: the time series, the summary and the claims.

    ``result.t``, ``result["v_9"]``, ``result["F_T"]``: columns as float64
    NumPy arrays of shape ``(len(result),)``, named and in the units of
    ``timeseries.csv`` (README.md, "Output"); ``result.columns`` lists them in
    file order. Each access returns a new array. ``result.summary`` is
    ``summary.json`` as a dict, ``result.claims`` the checks C1-C4.
    """

    def __init__(self, inner: Any) -> None:
        self._inner = inner
        #: The run's warnings (summary.json's), also raised as RunWarning.
        self.warnings = _warnings.emit(_warnings.RunWarning, inner.summary.get("warnings", []))

    @property
    def columns(self) -> list:
        """Column names, in the order of timeseries.csv."""
        return self._inner.columns

    def __getitem__(self, name: str) -> np.ndarray:
        return self._inner.column(name)

    def __contains__(self, name: object) -> bool:
        return name in self._inner.columns

    def __iter__(self) -> Iterator[str]:
        return iter(self._inner.columns)

    def keys(self) -> list:
        """Column names (as :attr:`columns`)."""
        return self._inner.columns

    def __len__(self) -> int:
        """Number of samples (rows of timeseries.csv)."""
        return len(self._inner)

    @property
    def t(self) -> np.ndarray:
        """Sample times [s]."""
        return self._inner.column("t")

    @property
    def summary(self) -> dict:
        """summary.json as a dict (same keys and values)."""
        return self._inner.summary

    @property
    def claims(self) -> list:
        """The paper's claims C1-C4: dicts with id, statement, pass, applicable, detail."""
        return self._inner.claims

    @property
    def passed(self) -> bool:
        """Whether every applicable claim passes."""
        return all(c["pass"] for c in self.claims if c["applicable"])

    @property
    def solve_wall_s(self) -> float:
        """Wall time of the integration alone [s] (summary.json's solve_wall_s)."""
        return self._inner.solve_wall_s

    @property
    def library_wall_s(self) -> float:
        """Wall time of the whole library call behind :func:`run` [s]."""
        return self._inner.library_wall_s

    @property
    def library_cpu_s(self) -> float:
        """CPU time of the calling thread in that library call [s] (NaN if unknown)."""
        return self._inner.library_cpu_s

    @property
    def wall_interval(self) -> tuple:
        """Wall-clock (start, end) of the library call, UNIX time [s].

        The GIL is released for the call, so the intervals of runs in
        different threads overlap when they ran at the same time.
        """
        return self._inner.wall_interval

    def to_numpy(self) -> np.ndarray:
        """All columns as one float64 array of shape (samples, columns), in file order."""
        return self._inner.table().T

    def to_pandas(self) -> "pandas.DataFrame":
        """The time series as a DataFrame with the columns of timeseries.csv."""
        import pandas as pd

        return pd.DataFrame(self._inner.table().T, columns=self.columns)

    def to_csv(self) -> str:
        """timeseries.csv as text (the bytes ``slushsim run`` writes)."""
        return self._inner.to_csv()

    def save(
        self,
        dir: PathLike,
        *,
        figures: bool = True,
        layers: Optional[Sequence[int]] = None,
        heat_layers: Optional[Sequence[int]] = None,
        instants: Optional[Sequence[float]] = None,
    ) -> None:
        """Writes what ``slushsim run --out DIR`` writes.

        ``DIR/timeseries.csv``, ``DIR/summary.json`` and, unless
        ``figures=False``, ``DIR/figures/*.png|svg``; each file atomically.
        ``layers``, ``heat_layers``, ``instants`` are ``--layers``,
        ``--heat-layers``, ``--instants``.
        """
        self._inner.save(
            os.fspath(dir),
            figures,
            _opt_list(layers),
            _opt_list(heat_layers),
            _opt_list(instants),
        )

    def figures(
        self,
        dir: PathLike,
        *,
        layers: Optional[Sequence[int]] = None,
        heat_layers: Optional[Sequence[int]] = None,
        instants: Optional[Sequence[float]] = None,
    ) -> int:
        """Draws the command line's figures into ``DIR/figures`` (PNG and SVG); returns how many."""
        return self._inner.figures(
            os.fspath(dir), _opt_list(layers), _opt_list(heat_layers), _opt_list(instants)
        )

    def _repr_html_(self) -> str:
        s = self.summary
        rows = [
            ("samples", len(self)),
            ("peak F_T/F_n", s["peak_force_coefficient"]),
            ("at t [s]", s["peak_time"]),
            ("claims C1-C4", "all applicable pass" if self.passed else "not all pass"),
            ("solve wall time [s]", s.get("solve_wall_s")),
        ]
        figs = {n: (t, png) for n, t, png in self._inner.figure_pngs()}
        title, png = figs.get("fig4_force_coefficient", ("", None))
        return _html.page("slushsim run", rows, png, title, self.warnings)

    def __repr__(self) -> str:
        s = self.summary
        return (
            f"<slushsim.RunResult {len(self)} samples, peak F_T/F_n "
            f"{s['peak_force_coefficient']:.4f} at t = {s['peak_time']:.3f} s>"
        )


def _opt_list(x: Optional[Sequence[Any]]) -> Optional[list]:
    return None if x is None else list(x)


def run(
    scenario: Optional[Scenario] = None,
    *,
    method: Optional[str] = None,
    output_interval: Optional[float] = None,
    duration: Optional[float] = None,
    rtol: Optional[float] = None,
    atol: Optional[float] = None,
    dt: Optional[float] = None,
    drive: Union["Measurement", PathLike, None] = None,
    cutoff_hz: Optional[float] = None,
    compare_from: Optional[float] = None,
) -> RunResult:
    """Runs a scenario (default: the reference) and returns its result.

    The keyword arguments override the scenario as ``slushsim run``'s options
    do (``--method rodas4|rodas5p|dopri5|rk4``, ``--rtol``, ``--atol``, ``--dt``,
    ``--duration``; ``output_interval`` is ``run.output_interval``).
    ``drive`` is a :class:`Measurement`, or a CSV path as ``--drive FILE``;
    ``cutoff_hz`` low-passes its channels first, ``compare_from`` [s] starts
    the model-measurement comparison (``--compare-from``, default 0.5 s); a
    driven run lasts as long as its measurement, or ``duration``. The solve releases the GIL,
    so runs in several threads go in parallel.

    Runs the continuous contact (the paper's): a scenario with
    ``contact.mode = "rolling"`` raises :class:`ScenarioError`;
    :func:`slushsim.rolling` runs the rolling contact. The run's warnings
    are raised as :class:`RunWarning` and kept on ``result.warnings``.
    A slip angle (``drive.slip_angle`` [deg]) runs the planar model: the
    result then also has the columns ``alpha``, ``v_i_y``, ``v_b_y``,
    ``F_y``, ``mu_y``, ``dv_y``, ``deflection_y`` and ``q_b_y``, and
    ``summary["lateral"]`` the peak mu_y and the cornering stiffness.

    Raises :class:`ScenarioError` for a bad scenario or override,
    :class:`MeasurementError` for a bad measurement, :class:`RunError` when
    the integration fails (e.g. an unstable RK4 step).
    """
    from ._measure import Measurement

    sc = reference_or_copy(scenario)
    overrides = {
        "solver.method": method,
        "run.output_interval": output_interval,
        "solver.rtol": rtol,
        "solver.atol": atol,
        "solver.dt": dt,
    }
    given = {k: v for k, v in overrides.items() if v is not None}
    if given:
        sc.set(given)
    measurement = None
    if isinstance(drive, Measurement):
        measurement = drive._inner
    else:
        if drive is not None:
            # as `slushsim run --drive FILE`: the path as given
            sc["measurement"] = {"file": os.fspath(drive)}
            sc.base_dir = None
        if cutoff_hz is not None or compare_from is not None:
            if sc.get("measurement") is None:
                raise _slushsim.ScenarioError(
                    "cutoff_hz and compare_from need a measurement (drive=..., or [measurement] in the scenario)"
                )
            if cutoff_hz is not None:
                sc["measurement.cutoff_hz"] = cutoff_hz
            if compare_from is not None:
                sc["measurement.compare_from"] = compare_from
    inner = _slushsim.run(
        sc._inner, sc.name, sc.base_dir, measurement, cutoff_hz, compare_from, duration
    )
    return RunResult(inner)


def reference_or_copy(scenario: Optional[Scenario]) -> Scenario:
    """A copy of ``scenario``, or the reference."""
    if scenario is None:
        return Scenario()
    if not isinstance(scenario, Scenario):
        raise TypeError(f"scenario must be a slushsim.Scenario, got {type(scenario).__name__}")
    return scenario.copy()


__all__ = ["RunResult", "run"]
