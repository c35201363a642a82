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
    DataFileError
        A file that cannot be read as a signal.

A :class:`Signal` is what every reader here returns and what the signal analysis
(:mod:`gearvib.signal`) consumes, one channel at a time: ``data`` of shape (n_samples,
n_channels), the sampling rate ``fs`` [Hz], channel names and units, and metadata. The sampling
rate comes from, in order: the ``fs`` argument, the file (a header field, a ``fs``/``dt``
variable, a TDMS ``wf_increment``, a UFF abscissa increment, the WAV header), or an evenly spaced
time column/variable. When none gives it, the reader fails with :class:`DataFileError`; an
unknown channel raises :class:`gearvib.errors.ParameterError` listing the channels available.

Formats
    CSV / TXT (plain or gzipped, ``.csv.gz``), MATLAB ``.mat`` v5 (scipy) and v7.3 (HDF5, h5py),
    WAV (soundfile), NI TDMS (npTDMS), UFF/UNV dataset type 58 (pyuff).

CSV conventions: optional ``#`` comment lines at the top with ``key = value`` or ``key: value``
(``fs = 51200`` gives the rate); an optional header row of channel names, ``name [unit]`` giving a
unit; a column named ``t``/``time``/``time_s`` is taken as time, not as a channel.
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
        Whatever else the source gave (file path, format, header fields).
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

_FS_KEYS = (
    "fs",
    "sampling_rate",
    "sample_rate",
    "samplerate",
    "sampling_frequency",
    "sr",
    "fs_hz",
    "rate",
)
_DT_KEYS = ("dt", "ts", "sampling_interval", "sample_interval", "increment")
_TIME_KEYS = ("t", "time", "time_s", "times", "seconds")


class DataFileError(GearvibError, ValueError):
    """A data file cannot be read, or lacks what the analysis needs (e.g. a sampling rate)."""


Channels = str | int | Sequence[str | int] | None


def _norm(key: str) -> str:
    return re.sub(r"[\s\-\[\]()]+", "_", key.strip().lower()).strip("_")


def _finish(
    path: Path,
    data: np.ndarray,
    fs_file: float | None,
    fs: float | None,
    names: Sequence[str],
    units: Sequence[str],
    channels: Channels,
    metadata: dict[str, Any],
    how: str,
) -> Signal:
    if fs is not None:
        rate = check_range("fs", fs, 0.0, unit="Hz")
    elif fs_file is not None and math.isfinite(fs_file) and fs_file > 0:
        rate = float(fs_file)
    else:
        raise DataFileError(
            f"{path}: no sampling rate in the file ({how}); give it (fs=..., --fs ...)"
        )
    if data.ndim != 2 or data.shape[0] < 1 or data.shape[1] < 1:
        raise DataFileError(f"{path}: no signal data found")
    if not np.all(np.isfinite(data)):
        raise DataFileError(f"{path}: the signal contains missing or non-numeric values")
    sig = Signal(
        data,
        rate,
        tuple(names),
        tuple(units),
        {"path": str(path), "fs_source": "argument" if fs is not None else "file", **metadata},
    )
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
) -> Signal:
    """Read a delimited text file, plain or gzipped.

    Parameters
    ----------
    path : str or Path
        ``.csv``, ``.txt``, ``.csv.gz`` ... (gzip is recognised from the content).
    fs : float, optional
        Sampling rate [Hz]; overrides what the file says.
    channels : str, int or sequence, optional
        Channels to keep (names or positions); default all.
    delimiter : str, optional
        Default: sniffed from the first data line (``,``, ``;``, tab or whitespace).
    """
    import pandas as pd

    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"{path}: no such file")
    meta: dict[str, Any] = {"format": "csv"}
    fs_file: float | None = None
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
                        key, value = _norm(m.group(1)), m.group(2)
                        meta[key] = value
                        if key in _FS_KEYS:
                            fs_file = float(re.sub(r"[^\d.eE+-]", "", value))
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
    try:
        values = frame.to_numpy(dtype=float)
    except (TypeError, ValueError):
        raise DataFileError(f"{path}: non-numeric values in the data rows") from None
    time_idx = [i for i, n in enumerate(names) if _norm(n) in _TIME_KEYS]
    how = "no 'fs = ...' header line and no time column"
    if time_idx:
        i = time_idx[0]
        if fs_file is None:
            fs_file = _fs_from_time(values[:, i], path)
        keep = [j for j in range(len(names)) if j != i]
        values, names, units = values[:, keep], [names[j] for j in keep], [units[j] for j in keep]
    return _finish(path, values, fs_file, fs, names, units, channels, meta, how)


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


def _mat_variables(path: Path) -> tuple[dict[str, np.ndarray], str]:
    if _is_hdf5(path):
        import h5py

        out: dict[str, np.ndarray] = {}
        try:
            with h5py.File(path, "r") as f:

                def visit(name: str, obj: Any) -> None:
                    if isinstance(obj, h5py.Dataset) and not name.startswith("#"):
                        is_char = obj.attrs.get("MATLAB_class", b"") == b"char"
                        if obj.dtype.kind in "fiu" and not is_char:
                            # MATLAB stores column-major: transpose back
                            out[name.replace("/", ".")] = np.asarray(obj[()]).T

                f.visititems(visit)
        except Exception as exc:  # h5py raises OSError, KeyError, ValueError ... on bad files
            raise DataFileError(f"{path}: not a readable MATLAB v7.3 (HDF5) file ({exc})") from None
        return out, "mat-v7.3"
    import scipy.io

    try:
        raw = scipy.io.loadmat(path, squeeze_me=True, struct_as_record=False)
    except Exception as exc:  # scipy raises MatReadError, IndexError, ValueError ... on bad files
        raise DataFileError(f"{path}: not a readable MATLAB .mat file ({exc})") from None
    out = {}

    def add(prefix: str, v: Any) -> None:
        if hasattr(v, "_fieldnames"):
            for k in v._fieldnames:
                add(f"{prefix}.{k}", getattr(v, k))
        elif isinstance(v, np.ndarray) and v.dtype.kind in "fiu":
            out[prefix] = v
        elif isinstance(v, (int, float)) and not isinstance(v, bool):
            out[prefix] = np.asarray(v, dtype=float)

    for k, v in raw.items():
        if not k.startswith("__"):
            add(k, v)
    return out, "mat-v5"


def read_mat(path: str | Path, *, fs: float | None = None, channels: Channels = None) -> Signal:
    """Read a MATLAB ``.mat`` file, v5 (``scipy.io.loadmat``) or v7.3 (HDF5, ``h5py``).

    Scalars named ``fs``/``Fs``/``sampling_rate``... give the rate, ``dt`` its inverse, a vector
    ``t``/``time`` an evenly spaced time base. Every other numeric vector or matrix whose long
    axis has the signal length is data: a vector is a channel named after its variable, a matrix
    ``X`` with k columns gives channels ``X_1 .. X_k`` (MATLAB's column numbers). Struct fields
    are named ``struct.field``.

    Parameters
    ----------
    path : str or Path
        The ``.mat`` file (v5 or v7.3).
    fs : float, optional
        Sampling rate [Hz]; overrides the file's. Needed when the file gives none.
    channels : str, int or sequence, optional
        Channels to keep (names, ``X_1`` for a matrix's columns, or positions); default all.

    Returns
    -------
    Signal
        The samples, one column per channel, with the sampling rate, names, units and metadata.
    """
    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"{path}: no such file")
    variables, fmt = _mat_variables(path)
    fs_file: float | None = None
    time: np.ndarray | None = None
    arrays: dict[str, np.ndarray] = {}
    for name, v in variables.items():
        key = _norm(name.split(".")[-1])
        a = np.asarray(v, dtype=float)
        if a.size == 1:
            if key in _FS_KEYS:
                fs_file = float(a.ravel()[0])
            elif key in _DT_KEYS and fs_file is None and float(a.ravel()[0]) > 0:
                fs_file = 1.0 / float(a.ravel()[0])
            continue
        if key in _TIME_KEYS and a.squeeze().ndim == 1:
            time = a.ravel()
            continue
        if a.ndim <= 2:
            arrays[name] = a
    if not arrays:
        raise DataFileError(f"{path}: no numeric signal variables")
    n = max(max(a.shape) for a in arrays.values())
    cols, names = [], []
    for name, a in arrays.items():
        if a.ndim == 1 or 1 in a.shape:
            if a.size == n:
                cols.append(a.ravel())
                names.append(name)
            continue
        m = a if a.shape[0] == n else (a.T if a.shape[1] == n else None)
        if m is None:
            continue
        for j in range(m.shape[1]):
            cols.append(m[:, j])
            names.append(f"{name}_{j + 1}")
    if fs_file is None and time is not None and time.size == n:
        fs_file = _fs_from_time(time, path)
    data = np.column_stack(cols)
    return _finish(
        path,
        data,
        fs_file,
        fs,
        names,
        [""] * len(names),
        channels,
        {"format": fmt},
        "no fs, dt or time variable",
    )


# --------------------------------------------------------------------------------------------
# WAV, TDMS, UFF


def read_wav(path: str | Path, *, fs: float | None = None, channels: Channels = None) -> Signal:
    """Read a WAV file (soundfile); samples as float in [-1, 1] for integer formats.

    The rate comes from the header (``fs`` overrides it, e.g. for a recorder that was replayed
    at another speed); channels are named ``ch0, ch1, ...``.

    Parameters
    ----------
    path : str or Path
        The ``.wav`` file.
    fs : float, optional
        Sampling rate [Hz]; overrides the file's. Needed when the file gives none.
    channels : str, int or sequence, optional
        Channels to keep (names ``ch0, ch1, ...`` or positions); default all.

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
    return _finish(
        path, data, float(rate), fs, names, [""] * len(names), channels, meta, "WAV header"
    )


def read_tdms(path: str | Path, *, fs: float | None = None, channels: Channels = None) -> Signal:
    """Read an NI TDMS file (npTDMS).

    Channels are named ``group/channel`` (a bare channel name selects it when unique); the rate is
    ``1 / wf_increment`` (NI waveform property) or a ``fs``/``sampling_rate`` property of the
    channel, group or file; the unit is the ``unit_string`` property. Channels of a different
    length than the first selected one are left out.

    Parameters
    ----------
    path : str or Path
        The ``.tdms`` file.
    fs : float, optional
        Sampling rate [Hz]; overrides the file's. Needed when the file gives none.
    channels : str, int or sequence, optional
        Channels to keep (``group/channel`` names, a channel name unique in the file, or
        positions); default all.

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
    entries = []
    for g in f.groups():
        for c in g.channels():
            arr = np.asarray(c[:])
            if arr.size and arr.dtype.kind in "fiu":
                entries.append((f"{g.name}/{c.name}", arr.astype(float), c, g))
    if not entries:
        raise DataFileError(f"{path}: no numeric channels")
    if channels is not None:
        # select first so that channels of other lengths elsewhere do not matter
        names_all = [e[0] for e in entries]
        probe = Signal(np.zeros((1, len(entries))), 1.0, tuple(names_all))
        keys = [channels] if isinstance(channels, (str, int)) else list(channels)
        entries = [entries[probe.index(k)] for k in keys]
    n = entries[0][1].size
    entries = [e for e in entries if e[1].size == n]
    fs_file = None
    props_chain = [entries[0][2].properties, entries[0][3].properties, f.properties]
    for props in props_chain:
        low = {_norm(str(k)): v for k, v in props.items()}
        if "wf_increment" in low and float(low["wf_increment"]) > 0:
            fs_file = 1.0 / float(low["wf_increment"])
            break
        hit = next((low[k] for k in _FS_KEYS if k in low), None)
        if hit is not None:
            fs_file = float(hit)
            break
    names = [e[0] for e in entries]
    units = [str(e[2].properties.get("unit_string", "")) for e in entries]
    data = np.column_stack([e[1] for e in entries])
    how = "no wf_increment or sampling-rate property"
    return _finish(path, data, fs_file, fs, names, units, None, {"format": "tdms"}, how)


def read_uff(path: str | Path, *, fs: float | None = None, channels: Channels = None) -> Signal:
    """Read the time-response (function type 1) datasets of type 58 of a UFF/UNV file (pyuff).

    Each dataset is a channel named by its ``id1`` line (or ``node<rsp_node>:<rsp_dir>`` when
    empty); the rate is ``1 / abscissa_inc``; the unit is the ordinate axis label.

    Parameters
    ----------
    path : str or Path
        The ``.uff`` or ``.unv`` file.
    fs : float, optional
        Sampling rate [Hz]; overrides the file's. Needed when the file gives none.
    channels : str, int or sequence, optional
        Channels to keep (names or positions); default all.

    Returns
    -------
    Signal
        The samples, one column per channel, with the sampling rate, names, units and metadata.
    """
    import pyuff

    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"{path}: no such file")
    try:
        uff = pyuff.UFF(str(path))
        types = list(uff.get_set_types())
        idx = [i for i, t in enumerate(types) if int(t) == 58]
        sets = [uff.read_sets(i) for i in idx]
    except Exception as exc:  # pyuff raises a variety of plain exceptions on bad input
        raise DataFileError(f"{path}: not a readable UFF file ({exc})") from None
    sets = [s for s in sets if int(s.get("func_type", 0)) == 1]
    if not sets:
        raise DataFileError(f"{path}: no type-58 time-response datasets")
    n = len(sets[0]["data"])
    sets = [s for s in sets if len(s["data"]) == n]
    names = []
    for s in sets:
        label = str(s.get("id1", "")).strip()
        if not label or label.lower() == "none" or label in names:
            label = f"node{s.get('rsp_node', 0)}:{s.get('rsp_dir', 0)}"
        names.append(label)
    inc = float(sets[0].get("abscissa_inc", 0.0) or 0.0)
    fs_file = 1.0 / inc if inc > 0 else None
    units = [str(s.get("ordinate_axis_units_lab", "")).strip() for s in sets]
    data = np.column_stack([np.real(np.asarray(s["data"], dtype=complex)) for s in sets])
    return _finish(
        path,
        data,
        fs_file,
        fs,
        names,
        units,
        channels,
        {"format": "uff58"},
        "no abscissa increment",
    )


#: Order of the channels of a simulated response: what a sensor measures first.
_KINDS = (("acceleration", "acc", "/s^2"), ("velocity", "vel", "/s"), ("displacement", "disp", ""))


def read_netcdf(path: str | Path, *, fs: float | None = None, channels: Channels = None) -> Signal:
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
        Sampling rate [Hz]; overrides the file's. Needed when the file gives none.
    channels : str, int or sequence, optional
        Channels to keep (names or positions); default all.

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
    with ds:
        names: list[str] = []
        units: list[str] = []
        cols: list[np.ndarray] = []
        if "signal" in ds and ds["signal"].dims == ("time", "channel"):
            da = ds["signal"]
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
                values = np.asarray(ds[var].values, float)
                for d in order:
                    base = "rad" if d.startswith("theta") else "m"
                    names.append(f"{prefix}_{d}")
                    units.append(base + suffix)
                    cols.append(values[:, dofs.index(d)])
            for var in ds.data_vars:
                if ds[var].dims == ("time",):
                    names.append(str(var))
                    units.append(str(ds[var].attrs.get("units", "")))
                    cols.append(np.asarray(ds[var].values, float))
        else:
            raise DataFileError(
                f"{path}: no gearvib signal in the file (expected a 'signal' variable on "
                "(time, channel) or a simulated response with 'acceleration' on (time, dof))"
            )
        fs_file = ds.attrs.get("fs")
        if fs_file is None and "signal" in ds:
            fs_file = ds["signal"].attrs.get("fs")
        if fs_file is None and "time" in ds.coords:
            fs_file = _fs_from_time(np.asarray(ds["time"].values, float), path)
        meta = {"format": "netcdf", **{k: v for k, v in ds.attrs.items() if isinstance(v, str)}}
    data = np.column_stack(cols) if cols else np.zeros((0, 0))
    return _finish(
        path, data, fs_file, fs, names, units, channels, meta, "no fs attribute or time axis"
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
) -> Signal:
    """Read any supported file into a :class:`Signal`, by its extension (or ``format``).

    Parameters
    ----------
    path : str or Path
        The file.
    fs : float, optional
        Sampling rate [Hz]; needed when the file has none, overrides the file's otherwise.
    channels : str, int or sequence, optional
        Channels to keep; default all.
    format : {"csv", "mat", "wav", "tdms", "uff", "netcdf"}, optional
        Override the extension (``netcdf`` reads ``.nc`` and ``.zarr``: gearvib's own output).

    Raises
    ------
    DataFileError
        Unreadable or corrupt file, or no sampling rate anywhere.
    ParameterError
        Unknown channel, bad ``fs``.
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
    return reader(path, fs=fs, channels=channels)
