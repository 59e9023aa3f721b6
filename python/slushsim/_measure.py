"""Drum-test measurements, as ``slushsim measure``: import with a column and
unit mapping, derived quantities, zero-phase filter, Magic Formula fit."""

from __future__ import annotations

import os
from collections.abc import Mapping
from typing import TYPE_CHECKING, Any, Optional, Union

import numpy as np

from . import _slushsim, _warnings

if TYPE_CHECKING:  # pragma: no cover
    import pandas

PathLike = Union[str, "os.PathLike[str]"]


class Analysis:
    """Derived quantities of a measurement and its summary (``measure analyze``).

    ``raw`` and ``filtered`` (None without a cut-off) are dicts of float64
    arrays ``t, F_z, F_x, R_dyn, V_dr, V_T, S_x, mu_x, F_n``; ``summary`` is
    measurement.json as a dict.
    """

    def __init__(self, inner: Any) -> None:
        self._inner = inner

    @property
    def summary(self) -> dict:
        """measurement.json as a dict."""
        return self._inner.summary

    @property
    def raw(self) -> dict:
        """Derived series of the raw channels (dict of float64 arrays)."""
        return self._inner.raw

    @property
    def filtered(self) -> Optional[dict]:
        """Derived series of the low-passed channels, or None without a cut-off."""
        return self._inner.filtered

    def to_csv(self) -> str:
        """derived.csv as text."""
        return self._inner.to_csv()

    def to_pandas(self) -> "pandas.DataFrame":
        """derived.csv's columns as a DataFrame (``*_filtered`` columns with a cut-off)."""
        import pandas as pd

        cols = dict(self.raw)
        if self.filtered is not None:
            for k, v in self.filtered.items():
                if k not in ("t", "R_dyn"):
                    cols[f"{k}_filtered"] = v
        return pd.DataFrame(cols)

    def save(self, dir: PathLike) -> None:
        """Writes ``DIR/derived.csv``, ``DIR/measurement.json`` (with the Magic
        Formula fit) and ``DIR/longitudinal.tir`` (as ``--out DIR``)."""
        self._inner.save(os.fspath(dir))


class Measurement:
    """A drum-test time series in SI units (t, F_z, F_x, V_T, V_dr, R_dyn).

    Make one with :meth:`from_csv` (a file or text, with the column and unit
    mapping of ``slushsim measure --column/--unit``) or :meth:`from_arrays`.
    Invalid data raises :class:`MeasurementError` naming the file (or source),
    line (or sample) and column.
    """

    def __init__(self, inner: Any) -> None:
        self._inner = inner

    @classmethod
    def from_csv(
        cls,
        source: PathLike,
        *,
        columns: Optional[Mapping[str, str]] = None,
        units: Optional[Mapping[str, str]] = None,
        dynamic_radius: Optional[float] = None,
        drum_radius: Optional[float] = None,
        delimiter: Optional[str] = None,
        decimal_comma: Optional[bool] = None,
    ) -> "Measurement":
        """Reads a drum-test CSV (a path, or CSV text with a newline).

        ``columns``: channel -> column name (``{"t": "time_ms", "F_z": "Fz"}``);
        ``units``: channel -> unit (``{"t": "ms", "F_z": "kN", "omega_T": "rpm"}``);
        ``dynamic_radius`` [m] when the file has no R_dyn column (0.30);
        ``drum_radius`` [m] for omega_dr -> V_dr (1.9); ``delimiter`` ``","``,
        ``";"`` or ``"\\t"`` and ``decimal_comma`` (``0,5``) are detected from
        the header row unless given.
        """
        if isinstance(source, os.PathLike) or "\n" not in source:
            name = os.fspath(source)
            with open(name, encoding="utf-8") as f:
                text = f.read()
        else:
            name, text = "(text)", source
        m = cls(
            _slushsim._Measurement.from_csv(
                text,
                name,
                dict(columns) if columns else None,
                dict(units) if units else None,
                dynamic_radius,
                drum_radius,
                delimiter,
                decimal_comma,
            )
        )
        # a file that imported but looks like a wrong unit says so, as the
        # command line prints it (also kept on ``.warnings``)
        _warnings.emit(_warnings.MeasurementWarning, m.warnings)
        return m

    @classmethod
    def from_arrays(
        cls,
        *,
        t: Any,
        F_z: Any,
        F_x: Any,
        V_T: Any = None,
        V_dr: Any = None,
        omega_T: Any = None,
        omega_dr: Any = None,
        R_dyn: Any = None,
        alpha: Any = None,
        F_y: Any = None,
        dynamic_radius: Optional[float] = None,
        drum_radius: Optional[float] = None,
        name: str = "(arrays)",
        synthetic: bool = False,
    ) -> "Measurement":
        """Builds a measurement from arrays (SI units), checked as a file is.

        The tire as ``V_T`` [m/s] or ``omega_T`` [rad/s] (times R_dyn), the drum
        as ``V_dr`` [m/s] or ``omega_dr`` [rad/s] (times ``drum_radius``).
        ``name`` names it in messages and in a run's summary. A cornering
        test adds the slip angle ``alpha`` [deg] (it then drives the planar
        model) and the lateral force ``F_y`` [N].
        """
        given = {
            "t": t,
            "F_z": F_z,
            "F_x": F_x,
            "V_T": V_T,
            "V_dr": V_dr,
            "omega_T": omega_T,
            "omega_dr": omega_dr,
            "R_dyn": R_dyn,
            "alpha": alpha,
            "F_y": F_y,
        }
        channels = {
            k: np.ascontiguousarray(v, dtype=np.float64).reshape(-1)
            for k, v in given.items()
            if v is not None
        }
        return cls(
            _slushsim._Measurement.from_arrays(
                channels, name, dynamic_radius, drum_radius, synthetic
            )
        )

    @property
    def source(self) -> str:
        """The file (or name) it came from."""
        return self._inner.source

    @property
    def synthetic(self) -> bool:
        """Whether the file declares itself synthetic."""
        return self._inner.synthetic

    @property
    def gaps(self) -> list:
        """Gaps in the sampling (dicts line, from, to), reported and never filled in."""
        return self._inner.gaps

    @property
    def warnings(self) -> list:
        """Channels whose numbers look like a wrong unit (time stamps in ms
        read as s, kN read as N, ...): messages whose hints name the keyword
        argument of :meth:`from_csv` that fixes the file (``units={"F_z": "kN"}``)."""
        return self._inner.warnings

    def __len__(self) -> int:
        return len(self._inner)

    def channels(self) -> dict:
        """The channels in SI units: t, F_z, F_x, V_T, V_dr, R_dyn and, when
        measured, alpha [deg] and F_y (float64 arrays)."""
        return self._inner.channels()

    def to_pandas(self) -> "pandas.DataFrame":
        """The channels as a DataFrame."""
        import pandas as pd

        return pd.DataFrame(self.channels())

    def analyze(
        self,
        *,
        cutoff_hz: Optional[float] = None,
        contact_area: float = 1.0e-4,
        print_area: float = 0.0191,
    ) -> Analysis:
        """Derived quantities (V_dr, V_T, S_x, mu_x, F_n), zero-phase low-pass
        copies with ``cutoff_hz`` [Hz], and the summary (``measure analyze``)."""
        return Analysis(self._inner.analyze(cutoff_hz, contact_area, print_area))

    def fit(
        self,
        *,
        cutoff_hz: Optional[float] = None,
        shifts: bool = False,
        out: Optional[PathLike] = None,
    ) -> dict:
        """Least-squares Magic Formula fit of mu_x(S_x), as ``measure fit``.

        Returns fit.json as a dict (``coefficients`` B, C, D, E, sh, sv,
        ``standard_errors``, ``rms``, ``points``, ``iterations``, ``shifts``)
        plus ``tir``, the complete MF 6.1 ``.tir`` file; with ``out``,
        writes ``out/fit.json`` and ``out/longitudinal.tir`` too.
        """
        return self._inner.fit(cutoff_hz, shifts, None if out is None else os.fspath(out))

    def __repr__(self) -> str:
        syn = ", SYNTHETIC" if self.synthetic else ""
        return f"<slushsim.Measurement {self.source}: {len(self)} samples{syn}>"


def synthetic_measurement(seed: int = 1) -> Measurement:
    """The synthetic reference drum test of ``slushsim measure synth`` (seeded)."""
    inner, _text = _slushsim.synthetic_measurement(seed)
    return Measurement(inner)


def synthetic_csv(seed: int = 1) -> str:
    """The CSV text ``slushsim measure synth --seed SEED`` writes."""
    return _slushsim.synthetic_measurement(seed)[1]


def fit_magic_formula(slip: Any, mu: Any, *, shifts: bool = False, fz_nominal: float = 4000.0) -> dict:
    """Fits the Magic Formula mu = D sin(C atan(B S - E (B S - atan(B S)))) to arrays.

    Returns the same dict as :meth:`Measurement.fit` (``tir`` at nominal load
    ``fz_nominal`` [N]).
    """
    s = np.ascontiguousarray(slip, dtype=np.float64).reshape(-1)
    m = np.ascontiguousarray(mu, dtype=np.float64).reshape(-1)
    return _slushsim.fit_magic_formula(s, m, shifts, fz_nominal)


__all__ = [
    "Analysis",
    "Measurement",
    "fit_magic_formula",
    "synthetic_csv",
    "synthetic_measurement",
]
