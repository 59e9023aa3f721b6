"""Studies on executors: a Dask LocalCluster of two worker processes (one of
them killed, its OS process, in the middle), concurrent.futures pools, the
study directory's lock, and Ctrl-C (a real SIGINT) on the local and the
distributed path. Every study must give the rows of the local study."""

from __future__ import annotations

import os
import pickle
import signal
import subprocess
import threading
import time
from concurrent.futures import ProcessPoolExecutor, ThreadPoolExecutor
from pathlib import Path

import pytest

import slushsim

if os.environ.get("CI"):
    import distributed  # CI installs dask[distributed]: never skipped there
else:
    distributed = pytest.importorskip("distributed")

# 64 base samples of 2 parameters: 256 runs of 0.5 s, a few seconds in all
PLAN = {
    "run": {"duration": 0.5, "output_interval": 0.05},
    "design": {"kind": "sobol", "n": 64, "seed": 3},
    "analysis": {"bootstrap": 20},
    "parameter": [
        {"key": "drive.drum_speed", "from": 8.0, "to": 20.0},
        {"key": "friction.mu_v0", "distribution": "normal", "mean": 0.32, "sd": 0.03},
    ],
}
POINTS = 256


def rows(path: Path) -> int:
    try:
        return max(0, len(path.read_text().splitlines()) - 1)
    except FileNotFoundError:
        return 0


def frame(study: slushsim.Study):
    """runs.csv without the one measured column."""
    return study.to_pandas().drop(columns="wall_s")


@pytest.fixture(scope="module")
def local(tmp_path_factory) -> slushsim.Study:
    return slushsim.run_study(PLAN, tmp_path_factory.mktemp("local") / "s", figures=False)


def when_rows(path: Path, n: int, action, timeout: float = 120.0) -> threading.Thread:
    """Runs `action(rows)` on a thread once `path` holds `n` rows."""

    def watch() -> None:
        t0 = time.monotonic()
        while rows(path) < n:
            if time.monotonic() - t0 > timeout:
                return
            time.sleep(0.002)
        action(rows(path))

    th = threading.Thread(target=watch, daemon=True)
    th.start()
    return th


def test_a_dask_study_with_a_worker_killed_in_the_middle_gives_the_rows_of_the_local_study(
    tmp_path, local
):
    out = tmp_path / "dask"
    with distributed.LocalCluster(
        n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None
    ) as cluster, distributed.Client(cluster) as client:
        pids = client.run(os.getpid)
        assert len(pids) == 2 and os.getpid() not in pids.values()
        victim = sorted(pids.values())[0]
        killed: dict = {}

        def kill(n: int) -> None:
            killed["rows"] = n
            os.kill(victim, signal.SIGKILL)  # the worker's OS process
            killed["at"] = time.monotonic()

        watcher = when_rows(out / "runs.csv", POINTS // 4, kill)
        s = slushsim.run_study(PLAN, out, executor=client, batch_size=8, figures=False)
        watcher.join()
        assert "rows" in killed, "the worker was never killed"
        assert killed["rows"] < POINTS, killed
        with pytest.raises(ProcessLookupError):
            os.kill(victim, 0)
    # every point once, each the row of the local study
    df = frame(s)
    assert list(df["index"]) == list(range(POINTS))
    assert (df["status"] == "ok").all()
    assert df.equals(frame(local))
    assert s.info["ok"] == POINTS
    assert s.sensitivity == local.sensitivity
    assert not (out / "runs.csv.lock").exists()


def test_an_interrupted_dask_study_says_what_it_kept_and_resumes_without_loss_or_repeat(
    tmp_path, local
):
    out = tmp_path / "dask"
    with distributed.LocalCluster(
        n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None
    ) as cluster, distributed.Client(cluster) as client:
        watcher = when_rows(
            out / "runs.csv", POINTS // 3, lambda n: os.kill(os.getpid(), signal.SIGINT)
        )
        with pytest.raises(KeyboardInterrupt) as e:
            slushsim.run_study(PLAN, out, executor=client, batch_size=8, figures=False)
        watcher.join()
        kept = rows(out / "runs.csv")
        assert 0 < kept < POINTS
        msg = str(e.value)
        assert f"interrupted: {kept} of {POINTS} design points are done and kept in" in msg, msg
        assert "call run_study with the same plan and out" in msg, msg
        assert not (out / "runs.csv.lock").exists(), "the lock is released"
        s = slushsim.run_study(PLAN, out, executor=client, figures=False)
    assert list(frame(s)["index"]) == list(range(POINTS))
    assert frame(s).equals(frame(local))


@pytest.mark.parametrize("pool", [ThreadPoolExecutor, ProcessPoolExecutor])
def test_a_study_on_a_concurrent_futures_pool_gives_the_rows_of_the_local_study(
    tmp_path, local, pool
):
    with pool(max_workers=2) as ex:
        s = slushsim.run_study(PLAN, tmp_path / "s", executor=ex, figures=False)
    assert frame(s).equals(frame(local))


def test_the_batch_function_pickles_by_name_and_runs_the_rows_of_the_plan(tmp_path, local):
    f = pickle.loads(pickle.dumps(slushsim.run_batch))
    assert f is slushsim.run_batch
    plan_json = (Path(local.dir) / "plan.json").read_text()
    got = f("k", plan_json, str(tmp_path), [5, 0])
    assert [g[0] for g in got] == [5, 0] and all(g[2] for g in got)
    lines = (Path(local.dir) / "runs.csv").read_text().splitlines()
    for i, line, _ in got:
        # every field but wall_s (the last metric before status, error)
        want = lines[1 + i].split(",")
        have = line.rstrip("\n").split(",")
        w = lines[0].split(",").index("wall_s")
        assert have[:w] + have[w + 1 :] == want[:w] + want[w + 1 :]
    with pytest.raises(ValueError, match="design point 999 is not in this plan of 256 points"):
        f("k", plan_json, str(tmp_path), [999])


def test_a_second_writer_is_refused_with_the_holder_named(tmp_path, slushsim_cli):
    out = tmp_path / "s"
    w = slushsim._slushsim.open_study(PLAN, "(dict)", ".", str(out))
    try:
        with pytest.raises(slushsim.RunError) as e:
            slushsim.run_study(PLAN, out, figures=False)
        msg = str(e.value)
        assert "runs.csv is being written by another process" in msg, msg
        assert f"pid {os.getpid()} on host " in msg and "started 20" in msg, msg
        # the command line respects the same lock
        plan = tmp_path / "plan.toml"
        plan.write_text(
            '[run]\nduration = 0.5\noutput_interval = 0.05\n[design]\nkind = "sobol"\nn = 64\n'
            'seed = 3\n[analysis]\nbootstrap = 20\n[[parameter]]\nkey = "drive.drum_speed"\n'
            'from = 8.0\nto = 20.0\n[[parameter]]\nkey = "friction.mu_v0"\n'
            'distribution = "normal"\nmean = 0.32\nsd = 0.03\n'
        )
        err = slushsim_cli.error("study", plan, "--out", out, "--no-figures")
        assert f"pid {os.getpid()} on host " in err, err
    finally:
        w.close()
    assert not (out / "runs.csv.lock").exists()
    assert len(slushsim.run_study(PLAN, out, figures=False)) == POINTS


def test_a_stale_lock_of_a_killed_process_is_recovered(tmp_path, local):
    out = tmp_path / "s"
    # a Python process that takes the lock and is then killed (SIGKILL)
    code = (
        "import slushsim, sys, time\n"
        f"w = slushsim._slushsim.open_study({PLAN!r}, '(dict)', '.', sys.argv[1])\n"
        "print('locked', flush=True)\n"
        "time.sleep(60)\n"
    )
    p = subprocess.Popen(
        [os.sys.executable, "-c", code, str(out)], stdout=subprocess.PIPE, text=True
    )
    assert p.stdout.readline().strip() == "locked"
    p.kill()
    p.wait()
    assert f'"pid":{p.pid}' in (out / "runs.csv.lock").read_text()
    w = slushsim._slushsim.open_study(PLAN, "(dict)", ".", str(out))
    try:
        assert w.recovered_lock().startswith(f"pid {p.pid} on host ")
    finally:
        w.close()
    s = slushsim.run_study(PLAN, out, figures=False)
    assert frame(s).equals(frame(local))


def test_ctrl_c_stops_a_local_study_with_what_was_kept(tmp_path, local):
    out = tmp_path / "s"
    watcher = when_rows(out / "runs.csv", 20, lambda n: os.kill(os.getpid(), signal.SIGINT))
    with pytest.raises(KeyboardInterrupt) as e:
        slushsim.run_study(PLAN, out, threads=1, figures=False)
    watcher.join()
    kept = rows(out / "runs.csv")
    assert 20 <= kept < POINTS
    assert f"interrupted: {kept} of {POINTS} design points are done and kept in" in str(e.value)
    s = slushsim.run_study(PLAN, out, figures=False)
    assert frame(s).equals(frame(local))


def test_a_bad_executor_or_batch_size_is_named(tmp_path):
    with pytest.raises(TypeError, match="expected a concurrent.futures.Executor"):
        slushsim.run_study(PLAN, tmp_path / "a", executor=object())
    with ThreadPoolExecutor(1) as ex, pytest.raises(ValueError, match="batch_size = 0"):
        slushsim.run_study(PLAN, tmp_path / "b", executor=ex, batch_size=0)
