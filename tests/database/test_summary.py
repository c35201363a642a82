"""Reading a database back: the study's Table 3 from our data, statistics, loaders, NetCDF."""

from __future__ import annotations

import numpy as np
import pytest

import gearvib.database as gdb


@pytest.fixture(scope="module")
def table3_db(tmp_path_factory):
    out = tmp_path_factory.mktemp("t3") / "table3"
    summary = gdb.run(gdb.load_spec("reference-table3"), out, workers=2)
    assert summary["failed"] == 0
    return out


@pytest.mark.parametrize("fault", ["crack", "pitting"])
def test_every_table3_indicator_grows_with_severity(table3_db, fault):
    t = gdb.table3(table3_db)
    healthy = t.loc[("healthy", "-")]
    rows = t.loc[fault]
    assert list(rows.index) == (
        ["0.5 mm", "1.5 mm", "3 mm"] if fault == "crack" else ["5 %", "15 %", "30 %"]
    )
    rms = [0.0, *rows["rms_increase_pct"]]
    side = [healthy["sideband_db"], *rows["sideband_db"]]
    kurt = [healthy["kurtosis"], *rows["kurtosis"]]
    assert all(b > a for a, b in zip(rms, rms[1:], strict=False)), rms
    assert all(b > a for a, b in zip(side, side[1:], strict=False)), side
    assert all(b >= a - 1e-3 for a, b in zip(kurt, kurt[1:], strict=False)), kurt
    assert kurt[-1] > kurt[0] + 0.5
    # the study's values are shown beside ours (Table 3 of the reference study)
    study = rows["study_sideband_db"].tolist()
    assert study == ([-35.0, -28.0, -22.0] if fault == "crack" else [-40.0, -36.0, -31.0])


def test_table3_rms_increase_is_against_the_healthy_case(table3_db):
    ds = gdb.open(table3_db)
    rms = ds["acc_pinion_y.raw_rms"].values
    kinds = ds["fault_type"].values
    t = gdb.table3(table3_db)
    expect = 100 * (rms[kinds == "crack"][-1] / rms[kinds == "healthy"][0] - 1)
    assert t.loc[("crack", "3 mm"), "rms_increase_pct"] == pytest.approx(expect, rel=1e-9)


def test_summary_groups_by_fault_and_severity(table3_db):
    s = gdb.summary_table(table3_db)
    assert s["cases"].sum() == 7 and (s["failed"] == 0).all()
    assert list(s.index.get_level_values(0)) == ["healthy"] + ["crack"] * 3 + ["pitting"] * 3
    ds = gdb.open(table3_db)
    k = ds["acc_pinion_y.FM4"].values[ds["fault_type"].values == "pitting"]
    assert s.loc[("pitting", "15 %"), "FM4 mean"] == pytest.approx(k[1])


def test_a_loader_sees_every_case_with_its_label(table3_db):
    data = gdb.CaseDataset(table3_db)
    assert len(data) == 7 and data.classes == ["crack", "healthy", "pitting"]
    x, y = data[0]
    assert x.dtype == np.float32 and x.shape == (1, 51200)
    assert data.classes[y] == "healthy"
    assert data.classes[data[-1][1]] == "pitting"
    with pytest.raises(IndexError):
        data[7]
    sev = gdb.CaseDataset(table3_db, target="severity")
    assert sev[3][1] == pytest.approx(3e-3)
    assert len(data.labels) == 7


def test_export_to_netcdf_round_trips(table3_db, tmp_path):
    import xarray as xr

    path = tmp_path / "t3.nc"
    gdb.to_netcdf(table3_db, path)
    with xr.open_dataset(path, engine="h5netcdf") as back:
        ref = gdb.open(table3_db)
        np.testing.assert_array_equal(back["signals"].values, ref["signals"].values)
        assert list(back["fault_type"].values) == list(ref["fault_type"].values)
