"""Studies (parameter sweeps, Sobol' sensitivity), as ``slushsim study``."""

from __future__ import annotations

import os
from collections.abc import Mapping, Sequence
from typing import TYPE_CHECKING, Any, Optional, Union

import numpy as np

from . import _html, _slushsim
from ._warnings import StudyWarning, emit
from ._scenario import _is_path
from ._slushsim import RunError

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
        # study.json's warnings, raised as StudyWarning when the result is
        # made (or loaded) and kept
        self._warnings = emit(StudyWarning, inner.info.get("warnings", []), stacklevel=4)

    @property
    def warnings(self) -> list:
        """The study's warnings (study.json's ``warnings``) as
        :class:`StudyWarning` objects; each was also raised when the study
        was made or loaded."""
        return list(self._warnings)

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

    def _repr_html_(self) -> str:
        i = self.info
        mean = i["run_wall_mean_s"]
        rows = [
            ("design", f"{i['design']}, {i['points']} points"),
            ("parameters", ", ".join(i["parameters"])),
            ("ok / failed", f"{i['ok']} / {i['failed']}"),
            ("wall time [s]", i["wall_s"]),
            # null in study.json when no run finished
            ("mean run wall time [s]", "no run finished" if mean is None else mean),
        ]
        fig = os.path.join(self.dir, "figures")
        png = None
        if os.path.isdir(fig):
            names = sorted(n for n in os.listdir(fig) if n.endswith(".png"))
            # the peak force coefficient's indices (Sobol'), else its scatter
            prefer = ["sobol_peak_force_coefficient.png", "scatter_peak_force_coefficient.png"]
            main = [n for n in prefer if n in names] or names
            if main:
                with open(os.path.join(fig, main[0]), "rb") as f:
                    png = f.read()
        fails = [f"run {f['index']} {f['status']}: {f['error']}" for f in i["failures"][:5]]
        return _html.page(f"slushsim study {self.dir}", rows, png, "", fails)

    def __repr__(self) -> str:
        i = self.info
        return f"<slushsim.Study {self.dir}: {i['points']} points, {i['ok']} ok, {i['failed']} failed>"


def _plan_source(plan: Union[Mapping[str, Any], PathLike]) -> tuple:
    """(name in messages, base directory of relative paths, text or dict)."""
    if isinstance(plan, Mapping):
        return "(dict)", ".", dict(plan)
    if _is_path(plan):
        path = os.fspath(plan)
        with open(path, encoding="utf-8") as f:
            body = f.read()
        return path, os.path.dirname(path) or ".", body
    return "(text)", ".", plan


def run_study(
    plan: Union[Mapping[str, Any], PathLike],
    out: PathLike = "study",
    *,
    threads: Optional[int] = None,
    figures: bool = True,
    executor: Any = None,
    batch_size: Optional[int] = None,
) -> Study:
    """Runs a study as ``slushsim study PLAN --out OUT`` and returns it.

    ``plan`` is a study file (a path), its TOML text, or a dict of its
    tables (``slushsim study template`` prints a commented example).

    Where the runs go:

    - ``executor=None`` (default): on this machine's cores (``threads``,
      default one per core), the GIL released.
    - any :class:`concurrent.futures.Executor` (a ``ProcessPoolExecutor``,
      ``ThreadPoolExecutor``, a Dask ``client.get_executor()``), or a Dask
      ``distributed.Client`` itself: the design points are sent in batches
      of ``batch_size`` (default: about four batches per worker, at most 64
      points) to :func:`run_batch`, which a worker process runs through the
      library; each batch's rows are appended to ``OUT/runs.csv`` the
      moment it comes back, by this process alone (the study directory's
      lock). A batch whose worker died is sent again (Dask does this
      itself); a point that comes back twice is written once.

    The rows do not depend on where they ran (only ``wall_s`` is measured).
    An interrupted study (Ctrl-C: KeyboardInterrupt, whose message says how
    many points are kept) resumes from ``OUT/runs.csv`` when called again
    with the same plan and ``out``. A second writer of the same directory
    (another process, or another call still open here) is refused with a
    :class:`RunError` naming the holder (host, pid, start time).
    """
    source, base, body = _plan_source(plan)
    out = os.fspath(out)
    if executor is None:
        return Study(_slushsim.run_study(body, source, base, out, threads, figures))
    return _run_on_executor(body, source, base, out, executor, batch_size, figures)


#: Plans parsed in this (worker) process, by key: a worker runs many
#: batches of one study and parses its plan once.
_PLANS: dict = {}


def run_batch(key: str, plan_json: str, out: str, indices: Sequence[int]) -> list:
    """Runs design points ``indices`` of a study plan (plan.json's text,
    cached in this process under ``key``) and returns their rows as
    ``(index, line, ok)``. The function an executor's workers run: it is
    importable (``slushsim.run_batch``), so it pickles by name, and the
    worker process only needs slushsim installed.
    """
    p = _PLANS.get(key)
    if p is None:
        if len(_PLANS) > 8:
            _PLANS.clear()
        p = _PLANS[key] = _slushsim._Plan.from_json(plan_json)
    return p.run_points(out, list(indices))


def _as_executor(executor: Any) -> Any:
    """A Dask Client's concurrent.futures view; any other executor as given."""
    if not hasattr(executor, "submit") or type(executor).__name__ == "Client":
        get = getattr(executor, "get_executor", None)
        if get is None:
            raise TypeError(
                f"executor={executor!r}: expected a concurrent.futures.Executor "
                "or a dask.distributed.Client"
            )
        return get()
    return executor


def _workers(executor: Any, dask_client: Any) -> int:
    """How many tasks the executor runs at once (a guess where it cannot say)."""
    if dask_client is not None:
        try:
            ws = dask_client.scheduler_info()["workers"].values()
            return max(1, sum(int(w.get("nthreads", 1)) for w in ws))
        except Exception:  # pragma: no cover - an old or odd Dask
            return 4
    n = getattr(executor, "_max_workers", None)
    return int(n) if isinstance(n, int) and n > 0 else os.cpu_count() or 4


def _run_on_executor(body, source, base, out, executor, batch_size, figures) -> Study:
    import concurrent.futures as cf
    import hashlib

    dask_client = executor if type(executor).__name__ == "Client" else None
    ex = _as_executor(executor)
    if batch_size is not None and batch_size < 1:
        raise ValueError(f"batch_size = {batch_size}: needs at least 1 point a batch")
    w = _slushsim.open_study(body, source, base, out)
    try:
        todo = w.todo()
        plan_json = w.plan_json()
        key = hashlib.sha256(plan_json.encode()).hexdigest()[:16]
        workers = _workers(ex, dask_client)
        if batch_size is None:
            batch_size = max(1, min(64, -(-len(todo) // (4 * workers))))
        batches = [todo[i : i + batch_size] for i in range(0, len(todo), batch_size)]
        pending: dict = {}
        tries: dict = {}
        queue = list(reversed(batches))
        in_flight = max(4, 4 * workers)
        # Dask: the plan goes to every worker once, not with every batch
        plan_arg: Any = plan_json
        if dask_client is not None and batches:
            plan_arg = dask_client.scatter(plan_json, broadcast=True, hash=False)

        def submit(batch: list) -> None:
            f = ex.submit(run_batch, key, plan_arg, out, batch)
            pending[f] = batch

        try:
            while queue or pending:
                while queue and len(pending) < in_flight:
                    submit(queue.pop())
                done, _ = cf.wait(list(pending), timeout=0.5, return_when=cf.FIRST_COMPLETED)
                for f in done:
                    batch = pending.pop(f)
                    try:
                        rows = f.result()
                    except Exception as e:
                        # a lost worker or a broken pool: the batch again,
                        # three times at most
                        n = tries[batch[0]] = tries.get(batch[0], 0) + 1
                        if n > 3:
                            raise RunError(
                                f"study {source}: the batch of points {batch[0]}..{batch[-1]} "
                                f"failed {n} times on the executor ({type(e).__name__}: {e}); "
                                f"{w.done()} of {w.points()} points are kept in "
                                f"{os.path.join(out, 'runs.csv')}; run the study again to resume"
                            ) from e
                        queue.append(batch)
                        continue
                    w.record(rows)
        except KeyboardInterrupt:
            for f in pending:
                f.cancel()
            raise KeyboardInterrupt(w.interrupted_message()) from None
        return Study(w.complete(figures))
    finally:
        w.close()


#: ``slushsim.study(...)`` is :func:`run_study`.
study = run_study


def load_study(dir: PathLike) -> Study:
    """Reads a finished study directory."""
    return Study(_slushsim.load_study(os.fspath(dir)))


def study_template() -> str:
    """The commented example study file ``slushsim study template`` prints."""
    return _slushsim.STUDY_TEMPLATE


__all__ = ["Study", "load_study", "run_batch", "run_study", "study", "study_template"]
