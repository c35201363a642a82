"""``simulate_batch`` (:mod:`gearvib.dynamics.batch`): parallel runs, resumable output, case keys."""

from __future__ import annotations

import numpy as np
import pytest
import xarray as xr

from gearvib.dynamics import (
    case_key,
    simulate,
    simulate_batch,
)
from gearvib.errors import ParameterError


def test_batch_equals_single_runs(pair, healthy, cracked):
    cases = [
        {"mesh": healthy, "torque": 10.0},
        {"mesh": cracked, "torque": 30.0},
        {"mesh": healthy, "speed_rpm": 1200.0},
    ]
    out = simulate_batch(cases, pair=pair, duration=0.05, workers=2)
    assert len(out) == 3
    for c, r in zip(cases, out, strict=True):
        single = simulate(pair, duration=0.05, **c)
        assert np.array_equal(single.dte, r.dte)


def test_batch_writes_each_case_and_resumes(tmp_path, pair):
    """A batch with ``out`` writes every finished case at once and skips it on a rerun."""
    cases = [{"speed_rpm": rpm} for rpm in (1500.0, 1800.0, 2100.0)]
    paths = simulate_batch(cases, out=tmp_path, pair=pair, duration=0.05, workers=2)
    assert [p.name for p in paths] == ["case-00000.nc", "case-00001.nc", "case-00002.nc"]
    assert not list(tmp_path.glob(".*.part"))
    with xr.open_dataset(paths[1]) as ds:
        assert ds.attrs["case"] == 1 and ds.sizes["time"] > 0
    stamp = paths[0].stat().st_mtime_ns
    paths[2].unlink()  # as if the batch had been stopped before the last case
    again = simulate_batch(cases, out=tmp_path, pair=pair, duration=0.05, workers=2)
    assert again == paths and paths[2].exists()
    assert paths[0].stat().st_mtime_ns == stamp  # finished cases are not recomputed
    # another batch into the same folder is refused, not answered with the old files
    other = [{"speed_rpm": rpm, "torque": 99.0} for rpm in (1500.0, 1800.0, 2100.0)]
    with pytest.raises(ParameterError, match="case-00000.nc there holds case 0 with other"):
        simulate_batch(other, out=tmp_path, pair=pair, duration=0.05, workers=1)
    with pytest.raises(ParameterError, match="other parameters"):
        simulate_batch(cases, out=tmp_path, pair=pair, duration=0.06, workers=2)


def test_case_key_follows_every_input(pair, healthy, cracked):
    base = {"pair": pair, "mesh": healthy, "speed_rpm": 1800.0}
    assert case_key(base) == case_key(dict(base))
    assert case_key(base) != case_key({**base, "speed_rpm": 1801.0})
    assert case_key(base) != case_key({**base, "mesh": cracked})
    assert case_key(base) != case_key({**base, "friction": 0.0})
