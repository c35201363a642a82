"""The same sweep on a Dask cluster (a LocalCluster on loopback, started here) as locally."""

from __future__ import annotations

import os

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
