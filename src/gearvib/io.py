"""Sampled signals (:class:`Signal`) and the readers and writers of measured vibration data.

Public names
    Signal
        Sampled channels with their rate, names, units and metadata.
    read_signal, SIGNAL_FORMATS
        Read any supported file, chosen by its ending.
    read_csv, read_mat, read_wav, read_tdms, read_uff, read_netcdf
        One reader per format (gearvib's own NetCDF and Zarr output included).
    write_csv
        Write a :class:`Signal` as CSV with its rate and units in the header.
    join_channels
        One multichannel record from files written one channel per file.
    DataFileError
        A file that cannot be read as a signal.
    FS_TOLERANCE
        How far a given ``fs`` may differ from the file's (relative).

A :class:`Signal` is what every reader here returns and what the signal analysis
(:mod:`gearvib.signal`) consumes, one channel at a time: ``data`` of shape (n_samples,
n_channels), the sampling rate ``fs`` [Hz], channel names and units, and metadata.

The sampling rate comes from the file when it gives one (a header field, a ``fs``/``dt``
variable, a TDMS ``wf_increment``, a UFF abscissa increment, the WAV header, or an evenly spaced
time column/variable). A ``fs`` argument is needed when the file gives none, and must agree with
the file's rate otherwise (relative difference at most :data:`FS_TOLERANCE`; the file's rate is
then used): a contradiction is a :class:`DataFileError` naming both. ``fs_default`` is the rate used when neither gives one;
without it, a file with no rate fails with :class:`DataFileError`. An unknown channel raises
:class:`gearvib.errors.ParameterError` listing the channels available.

Every reader records in ``Signal.metadata``: ``fs_source``, one of ``"argument"``, ``"file"``
and ``"default"``; ``fs_origin``, where the rate came from (``"Head_1.SampFreq"``,
``"wf_increment (channel rig/acc0)"``, ``"abscissa_inc"``, ``"WAV header"``, ``"time column
't'"``, ``"# fs header line"``, ``"fs argument"``, ``"fs_default"``); and ``skipped``, one short
line per variable, column, channel or dataset of the file that was not read, with the reason.

Formats
    CSV / TXT (plain or gzipped, ``.csv.gz``), MATLAB ``.mat`` v4 and v5 (scipy) and v7.3 (HDF5,
    h5py), WAV (soundfile), NI TDMS (npTDMS), UFF/UNV dataset type 58 (pyuff).

CSV conventions: optional ``#`` comment lines at the top with ``key = value`` or ``key: value``
(``fs = 51200`` or ``dt = 1e-4`` gives the rate); an optional header row of channel names,
``name [unit]`` giving a unit; a column named ``t``/``time``/``time_s`` is taken as time, not as a
channel; a column of text only is skipped.
"""

from __future__ import annotations

import csv
import gzip
import io as _io
import math
import re
import zlib
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from .errors import GearvibError, ParameterError, check_range

__all__ = [
    "Signal",
    "DataFileError",
    "read_signal",
    "read_csv",
    "read_mat",
    "read_wav",
    "read_tdms",
    "read_uff",
    "write_csv",
    "SIGNAL_FORMATS",
    "read_netcdf",
    "FS_TOLERANCE",
    "join_channels",
]


@dataclass(frozen=True)
class Signal:
    """Sampled channels.

    Attributes
    ----------
    data : ndarray, shape (n_samples, n_channels)
        One column per channel (the layout of CSV files and of most acquisition systems). A 1-D
        array is taken as one channel.
    fs : float
        Sampling rate [Hz].
    channels : tuple of str
        Channel names, one per column.
    units : tuple of str
        Unit of each channel ("" when unknown).
    metadata : dict
        Whatever else the source gave (file path, format, header fields); from a reader also
        ``fs_source`` (``"argument"``, ``"file"`` or ``"default"``), ``fs_origin`` (where the
        rate came from) and ``skipped`` (what the file holds but was not read, with the reason).
    """

    data: np.ndarray
    fs: float
    channels: tuple[str, ...] = ()
    units: tuple[str, ...] = ()
    metadata: dict[str, Any] = field(default_factory=dict)

    def __post_init__(self) -> None:
        a = np.asarray(self.data, dtype=float)
        if a.ndim == 1:
            a = a[:, np.newaxis]
        if a.ndim != 2 or a.shape[0] < 1 or a.shape[1] < 1:
            raise ParameterError("data", f"shape {np.shape(self.data)}", "(n_samples, n_channels)")
        object.__setattr__(self, "data", a)
        object.__setattr__(self, "fs", check_range("fs", self.fs, 0.0, unit="Hz"))
        names = tuple(str(c) for c in self.channels) or tuple(f"ch{i}" for i in range(a.shape[1]))
        if len(names) != a.shape[1]:
            raise ParameterError("channels", names, f"{a.shape[1]} names, one per column")
        if len(set(names)) != len(names):
            raise ParameterError("channels", names, "distinct names")
        object.__setattr__(self, "channels", names)
        units = tuple(str(u) for u in self.units) or ("",) * a.shape[1]
        if len(units) != a.shape[1]:
            raise ParameterError("units", units, f"{a.shape[1]} units, one per column")
        object.__setattr__(self, "units", units)

    @property
    def n_samples(self) -> int:
        """Samples per channel."""
        return int(self.data.shape[0])

    @property
    def n_channels(self) -> int:
        """Number of channels."""
        return int(self.data.shape[1])

    @property
    def duration(self) -> float:
        """Length of the record, ``n_samples / fs`` [s]."""
        return self.n_samples / self.fs

    @property
    def time(self) -> np.ndarray:
        """Sample times [s], starting at 0."""
        return np.arange(self.n_samples) / self.fs

    def index(self, key: str | int) -> int:
        """Column of a channel given by name or position.

        Parameters
        ----------
        key : str or int
            The channel's name, its position (negative from the end, or as a string of digits),
            or a name's unique last part (``"channel"`` for ``"group/channel"``).

        Raises
        ------
        ParameterError
            If no channel, or more than one, answers to ``key``.
        """
        if isinstance(key, (int, np.integer)) and not isinstance(key, bool):
            if -self.n_channels <= int(key) < self.n_channels:
                return int(key) % self.n_channels
        elif isinstance(key, str):
            if key in self.channels:
                return self.channels.index(key)
            if key.lstrip("-").isdigit():
                return self.index(int(key))
            # a unique suffix ("group/channel" written as "channel")
            hits = [i for i, c in enumerate(self.channels) if c.split("/")[-1] == key]
            if len(hits) == 1:
                return hits[0]
        raise ParameterError("channel", key, f"one of {', '.join(self.channels)}")

    def channel(self, key: str | int) -> np.ndarray:
        """The samples of one channel (by name or position).

        Parameters
        ----------
        key : str or int
            The channel, as :meth:`index` takes it.
        """
        return self.data[:, self.index(key)]

    def select(self, keys: str | int | Sequence[str | int]) -> Signal:
        """A :class:`Signal` with only the given channels, in that order.

        Parameters
        ----------
        keys : str, int or sequence of str or int
            The channels to keep, each as :meth:`index` takes it.
        """
        if isinstance(keys, (str, int)):
            keys = [keys]
        idx = [self.index(k) for k in keys]
        return Signal(
            self.data[:, idx],
            self.fs,
            tuple(self.channels[i] for i in idx),
            tuple(self.units[i] for i in idx),
            dict(self.metadata),
        )

    def to_xarray(self) -> Any:
        """The channels as an ``xarray.DataArray``.

        Returns
        -------
        xarray.DataArray
            Dims ``("time", "channel")``; fs, units and metadata as attributes.
        """
        import xarray as xr

        return xr.DataArray(
            self.data,
            dims=("time", "channel"),
            coords={
                "time": self.time,
                "channel": list(self.channels),
                "unit": ("channel", list(self.units)),
            },
            name="signal",
            attrs={
                "fs": self.fs,
                "time_units": "s",
                **{k: v for k, v in self.metadata.items() if isinstance(v, (str, int, float))},
            },
        )

    def to_pandas(self) -> Any:
        """A ``pandas.DataFrame`` indexed by time [s], one column per channel."""
        import pandas as pd

        return pd.DataFrame(
            self.data, index=pd.Index(self.time, name="time"), columns=list(self.channels)
        )


SIGNAL_FORMATS: dict[str, str] = {
    ".csv": "csv",
    ".txt": "csv",
    ".tsv": "csv",
    ".csv.gz": "csv",
    ".txt.gz": "csv",
    ".mat": "mat",
    ".wav": "wav",
    ".tdms": "tdms",
    ".uff": "uff",
    ".unv": "uff",
    ".nc": "netcdf",
    ".zarr": "netcdf",
}

#: Relative difference between a given ``fs`` and the file's rate beyond which they contradict.
FS_TOLERANCE = 1e-4

#: Names (normalised: lower case, ``_`` for separators) of a sampling rate [Hz] ...
_FS_KEYS = (
    "fs",
    "sampling_rate",
    "sample_rate",
    "samplerate",
    "samplingrate",
    "sampling_frequency",
    "samplingfrequency",
    "sample_frequency",
    "samplefrequency",
    "sampfreq",
    "samp_freq",
    "sample_freq",
    "samplefreq",
    "sr",
    "fs_hz",
    "rate",
)
#: ... of a sampling interval [s] ...
_DT_KEYS = (
    "dt",
    "ts",
    "sampling_interval",
    "sample_interval",
    "samplinginterval",
    "sampleinterval",
    "increment",
    "xinc",
    "x_inc",
    "time_step",
    "timestep",
)
#: ... and of a time column or vector [s].
_TIME_KEYS = ("t", "time", "time_s", "times", "seconds")


class DataFileError(GearvibError, ValueError):
    """A data file cannot be read, or lacks what the analysis needs (e.g. a sampling rate)."""


Channels = str | int | Sequence[str | int] | None

#: A sampling rate found in a file: (rate [Hz], where it came from).
FileRate = tuple[float, str]


def _norm(key: str) -> str:
    return re.sub(r"[\s\-\[\]()]+", "_", key.strip().lower()).strip("_")


def _ordinal(k: int) -> str:
    suffix = "th" if 10 <= k % 100 <= 20 else {1: "st", 2: "nd", 3: "rd"}.get(k % 10, "th")
    return f"{k}{suffix}"


_NUMBER = re.compile(r"^\s*([-+]?(?:\d+(?:[.,]\d*)?|[.,]\d+)(?:[eE][-+]?\d+)?)\s*([^\s\d]*)\s*$")
_RATE_UNITS = {"": 1.0, "hz": 1.0, "1/s": 1.0, "khz": 1e3, "sps": 1.0, "s/s": 1.0}
_TIME_UNITS = {"": 1.0, "s": 1.0, "sec": 1.0, "ms": 1e-3, "us": 1e-6, "µs": 1e-6, "ns": 1e-9}


def _number_text(text: str, units: dict[str, float]) -> float | None:
    """A number written as text (``"25600"``, ``"38400,0"``, ``"51.2 kHz"``), in the units of
    ``units`` (a unit suffix -> its factor); None when it is not one."""
    m = _NUMBER.match(str(text))
    if not m:
        return None
    scale = units.get(m.group(2).lower())
    return None if scale is None else float(m.group(1).replace(",", ".")) * scale


def _rate_from_text(key: str, text: str) -> float | None:
    """The rate [Hz] that a ``key = text`` header line gives (a rate, or an interval)."""
    if key in _FS_KEYS:
        return _number_text(text, _RATE_UNITS)
    dt = _number_text(text, _TIME_UNITS)
    return 1.0 / dt if dt is not None and dt > 0 else None


def _valid_rate(rate: Any) -> bool:
    try:
        return math.isfinite(float(rate)) and float(rate) > 0
    except (TypeError, ValueError):
        return False


def _agree(a: float, b: float) -> bool:
    return abs(a - b) <= FS_TOLERANCE * max(abs(a), abs(b))


def _rate(
    path: Path,
    file_rate: FileRate | None,
    fs: float | None,
    fs_default: float | None,
    how: str,
) -> tuple[float, str, str]:
    """The sampling rate [Hz], its source (argument, file, default) and where it came from: a
    given ``fs`` is used when the file has no rate, checked against it otherwise (the file's
    rate is then used)."""
    if fs is not None:
        given = check_range("fs", fs, 0.0, unit="Hz")
        if file_rate is None:
            return given, "argument", "fs argument"
        rate, origin = file_rate
        if not _agree(given, rate):
            raise DataFileError(
                f"{path}: fs = {given:g} Hz given, but the file says {rate:g} Hz ({origin}); "
                "give no fs (--fs), or the file's rate"
            )
        return float(rate), "file", f"{origin} (the fs given agrees)"
    if file_rate is not None:
        return float(file_rate[0]), "file", file_rate[1]
    if fs_default is not None:
        return check_range("fs_default", fs_default, 0.0, unit="Hz"), "default", "fs_default"
    raise DataFileError(f"{path}: no sampling rate in the file ({how}); give it (fs=..., --fs ...)")


def _finish(
    path: Path,
    data: np.ndarray,
    file_rate: FileRate | None,
    fs: float | None,
    fs_default: float | None,
    names: Sequence[str],
    units: Sequence[str],
    channels: Channels,
    metadata: dict[str, Any],
    how: str,
    skipped: Sequence[str] = (),
) -> Signal:
    rate, source, origin = _rate(path, file_rate, fs, fs_default, how)
    if data.ndim != 2 or data.shape[0] < 1 or data.shape[1] < 1:
        raise DataFileError(f"{path}: no signal data found")
    if not np.all(np.isfinite(data)):
        raise DataFileError(f"{path}: the signal contains missing or non-numeric values")
    meta = {
        "path": str(path),
        **metadata,
        "fs_source": source,
        "fs_origin": origin,
        "skipped": list(skipped),
    }
    sig = Signal(data, rate, tuple(names), tuple(units), meta)
    return sig if channels is None else sig.select(channels)


def _fs_from_time(t: np.ndarray, path: Path) -> float:
    t = np.asarray(t, dtype=float).ravel()
    if t.size < 2:
        raise DataFileError(f"{path}: the time column has fewer than two samples")
    dt = np.diff(t)
    step = float(np.median(dt))
    if step <= 0 or np.max(np.abs(dt - step)) > 1e-3 * step:
        raise DataFileError(f"{path}: the time column is not evenly spaced")
    return 1.0 / step


def _time_rate(
    t: np.ndarray, origin: str, file_rate: FileRate | None, path: Path, skipped: list[str]
) -> FileRate | None:
    """The rate of a time column/vector when the file gave none (an uneven one then fails);
    beside a rate from the file, a time base that disagrees with it is noted in ``skipped``."""
    if file_rate is None:
        return _fs_from_time(t, path), origin
    try:
        rate = _fs_from_time(t, path)
    except DataFileError:
        skipped.append(f"{origin}: not evenly spaced; the rate is {file_rate[1]}'s")
        return file_rate
    if not _agree(rate, file_rate[0]):
        skipped.append(
            f"{origin}: its step gives {rate:g} Hz, not the {file_rate[0]:g} Hz of "
            f"{file_rate[1]}; not used"
        )
    return file_rate


# --------------------------------------------------------------------------------------------
# CSV


def _open_text(path: Path) -> _io.TextIOBase:
    with open(path, "rb") as fh:
        magic = fh.read(2)
    if magic == b"\x1f\x8b":
        return _io.TextIOWrapper(gzip.open(path, "rb"), encoding="utf-8", errors="replace")
    return open(path, encoding="utf-8", errors="replace")


_NAME_UNIT = re.compile(r"^\s*(.*?)\s*[\[(]\s*([^\])]*)\s*[\])]\s*$")


def read_csv(
    path: str | Path,
    *,
    fs: float | None = None,
    channels: Channels = None,
    delimiter: str | None = None,
    fs_default: float | None = None,
) -> Signal:
    """Read a delimited text file, plain or gzipped.

    The rate comes from a ``# fs = 51200`` (or ``# dt = ...``) comment line at the top, else from
    an evenly spaced time column (``t``, ``time``, ``time_s``); units from ``name [unit]`` header
    cells. A column holding only text is skipped (noted in ``metadata["skipped"]``).

    Parameters
    ----------
    path : str or Path
        ``.csv``, ``.txt``, ``.csv.gz`` ... (gzip is recognised from the content).
    fs : float, optional
        Sampling rate [Hz]; needed when the file gives none, and must agree with the file's
        otherwise (see :data:`FS_TOLERANCE`).
    channels : str, int or sequence, optional
        Channels to keep (names or positions); default all.
    delimiter : str, optional
        Default: sniffed from the first data line (``,``, ``;``, tab or whitespace).
    fs_default : float, optional
        Sampling rate [Hz] used when neither ``fs`` nor the file gives one
        (``metadata["fs_source"]`` is then ``"default"``); default: fail.

    Returns
    -------
    Signal
        The samples, one column per channel, with the sampling rate, names, units and metadata.
    """
    import pandas as pd

    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"{path}: no such file")
    meta: dict[str, Any] = {"format": "csv"}
    skipped: list[str] = []
    file_rate: FileRate | None = None
    try:
        with _open_text(path) as fh:
            n_comment = 0
            first = ""
            for line in fh:
                s = line.strip()
                if s.startswith("#") or not s:
                    n_comment += 1
                    m = re.match(r"^#\s*([^=:]+?)\s*[=:]\s*(.+?)\s*$", s)
                    if m:
                        raw_key, value = m.group(1), m.group(2)
                        key = _norm(raw_key)
                        meta[key] = value
                        if file_rate is None and (key in _FS_KEYS or key in _DT_KEYS):
                            rate = _rate_from_text(key, value)
                            if rate is None or not _valid_rate(rate):
                                skipped.append(f"'# {raw_key} = {value}': not a sampling rate")
                            else:
                                file_rate = (rate, f"# {raw_key} header line")
                    continue
                first = s
                break
            if not first:
                raise DataFileError(f"{path}: no data rows")
            if delimiter is None:
                counts = {d: first.count(d) for d in (",", ";", "\t")}
                delimiter = max(counts, key=counts.get) if max(counts.values()) else r"\s+"
                if delimiter == r"\s+" and _float_or_none(first.split()[0]) is None:
                    # a header and no separator: one named column ("acc [m/s^2]") unless
                    # the data rows have several whitespace-separated numbers
                    second = next((ln.strip() for ln in fh if ln.strip()), "")
                    if len(second.split()) <= 1:
                        delimiter = ","
            fields = [f.strip().strip('"') for f in re.split(delimiter, first)]
            has_header = any(_float_or_none(f) is None for f in fields)
        with _open_text(path) as fh:
            frame = pd.read_csv(
                fh,
                sep=delimiter,
                comment="#",
                header=0 if has_header else None,
                skiprows=n_comment,
                engine="c" if delimiter != r"\s+" else "python",
                skip_blank_lines=True,
            )
    except DataFileError:
        raise
    except (
        OSError,
        EOFError,
        UnicodeError,
        ValueError,
        pd.errors.ParserError,
        gzip.BadGzipFile,
        zlib.error,
    ) as exc:
        raise DataFileError(f"{path}: not a readable delimited text file ({exc})") from None
    if has_header:
        raw_names = [str(c) for c in frame.columns]
    else:
        raw_names = [f"ch{i}" for i in range(frame.shape[1])]
    names, units = [], []
    for n in raw_names:
        m = _NAME_UNIT.match(n)
        names.append(m.group(1) if m else n.strip())
        units.append(m.group(2) if m else "")
    keep = []
    for j in range(frame.shape[1]):
        column = frame.iloc[:, j]
        if column.dtype.kind == "O" and column.notna().any():
            if pd.to_numeric(column, errors="coerce").notna().any():  # numbers and text
                raise DataFileError(f"{path}: non-numeric values in the data rows")
            skipped.append(f"column {names[j]!r}: text, not a signal")
            continue
        keep.append(j)
    try:
        values = frame.iloc[:, keep].to_numpy(dtype=float)
    except (TypeError, ValueError):
        raise DataFileError(f"{path}: non-numeric values in the data rows") from None
    names, units = [names[j] for j in keep], [units[j] for j in keep]
    time_idx = [i for i, n in enumerate(names) if _norm(n) in _TIME_KEYS]
    how = "no 'fs = ...' header line and no time column"
    if time_idx:
        i = time_idx[0]
        file_rate = _time_rate(values[:, i], f"time column '{names[i]}'", file_rate, path, skipped)
        rest = [j for j in range(len(names)) if j != i]
        values, names, units = values[:, rest], [names[j] for j in rest], [units[j] for j in rest]
    return _finish(
        path, values, file_rate, fs, fs_default, names, units, channels, meta, how, skipped
    )


def _float_or_none(s: str) -> float | None:
    try:
        return float(s)
    except ValueError:
        return None


def write_csv(path: str | Path, signal: Signal, *, precision: int = 9) -> Path:
    """Write a :class:`Signal` as CSV (gzipped when the name ends in ``.gz``).

    The first line is ``# fs = <rate>``; the header row has ``name [unit]`` for channels with a
    unit. :func:`read_csv` reads it back exactly to ``precision`` significant digits.

    Parameters
    ----------
    path : str or Path
        The file to write (gzipped when its name ends in ``.gz``); an existing file is replaced.
    signal : Signal
        The samples, sampling rate, channel names and units to write.
    precision : int
        Significant digits of each sample.

    Returns
    -------
    Path
        ``path``.
    """
    path = Path(path)
    header = [f"{c} [{u}]" if u else c for c, u in zip(signal.channels, signal.units, strict=True)]
    buf = _io.StringIO()
    buf.write(f"# fs = {signal.fs!r}\n")
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(header)
    np.savetxt(buf, signal.data, delimiter=",", fmt=f"%.{precision}g")
    text = buf.getvalue().encode()
    if path.suffix == ".gz":
        with gzip.open(path, "wb") as fh:
            fh.write(text)
    else:
        path.write_bytes(text)
    return path


# --------------------------------------------------------------------------------------------
# MATLAB


def _is_hdf5(path: Path) -> bool:
    with open(path, "rb") as fh:
        head = fh.read(128)
        fh.seek(512)
        sig = fh.read(8)
    return b"MATLAB 7.3" in head or sig == b"\x89HDF\r\n\x1a\n" or head[:8] == b"\x89HDF\r\n\x1a\n"


def _h5_value(f: Any, obj: Any) -> Any:
    """A MATLAB v7.3 dataset as a float array, a string, a list of strings, or None."""
    cls = obj.attrs.get("MATLAB_class", b"")
    cls = cls.decode() if isinstance(cls, bytes) else str(cls)
    if obj.attrs.get("MATLAB_empty", 0):
        return "" if cls == "char" else None
    if cls == "char" and obj.dtype.kind in "ui":
        rows = np.atleast_2d(np.asarray(obj[()]).T)  # column-major: a row per string
        strings = ["".join(chr(int(c)) for c in row).strip("\x00 ") for row in rows]
        return strings[0] if len(strings) == 1 else strings
    if cls == "cell" and obj.dtype.kind == "O":
        items = []
        for ref in np.asarray(obj[()]).T.ravel():
            target = f[ref]
            value = _h5_value(f, target) if hasattr(target, "dtype") else None
            if not isinstance(value, str):
                return None
            items.append(value)
        return items
    if obj.dtype.kind in "fiub":
        return np.asarray(obj[()], dtype=float).T  # MATLAB stores column-major
    return None


def _mat_v73_variables(path: Path, skipped: list[str]) -> list[tuple[str, Any]]:
    import h5py

    out: list[tuple[str, Any]] = []
    try:
        with h5py.File(path, "r") as f:

            def visit(name: str, obj: Any) -> None:
                if isinstance(obj, h5py.Dataset) and not name.startswith("#"):
                    value = _h5_value(f, obj)
                    dotted = name.replace("/", ".")
                    if value is None:
                        skipped.append(f"{dotted}: {obj.dtype} data, not read")
                    else:
                        out.append((dotted, value))

            f.visititems(visit)
    except Exception as exc:  # h5py raises OSError, KeyError, ValueError ... on bad files
        raise DataFileError(f"{path}: not a readable MATLAB v7.3 (HDF5) file ({exc})") from None
    return out


def _mat_v5_variables(path: Path, skipped: list[str]) -> tuple[list[tuple[str, Any]], str]:
    """Every variable of a v4/v5 MAT file in the order stored, duplicate names included
    (``scipy.io.loadmat`` keeps only the last of those)."""
    import scipy.io
    from scipy.io.matlab import MatReadError, matfile_version

    try:
        with open(path, "rb") as fh:
            major, _ = matfile_version(fh)
            if major != 1:  # v4: no struct, no duplicate
                raw = scipy.io.loadmat(path, squeeze_me=True, struct_as_record=False)
                return [(k, v) for k, v in raw.items() if not k.startswith("__")], "mat-v4"
            from scipy.io.matlab._mio5 import MatFile5Reader

            fh.seek(0)
            reader = MatFile5Reader(fh, squeeze_me=True, struct_as_record=False)
            reader.initialize_read()
            reader.read_file_header()
            out = []
            while not reader.end_of_stream():
                hdr, next_position = reader.read_var_header()
                name = "None" if hdr.name is None else hdr.name.decode("latin1")
                if name:  # an empty name is a MATLAB function workspace
                    try:
                        out.append((name, reader.read_var_array(hdr, process=True)))
                    except MatReadError as exc:
                        skipped.append(f"{name}: unreadable ({exc})")
                reader.mat_stream.seek(next_position)
    except Exception as exc:  # scipy raises MatReadError, IndexError, ValueError ... on bad files
        raise DataFileError(f"{path}: not a readable MATLAB .mat file ({exc})") from None
    return out, "mat-v5"


def _flatten(prefix: str, v: Any, out: list[tuple[str, Any]], skipped: list[str]) -> None:
    """A variable as (``struct.field`` name, value) pairs: float arrays, strings, lists of
    strings; what is none of them goes to ``skipped``."""
    if hasattr(v, "_fieldnames"):
        for k in v._fieldnames:
            _flatten(f"{prefix}.{k}", getattr(v, k), out, skipped)
    elif isinstance(v, str):
        out.append((prefix, v.strip()))
    elif isinstance(v, bytes):
        out.append((prefix, v.decode("latin1").strip()))
    elif isinstance(v, (bool, int, float, np.bool_, np.integer, np.floating)):
        out.append((prefix, np.asarray(float(v))))
    elif isinstance(v, np.ndarray):
        kind = v.dtype.kind
        if kind in "US":
            out.append((prefix, [str(s).strip() for s in v.ravel()]))
        elif kind == "O":
            items = list(v.ravel())
            texts = [
                "" if isinstance(s, np.ndarray) and s.size == 0 else s for s in items
            ]  # an empty char in a cell array
            if items and all(isinstance(s, str) for s in texts):
                out.append((prefix, [s.strip() for s in texts]))
            elif items and all(hasattr(s, "_fieldnames") for s in items):
                for i, s in enumerate(items):
                    _flatten(f"{prefix}({i + 1})", s, out, skipped)
            else:
                skipped.append(f"{prefix}: a cell array, not read")
        elif kind in "fiub":
            if v.size == 0:
                skipped.append(f"{prefix}: empty")
            else:
                out.append((prefix, v.astype(float)))
        elif kind == "c":
            skipped.append(f"{prefix}: complex values, not read")
        else:
            skipped.append(f"{prefix}: {v.dtype} data, not read")
    else:
        skipped.append(f"{prefix}: a {type(v).__name__}, not read")


def _uninformative(v: Any) -> str | None:
    """Why a variable carries no signal (all zeros, constant, no numbers); None if it does."""
    flat: list[tuple[str, Any]] = []
    _flatten("", v, flat, [])
    arrays = [a for _, a in flat if isinstance(a, np.ndarray) and a.size > 1]
    if not arrays:
        return "a duplicate name"
    finite = [a[np.isfinite(a)] for a in arrays]
    if any(a.size and a.max() != a.min() for a in finite):
        return None
    values = {float(a[0]) for a in finite if a.size}
    if values == {0.0}:
        return "all zeros"
    return f"constant ({values.pop():g})" if len(values) == 1 else "constant"


def _unique_variables(raw: list[tuple[str, Any]], skipped: list[str]) -> list[tuple[str, Any]]:
    """One variable per name: of several of the same name (allowed in MAT v5), the last one
    that is not all zeros or constant (else the last); the others are noted in ``skipped``."""
    positions: dict[str, list[int]] = {}
    for i, (name, _) in enumerate(raw):
        positions.setdefault(name, []).append(i)
    chosen = set()
    for name, idx in positions.items():
        if len(idx) == 1:
            chosen.add(idx[0])
            continue
        why = [_uninformative(raw[i][1]) for i in idx]
        informative = [k for k, w in enumerate(why) if w is None]
        pick = informative[-1] if informative else len(idx) - 1
        chosen.add(idx[pick])
        for k in range(len(idx)):
            if k != pick:
                skipped.append(
                    f"{name} ({_ordinal(k + 1)} of {len(idx)}): {why[k] or 'a duplicate name'};"
                    f" the {_ordinal(pick + 1)} is read"
                )
    return [raw[i] for i in sorted(chosen)]


_NAME_KEYS = (
    "name",
    "names",
    "label",
    "labels",
    "channel_name",
    "channel_names",
    "channelnames",
    "chan_names",
    "signalname",
    "signal_name",
    "signalnames",
    "signal_names",
    "titles",
    "channels",
)
#: At the top level of a file only the plural ones name channels (a lone ``name`` seldom does).
_TOP_NAME_KEYS = tuple(k for k in _NAME_KEYS if k.endswith("s"))
_UNIT_KEYS = ("unit", "units", "unit_string", "unitstring", "unit_name", "unitname")
#: LMS Test.Lab: the channel names and the unit of ``<struct>.y_values.values``.
_LMS_FIELDS = ("function_record.name", "y_values.quantity.label")
_DEWESOFT_TIME = re.compile(r"^data\d*_time(_|$)")


@dataclass
class _Block:
    """A data variable's columns: (n, k) samples, their names and units."""

    var: str
    data: np.ndarray
    names: list[str]
    units: list[str]
    rule: str = ""


def _parent(dotted: str) -> str:
    return dotted.rpartition(".")[0]


def _digits(name: str) -> str:
    m = re.search(r"(\d+)$", name.split(".")[0])
    return m.group(1) if m else ""


def _lms_target(dotted: str) -> str | None:
    low = dotted.lower()
    for suffix in _LMS_FIELDS:
        if low == suffix or low.endswith("." + suffix):
            root = dotted[: len(dotted) - len(suffix)].rstrip(".")
            return f"{root}.y_values.values" if root else "y_values.values"
    return None


def _header_target(
    dotted: str, count: int, blocks: list[_Block], named: dict[str, _Block]
) -> tuple[_Block | None, str, str]:
    """The data block that the names or units at ``dotted`` (``count`` of them) describe:
    (block or None, the rule that found it, why none did)."""
    parent = _parent(dotted)
    by_var = {b.var.lower(): b for b in blocks}
    explicit, rule = _lms_target(dotted), "LMS Test.Lab"
    root = dotted.split(".")[0]
    m = re.fullmatch(r"(.+)_header", root, flags=re.IGNORECASE)
    if explicit is None and m and parent == root:
        explicit, rule = f"{m.group(1)}_Data", "Channel_N_Header / Channel_N_Data"
    if explicit is not None:
        block = by_var.get(explicit.lower())
        if block is None:
            return None, "", f"no {explicit} to apply them to"
        if count not in (1, block.data.shape[1]):
            return None, "", f"for the {block.data.shape[1]} columns of {block.var}"
        return block, rule, ""
    if parent in named and count in (1, named[parent].data.shape[1]):
        return named[parent], named[parent].rule, ""
    siblings = [b for b in blocks if parent and _parent(b.var) == parent]
    top = [b for b in blocks if "." not in b.var]
    for group, where in ((siblings, "beside them"), (top, "at the top level")):
        hits = [b for b in group if b.data.shape[1] == count]
        if len(hits) > 1 and _digits(root):
            hits = [b for b in hits if _digits(b.var) == _digits(root)] or hits
        if len(hits) == 1:
            rule = f"header struct {root}" if parent else "header variables"
            return hits[0], rule, ""
        if len(hits) > 1:
            shown = ", ".join(b.var for b in hits)
            return None, "", f"{len(hits)} matrices with {count} columns {where} ({shown})"
        if count == 1 and len(group) == 1:  # one unit for every column of the only block
            return group[0], f"header struct {root}" if parent else "header variables", ""
    return None, "", f"no data matrix with {count} columns"


def _interpret_mat(
    path: Path, flat: list[tuple[str, Any]], skipped: list[str]
) -> tuple[list[_Block], FileRate | None, dict[str, Any]]:
    """The data blocks, the file's rate and the header fields of a MAT file's variables."""
    values = dict(flat)
    lower = {k.lower(): k for k in values}
    header: dict[str, Any] = {}
    rates: list[tuple[int, float, str]] = []  # (0 a rate, 1 an interval; Hz; where)
    times: list[tuple[str, np.ndarray]] = []
    labels: list[tuple[str, list[str]]] = []
    unit_lists: list[tuple[str, list[str]]] = []
    arrays: dict[str, np.ndarray] = {}

    def sibling(dotted: str, name: str) -> Any:
        parent = _parent(dotted)
        return values.get(lower.get(f"{parent}.{name}".lstrip(".").lower(), ""))

    for dotted, v in flat:
        parent = _parent(dotted)
        key = _norm(dotted.rpartition(".")[2])
        low = dotted.lower()
        on_x_axis = "x_values" in low.split(".")
        if isinstance(v, (str, list)):
            strings = [v] if isinstance(v, str) else v
            if (key in _FS_KEYS or key in _DT_KEYS) and len(strings) == 1:
                rate = _rate_from_text(key, strings[0])
                if rate is not None and _valid_rate(rate):
                    rates.append((0 if key in _FS_KEYS else 1, rate, dotted))
                else:
                    skipped.append(f"{dotted}: {strings[0]!r} is not a sampling rate")
                header[dotted] = strings[0]
            elif _lms_target(dotted) and low.endswith("quantity.label"):
                unit_lists.append((dotted, strings))
            elif (
                key in (_NAME_KEYS if parent else _TOP_NAME_KEYS)
                and not on_x_axis
                and ("quantity" not in low.split("."))
            ):
                labels.append((dotted, strings))
            elif key in _UNIT_KEYS and not on_x_axis:
                unit_lists.append((dotted, strings))
            else:
                if isinstance(v, str) and len(v) <= 200:
                    header[dotted] = v
                if not parent and key != "isi_units":  # isi_units goes with isi
                    skipped.append(f"{dotted}: text, not a signal")
            continue
        a = np.asarray(v, dtype=float)
        if a.size == 1:
            x = float(a.ravel()[0])
            header[dotted] = x
            if key in _FS_KEYS:
                rates.append((0, x, dotted))
            elif key in _DT_KEYS or key == "isi":
                scale = 1.0
                if key == "isi":  # AcqKnowledge/Biopac: the interval in isi_units
                    scale = _TIME_UNITS.get(_norm(str(sibling(dotted, "isi_units") or "?")))
                    if scale is None:
                        skipped.append(f"{dotted}: an interval in no known unit (isi_units)")
                        continue
                if on_x_axis:  # LMS: an abscissa in Hz is a spectrum's
                    label = sibling(dotted, "quantity.label")
                    if isinstance(label, str) and _norm(label) in ("hz", "1/s", "rpm"):
                        skipped.append(f"{dotted}: an abscissa in {label}, not a time step")
                        continue
                if x > 0:
                    rates.append((1, 1.0 / (x * scale), dotted))
                else:
                    skipped.append(f"{dotted}: {x:g} is not a sampling interval")
            continue
        if (key in _FS_KEYS or key in _DT_KEYS) and np.all(a == a.ravel()[0]):
            x = float(a.ravel()[0])  # one rate per channel, all the same
            if x > 0:
                rates.append((0, x, dotted) if key in _FS_KEYS else (1, 1.0 / x, dotted))
            continue
        squeezed = a.squeeze()
        if squeezed.ndim == 1 and (
            key in _TIME_KEYS or _DEWESOFT_TIME.match(key) or (on_x_axis and key == "values")
        ):
            times.append((dotted, squeezed))
            continue
        if squeezed.ndim > 2:
            skipped.append(f"{dotted}: a {squeezed.ndim}-D array, not read")
            continue
        arrays[dotted] = squeezed

    if not arrays:
        raise DataFileError(f"{path}: no numeric signal variables")
    n = max(max(a.shape) for a in arrays.values())
    blocks: list[_Block] = []
    for dotted, a in arrays.items():
        if a.ndim == 1:
            if a.size == n:
                blocks.append(_Block(dotted, a[:, np.newaxis], [dotted], [""]))
            else:
                skipped.append(f"{dotted}: {a.size} values, not the {n} samples of the signal")
            continue
        m = a if a.shape[0] == n else (a.T if a.shape[1] == n else None)
        if m is None:
            skipped.append(
                f"{dotted}: shape {a.shape[0]}x{a.shape[1]}, no axis of the signal's {n} samples"
            )
            continue
        k = m.shape[1]
        blocks.append(_Block(dotted, m, [f"{dotted}_{j + 1}" for j in range(k)], [""] * k))

    # names and units from the header, where their count matches the data's columns
    named: dict[str, _Block] = {}
    for dotted, strings in labels:
        block, rule, why = _header_target(dotted, len(strings), blocks, named)
        if block is not None and block.data.shape[1] != len(strings):
            block, why = None, f"for the {block.data.shape[1]} columns of {block.var}"
        if block is None:
            skipped.append(f"{dotted}: {len(strings)} names, {why}; not applied")
            continue
        if len(set(strings)) != len(strings):
            skipped.append(f"{dotted}: the names are not distinct; not applied")
            continue
        block.names = [s or default for s, default in zip(strings, block.names, strict=True)]
        block.rule = rule
        named[_parent(dotted)] = block
    for dotted, strings in unit_lists:
        block, rule, why = _header_target(dotted, len(strings), blocks, named)
        if block is None:
            skipped.append(f"{dotted}: {len(strings)} units, {why}; not applied")
            continue
        block.units = list(strings) if len(strings) > 1 else strings * block.data.shape[1]
        block.rule = block.rule or rule

    # a channel in seconds that counts evenly upwards is a time base (B&K PULSE's channel 1)
    for block in list(blocks):
        if block.data.shape[1] == 1 and _norm(block.units[0]) in ("s", "sec", "seconds"):
            step = np.diff(block.data[:, 0])
            if step.size and np.all(step > 0) and np.ptp(step) <= 1e-3 * np.median(step):
                blocks.remove(block)
                times.append((block.var, block.data[:, 0]))

    file_rate: FileRate | None = None
    for _, rate, origin in sorted(rates, key=lambda r: r[0]):
        if not _valid_rate(rate):
            skipped.append(f"{origin}: {rate:g} is not a sampling rate")
        elif file_rate is None:
            file_rate = (rate, origin)
        elif not _agree(rate, file_rate[0]):
            skipped.append(
                f"{origin}: {rate:g} Hz, not the {file_rate[0]:g} Hz of {file_rate[1]}; not used"
            )
    for origin, t in times:
        if t.size != n:
            skipped.append(f"{origin}: a time base of {t.size} samples, not {n}")
        else:
            file_rate = _time_rate(t, f"time vector {origin}", file_rate, path, skipped)
    rules = [b.rule for b in blocks if b.rule]
    if any(_DEWESOFT_TIME.match(_norm(o.split(".")[-1])) for o, _ in times):
        rules.append("DEWESoft (Data1_<channel>, Data1_time_<channel>)")
    header["layout"] = "; ".join(dict.fromkeys(rules)) or "variables"
    return blocks, file_rate, header


def _distinct(names: list[str], blocks: list[_Block]) -> list[str]:
    """Channel names made distinct across variables: a header name that another variable also
    gives is prefixed with its variable's name."""
    out = list(names)
    owners = [b.var for b in blocks for _ in b.names]
    seen: dict[str, int] = {}
    for name in out:
        seen[name] = seen.get(name, 0) + 1
    for i, name in enumerate(out):
        if seen[name] > 1 and not name.startswith(owners[i]):
            out[i] = f"{owners[i]}.{name}"
    counts: dict[str, int] = {}
    for i, name in enumerate(out):  # still the same (a matrix's own names): number them
        counts[name] = counts.get(name, 0) + 1
        if counts[name] > 1:
            out[i] = f"{name}~{counts[name]}"
    return out


def read_mat(
    path: str | Path,
    *,
    fs: float | None = None,
    channels: Channels = None,
    fs_default: float | None = None,
) -> Signal:
    """Read a MATLAB ``.mat`` file, v4/v5 (scipy) or v7.3 (HDF5, ``h5py``).

    Every numeric vector or matrix whose long axis has the signal length (the longest) is data:
    a vector is a channel named after its variable, a matrix ``X`` with k columns gives channels
    ``X_1 .. X_k`` (MATLAB's column numbers), unless a header names them. Struct fields are named
    ``struct.field``; field names are matched case-insensitively. A file may hold several
    variables of one name (MAT v5 allows it; ``scipy.io.loadmat`` keeps the last): the last that
    is not all zeros or constant is read. What is not read is listed, with the reason, in
    ``metadata["skipped"]``; ``metadata["layout"]`` says which layout named the channels and
    ``metadata["header"]`` holds the scalar and text fields.

    The rate is a scalar (or text, ``"38400,0"``) named like a rate (``fs``, ``Fs``,
    ``SampleRate``, ``Sample_rate``, ``SampFreq``, ``SampleFrequency``, ``sr`` ...) or an interval
    (``dt``, ``XInc``, ``increment``, ``isi`` with ``isi_units``), anywhere in the file (rates
    before intervals, then file order), else an evenly spaced time vector (``t``, ``time``,
    ``Data1_time_<ch>``, ``x_values.values``, a channel in ``s``). A rate that disagrees with the
    one used is noted in ``skipped``.

    Layouts recognised (the sources that document them in brackets):

    * a header struct, e.g. ``Head_1`` with ``SampFreq``, ``XInc``, ``Name`` (a cell array or
      char matrix, or one string) and ``Unit``, beside its data ``Data1`` (n_samples x
      n_channels); a header's names or units apply to the data matrix (or vector) with as many
      columns, next to it in its struct or at the top level (of several, the one sharing the
      header's number); a single unit applies to every column (written by libmatio-based DAQ
      software; a file of this kind also stores a zero-filled ``Data1`` before the real one);
    * Siemens/LMS Test.Lab: a struct (``Signal``, ``Signal_0`` ...) with ``x_values.increment``
      (``start_value``, ``number_of_values``, ``quantity.label``), ``y_values.values``
      (n_samples x n_channels), ``y_values.quantity.label`` (the unit) and
      ``function_record.name`` (the channel names); an abscissa in Hz (a spectrum) gives no
      rate [public scripts reading Test.Lab exports, e.g. the KAIST vibration data set's];
    * B&K PULSE: ``File_Header.SampleFrequency`` (text), ``Channel_<n>_Header.SignalName`` and
      ``.Unit`` for ``Channel_<n>_Data``; a channel in ``s`` is the time base [cftscal's PULSE
      reader and its tests]. Any ``<X>_Header`` struct names ``<X>_Data`` the same way;
    * DEWESoft: channel vectors ``Data1_<channel>``, their time vectors ``Data1_time_<channel>``
      and ``Sample_rate`` [public scripts loading DEWESoft MATLAB exports];
    * AcqKnowledge/Biopac: ``data`` (n_samples x n_channels), ``labels``, ``units``, ``isi``
      with ``isi_units`` [the AcqKnowledge manual, MATLAB export];
    * AnyWave: ``data`` (channels x samples), ``channels`` (labels), ``sr`` [AnyWave's wiki];
    * generic: ``fs``/``Fs``/``SampleRate``/``dt`` scalars and ``names``/``labels``/
      ``units`` variables.

    Not recognised: LabChart's concatenated ``data`` with ``datastart``/``dataend`` (read as
    one long channel, if at all), DEWESoft's per-channel ``.info`` structs, and HBM catman's MAT
    export as such (not verified: written as ``Channel_N_Header``/``Channel_N_Data`` it reads as
    PULSE's).

    Parameters
    ----------
    path : str or Path
        The ``.mat`` file (v4, v5 or v7.3).
    fs : float, optional
        Sampling rate [Hz]; needed when the file gives none, and must agree with the file's
        otherwise (see :data:`FS_TOLERANCE`).
    channels : str, int or sequence, optional
        Channels to keep (names, ``X_1`` for a matrix's columns, or positions); default all.
    fs_default : float, optional
        Sampling rate [Hz] used when neither ``fs`` nor the file gives one
        (``metadata["fs_source"]`` is then ``"default"``); default: fail.

    Returns
    -------
    Signal
        The samples, one column per channel, with the sampling rate, names, units and metadata.
    """
    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"{path}: no such file")
    skipped: list[str] = []
    if _is_hdf5(path):
        flat, fmt = _mat_v73_variables(path, skipped), "mat-v7.3"
    else:
        raw, fmt = _mat_v5_variables(path, skipped)
        flat = []
        for name, value in _unique_variables(raw, skipped):
            _flatten(name, value, flat, skipped)
    blocks, file_rate, header = _interpret_mat(path, flat, skipped)
    if not blocks:
        raise DataFileError(f"{path}: no numeric signal variables")
    names = _distinct([name for b in blocks for name in b.names], blocks)
    units = [unit for b in blocks for unit in b.units]
    data = np.column_stack([b.data for b in blocks])
    layout = header.pop("layout")
    meta = {"format": fmt, "layout": layout, "header": header}
    how = "no fs, dt or time variable"
    return _finish(
        path, data, file_rate, fs, fs_default, names, units, channels, meta, how, skipped
    )


# --------------------------------------------------------------------------------------------
# WAV, TDMS, UFF


def read_wav(
    path: str | Path,
    *,
    fs: float | None = None,
    channels: Channels = None,
    fs_default: float | None = None,
) -> Signal:
    """Read a WAV file (soundfile); samples as float in [-1, 1] for integer formats.

    The rate comes from the header (``fs_origin`` ``"WAV header"``); a given ``fs`` must agree
    with it. Channels are named ``ch0, ch1, ...``.

    Parameters
    ----------
    path : str or Path
        The ``.wav`` file.
    fs : float, optional
        Sampling rate [Hz]; must agree with the header's (see :data:`FS_TOLERANCE`).
    channels : str, int or sequence, optional
        Channels to keep (names ``ch0, ch1, ...`` or positions); default all.
    fs_default : float, optional
        Sampling rate [Hz] used when neither ``fs`` nor the file gives one (a WAV header
        always does).

    Returns
    -------
    Signal
        The samples, one column per channel, with the sampling rate, names, units and metadata.
    """
    import soundfile as sf

    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"{path}: no such file")
    try:
        data, rate = sf.read(path, dtype="float64", always_2d=True)
        info = sf.info(path)
    except (RuntimeError, sf.LibsndfileError, TypeError) as exc:
        raise DataFileError(f"{path}: not a readable WAV file ({exc})") from None
    names = [f"ch{i}" for i in range(data.shape[1])]
    meta = {"format": "wav", "subtype": info.subtype}
    file_rate = (float(rate), "WAV header") if _valid_rate(rate) else None
    return _finish(
        path,
        data,
        file_rate,
        fs,
        fs_default,
        names,
        [""] * len(names),
        channels,
        meta,
        "WAV header",
    )


#: What a TDMS channel of each numpy dtype kind holds, when it is not a signal.
_NOT_SIGNAL_KINDS = {"M": "timestamps", "m": "durations", "U": "text", "S": "text", "O": "text"}


def read_tdms(
    path: str | Path,
    *,
    fs: float | None = None,
    channels: Channels = None,
    fs_default: float | None = None,
) -> Signal:
    """Read an NI TDMS file (npTDMS).

    Channels are named ``group/channel`` (a bare channel name selects it when unique); the rate is
    ``1 / wf_increment`` (NI waveform property) or a ``fs``/``sampling_rate`` property of the
    first channel, its group or the file (``fs_origin`` says which); the unit is the
    ``unit_string`` property. Channels of a different length or ``wf_increment`` than the first
    selected one, and channels of text or timestamps, are left out and listed in
    ``metadata["skipped"]``.

    Parameters
    ----------
    path : str or Path
        The ``.tdms`` file.
    fs : float, optional
        Sampling rate [Hz]; needed when the file gives none, and must agree with the file's
        otherwise (see :data:`FS_TOLERANCE`).
    channels : str, int or sequence, optional
        Channels to keep (``group/channel`` names, a channel name unique in the file, or
        positions); default all.
    fs_default : float, optional
        Sampling rate [Hz] used when neither ``fs`` nor the file gives one
        (``metadata["fs_source"]`` is then ``"default"``); default: fail.

    Returns
    -------
    Signal
        The samples, one column per channel, with the sampling rate, names, units and metadata.
    """
    from nptdms import TdmsFile

    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"{path}: no such file")
    try:
        f = TdmsFile.read(path)
    except Exception as exc:  # npTDMS raises plain ValueError/KeyError/struct.error
        raise DataFileError(f"{path}: not a readable TDMS file ({exc})") from None
    skipped: list[str] = []
    entries = []
    for g in f.groups():
        for c in g.channels():
            name = f"{g.name}/{c.name}"
            arr = np.asarray(c[:])
            if not arr.size:
                skipped.append(f"{name}: empty")
            elif arr.dtype.kind in "fiub":
                entries.append((name, arr.astype(float), c, g))
            else:
                what = _NOT_SIGNAL_KINDS.get(arr.dtype.kind, f"{arr.dtype} values")
                skipped.append(f"{name}: {what}, not a signal")
    if not entries:
        raise DataFileError(f"{path}: no numeric channels")
    if channels is not None:
        # select first so that channels of other lengths elsewhere do not matter
        names_all = [e[0] for e in entries]
        probe = Signal(np.zeros((1, len(entries))), 1.0, tuple(names_all))
        keys = [channels] if isinstance(channels, (str, int)) else list(channels)
        entries = [entries[probe.index(k)] for k in keys]
    first = entries[0]
    n = first[1].size
    file_rate: FileRate | None = None
    chain = [
        (first[2].properties, f"channel {first[0]}"),
        (first[3].properties, f"group {first[3].name}"),
        (f.properties, "file"),
    ]
    for props, where in chain:
        low = {_norm(str(k)): (str(k), v) for k, v in props.items()}
        inc = low.get("wf_increment", (None, None))[1]
        if inc is not None and _valid_rate(inc):
            file_rate = (1.0 / float(inc), f"wf_increment ({where})")
            break
        hit = next((low[k] for k in _FS_KEYS if k in low), None)
        if hit is not None and _valid_rate(hit[1]):
            file_rate = (float(hit[1]), f"{hit[0]} property ({where})")
            break
    kept = [first]
    for e in entries[1:]:
        inc = e[2].properties.get("wf_increment")
        if e[1].size != n:
            skipped.append(f"{e[0]}: {e[1].size} samples, not the {n} of {first[0]}")
        elif (
            file_rate is not None
            and file_rate[1].startswith("wf_increment")
            and _valid_rate(inc)
            and not _agree(1.0 / float(inc), file_rate[0])
        ):
            skipped.append(f"{e[0]}: {1.0 / float(inc):g} Hz, not the {file_rate[0]:g} Hz of "
                           f"{first[0]}")  # fmt: skip
        else:
            kept.append(e)
    names = [e[0] for e in kept]
    units = [str(e[2].properties.get("unit_string", "")) for e in kept]
    data = np.column_stack([e[1] for e in kept])
    how = "no wf_increment or sampling-rate property"
    meta = {"format": "tdms"}
    return _finish(path, data, file_rate, fs, fs_default, names, units, None, meta, how, skipped)


def read_uff(
    path: str | Path,
    *,
    fs: float | None = None,
    channels: Channels = None,
    fs_default: float | None = None,
) -> Signal:
    """Read the time-response (function type 1) datasets of type 58 of a UFF/UNV file (pyuff).

    Each dataset is a channel named by its ``id1`` line (or ``node<rsp_node>:<rsp_dir>`` when
    empty); the rate is ``1 / abscissa_inc`` (``fs_origin`` ``"abscissa_inc"``); the unit is the
    ordinate axis label. Other datasets, and time responses of another length or increment than
    the first, are listed in ``metadata["skipped"]``.

    Parameters
    ----------
    path : str or Path
        The ``.uff`` or ``.unv`` file.
    fs : float, optional
        Sampling rate [Hz]; needed when the file gives none, and must agree with the file's
        otherwise (see :data:`FS_TOLERANCE`).
    channels : str, int or sequence, optional
        Channels to keep (names or positions); default all.
    fs_default : float, optional
        Sampling rate [Hz] used when neither ``fs`` nor the file gives one
        (``metadata["fs_source"]`` is then ``"default"``); default: fail.

    Returns
    -------
    Signal
        The samples, one column per channel, with the sampling rate, names, units and metadata.
    """
    import pyuff

    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"{path}: no such file")
    skipped: list[str] = []
    try:
        uff = pyuff.UFF(str(path))
        types = [int(t) for t in uff.get_set_types()]
        sets = [(i, uff.read_sets(i)) for i, t in enumerate(types) if t == 58]
    except Exception as exc:  # pyuff raises a variety of plain exceptions on bad input
        raise DataFileError(f"{path}: not a readable UFF file ({exc})") from None
    for i, t in enumerate(types):
        if t != 58:
            skipped.append(f"dataset {i + 1} (type {t}): not a type-58 function")
    time_sets = []
    for i, s in sets:
        func_type = int(s.get("func_type", 0))
        if func_type == 1:
            time_sets.append((i, s))
        else:
            label = str(s.get("id1", "")).strip() or f"dataset {i + 1}"
            skipped.append(f"{label} (type 58): function type {func_type}, not a time response")
    if not time_sets:
        raise DataFileError(f"{path}: no type-58 time-response datasets")
    n = len(time_sets[0][1]["data"])
    inc = float(time_sets[0][1].get("abscissa_inc", 0.0) or 0.0)
    kept = []
    names: list[str] = []
    for _, s in time_sets:
        label = str(s.get("id1", "")).strip()
        if not label or label.lower() == "none" or label in names:
            label = f"node{s.get('rsp_node', 0)}:{s.get('rsp_dir', 0)}"
        step = float(s.get("abscissa_inc", 0.0) or 0.0)
        if len(s["data"]) != n:
            skipped.append(f"{label}: {len(s['data'])} samples, not the {n} of the first")
        elif inc > 0 and step > 0 and not _agree(step, inc):
            skipped.append(f"{label}: abscissa_inc {step:g} s, not the first's {inc:g} s")
        else:
            kept.append(s)
            names.append(label)
    file_rate = (1.0 / inc, "abscissa_inc") if inc > 0 else None
    units = [str(s.get("ordinate_axis_units_lab", "")).strip() for s in kept]
    data = np.column_stack([np.real(np.asarray(s["data"], dtype=complex)) for s in kept])
    return _finish(
        path,
        data,
        file_rate,
        fs,
        fs_default,
        names,
        units,
        channels,
        {"format": "uff58"},
        "no abscissa increment",
        skipped,
    )


#: Order of the channels of a simulated response: what a sensor measures first.
_KINDS = (("acceleration", "acc", "/s^2"), ("velocity", "vel", "/s"), ("displacement", "disp", ""))


def read_netcdf(
    path: str | Path,
    *,
    fs: float | None = None,
    channels: Channels = None,
    fs_default: float | None = None,
) -> Signal:
    """Read a NetCDF (``.nc``) or Zarr (``.zarr``) file that gearvib wrote.

    A simulated response (``gearvib simulate``, :meth:`Response.to_xarray`) gives the channels
    ``acc_<dof>``, ``vel_<dof>`` and ``disp_<dof>`` of every DOF, the casing sensor's
    acceleration first (``acc_y_h`` with a housing, else ``acc_y_p``), then ``dte``,
    ``mesh_force`` and the other time series; a :meth:`Signal.to_xarray` file gives its own
    channels. The sampling rate is the file's ``fs`` attribute, or the time coordinate's step.

    Parameters
    ----------
    path : str or Path
        The ``.nc`` file, or the ``.zarr`` directory or file.
    fs : float, optional
        Sampling rate [Hz]; needed when the file gives none, and must agree with the file's
        otherwise (see :data:`FS_TOLERANCE`).
    channels : str, int or sequence, optional
        Channels to keep (names or positions); default all.
    fs_default : float, optional
        Sampling rate [Hz] used when neither ``fs`` nor the file gives one
        (``metadata["fs_source"]`` is then ``"default"``); default: fail.

    Returns
    -------
    Signal
        The samples, one column per channel, with the sampling rate, names, units and metadata.
    """
    import xarray as xr

    path = Path(path)
    try:
        if path.is_dir() or path.name.lower().endswith(".zarr"):
            ds = xr.open_zarr(path)
        else:
            ds = xr.open_dataset(path)
    except Exception as exc:  # netCDF4, h5netcdf and zarr raise many kinds of errors
        raise DataFileError(f"{path}: not a readable NetCDF/Zarr file ({exc})") from None
    skipped: list[str] = []
    with ds:
        names: list[str] = []
        units: list[str] = []
        cols: list[np.ndarray] = []
        used: set[str] = set()
        if "signal" in ds and ds["signal"].dims == ("time", "channel"):
            da = ds["signal"]
            used.add("signal")
            names = [str(c) for c in da["channel"].values]
            unit = da["unit"].values if "unit" in da.coords else [""] * len(names)
            units = [str(u) for u in unit]
            cols = [np.asarray(da.values[:, i], float) for i in range(len(names))]
        elif "acceleration" in ds and "dof" in ds.dims:
            dofs = [str(d) for d in ds["dof"].values]
            first = "y_h" if "y_h" in dofs else "y_p"
            order = [first] + [d for d in dofs if d != first]
            for var, prefix, suffix in _KINDS:
                if var not in ds:
                    continue
                used.add(var)
                values = np.asarray(ds[var].values, float)
                for d in order:
                    base = "rad" if d.startswith("theta") else "m"
                    names.append(f"{prefix}_{d}")
                    units.append(base + suffix)
                    cols.append(values[:, dofs.index(d)])
            for var in ds.data_vars:
                if ds[var].dims == ("time",):
                    used.add(str(var))
                    names.append(str(var))
                    units.append(str(ds[var].attrs.get("units", "")))
                    cols.append(np.asarray(ds[var].values, float))
        else:
            raise DataFileError(
                f"{path}: no gearvib signal in the file (expected a 'signal' variable on "
                "(time, channel) or a simulated response with 'acceleration' on (time, dof))"
            )
        for var in ds.data_vars:
            if str(var) not in used:
                skipped.append(f"{var}: dims {tuple(ds[var].dims)}, not a time series")
        file_rate: FileRate | None = None
        if _valid_rate(ds.attrs.get("fs")):
            file_rate = (float(ds.attrs["fs"]), "fs attribute")
        elif "signal" in ds and _valid_rate(ds["signal"].attrs.get("fs")):
            file_rate = (float(ds["signal"].attrs["fs"]), "signal.fs attribute")
        elif "time" in ds.coords:
            time = np.asarray(ds["time"].values, float)
            file_rate = (_fs_from_time(time, path), "time coordinate")
        meta = {"format": "netcdf", **{k: v for k, v in ds.attrs.items() if isinstance(v, str)}}
    data = np.column_stack(cols) if cols else np.zeros((0, 0))
    return _finish(
        path,
        data,
        file_rate,
        fs,
        fs_default,
        names,
        units,
        channels,
        meta,
        "no fs attribute or time axis",
        skipped,
    )


def join_channels(signals: Sequence[Signal], *, labels: Sequence[str] | None = None) -> Signal:
    """One multichannel record from records written one channel (or a few) per file.

    A DAQ that writes each channel of a run to its own file gives files of one record: the same
    rate, the same number of samples, the same start. Their channels are put side by side;
    names that would repeat (``ch0`` of every file) are prefixed with the file's label.

    Parameters
    ----------
    signals : sequence of Signal
        The parts, in channel order.
    labels : sequence of str, optional
        A label per part, for names and errors (default: each part's file stem, from its
        ``metadata["path"]``, else ``part<i>``).

    Returns
    -------
    Signal
        All channels, the common rate, and metadata ``{"parts": [...], "format": ...}``.

    Raises
    ------
    DataFileError
        Parts of different sampling rates or lengths (each named).
    """
    parts = list(signals)
    if not parts:
        raise ParameterError("signals", "none", "one or more Signals")
    for i, p in enumerate(parts):
        if not isinstance(p, Signal):
            raise ParameterError(f"signals[{i}]", type(p).__name__, "a Signal")
    if labels is None:
        labels = [
            Path(str(p.metadata.get("path", f"part{i}"))).name.split(".")[0]
            for i, p in enumerate(parts)
        ]
    labels = [str(v) for v in labels]
    if len(labels) != len(parts):
        raise ParameterError("labels", labels, f"{len(parts)} labels, one per part")
    first = parts[0]
    for label, p in zip(labels[1:], parts[1:], strict=True):
        if not _agree(p.fs, first.fs):
            raise DataFileError(
                f"{label}: sampled at {p.fs:g} Hz, but {labels[0]} at {first.fs:g} Hz: "
                "not channels of one record"
            )
        if p.n_samples != first.n_samples:
            raise DataFileError(
                f"{label}: {p.n_samples} samples, but {labels[0]} has {first.n_samples}: "
                "not channels of one record"
            )
    names = [c for p in parts for c in p.channels]
    repeated = {n for n in names if names.count(n) > 1}
    out_names = [
        (f"{label}/{c}" if c in repeated or p.n_channels == 1 and c.startswith("ch") else c)
        for label, p in zip(labels, parts, strict=True)
        for c in p.channels
    ]
    if len(set(out_names)) != len(out_names):  # labels themselves repeat
        out_names = [f"{i}:{n}" for i, n in enumerate(out_names)]
    meta = {
        "format": first.metadata.get("format", ""),
        "parts": [
            str(p.metadata.get("path", label)) for label, p in zip(labels, parts, strict=True)
        ],
        "fs_source": first.metadata.get("fs_source", "argument"),
        "fs_origin": first.metadata.get("fs_origin", ""),
        "skipped": [s for p in parts for s in p.metadata.get("skipped", [])],
    }
    return Signal(
        np.column_stack([p.data for p in parts]),
        first.fs,
        tuple(out_names),
        tuple(u for p in parts for u in p.units),
        meta,
    )


def _fmt_of(path: Path, format: str | None) -> str:
    if format is not None:
        if format not in set(SIGNAL_FORMATS.values()):
            raise ParameterError("format", format, ", ".join(sorted(set(SIGNAL_FORMATS.values()))))
        return format
    name = path.name.lower()
    for ext in sorted(SIGNAL_FORMATS, key=len, reverse=True):
        if name.endswith(ext):
            return SIGNAL_FORMATS[ext]
    raise ParameterError("file", path.name, "a file ending in " + ", ".join(SIGNAL_FORMATS))


def read_signal(
    path: str | Path,
    *,
    fs: float | None = None,
    channels: Channels = None,
    format: str | None = None,
    fs_default: float | None = None,
) -> Signal:
    """Read any supported file into a :class:`Signal`, by its extension (or ``format``).

    ``metadata["fs_source"]`` says where the rate came from (``"argument"``, ``"file"`` or
    ``"default"``), ``metadata["fs_origin"]`` which field, and ``metadata["skipped"]`` lists what
    the file holds but was not read, with the reason.

    Parameters
    ----------
    path : str or Path
        The file.
    fs : float, optional
        Sampling rate [Hz]; needed when the file gives none, and must agree with the file's
        otherwise (relative difference at most :data:`FS_TOLERANCE`).
    channels : str, int or sequence, optional
        Channels to keep; default all.
    format : {"csv", "mat", "wav", "tdms", "uff", "netcdf"}, optional
        Override the extension (``netcdf`` reads ``.nc`` and ``.zarr``: gearvib's own output).
    fs_default : float, optional
        Sampling rate [Hz] used when neither ``fs`` nor the file gives one
        (``metadata["fs_source"]`` is then ``"default"``); default: fail.

    Returns
    -------
    Signal
        The samples, one column per channel, with the sampling rate, names, units and metadata.

    Raises
    ------
    DataFileError
        Unreadable or corrupt file, no sampling rate anywhere (and no ``fs_default``), or a
        ``fs`` that contradicts the file's.
    ParameterError
        Unknown channel, bad ``fs`` or ``fs_default``.
    FileNotFoundError
        No such file.
    """
    path = Path(path)
    if not path.exists():
        raise FileNotFoundError(f"{path}: no such file")
    reader = {
        "csv": read_csv,
        "mat": read_mat,
        "wav": read_wav,
        "tdms": read_tdms,
        "uff": read_uff,
        "netcdf": read_netcdf,
    }[_fmt_of(path, format)]
    return reader(path, fs=fs, channels=channels, fs_default=fs_default)
