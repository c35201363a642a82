"""Each reader round-trips a small file written by the test; clear errors on what is missing."""

from __future__ import annotations

import gzip

import numpy as np
import pytest

import gearvib as gv
from gearvib.io import DataFileError

FS = 2048.0


@pytest.fixture
def data() -> np.ndarray:
    rng = np.random.default_rng(1)
    return rng.normal(size=(512, 3))


def test_signal_layout_and_xarray(data):
    s = gv.Signal(data, FS, ("a", "b", "c"), ("g", "g", "m/s^2"))
    assert s.n_samples == 512 and s.n_channels == 3
    assert s.duration == pytest.approx(512 / FS)
    np.testing.assert_array_equal(s.channel("b"), data[:, 1])
    np.testing.assert_array_equal(s.channel(2), data[:, 2])
    da = s.to_xarray()
    assert da.dims == ("time", "channel")
    assert da.attrs["fs"] == FS
    assert list(da["unit"].values) == ["g", "g", "m/s^2"]
    np.testing.assert_allclose(da.sel(channel="c").values, data[:, 2])
    with pytest.raises(gv.ParameterError, match="channel"):
        s.channel("zz")
    with pytest.raises(gv.ParameterError, match="fs"):
        gv.Signal(data, -1.0)


@pytest.mark.parametrize("name", ["sig.csv", "sig.csv.gz"])
def test_csv_roundtrip(tmp_path, data, name):
    s = gv.Signal(data, FS, ("a1", "a2", "a3"), ("g", "", "g"))
    p = gv.io.write_csv(tmp_path / name, s)
    r = gv.read_signal(p)
    assert r.fs == FS
    assert r.channels == ("a1", "a2", "a3")
    assert r.units == ("g", "", "g")
    np.testing.assert_allclose(r.data, data, rtol=1e-8, atol=1e-12)
    assert gv.read_signal(p, channels="a2").channels == ("a2",)


def test_csv_time_column_gives_fs(tmp_path, data):
    t = np.arange(data.shape[0]) / 1000.0
    p = tmp_path / "t.csv"
    np.savetxt(p, np.column_stack([t, data[:, 0]]), delimiter=",", header="time,acc", comments="")
    r = gv.io.read_csv(p)
    assert r.fs == pytest.approx(1000.0)
    assert r.channels == ("acc",)


def test_csv_without_rate_needs_fs(tmp_path, data):
    p = tmp_path / "norate.csv.gz"
    with gzip.open(p, "wt") as fh:
        fh.write("a1,a2,a3\n")
        np.savetxt(fh, data, delimiter=",")
    with pytest.raises(DataFileError, match="no sampling rate"):
        gv.read_signal(p)
    r = gv.read_signal(p, fs=FS, channels=["a3", "a1"])
    assert r.channels == ("a3", "a1")
    np.testing.assert_allclose(r.data[:, 0], data[:, 2])
    with pytest.raises(gv.ParameterError, match="a9"):
        gv.read_signal(p, fs=FS, channels="a9")


def test_corrupt_files(tmp_path):
    bad = tmp_path / "bad.csv.gz"
    bad.write_bytes(b"\x1f\x8b\x08\x00garbage-not-gzip")
    with pytest.raises(DataFileError):
        gv.read_signal(bad, fs=FS)
    for name in ("bad.mat", "bad.wav", "bad.tdms", "bad.uff"):
        p = tmp_path / name
        p.write_bytes(b"this is not a data file at all" * 10)
        with pytest.raises(DataFileError):
            gv.read_signal(p, fs=FS)
    # a MAT v5 header followed by garbage, and random bytes: scipy raises MatReadError or
    # IndexError there, not ValueError
    trunc = tmp_path / "trunc.mat"
    trunc.write_bytes(b"MATLAB 5.0 MAT-file".ljust(116) + bytes(8) + b"\x00\x01IM" + bytes(4))
    rand = tmp_path / "random.mat"
    rand.write_bytes(np.random.default_rng(0).integers(0, 256, 100, dtype=np.uint8).tobytes())
    for p in (trunc, rand):
        with pytest.raises(DataFileError, match="not a readable MATLAB"):
            gv.read_signal(p, fs=FS)
    with pytest.raises(FileNotFoundError):
        gv.read_signal(tmp_path / "missing.csv")
    with pytest.raises(gv.ParameterError, match="file"):
        (tmp_path / "x.xyz").write_text("1")
        gv.read_signal(tmp_path / "x.xyz")


def test_mat_v5_roundtrip(tmp_path, data):
    import scipy.io

    p = tmp_path / "v5.mat"
    scipy.io.savemat(p, {"fs": FS, "acc": data[:, :2], "tacho": data[:, 2]})
    r = gv.read_signal(p)
    assert r.fs == FS
    assert set(r.channels) == {"acc_1", "acc_2", "tacho"}
    np.testing.assert_allclose(r.channel("acc_2"), data[:, 1])
    np.testing.assert_allclose(r.channel("tacho"), data[:, 2])
    q = tmp_path / "v5_norate.mat"
    scipy.io.savemat(q, {"x": data[:, 0]})
    with pytest.raises(DataFileError, match="no sampling rate"):
        gv.read_signal(q)
    q2 = tmp_path / "v5_dt.mat"
    scipy.io.savemat(q2, {"x": data[:, 0], "dt": 1 / FS})
    assert gv.read_signal(q2).fs == pytest.approx(FS)


def test_mat_v73_roundtrip(tmp_path, data):
    import h5py

    p = tmp_path / "v73.mat"
    # MATLAB v7.3: an HDF5 file with a 512-byte user block; arrays stored column-major
    with h5py.File(p, "w", userblock_size=512) as f:
        f.create_dataset("acc", data=data.T)  # MATLAB (n, 3) matrix
        f.create_dataset("Fs", data=np.array([[FS]]))
    with open(p, "r+b") as fh:
        fh.write(b"MATLAB 7.3 MAT-file, written by the gearvib test".ljust(116, b" "))
    r = gv.io.read_mat(p)
    assert r.fs == FS
    assert r.channels == ("acc_1", "acc_2", "acc_3")
    np.testing.assert_allclose(r.data, data)


def test_wav_roundtrip(tmp_path, data):
    import soundfile as sf

    x = 0.9 * data[:, :2] / np.abs(data[:, :2]).max()
    p = tmp_path / "s.wav"
    sf.write(p, x, int(FS), subtype="FLOAT")
    r = gv.read_signal(p)
    assert r.fs == FS and r.channels == ("ch0", "ch1")
    np.testing.assert_allclose(r.data, x, rtol=1e-6, atol=1e-7)


def test_tdms_roundtrip(tmp_path, data):
    from nptdms import ChannelObject, TdmsWriter

    p = tmp_path / "s.tdms"
    props = {"wf_increment": 1 / FS, "unit_string": "g"}
    with TdmsWriter(p) as w:
        w.write_segment(
            [ChannelObject("rig", f"acc{i}", data[:, i], properties=props) for i in range(3)]
        )
    r = gv.read_signal(p)
    assert r.fs == pytest.approx(FS)
    assert r.channels == ("rig/acc0", "rig/acc1", "rig/acc2")
    assert r.units == ("g", "g", "g")
    np.testing.assert_allclose(r.data, data)
    assert gv.read_signal(p, channels="acc1").channels == ("rig/acc1",)
    q = tmp_path / "norate.tdms"
    with TdmsWriter(q) as w:
        w.write_segment([ChannelObject("rig", "acc0", data[:, 0])])
    with pytest.raises(DataFileError, match="no sampling rate"):
        gv.read_signal(q)


def test_uff58_roundtrip(tmp_path, data):
    import pyuff

    p = tmp_path / "s.uff"
    u = pyuff.UFF(str(p))
    sets = []
    for i in range(2):
        sets.append(
            pyuff.prepare_58(
                binary=0,
                func_type=1,
                rsp_node=i + 1,
                rsp_dir=3,
                ref_node=0,
                ref_dir=0,
                id1=f"acc{i}",
                data=data[:, i],
                x=np.arange(data.shape[0]) / FS,
                abscissa_spacing=1,
                abscissa_min=0.0,
                abscissa_inc=1 / FS,
                ordinate_axis_units_lab="m/s^2",
                abscissa_axis_units_lab="s",
                abscissa_spec_data_type=17,
                ordinate_spec_data_type=12,
                orddenom_spec_data_type=0,
                z_axis_spec_data_type=0,
                ord_data_type=4,
                id2="gearvib test",
                id3="",
                id4="",
                id5="",
            )
        )
    u.write_sets(sets, mode="overwrite")
    r = gv.read_signal(p)
    assert r.fs == pytest.approx(FS, rel=1e-6)
    assert r.channels == ("acc0", "acc1")
    assert r.units[0] == "m/s^2"
    np.testing.assert_allclose(r.data, data[:, :2], rtol=1e-5, atol=1e-6)


def test_netcdf_and_zarr_of_a_simulated_response(tmp_path):
    """``gearvib simulate`` writes NetCDF or Zarr; ``read_signal`` (and ``gearvib analyze``)
    reads them back, the casing sensor's acceleration first."""
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        r = gv.simulate(duration=0.05, housing=gv.dynamics.Housing())
        ds = r.to_xarray()
        ds.to_netcdf(tmp_path / "r.nc")
        ds.to_zarr(tmp_path / "r.zarr")
    for name in ("r.nc", "r.zarr"):
        sig = gv.read_signal(tmp_path / name)
        assert sig.fs == r.fs and sig.data.shape[0] == r.time.size
        assert sig.channels[0] == "acc_y_h" and sig.units[0] == "m/s^2"
        for ch in ("acc_y_h", "vel_theta_p", "disp_x_g", "dte", "mesh_force"):
            np.testing.assert_array_equal(sig.select([ch]).data[:, 0], r.channel(ch))
    assert gv.read_signal(tmp_path / "r.nc", channels=["dte"]).channels == ("dte",)


def test_netcdf_of_a_signal_and_of_something_else(tmp_path, data):
    import xarray as xr

    sig = gv.Signal(data, 1000.0, ("a", "b", "c"), ("m/s^2", "V", ""))
    sig.to_xarray().to_netcdf(tmp_path / "s.nc")
    back = gv.read_signal(tmp_path / "s.nc")
    assert back.channels == ("a", "b", "c") and back.units == ("m/s^2", "V", "")
    assert back.fs == 1000.0
    np.testing.assert_array_equal(back.data, sig.data)
    xr.Dataset({"x": ("n", np.arange(3.0))}).to_netcdf(tmp_path / "other.nc")
    with pytest.raises(DataFileError, match="no gearvib signal"):
        gv.read_signal(tmp_path / "other.nc")
    (tmp_path / "junk.nc").write_bytes(b"not netcdf at all")
    with pytest.raises(DataFileError, match="not a readable NetCDF"):
        gv.read_signal(tmp_path / "junk.nc")
