"""``gearvib analyze``: table, JSON, figures, one-line errors."""

from __future__ import annotations

import json

import numpy as np
import pytest

import gearvib as gv


@pytest.fixture
def rig_file(tmp_path):
    fs, fr, z = 25600.0, 30.0, 23
    x = gv.signal.synthetic_gear_signal(fs=fs, duration=2.0, teeth=z, shaft_hz=fr, noise=0.2)
    t = np.arange(x.size) / fs
    tacho = (np.mod(fr * t, 1.0) < 0.1).astype(float)
    sig = gv.Signal(np.column_stack([x, tacho]), fs, ("acc", "tach"), ("g", "V"))
    path = tmp_path / "rig.csv.gz"
    gv.io.write_csv(path, sig)
    return path


def test_default_run_prints_table_and_writes_figures(cli, tmp_path):
    code, out, err = cli("analyze", "--out", str(tmp_path / "o"))
    assert code == 0, err
    for name in ("FM0", "FM4", "NA4", "M8A", "energy_ratio", "sideband_level_factor"):
        assert name in out
    pngs = sorted(p.name for p in (tmp_path / "o").glob("*.png"))
    assert pngs == [
        "synthetic_raw.png",
        "synthetic_residual.png",
        "synthetic_spectrum.png",
        "synthetic_tsa.png",
    ]


def test_json_with_tacho_matches_api(cli, tmp_path, rig_file):
    code, out, err = cli(
        "analyze",
        str(rig_file),
        "--teeth",
        "23",
        "--tacho",
        "tach",
        "--json",
        "--no-plot",
        "--out",
        str(tmp_path / "o"),
    )
    assert code == 0, err
    summary = json.loads(out)
    assert summary["speed_source"] == "tacho"
    assert summary["channel"] == "acc"
    assert summary["shaft_hz"] == pytest.approx(30.0, rel=1e-4)
    sig = gv.read_signal(rig_file)
    pulses = gv.signal.detect_pulses(sig.channel("tach"), sig.fs)
    api = gv.indicators(sig.channel("acc"), sig.fs, teeth=23, pulse_times=pulses)
    for k, v in api.items():
        assert summary["indicators"][k] == pytest.approx(v, rel=1e-9)
    assert summary["sidebands"]["relative_to"].startswith("dB re")
    assert summary["figures"] == []


def test_nominal_speed_with_units_and_mesh_tracking(cli, tmp_path, rig_file):
    code, out, _ = cli(
        "analyze",
        str(rig_file),
        "-z",
        "23",
        "--shaft-hz",
        "1800rpm",
        "--channel",
        "acc",
        "--json",
        "--no-plot",
    )
    assert code == 0 and json.loads(out)["shaft_hz"] == pytest.approx(30.0)
    code, out, _ = cli(
        "analyze", str(rig_file), "-z", "23", "--channel", "acc", "--json", "--no-plot"
    )
    s = json.loads(out)
    assert code == 0 and s["speed_source"] == "mesh-tracking"
    assert s["shaft_hz"] == pytest.approx(30.0, rel=1e-3)


@pytest.mark.parametrize(
    "args, message",
    [
        (["--teeth", "23", "--channel", "nope"], "channel = 'nope'"),
        (["--teeth", "0", "--shaft-hz", "30"], "teeth = 0"),
        (["--shaft-hz", "30"], "--teeth"),
        (["--teeth", "23", "--shaft-hz", "30", "--tacho", "tach"], "one speed source"),
    ],
)
def test_one_line_errors(cli, rig_file, args, message):
    code, out, err = cli("analyze", str(rig_file), *args, "--no-plot")
    assert code == 2
    assert err.count("\n") == 1 and message in err


def test_missing_sampling_rate_runs_in_cycles_per_sample(cli, tmp_path):
    """Without a rate anywhere the analysis runs at fs = 1 and says so; --fs sets it."""
    fs = 10_000.0
    x = gv.signal.synthetic_gear_signal(fs=fs, duration=2.0, teeth=23, shaft_hz=20.0, noise=0.1)
    p = tmp_path / "norate.csv"
    np.savetxt(p, np.column_stack([x, x]), delimiter=",")
    code, out, err = cli("analyze", str(p), "--teeth", "23", "--json", "--no-plot")
    assert code == 0, err
    s = json.loads(out)
    assert s["fs"] is None and "cycles per sample" in s["undefined"]["fs"]
    assert s["units"]["shaft_hz"] == "cycles/sample"
    assert s["shaft_hz"] == pytest.approx(20.0 / fs, rel=1e-3)
    code, out, err = cli(
        "analyze", str(p), "--teeth", "23", "--fs", "10khz", "--shaft-hz", "20", "--json",
        "--no-plot",
    )  # fmt: skip
    assert code == 0, err
    assert json.loads(out)["fs"] == 10000.0
    code, out, err = cli("analyze", str(p), "--teeth", "23", "-o", str(tmp_path / "o"))
    assert code == 0, err
    assert "fs unknown (cycles per sample)" in out
    assert (tmp_path / "o" / "norate_spectrum.png").is_file()
    # a nominal speed in cycles per sample that is off: the warning speaks the same unit
    code, _, err = cli("analyze", str(p), "--teeth", "23", "--shaft-hz", "0.00196", "--no-plot")
    assert code == 0 and "cycles/sample" in err and " Hz" not in err
    # noise has no mesh line: a clear error, not a guess
    np.savetxt(p, np.random.default_rng(0).normal(size=(4096, 2)), delimiter=",")
    code, _, err = cli("analyze", str(p), "--teeth", "23", "--no-plot")
    assert code == 2 and "spectral line" in err and err.count("\n") == 1


@pytest.mark.parametrize(
    "name, content",
    [
        ("bad.csv.gz", b"\x1f\x8b\x08\x00garbage"),
        ("bad.mat", b"garbage\x00\x01"),  # scipy: MatReadError
        ("random.mat", np.random.default_rng(0).integers(0, 256, 100, dtype=np.uint8).tobytes()),
        ("bad.wav", b"RIFF" + bytes(100)),
        ("bad.tdms", b"not a tdms file" * 20),
    ],
)
def test_corrupt_file_is_one_line_exit_2(cli, tmp_path, name, content):
    p = tmp_path / name
    p.write_bytes(content)
    code, _, err = cli("analyze", str(p), "--teeth", "23", "--fs", "1000", "--no-plot")
    assert code == 2, err
    assert err.count("\n") == 1 and name in err and "Traceback" not in err


def test_json_of_a_silent_channel_is_valid(cli, tmp_path):
    # zero sideband amplitudes give -inf dB and the statistics NaN: JSON null, not a crash
    p = tmp_path / "zero.csv"
    gv.io.write_csv(p, gv.Signal(np.zeros((20000, 1)), 10000.0, ("a",)))
    code, out, err = cli(
        "analyze", str(p), "--teeth", "23", "--shaft-hz", "10", "--fixed-speed", "--json",
        "--no-plot",
    )  # fmt: skip
    assert code == 0, err
    s = json.loads(out)
    assert s["indicators"]["kurtosis"] is None and s["indicators"]["rms"] == 0.0
    assert all(r["level_db"] is None for r in s["sidebands"]["rows"])


def test_several_files_are_one_run_for_na4(cli, tmp_path):
    """NA4 of a later record is normalised by the variances of the records before it."""
    fs = 25600.0
    paths, residuals = [], []
    for i, fault in enumerate((0.0, 0.2, 0.6)):
        x = gv.signal.synthetic_gear_signal(fs=fs, duration=1.0, fault=fault, noise=0.2, seed=i)
        path = tmp_path / f"r{i}.csv"
        gv.io.write_csv(path, gv.Signal(x[:, None], fs, ("acc",)))
        paths.append(str(path))
        result = gv.analyze_signal(x, fs, teeth=23, shaft_hz=30.0, track_speed=False)
        residuals.append(result.residual)
    code, out, err = cli(
        "analyze", *paths, "--teeth", "23", "--shaft-hz", "30", "--fixed-speed",
        "--files-are", "run", "--json", "--no-plot",
    )  # fmt: skip
    assert code == 0, err
    records = json.loads(out)
    assert [r["run_position"] for r in records] == [0, 1, 2]
    expected = gv.signal.na4_series(residuals)
    got = [r["indicators"]["NA4"] for r in records]
    np.testing.assert_allclose(got, expected, rtol=1e-6)
    assert got[2] > got[1] > got[0]


def test_channel_options_that_cannot_apply_are_refused(cli, tmp_path):
    code, _, err = cli("analyze", "--channel", "nope", "--no-plot")
    assert code == 2 and "--channel" in err and len(err.strip().splitlines()) == 1
    path = tmp_path / "one.csv"
    gv.io.write_csv(path, gv.Signal(np.arange(64.0)[:, None], 51200.0, ("acc",)))
    code, _, err = cli("analyze", str(path), "--teeth", "23", "--tacho", "acc", "--no-plot")
    assert code == 2 and "--tacho" in err and "Traceback" not in err


def test_analyze_reads_what_simulate_wrote(cli, tmp_path):
    code, _, err = cli("simulate", "--duration", "0.3s", "--no-plot", "-o", str(tmp_path))
    assert code == 0, err
    code, out, err = cli(
        "analyze", str(tmp_path / "response.nc"), "--teeth", "23", "--shaft-hz", "30",
        "--json", "--no-plot", "-o", str(tmp_path / "a"),
    )  # fmt: skip
    assert code == 0, err
    s = json.loads(out)
    assert s["channel"] == "acc_y_p" and s["fs"] == 51_200.0 and s["n_revolutions"] >= 4


# -- records as users bring them: DAQ MAT files, several channels, one file per channel -------


def rig_channels(n=3, duration=4.0, fs=25600.0, rpm=1999.77, seed=3):
    """Accelerometers of one gearbox run (23 teeth, sidebands of a local fault), each its own
    gain, phase and noise, at a speed a little off the nominal 2000 rpm."""
    fr = rpm / 60
    t = np.arange(int(duration * fs)) / fs
    theta = 2 * np.pi * fr * t
    rng = np.random.default_rng(seed)
    mod = 1 + 0.2 * np.cos(theta) + 0.08 * np.cos(2 * theta)
    cols = [
        g * (np.cos(23 * theta + p) + 0.4 * np.cos(46 * theta + 2 * p)) * mod
        + 0.3 * rng.normal(size=t.size)
        for g, p in zip(np.linspace(1.0, 0.4, n), np.linspace(0, 2, n), strict=True)
    ]
    return np.column_stack(cols), fs, fr


def test_a_daq_mat_file_gives_rate_and_names_and_all_channels_are_analysed(cli, tmp_path):
    """A libmatio-written DAQ file: Head_1 with SampFreq and the names, the data in Data1 after
    a zero-filled Data1; the nominal 2000 rpm is 0.0115 % off the run's speed."""
    import io

    import scipy.io

    data, fs, fr = rig_channels()
    names = np.array([f"Input{i + 1}(t)" for i in range(3)], dtype=object)
    blobs = []
    for group in (
        {"Head_1": {"SampFreq": fs, "XInc": 1 / fs, "Name": names}, "Data1": 0 * data},
        {"Data1": data},
    ):
        buf = io.BytesIO()
        scipy.io.savemat(buf, group)
        blobs.append(buf.getvalue())
    path = tmp_path / "run.mat"
    path.write_bytes(blobs[0] + blobs[1][128:])
    code, out, err = cli(
        "analyze", str(path), "--teeth", "23", "--shaft-hz", "2000rpm", "--channel", "all",
        "--json", "--no-plot",
    )  # fmt: skip
    assert code == 0, err
    rows = json.loads(out)
    assert [r["channel"] for r in rows] == ["Input1(t)", "Input2(t)", "Input3(t)"]
    assert all(r["fs"] == fs for r in rows)
    for r in rows:
        sp = r["speed"]
        assert sp["source"] == "mesh-tracking" and sp["reference"] == "Input1(t)"
        assert sp["tracked_hz"] == pytest.approx(fr, rel=2e-5)
        assert sp["nominal_hz"] == pytest.approx(2000 / 60)
        assert sp["fixed_speed_retention"] < 0.9
    # the disagreement is reported on stderr, once for the record
    assert err.count("warning") == 1 and "nominal speed 33.3333 Hz is not the signal's" in err
    # --fixed-speed averages at the nominal speed and says what that loses
    code, out, err = cli(
        "analyze", str(path), "--teeth", "23", "--shaft-hz", "2000rpm", "--fixed-speed",
        "--channel", "Input2(t)", "--json", "--no-plot",
    )  # fmt: skip
    assert code == 0, err
    fixed = json.loads(out)
    assert fixed["speed_source"] == "nominal" and "fixed nominal speed" in err
    tracked = next(r for r in rows if r["channel"] == "Input2(t)")
    assert fixed["indicators"]["rms"] < tracked["indicators"]["rms"]  # the mesh smeared out
    # a rate that contradicts the file's is an error naming both
    code, _, err = cli("analyze", str(path), "--teeth", "23", "--fs", "51200", "--no-plot")
    assert code == 2 and "51200" in err and "25600" in err and "Head_1.SampFreq" in err


def test_one_file_per_channel_is_one_record(cli, tmp_path):
    data, fs, fr = rig_channels()
    for i in range(3):
        gv.io.write_csv(tmp_path / f"run_ch{i}.csv", gv.Signal(data[:, i], fs, ("acc",), ("g",)))
    pattern = str(tmp_path / "run_ch*.csv")
    code, out, err = cli(
        "analyze", pattern, "--teeth", "23", "--channel", "all", "--speed-channel", "2",
        "--json", "-o", str(tmp_path / "o"),
    )  # fmt: skip
    assert code == 0, err
    rows = json.loads(out)
    assert len(rows) == 3 and len({r["record"] for r in rows}) == 1
    assert rows[0]["speed"]["reference"] == rows[0]["channel"].replace("0", "2")
    assert len({r["shaft_hz"] for r in rows}) == 1
    assert rows[0]["run_position"] == rows[2]["run_position"] == 0  # not a run in time order
    files = sorted(str(tmp_path / f"run_ch{i}.csv") for i in range(3))
    code, out2, err = cli(
        "analyze", *files, "--files-are", "channels", "--teeth", "23", "--channel", "all",
        "--speed-channel", "2", "--json", "--no-plot",
    )  # fmt: skip
    assert code == 0, err
    again = json.loads(out2)
    assert [r["indicators"] for r in again] == [r["indicators"] for r in rows]
    # files that cannot be channels of one record are named
    gv.io.write_csv(tmp_path / "short.csv", gv.Signal(data[:1000, 0], fs, ("acc",)))
    code, _, err = cli(
        "analyze", files[0], str(tmp_path / "short.csv"), "--files-are", "channels",
        "--teeth", "23", "--no-plot",
    )  # fmt: skip
    assert code == 2 and "1000 samples" in err and err.count("\n") == 1
    code, _, err = cli("analyze", str(tmp_path / "nothing*.csv"), "--teeth", "23", "--no-plot")
    assert code == 2 and "no file matches" in err


def test_the_table_of_several_channels_and_its_csv(cli, tmp_path):
    data, fs, _ = rig_channels()
    path = tmp_path / "rec.csv"
    gv.io.write_csv(path, gv.Signal(data, fs, ("a", "b", "c"), ("g", "g", "g")))
    code, out, err = cli(
        "analyze", str(path), "--teeth", "23", "--channel", "a,c", "--mate-teeth", "84",
        "--fmax", "3khz", "-o", str(tmp_path / "o"),
    )  # fmt: skip
    assert code == 0, err
    lines = out.splitlines()
    assert lines[0].startswith("rec: fs 25600 Hz, 2 channels")
    assert lines[1].startswith("speed: shaft") and "on a" in lines[1]
    assert any(line.split()[:1] == ["a"] for line in lines) and any(
        line.split()[:1] == ["c"] for line in lines
    )
    import csv

    rows = list(csv.DictReader(open(tmp_path / "o" / "indicators.csv")))
    assert [r["channel"] for r in rows] == ["a", "c"]
    assert float(rows[0]["kurtosis"]) > 0 and rows[0]["speed_reference"] in ("a", "c")
    assert (tmp_path / "o" / "rec_c_spectrum.png").is_file()
    code, _, err = cli("analyze", str(path), "--teeth", "23", "--channel", "a,zz", "--no-plot")
    assert code == 2 and "--channel = 'zz'" in err
    code, _, err = cli("analyze", str(path), "--teeth", "23", "--fixed-speed", "--no-plot")
    assert code == 2 and "--fixed-speed" in err and "--shaft-hz" in err
    code, _, err = cli("analyze", str(path), "--teeth", "23", "--files-are", "x", "--no-plot")
    assert code == 2 and "--files-are = 'x'" in err


def test_a_glob_as_a_run_and_flags_checked_up_front(cli, tmp_path):
    fs = 25600.0
    for i, fault in enumerate((0.0, 0.3)):
        x = gv.signal.synthetic_gear_signal(fs=fs, duration=1.0, fault=fault, seed=i)
        gv.io.write_csv(tmp_path / f"r{i}.csv", gv.Signal(x, fs, ("acc",)))
    pattern = str(tmp_path / "r*.csv")
    code, out, err = cli(
        "analyze", pattern, "--teeth", "23", "--files-are", "run", "--json", "--no-plot"
    )
    assert code == 0, err
    rows = json.loads(out)
    assert [r["record"] for r in rows] == ["r0", "r1"]
    assert [r["run_position"] for r in rows] == [0, 1]
    for args, flag in (
        (["--mate-teeth", "0"], "--mate-teeth = 0"),
        (["--fmax", "-3"], "--fmax"),
        (["--shaft-hz", "abc"], "--shaft-hz"),
        (["--fs", "0"], "--fs"),
    ):
        code, _, err = cli("analyze", pattern, "--teeth", "23", *args, "--no-plot")
        assert code == 2 and flag in err and err.count("\n") == 1, (args, err)


def test_the_tacho_is_not_analysed_as_vibration(cli, rig_file):
    code, _, err = cli(
        "analyze", str(rig_file), "--teeth", "23", "--tacho", "tach", "--channel", "acc,tach",
        "--no-plot",
    )  # fmt: skip
    assert code == 2 and "--channel" in err and "tacho" in err
    code, _, err = cli(
        "analyze", str(rig_file), "--teeth", "23", "--tacho", "tach", "--mesh-hz", "690",
        "--no-plot",
    )  # fmt: skip
    assert code == 2 and "--mesh-hz" in err
