"""The package's warnings: a result that should not be trusted as it is.

Every warning the library attaches to a result (``summary.json``'s
``warnings``, ``calibration.json``'s ``warnings``, ``study.json``'s
``warnings``) is also raised with
:func:`warnings.warn` in one of these categories when the result is made,
and kept on the result's ``.warnings``. Filter them as any warning::

    import warnings, slushsim
    warnings.simplefilter("error", slushsim.CalibrationWarning)   # make them errors
    warnings.simplefilter("ignore", slushsim.SlushsimWarning)      # or silence all
"""

from __future__ import annotations

import warnings
from typing import Iterable, Optional


class SlushsimWarning(UserWarning):
    """Base of slushsim's warnings. ``kind`` is the library's kind of the
    warning (``several_minima``, ``outliers``, ...; ``None`` for a run's)."""

    def __init__(self, message: str, kind: Optional[str] = None, parameters: tuple = ()) -> None:
        super().__init__(message)
        self.kind = kind
        self.parameters = tuple(parameters)


class RunWarning(SlushsimWarning):
    """A warning of a run (continuous or rolling): a drive table that does
    not cover the run, a measurement whose fit failed, ..."""


class CalibrationWarning(SlushsimWarning):
    """A warning of a calibration: several minima, outliers, a parameter at
    its bound, a near-singular Jacobian, intervals widened by the bootstrap, ..."""


class StudyWarning(SlushsimWarning):
    """A warning of a study: Sobol' indices too imprecise at the design's
    base sample count to rank the parameters, ..."""


class MeasurementWarning(SlushsimWarning):
    """A warning of a measurement's import: a channel whose numbers look
    like a wrong unit (time stamps in ms read as s, kN read as N, ...),
    its hint in the keyword argument of ``Measurement.from_csv`` that fixes it."""


def emit(category: type, items: Iterable, stacklevel: int = 3) -> list:
    """Raises each item (a message, or a dict with kind, parameters,
    message) as a warning of ``category``; returns them as warnings."""
    out = []
    for it in items:
        if isinstance(it, dict):
            w = category(it.get("message", ""), it.get("kind"), it.get("parameters", ()))
        else:
            w = category(str(it))
        warnings.warn(w, stacklevel=stacklevel)
        out.append(w)
    return out


__all__ = ["CalibrationWarning", "MeasurementWarning", "RunWarning", "SlushsimWarning", "StudyWarning"]
