"""The same sweep on a Dask cluster (a LocalCluster on loopback, started here) as locally."""

from __future__ import annotations

import os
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


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="glibc's malloc settings")
def test_a_worker_started_with_a_fixed_trim_threshold_keeps_its_freed_arrays(tmp_path):
    """Dask's nanny starts workers with MALLOC_TRIM_THRESHOLD_=65536, which makes glibc map
    every array above 128 KiB anew: a second's signal (51200 values) then faults its pages in
    on every allocation. The first case a worker runs gives it glibc's usual reuse back."""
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
    assert before >= 0.9 * 50 * pages
    assert after <= before / 50
