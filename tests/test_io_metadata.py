"""The readers take the sampling rate, channel names and units from the file's metadata, say where
the rate came from (``fs_source``, ``fs_origin``) and what they did not read (``skipped``); a given
``fs`` that contradicts the file is an error, ``fs_default`` stands in for a missing rate.

Every file is written here, in the layouts that DAQ software exports (see :func:`gearvib.io.read_mat`
for the sources of each layout)."""

from __future__ import annotations

import io

import numpy as np
import pytest
import scipy.io

import gearvib as gv
from gearvib.io import DataFileError

FS = 25600.0


@pytest.fixture
def data() -> np.ndarray:
    return np.random.default_rng(7).normal(size=(1024, 2))


def _savemat_bytes(variables: dict) -> bytes:
    buf = io.BytesIO()
    scipy.io.savemat(buf, variables)
    return buf.getvalue()


def write_mat_variables(path, *groups: dict):
    """A MAT v5 file holding the variables of each group in turn: a name may occur in several
    groups (MAT v5 allows it; ``savemat`` alone cannot write it). Each group is written by
    ``savemat``; the file is the first's bytes, then the others' variables (after the 128-byte
    header)."""
    blobs = [_savemat_bytes(g) for g in groups]
    path.write_bytes(blobs[0] + b"".join(b[128:] for b in blobs[1:]))
    return path


def _head(names, **extra) -> dict:
    return {"SampFreq": FS, "XInc": 1 / FS, "Name": names, **extra}


# -- MAT: a header struct and a duplicate zero-filled data variable (libmatio-written DAQ files) --

CELL = np.array(["Input1(t)", "Input2(t)"], dtype=object)  # a cell array of names
CHAR = np.array(["Input1(t)", "Input2(t)"])  # a char matrix


@pytest.mark.parametrize("names", [CELL, CHAR], ids=["cell", "char-matrix"])
def test_head_struct_names_and_a_zero_duplicate_stored_first(tmp_path, data, names):
    p = write_mat_variables(
        tmp_path / "daq.mat",
        {"Head_1": _head(names, Unit=np.array(["g", "m/s^2"], dtype=object)), "Data1": 0 * data},
        {"Data1": data},
    )
    listed = scipy.io.whosmat(p)
    assert [v[0] for v in listed] == ["Head_1", "Data1", "Data1"]
    sig = gv.read_signal(p)
    assert sig.channels == ("Input1(t)", "Input2(t)")
    assert sig.units == ("g", "m/s^2")
    assert sig.fs == FS
    np.testing.assert_array_equal(sig.data, data)
    assert sig.metadata["fs_source"] == "file"
    assert sig.metadata["fs_origin"] == "Head_1.SampFreq"
    assert sig.metadata["skipped"] == ["Data1 (1st of 2): all zeros; the 2nd is read"]
    assert sig.metadata["format"] == "mat-v5" and "Head_1" in sig.metadata["layout"]
    assert sig.channel("Input2(t)") is not None


def test_the_duplicate_read_is_the_one_with_a_signal_wherever_it_is(tmp_path, data):
    p = write_mat_variables(
        tmp_path / "daq.mat",
        {"Head_1": _head(CELL), "Data1": data},
        {"Data1": np.full_like(data, 3.5)},
        {"Data1": np.zeros_like(data)},
    )
    sig = gv.read_signal(p)
    np.testing.assert_array_equal(sig.data, data)
    assert sig.metadata["skipped"] == [
        "Data1 (2nd of 3): constant (3.5); the 1st is read",
        "Data1 (3rd of 3): all zeros; the 1st is read",
    ]
    # two copies with a signal: the last is read, as scipy.io.loadmat does
    q = write_mat_variables(tmp_path / "two.mat", {"x": data, "fs": FS}, {"x": 2 * data})
    sig = gv.read_signal(q)
    np.testing.assert_array_equal(sig.data, 2 * data)
    assert sig.metadata["skipped"] == ["x (1st of 2): a duplicate name; the 2nd is read"]


def test_a_single_name_string_names_a_single_channel(tmp_path, data):
    p = tmp_path / "one.mat"
    scipy.io.savemat(p, {"Head_1": _head("Input1(t)", Unit="V"), "Data1": data[:, 0]})
    sig = gv.read_signal(p)
    assert sig.channels == ("Input1(t)",) and sig.units == ("V",)


def test_names_that_do_not_match_the_columns_keep_the_matrix_naming(tmp_path, data):
    p = tmp_path / "three.mat"
    names = np.array(["a", "b", "c"], dtype=object)
    scipy.io.savemat(p, {"Head_1": _head(names), "Data1": data})
    sig = gv.read_signal(p)
    assert sig.channels == ("Data1_1", "Data1_2")
    (line,) = sig.metadata["skipped"]
    assert line.startswith("Head_1.Name: 3 names") and line.endswith("not applied")


def test_field_names_are_matched_whatever_their_case(tmp_path, data):
    p = tmp_path / "case.mat"
    head = {"SAMPFREQ": FS, "name": CELL, "UNIT": np.array(["g", "g"], dtype=object)}
    scipy.io.savemat(p, {"HEAD_1": head, "DATA1": data})
    sig = gv.read_signal(p)
    assert sig.fs == FS and sig.channels == ("Input1(t)", "Input2(t)") and sig.units == ("g", "g")
    assert sig.metadata["fs_origin"] == "HEAD_1.SAMPFREQ"
    q = tmp_path / "upper.mat"
    scipy.io.savemat(q, {"SAMPLERATE": 1000.0, "X": data[:, 0]})
    assert gv.read_signal(q).fs == 1000.0


def test_rates_that_disagree_in_the_file_are_noted(tmp_path, data):
    p = tmp_path / "disagree.mat"
    scipy.io.savemat(p, {"Head_1": {"XInc": 1 / 25000.0, "SampFreq": FS}, "Data1": data})
    sig = gv.read_signal(p)
    assert sig.fs == FS and sig.metadata["fs_origin"] == "Head_1.SampFreq"  # a rate first
    assert any(
        s.startswith("Head_1.XInc: 25000 Hz, not the 25600 Hz") for s in sig.metadata["skipped"]
    )


def test_what_is_not_read_is_listed_with_the_reason(tmp_path, data):
    p = tmp_path / "mixed.mat"
    scipy.io.savemat(
        p, {"fs": FS, "acc": data, "gains": np.array([1.0, 2.0, 3.0]), "operator": "rig 2"}
    )
    sig = gv.read_signal(p)
    assert sig.channels == ("acc_1", "acc_2")
    skipped = sig.metadata["skipped"]
    assert "gains: 3 values, not the 1024 samples of the signal" in skipped
    assert "operator: text, not a signal" in skipped
    assert sig.metadata["header"]["fs"] == FS


# -- MAT: other DAQ vendors' exports --------------------------------------------------------------


def test_lms_test_lab_layout(tmp_path, data):
    signal = {
        "x_values": {
            "start_value": 0.0,
            "increment": 1 / FS,
            "number_of_values": float(data.shape[0]),
            "quantity": {"label": "s"},
        },
        "y_values": {"values": data, "quantity": {"label": "g"}},
        "function_record": {"name": np.array(["3:Point1", "4:Point2"], dtype=object)},
    }
    p = tmp_path / "testlab.mat"
    scipy.io.savemat(p, {"Signal": signal})
    sig = gv.read_signal(p)
    assert sig.channels == ("3:Point1", "4:Point2") and sig.units == ("g", "g")
    assert sig.fs == pytest.approx(FS) and sig.metadata["fs_origin"] == "Signal.x_values.increment"
    assert sig.metadata["layout"] == "LMS Test.Lab"
    np.testing.assert_array_equal(sig.data, data)
    # a spectrum (abscissa in Hz) gives no time step
    signal["x_values"] = {"increment": 0.5, "quantity": {"label": "Hz"}}
    scipy.io.savemat(p, {"Signal": signal})
    with pytest.raises(DataFileError, match="no sampling rate"):
        gv.read_signal(p)


def test_bk_pulse_layout_with_a_time_channel_and_a_decimal_comma(tmp_path, data):
    t = np.arange(data.shape[0]) / FS
    p = tmp_path / "pulse.mat"
    scipy.io.savemat(
        p,
        {
            "File_Header": {"SampleFrequency": "25600,0", "NumberOfChannels": "3"},
            "Channel_1_Header": {"SignalName": "Time", "Unit": "s"},
            "Channel_2_Header": {"SignalName": "Acc_Carrier", "Unit": "mV"},
            "Channel_3_Header": {"SignalName": "Tacho", "Unit": "V"},
            "Channel_1_Data": t[:, None],
            "Channel_2_Data": data[:, :1],
            "Channel_3_Data": data[:, 1:],
        },
    )
    sig = gv.read_signal(p)
    assert sig.channels == ("Acc_Carrier", "Tacho") and sig.units == ("mV", "V")
    assert sig.fs == FS and sig.metadata["fs_origin"] == "File_Header.SampleFrequency"
    np.testing.assert_array_equal(sig.data, data)


def test_dewesoft_layout(tmp_path, data):
    t = np.arange(data.shape[0]) / FS
    p = tmp_path / "dewe.mat"
    variables = {"Data1_AI_1": data[:, 0], "Data1_AI_2": data[:, 1], "Data1_time_AI_1": t}
    scipy.io.savemat(p, {**variables, "Sample_rate": FS})
    sig = gv.read_signal(p)
    assert sig.channels == ("Data1_AI_1", "Data1_AI_2") and sig.fs == FS
    assert sig.metadata["fs_origin"] == "Sample_rate"
    scipy.io.savemat(p, variables)  # the time vector alone gives the rate
    sig = gv.read_signal(p)
    assert (
        sig.fs == pytest.approx(FS) and sig.metadata["fs_origin"] == "time vector Data1_time_AI_1"
    )
    assert "DEWESoft" in sig.metadata["layout"]


def test_acqknowledge_layout_interval_in_ms(tmp_path, data):
    p = tmp_path / "acq.mat"
    scipy.io.savemat(
        p,
        {
            "data": data,
            "labels": np.array(["ECG", "EMG"]),
            "units": np.array(["mV", "uV"]),
            "isi": 1000.0 / FS,
            "isi_units": "ms",
        },
    )
    sig = gv.read_signal(p)
    assert sig.channels == ("ECG", "EMG") and sig.units == ("mV", "uV")
    assert sig.fs == pytest.approx(FS) and sig.metadata["fs_origin"] == "isi"
    assert sig.metadata["skipped"] == []


def test_anywave_layout_channels_by_rows(tmp_path, data):
    p = tmp_path / "anywave.mat"
    labels = np.array(["Fz", "Cz"], dtype=object)
    scipy.io.savemat(p, {"sr": FS, "channels": labels, "data": data.T})
    sig = gv.read_signal(p)
    assert sig.channels == ("Fz", "Cz") and sig.fs == FS
    np.testing.assert_array_equal(sig.data, data)


def test_v73_header_struct_with_a_cell_of_names(tmp_path, data):
    import h5py

    def char(group, name, text):
        d = group.create_dataset(name, data=np.array([[ord(c)] for c in text], dtype=np.uint16))
        d.attrs["MATLAB_class"] = np.bytes_("char")
        return d

    p = tmp_path / "v73.mat"
    with h5py.File(p, "w", userblock_size=512) as f:
        head = f.create_group("Head_1")
        head.create_dataset("SampFreq", data=np.array([[FS]]))
        refs = f.create_group("#refs#")
        cells = [char(refs, f"n{i}", s).ref for i, s in enumerate(["Input1(t)", "Input2(t)"])]
        name = head.create_dataset("Name", data=np.array([cells], dtype=h5py.ref_dtype).T)
        name.attrs["MATLAB_class"] = np.bytes_("cell")
        char(head, "Unit", "g")
        f.create_dataset("Data1", data=data.T)
    with open(p, "r+b") as fh:
        fh.write(b"MATLAB 7.3 MAT-file, written by the gearvib test".ljust(116, b" "))
    sig = gv.read_signal(p)
    assert sig.channels == ("Input1(t)", "Input2(t)") and sig.units == ("g", "g")
    assert sig.fs == FS and sig.metadata["fs_origin"] == "Head_1.SampFreq"
    assert sig.metadata["format"] == "mat-v7.3"


# -- fs given, fs_default -------------------------------------------------------------------------


def test_a_given_fs_must_agree_with_the_file(tmp_path, data):
    p = tmp_path / "daq.mat"
    scipy.io.savemat(p, {"Head_1": _head(CELL), "Data1": data})
    with pytest.raises(DataFileError) as err:
        gv.read_signal(p, fs=51200.0)
    message = str(err.value)
    assert "fs = 51200 Hz given, but the file says 25600 Hz (Head_1.SampFreq)" in message
    assert str(p) in message
    sig = gv.read_signal(p, fs=FS * (1 + 5e-5))  # within FS_TOLERANCE
    assert sig.fs == FS and sig.metadata["fs_source"] == "file"


def test_fs_default_stands_in_for_a_missing_rate(tmp_path, data):
    p = tmp_path / "norate.mat"
    scipy.io.savemat(p, {"x": data})
    with pytest.raises(DataFileError, match="no sampling rate"):
        gv.read_signal(p)
    sig = gv.read_signal(p, fs_default=1.0)
    assert sig.fs == 1.0 and sig.metadata["fs_source"] == "default"
    sig = gv.read_signal(p, fs=2000.0, fs_default=1.0)
    assert sig.fs == 2000.0 and sig.metadata["fs_source"] == "argument"
    assert sig.metadata["fs_origin"] == "fs argument"
    q = tmp_path / "rate.mat"
    scipy.io.savemat(q, {"x": data, "fs": FS})
    assert gv.read_signal(q, fs_default=1.0).fs == FS  # the file first
    with pytest.raises(gv.ParameterError, match="fs_default"):
        gv.read_signal(p, fs_default=-1.0)


# -- the other formats ----------------------------------------------------------------------------


def test_csv_rate_origins_units_and_a_text_column(tmp_path, data):
    p = tmp_path / "header.csv"
    p.write_text("# fs = 25.6 kHz\ndate,acc [g],tach [V]\n" + "".join(
        f"mon,{a},{b}\n" for a, b in data
    ))  # fmt: skip
    sig = gv.read_signal(p)
    assert sig.fs == FS and sig.channels == ("acc", "tach") and sig.units == ("g", "V")
    assert sig.metadata["fs_source"] == "file" and sig.metadata["fs_origin"] == "# fs header line"
    assert sig.metadata["skipped"] == ["column 'date': text, not a signal"]
    with pytest.raises(DataFileError, match="fs = 1000 Hz given, but the file says 25600 Hz"):
        gv.read_signal(p, fs=1000.0)
    q = tmp_path / "time.csv"
    t = np.arange(data.shape[0]) / 1000.0
    np.savetxt(q, np.column_stack([t, data[:, 0]]), delimiter=",", header="t,acc", comments="")
    sig = gv.read_signal(q)
    assert sig.fs == pytest.approx(1000.0) and sig.metadata["fs_origin"] == "time column 't'"
    r = tmp_path / "dt.csv"
    r.write_text("# dt = 0.5 ms\nacc\n" + "".join(f"{a}\n" for a in data[:, 0]))
    assert gv.read_signal(r).fs == pytest.approx(2000.0)


def test_wav_rate_is_the_header(tmp_path, data):
    import soundfile as sf

    p = tmp_path / "s.wav"
    sf.write(p, 0.5 * data / np.abs(data).max(), int(FS), subtype="FLOAT")
    sig = gv.read_signal(p)
    assert sig.metadata["fs_source"] == "file" and sig.metadata["fs_origin"] == "WAV header"
    with pytest.raises(DataFileError, match="WAV header"):
        gv.read_signal(p, fs=48000.0)


def test_tdms_rate_units_and_channels_left_out(tmp_path, data):
    from nptdms import ChannelObject, TdmsWriter

    p = tmp_path / "s.tdms"
    props = {"wf_increment": 1 / FS, "unit_string": "m/s^2"}
    with TdmsWriter(p) as w:
        w.write_segment(
            [
                ChannelObject("rig", "acc0", data[:, 0], properties=props),
                ChannelObject("rig", "acc1", data[:, 1], properties=props),
                ChannelObject("rig", "short", data[:10, 0], properties=props),
                ChannelObject("rig", "slow", data[:, 0], properties={"wf_increment": 1e-3}),
                ChannelObject("rig", "note", np.array(["a", "b"])),
            ]
        )
    sig = gv.read_signal(p)
    assert sig.channels == ("rig/acc0", "rig/acc1") and sig.units == ("m/s^2", "m/s^2")
    assert sig.fs == pytest.approx(FS)
    assert sig.metadata["fs_origin"] == "wf_increment (channel rig/acc0)"
    skipped = sig.metadata["skipped"]
    assert "rig/note: text, not a signal" in skipped
    assert "rig/short: 10 samples, not the 1024 of rig/acc0" in skipped
    assert any(s.startswith("rig/slow: 1000 Hz") for s in skipped)


def test_uff_rate_units_and_sets_left_out(tmp_path, data):
    import pyuff

    def dataset(i, y, inc):
        return pyuff.prepare_58(
            binary=0, func_type=1, rsp_node=i + 1, rsp_dir=3, ref_node=0, ref_dir=0,
            id1=f"acc{i}", data=y, x=np.arange(y.size) * inc, abscissa_spacing=1,
            abscissa_min=0.0, abscissa_inc=inc, ordinate_axis_units_lab="m/s^2",
            abscissa_axis_units_lab="s", abscissa_spec_data_type=17, ordinate_spec_data_type=12,
            orddenom_spec_data_type=0, z_axis_spec_data_type=0, ord_data_type=4,
            id2="gearvib test", id3="", id4="", id5="",
        )  # fmt: skip

    p = tmp_path / "s.uff"
    sets = [dataset(0, data[:, 0], 1 / FS), dataset(1, data[:, 1], 1 / FS)]
    sets.append(dataset(2, data[:100, 0], 1 / FS))
    pyuff.UFF(str(p)).write_sets(sets, mode="overwrite")
    sig = gv.read_signal(p)
    assert sig.channels == ("acc0", "acc1") and sig.units == ("m/s^2", "m/s^2")
    assert sig.fs == pytest.approx(FS, rel=1e-6)
    assert sig.metadata["fs_source"] == "file" and sig.metadata["fs_origin"] == "abscissa_inc"
    assert sig.metadata["skipped"] == ["acc2: 100 samples, not the 1024 of the first"]


def test_netcdf_rate_origin(tmp_path, data):
    sig = gv.Signal(data, 1000.0, ("a", "b"), ("m/s^2", "V"))
    sig.to_xarray().to_netcdf(tmp_path / "s.nc")
    back = gv.read_signal(tmp_path / "s.nc")
    assert (
        back.metadata["fs_source"] == "file" and back.metadata["fs_origin"] == "signal.fs attribute"
    )
    assert back.units == ("m/s^2", "V")
