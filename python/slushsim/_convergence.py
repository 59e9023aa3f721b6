"""The convergence study over the layer count N, as ``slushsim convergence``
(docs/model.md §15)."""

from __future__ import annotations

import io
import os
from collections.abc import Sequence
from typing import TYPE_CHECKING, Any, Optional, Union

import numpy as np

from . import _html, _slushsim
from ._scenario import Scenario

if TYPE_CHECKING:  # pragma: no cover
    import pandas

PathLike = Union[str, "os.PathLike[str]"]


class Convergence:
    """A convergence study: each metric at every layer count, its observed
    order, the Richardson estimate N -> inf and the error of the scenario's
    own N.

    ``c.result`` is convergence.json as a dict; ``c.to_pandas()``
    convergence.csv; ``c.converges`` and ``c.verdict`` the study's verdict;
    ``c.layers`` the layer counts; ``c.values(metric)`` one metric's values.
    """

    def __init__(self, inner: Any) -> None:
        self._inner = inner
        self._r = inner.result

    @property
    def result(self) -> dict:
        """convergence.json as a dict."""
        return self._inner.result

    @property
    def layers(self) -> list:
        """The layer counts N run."""
        return [lv["layers"] for lv in self._r["levels"]]

    @property
    def metrics(self) -> list:
        """The metrics followed (names as in convergence.csv)."""
        return [m["metric"] for m in self._r["metrics"]]

    def values(self, metric: str) -> np.ndarray:
        """One metric at every layer count (float64)."""
        for m in self._r["metrics"]:
            if m["metric"] == metric:
                return np.array(m["values"], dtype=float)
        raise KeyError(f"no metric `{metric}` (metrics: {', '.join(self.metrics)})")

    @property
    def converges(self) -> bool:
        """Whether every metric converges."""
        return bool(self._r["converges"])

    @property
    def verdict(self) -> str:
        """The study's verdict, as ``slushsim convergence`` prints it."""
        return self._r["verdict"]

    def to_csv(self) -> str:
        """convergence.csv's text (the bytes ``slushsim convergence`` writes)."""
        return self._inner.to_csv()

    def to_pandas(self) -> "pandas.DataFrame":
        """convergence.csv as a DataFrame."""
        import pandas as pd

        return pd.read_csv(io.StringIO(self.to_csv()))

    def figures(self) -> list:
        """The figures as (name, title, PNG bytes)."""
        return self._inner.figures()

    def save(self, dir: PathLike, *, figures: bool = True) -> int:
        """Writes convergence.json, convergence.csv and figures/ into ``dir``,
        as ``slushsim convergence --out dir``; returns how many figures."""
        return self._inner.save(os.fspath(dir), figures)

    def _repr_html_(self) -> str:
        rows = [("layer counts N", ", ".join(map(str, self.layers)))]
        for m in self._r["metrics"]:
            order = "-" if m["order"] is None else f"{m['order']:.2f}"
            rows.append((f"{m['metric']} [{m['unit']}]", f"order {order}, N->inf {m['richardson']}"))
        rows.append(("verdict", self.verdict))
        figs = self.figures()
        return _html.page(
            "slushsim convergence study", rows, figs[0][2] if figs else None, figs[0][1] if figs else ""
        )

    def __repr__(self) -> str:
        return f"<slushsim.Convergence N = {self.layers}: {'converges' if self.converges else 'does not converge'}>"


def convergence(
    scenario: Optional[Scenario] = None,
    *,
    layers: Sequence[int] = (9, 18, 36, 72, 144),
) -> Convergence:
    """Runs a scenario (default: the reference) at each layer count of
    ``layers`` (strictly increasing; the observed order needs three levels
    in a constant ratio) and reports how its results converge, as
    ``slushsim convergence --layers ...``. The runs go in parallel with the
    GIL released. Raises :class:`ScenarioError` for a bad layer list or
    scenario, :class:`RunError` when a run fails.
    """
    from ._run import reference_or_copy

    sc = reference_or_copy(scenario)
    return Convergence(_slushsim.convergence_study(sc._inner, sc.name, [int(n) for n in layers]))


__all__ = ["Convergence", "convergence"]
