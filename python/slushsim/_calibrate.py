"""Calibration: scenario keys fitted to a drum test, as ``slushsim calibrate``."""

from __future__ import annotations

import os
from collections.abc import Mapping, Sequence
from typing import TYPE_CHECKING, Any, Optional, Union

import numpy as np

from . import _html, _slushsim, _warnings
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
        #: The calibration's warnings (several minima, outliers, a parameter
        #: at its bound, intervals widened, ...), also raised as
        #: :class:`CalibrationWarning` when the calibration was made.
        self.warnings = _warnings.emit(_warnings.CalibrationWarning, self.result.get("warnings", []))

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

    def _repr_html_(self) -> str:
        r = self.result
        rows = []
        for p in self.parameters:
            lo, hi = p["ci95"]
            rows.append((p["key"], f"{p['value']:.6g} ± {p['standard_error']:.2g}  (95 % [{lo:.6g}, {hi:.6g}])"))
        rows += [
            ("residual RMS", r["residual_rms"]),
            ("condition number", r["condition_number"]),
            ("starts / distinct minima", f"{len(r['starts'])} / {len(r['minima'])}"),
            ("model runs", r["evaluations"]),
        ]
        figs = self._inner.figure_pngs()
        main = [f for f in figs if f[0] == "calibration_slip"] or figs
        png, cap = (main[0][2], main[0][1]) if main else (None, "")
        return _html.page("slushsim calibration", rows, png, cap, self.warnings)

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


#: What each option of ``[calibration]`` does; the defaults come from the
#: library (``CALIBRATION_DEFAULTS``, its ``Default``), so they cannot drift.
#: A test checks that every option of the library is described here.
OPTION_DOCS = {
    "parameters": "the free parameters (``[[calibration.parameters]]``; use ``fit=``)",
    "starts": "number of starts: the given start values, then a seeded Latin hypercube",
    "seed": "seed of the Latin hypercube",
    "window": "compared window of model time ``[t0, t1]`` [s] (0 = the first sample; "
    "default: from 10 ms, the settling time, to the last sample)",
    "compared": '``"force_coefficient"`` (F_T/F_n at every sample) or ``"mu_bar"`` (the rolling '
    'contact\'s mean per passage); default ``"mu_bar"`` when ``contact.mode = "rolling"``',
    "target": '``"raw"`` measured mu_x samples or the low-pass ``"filtered"`` ones (needs a cut-off)',
    "weighting": '``"uniform"``, or ``"load"`` (w = F_z / mean F_z)',
    "rtol": "relative tolerance of the model runs inside the fit",
    "atol": "absolute tolerance of the model runs inside the fit",
    "fd_step": "finite-difference step, a fraction of each parameter's range",
    "max_iterations": "Levenberg-Marquardt iterations per start",
    "profile": "also compute profile-likelihood 95 % intervals",
    "bootstrap": "replicates of the parametric bootstrap over noise (0: none; 20 covered "
    "the truth in 96.7 % of twin fits), widening the intervals where the model is not linear",
    "condition_warning": "warn of a near-singular Jacobian above this condition number",
}


def _defaults() -> dict:
    import json

    return json.loads(_slushsim.CALIBRATION_DEFAULTS)


def _calibrate_doc() -> str:
    lines = [
        "Fits scenario keys to a drum test, as ``slushsim calibrate``.",
        "",
        "``drive`` is a :class:`Measurement` or a CSV path (else the scenario's",
        "``[measurement]``), low-passed at ``cutoff_hz`` (``--cutoff``). ``fit`` gives",
        'the free parameters as ``--fit`` texts (``["friction.mu_v0=0.2:0.5",',
        '"viscosity.mu0=50:500:log"]``) or a dict ``{key: (lower, upper[, "log"][, start])}``;',
        "without it the scenario's ``[calibration] parameters`` are fitted.",
        "",
        "Other keyword arguments are the keys of ``[calibration]`` (default in brackets):",
        "",
    ]
    for k, v in _defaults().items():
        if k == "parameters":
            continue
        d = "unset" if v is None else repr(v)
        lines.append(f"- ``{k}`` [{d}]: {OPTION_DOCS.get(k, '(undocumented)')}")
    lines += [
        "",
        "The calibration's warnings (several minima, outliers, a parameter at its",
        "bound, intervals widened by the bootstrap, ...) are raised as",
        ":class:`CalibrationWarning` and kept on the result's ``.warnings``.",
        "Ctrl-C (KeyboardInterrupt) returns at once; nothing is kept, and calling",
        "``calibrate`` again starts over.",
        "",
        "Raises :class:`ScenarioError` for bad options or parameters (named),",
        ":class:`MeasurementError` for a bad measurement.",
    ]
    return "\n".join("    " + l if l else "" for l in lines).lstrip()


calibrate.__doc__ = _calibrate_doc()

__all__ = ["Calibration", "calibrate"]
