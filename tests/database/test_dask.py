"""The same sweep on a Dask cluster (a LocalCluster on loopback, started here) as locally."""

from __future__ import annotations

import os
import platform
import subprocess
import sys

import numpy as np
import pytest

import gearvib.database as gdb
from gearvib.database import store

pytest.importorskip("distributed")


def test_a_dask_run_gives_the_local_dataset(small_db, small_spec, tmp_path):
    from distributed import LocalCluster

    with LocalCluster(
        n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None,
        host="127.0.0.1",
    ) as cluster:  # fmt: skip
        out = tmp_path / "dask"
        summary = gdb.run(small_spec, out, scheduler=cluster.scheduler_address)
        assert summary["ran"] == 4 and summary["failed"] == 0
        # the cluster's worker processes ran the cases, not this one (the records say which)
        pids = {r["pid"] for r in store.read_records(out)}
        assert pids and os.getpid() not in pids
    local, remote = gdb.open(small_db), gdb.open(out)
    np.testing.assert_array_equal(local["signals"].values, remote["signals"].values)
    a = store._table(small_db).drop(columns=["wall_time", "cpu_time", "pid"])
    b = store._table(out).drop(columns=["wall_time", "cpu_time", "pid"])
    assert a.equals(b)


@pytest.mark.skipif(platform.libc_ver()[0] != "glibc", reason="glibc's malloc settings")
def test_a_worker_started_with_a_fixed_trim_threshold_keeps_its_freed_arrays(tmp_path):
    """Dask's nanny starts workers with MALLOC_TRIM_THRESHOLD_=65536, which makes glibc map
    every array above 128 KiB anew: a second's signal (51200 values) then faults its pages in
    on every allocation. The first case a Dask worker runs gives it glibc's usual reuse back
    (here a process started with the variable that takes itself for a Dask worker)."""
    script = tmp_path / "faults.py"
    script.write_text(
        "import resource\n"
        "import numpy as np\n"
        "from gearvib.database import runner\n"
        "def faults():\n"
        "    f0 = resource.getrusage(resource.RUSAGE_SELF).ru_minflt\n"
        "    for _ in range(50):\n"
        "        a = np.ones(51200)\n"
        "        del a\n"
        "    return resource.getrusage(resource.RUSAGE_SELF).ru_minflt - f0\n"
        "faults()\n"
        "before = faults()\n"
        "runner._in_dask_worker = lambda: True\n"
        "runner._limit_this_process()\n"
        "faults()\n"
        "print(before, faults())\n"
    )
    env = {**os.environ, "MALLOC_TRIM_THRESHOLD_": "65536"}
    out = subprocess.run([sys.executable, str(script)], env=env, capture_output=True, text=True,
                         check=True)  # fmt: skip
    before, after = (int(v) for v in out.stdout.split())
    import resource

    pages = 51200 * 8 // resource.getpagesize()  # each allocation's pages, faulted in anew
    if before < 0.9 * 50 * pages:
        pytest.skip(f"this malloc does not map each array anew ({before} page faults)")
    assert after <= before / 50


def _run_on_a_deadly_cluster(spec, out, log, kill: int, **kw):
    """``gdb.run`` on a LocalCluster of 2 workers whose case ``kill`` ends its process (Dask
    gives up on a task at once); every case a worker starts is logged to ``log``. Returns the
    summary and the cases reported, in order."""
    import dask
    from distributed import Client, LocalCluster, WorkerPlugin

    class Deadly(WorkerPlugin):  # in every worker, those the nanny restarts too
        def setup(self, worker):
            from gearvib.database import runner

            real = runner._simulate_case

            def case_(spec_, spec_json, case):
                with open(log, "a") as f:
                    f.write(f"{case.index}\n")
                if case.index == kill:
                    os._exit(3)
                return real(spec_, spec_json, case)

            runner._simulate_case = case_

    ran = []
    with dask.config.set({"distributed.scheduler.allowed-failures": 0}):
        with LocalCluster(
            n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None,
            host="127.0.0.1",
        ) as cluster, Client(cluster) as client:  # fmt: skip
            client.register_plugin(Deadly())
            summary = gdb.run(spec, out, scheduler=cluster.scheduler_address,
                              progress=lambda r: ran.append(r["labels"]["case"]), **kw)  # fmt: skip
    return summary, ran


def _only_this_case_was_killed(out, ref, case: int) -> None:
    df = store._table(out)
    assert list(df.loc[df["status"] != "ok", "case"]) == [case]
    assert df.loc[df["case"] == case, "error"].iloc[0].startswith("KilledWorker")
    ok, good = gdb.open(out), gdb.open(ref)
    np.testing.assert_array_equal(ok["signals"].values, good["signals"].values[ok["case"].values])


def test_a_case_that_kills_its_dask_worker_is_recorded_and_the_others_run(
    sixteen, tmp_path, monkeypatch
):
    """On a cluster a task runs a few cases too. A case that kills its worker (every time;
    here Dask gives up on a task at once, and a task queued on the same worker fails with it)
    is committed as failed with Dask's KilledWorker once it fails alone; the cases its task had
    committed are kept, the others run again, and every case is reported once."""
    from gearvib.database import runner as run_module

    spec, ref = sixteen
    # four tasks of one case (two per worker thread), then 4..6: case 4 committed, 5 kills
    monkeypatch.setattr(run_module, "TASK_SECONDS", 1e9)
    monkeypatch.setattr(run_module, "MAX_CASES_PER_TASK", 3)
    log, out = tmp_path / "started.txt", tmp_path / "dask"
    summary, ran = _run_on_a_deadly_cluster(spec, out, log, kill=5)
    assert sorted(ran) == list(range(16)) and summary["ran"] == 16
    started = [int(v) for v in log.read_text().split()]
    assert started.count(4) == 1  # committed before its task's worker died: not run again
    assert summary["failed"] == 1
    _only_this_case_was_killed(out, ref, 5)


def test_a_retried_case_on_dask_is_not_taken_for_its_old_failed_record(
    sixteen, tmp_path, monkeypatch
):
    """``retry_failed`` on a cluster: cases 4-15 failed before; in the retry case 9 kills its
    worker in the task 8..9. Case 8's new commit is kept, and case 9's old record is not taken
    for its result: it is committed as killed."""
    from gearvib.database import runner as run_module

    spec, ref = sixteen
    out = tmp_path / "retried"
    real = run_module._simulate_case

    def transient(spec_, spec_json, case):
        if case.index >= 4:
            raise RuntimeError("transient")
        return real(spec_, spec_json, case)

    with monkeypatch.context() as m:
        m.setattr(run_module, "_simulate_case", transient)
        assert gdb.run(spec, out, workers=1)["failed"] == 12
    # the retried cases 4..15: four tasks of one case, then 8..9 (8 left for 2 worker threads)
    monkeypatch.setattr(run_module, "TASK_SECONDS", 1e9)
    monkeypatch.setattr(run_module, "MAX_CASES_PER_TASK", 3)
    log = tmp_path / "started.txt"
    summary, ran = _run_on_a_deadly_cluster(spec, out, log, kill=9, retry_failed=True)
    assert sorted(ran) == list(range(4, 16)) and summary["ran"] == 12
    started = [int(v) for v in log.read_text().split()]
    assert started.count(8) == 1 and started.count(9) >= 2  # in its task, then alone
    assert summary["failed"] == 1
    _only_this_case_was_killed(out, ref, 9)
