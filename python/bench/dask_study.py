"""Throughput of a study on a Dask LocalCluster against the local study.

    python python/bench/dask_study.py [N_BASE]

Runs the Sobol' study below (N_BASE base samples of 2 parameters, 4 runs
each; default 256 -> 1 024 runs of the 2 s reference run) on this machine's
threads (the default executor), then on a LocalCluster of 2 worker
processes of 1 thread each, at batch sizes 8, 32 and the default, and prints
runs/s and the overhead per run (wall time per run beyond the local study's).
The rows of every study are checked equal to the local ones.
"""

from __future__ import annotations

import sys
import tempfile
import time
from pathlib import Path

import slushsim


def plan(n: int) -> dict:
    return {
        "run": {"duration": 2.0, "output_interval": 0.01},
        "design": {"kind": "sobol", "n": n, "seed": 3},
        "analysis": {"bootstrap": 20},
        "parameter": [
            {"key": "drive.drum_speed", "from": 8.0, "to": 20.0},
            {"key": "friction.mu_v0", "distribution": "normal", "mean": 0.32, "sd": 0.03},
        ],
    }


def main() -> None:
    import distributed

    n = int(sys.argv[1]) if len(sys.argv) > 1 else 256
    p = plan(n)
    runs = 4 * n
    tmp = Path(tempfile.mkdtemp())
    t0 = time.perf_counter()
    local = slushsim.run_study(p, tmp / "local", threads=2, figures=False)
    t_local = time.perf_counter() - t0
    ref = local.to_pandas().drop(columns="wall_s")
    print(f"local, 2 threads:            {runs} runs in {t_local:6.2f} s = {runs / t_local:6.1f} runs/s")
    with distributed.LocalCluster(
        n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None
    ) as cluster, distributed.Client(cluster) as client:
        client.run(lambda: __import__("slushsim"))  # the workers import the package first
        for bs in (8, 32, None):
            out = tmp / f"dask{bs}"
            t0 = time.perf_counter()
            s = slushsim.run_study(p, out, executor=client, batch_size=bs, figures=False)
            t = time.perf_counter() - t0
            assert s.to_pandas().drop(columns="wall_s").equals(ref)
            over = (t - t_local) / runs * 1e3
            label = f"batch {bs}" if bs else "batch default"
            print(
                f"LocalCluster 2x1, {label:>13}: {runs} runs in {t:6.2f} s = {runs / t:6.1f} runs/s, "
                f"{over:+.3f} ms a run beyond the local study"
            )


if __name__ == "__main__":
    main()
