"""Calibration: scenario keys fitted to a drum test, as ``slushsim calibrate``."""

from __future__ import annotations

import os
from collections.abc import Mapping, Sequence
from typing import TYPE_CHECKING, Any, Optional, Union

import numpy as np

from . import _slushsim
from ._scenario import Scenario

if TYPE_CHECKING:  # pragma: no cover
    from ._measure import Measurement

PathLike = Union[str, "os.PathLike[str]"]


class Calibration:
    """A calibration: the fitted scenario, intervals and correlations.

    ``result`` is calibration.json as a dict; ``parameters`` the fitted keys
    with value, standard error, 95 % interval (and profile interval);
    ``correlation`` their correlation matrix; ``fitted`` the scenario with the
    fitted values; ``series`` the compared measured and fitted mu_x.
    """

    def __init__(self, inner: Any) -> None:
        self._inner = inner

    @property
    def result(self) -> dict:
        """calibration.json as a dict."""
        return self._inner.result

    @property
    def parameters(self) -> list:
        """The fitted parameters (dicts: key, value, standard_error, ci95, ...)."""
        return self._inner.parameters

    @property
    def values(self) -> dict:
        """Fitted value by key."""
        return {p["key"]: p["value"] for p in self.parameters}

    @property
    def correlation(self) -> np.ndarray:
        """Correlation matrix of the fitted parameters (k x k)."""
        return self._inner.correlation

    @property
    def series(self) -> dict:
        """The compared series: t, slip, measured, fitted (float64 arrays)."""
        return self._inner.series

    @property
    def fitted(self) -> Optional[Scenario]:
        """The scenario with the fitted values (None if the fit failed)."""
        inner = self._inner.fitted
        return None if inner is None else Scenario._wrap(inner, "(fitted)", None)

    def fitted_toml(self, name: str = "scenario") -> str:
        """fitted.toml as ``slushsim calibrate`` writes it: the fitted scenario, ready for ``slushsim run``."""
        return self._inner.fitted_toml(name)

    def save(self, dir: PathLike, *, figures: bool = True, name: str = "scenario") -> None:
        """Writes calibration.json, fitted.toml (headed with the scenario ``name``)
        and (``figures``) the figures and report.html into ``dir``, as
        ``slushsim calibrate --out dir`` does."""
        self._inner.save(os.fspath(dir), figures, name)

    def __repr__(self) -> str:
        v = ", ".join(f"{k} = {x:.6g}" for k, x in self.values.items())
        return f"<slushsim.Calibration {v}; residual RMS {self.result['residual_rms']:.4g}>"


def calibrate(
    scenario: Optional[Scenario] = None,
    *,
    drive: Union["Measurement", PathLike, None] = None,
    fit: Union[Sequence[str], Mapping[str, Sequence[Any]], None] = None,
    cutoff_hz: Optional[float] = None,
    **options: Any,
) -> Calibration:
    """Fits scenario keys to a drum test, as ``slushsim calibrate``.

    ``drive`` is a :class:`Measurement` or a CSV path (else the scenario's
    ``[measurement]``), low-passed at ``cutoff_hz`` (``--cutoff``). ``fit`` gives the free parameters as ``--fit`` texts
    (``["friction.mu_v0=0.2:0.5", "viscosity.mu0=50:500:log"]``) or a dict
    ``{key: (lower, upper[, "log"][, start])}``; without it the scenario's
    ``[calibration] parameters`` are fitted. Other keyword arguments are keys
    of ``[calibration]`` (``starts``, ``seed``, ``window``, ``target``,
    ``weighting``, ``profile``, ``rtol``, ``atol``, ``fd_step``,
    ``max_iterations``).
    """
    from ._measure import Measurement
    from ._run import reference_or_copy

    sc = reference_or_copy(scenario)
    if options:
        sc.set({f"calibration.{k}": v for k, v in options.items()})
    texts = None
    if isinstance(fit, Mapping):
        texts = [f"{k}=" + ":".join(str(x) for x in v) for k, v in fit.items()]
    elif fit is not None:
        texts = list(fit)
    measurement = None
    if isinstance(drive, Measurement):
        measurement = drive._inner
    elif drive is not None:
        sc["measurement"] = {"file": os.fspath(drive)}
        sc.base_dir = None
    if cutoff_hz is not None and measurement is None:
        sc["measurement.cutoff_hz"] = cutoff_hz
    return Calibration(
        _slushsim.calibrate_scenario(sc._inner, measurement, sc.base_dir, texts, cutoff_hz)
    )


__all__ = ["Calibration", "calibrate"]
