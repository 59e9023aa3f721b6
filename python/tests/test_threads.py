"""The solve releases the GIL: runs in two threads overlap in time."""

from __future__ import annotations

import threading
import time

import slushsim


def test_two_threads_solve_at_the_same_time():
    # dopri5 is held to ~1e-7 s steps by the stiff contact: ~0.1 s of model
    # time is ~0.5 s of solving, long enough to overlap on a loaded machine.
    sc = slushsim.reference_scenario()
    sc["run.duration"] = 0.05
    sc["solver.method"] = "dopri5"
    results: dict[str, list] = {"a": [], "b": []}
    barrier = threading.Barrier(2)

    def work(name: str) -> None:
        barrier.wait()
        for _ in range(2):
            results[name].append(slushsim.run(sc).wall_interval)

    threads = [threading.Thread(target=work, args=(n,)) for n in results]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    # Each interval is measured inside the library call, with the GIL
    # released; if the call held the GIL, no two could overlap at all.
    overlaps = [
        (a, b)
        for a in results["a"]
        for b in results["b"]
        if a[0] < b[1] and b[0] < a[1]
    ]
    assert overlaps, results


def test_python_runs_while_a_solve_is_under_way():
    sc = slushsim.reference_scenario()
    sc["run.duration"] = 0.05
    sc["solver.method"] = "dopri5"
    out = {}
    worker = threading.Thread(target=lambda: out.setdefault("r", slushsim.run(sc)))
    ticks = []
    worker.start()
    while worker.is_alive():
        ticks.append(time.time())
        time.sleep(0.001)
    worker.join()
    start, end = out["r"].wall_interval
    assert end - start > 0.05
    # the main thread ran Python in the middle of the solve
    middle = [t for t in ticks if start + 0.25 * (end - start) < t < end - 0.25 * (end - start)]
    assert middle, (start, end, len(ticks))
