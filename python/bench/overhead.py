"""Python call overhead against the Rust solve, and two threads against one.

    python python/bench/overhead.py            # after `pip install ./python`

For the reference run (docs/model.md §11, rodas4, 14 s) it times
`slushsim.run()` from Python and compares it with the library call behind it
(`result.library_wall_s` and `result.library_cpu_s`, timed inside Rust:
model build, solve, sampling, claims, summary). Overhead = Python time -
library time: the scenario copy, argument conversion, releasing and
re-taking the GIL, wrapping the result. The CPU-time columns (this thread's
CPU clock on both sides) are the ones to read on a loaded machine: waiting
for a core inflates wall times, not CPU times.
"""

from __future__ import annotations

import argparse
import statistics
import threading
import time

import slushsim


def time_runs(sc: slushsim.Scenario, repeat: int, columns: bool = False) -> dict:
    """Median wall and CPU times of `repeat` runs [s]; overhead = Python - library."""
    wall, cpu, lib_wall, lib_cpu, solve = [], [], [], [], []
    for _ in range(repeat):
        c0, t0 = time.thread_time(), time.perf_counter()
        r = slushsim.run(sc)
        if columns:
            r.to_numpy()
        wall.append(time.perf_counter() - t0)
        cpu.append(time.thread_time() - c0)
        lib_wall.append(r.library_wall_s)
        lib_cpu.append(r.library_cpu_s)
        solve.append(r.solve_wall_s)
    med = statistics.median
    return {
        "samples": len(r),
        "wall": med(wall),
        "lib_wall": med(lib_wall),
        "solve": med(solve),
        "over_wall": med([w - lw for w, lw in zip(wall, lib_wall)]),
        "lib_cpu": med(lib_cpu),
        "over_cpu": med([c - lc for c, lc in zip(cpu, lib_cpu)]),
    }


def threads(sc: slushsim.Scenario, runs: int, n_threads: int) -> float:
    def work(k: int) -> None:
        for _ in range(k):
            slushsim.run(sc)

    per = [runs // n_threads + (1 if i < runs % n_threads else 0) for i in range(n_threads)]
    ts = [threading.Thread(target=work, args=(k,)) for k in per]
    t0 = time.perf_counter()
    for t in ts:
        t.start()
    for t in ts:
        t.join()
    return time.perf_counter() - t0


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=50)
    ap.add_argument("--batch", type=int, default=16, help="runs in the threads comparison")
    a = ap.parse_args()

    sc = slushsim.reference_scenario()
    sc.validate()
    slushsim.run(sc, output_interval=0.1)  # warm up
    print(
        "| run | samples | library call (wall) | Python call (wall) | overhead (wall) "
        "| library call (CPU) | overhead (CPU) | overhead / library call (CPU) |"
    )
    print("|---|---|---|---|---|---|---|---|")
    for label, interval, cols in [
        ("reference, 0.1 s output", 0.1, False),
        ("reference, 1 ms output", 1e-3, False),
        ("reference, 1 ms output, then every column to NumPy", 1e-3, True),
    ]:
        s = sc.copy()
        s["run.output_interval"] = interval
        m = time_runs(s, a.repeat, cols)
        print(
            f"| {label} | {m['samples']} | {m['lib_wall'] * 1e3:.3f} ms | {m['wall'] * 1e3:.3f} ms "
            f"| {m['over_wall'] * 1e6:.1f} µs | {m['lib_cpu'] * 1e3:.3f} ms "
            f"| {m['over_cpu'] * 1e6:.1f} µs | {100 * m['over_cpu'] / m['lib_cpu']:.2f} % |"
        )
    s = sc.copy()
    s["run.output_interval"] = 0.1
    one = threads(s, a.batch, 1)
    two = threads(s, a.batch, 2)
    print()
    print(
        f"{a.batch} reference runs (0.1 s output): 1 thread {one:.3f} s, "
        f"2 threads {two:.3f} s, speed-up {one / two:.2f}x"
    )


if __name__ == "__main__":
    main()
