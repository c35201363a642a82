"""A database folder: signals in Zarr, labels and indicators in Parquet, one commit per case.

Layout of ``DIR``::

    manifest.json      package version, the spec's fingerprint, cases, channels, samples, rate
    spec.json          the spec's tables (the preset merged in)
    signals.zarr/      array ``signals`` (case x channel x sample), one chunk per case
    cases/NNNNNN.json  a case's labels, indicators and status: written last, atomically
    cases.parquet      the table of every committed case (rebuilt from cases/ when stale)

A case is committed when its ``cases/`` record exists: its worker writes the signals' chunk
first, then the record to a temporary name and renames it. A job killed between the two (even
by SIGKILL) leaves a chunk without a record, which the next run overwrites; so a case is either
whole or absent, and a rerun repeats no committed case.
"""

from __future__ import annotations

import functools
import json
import math
import os
import uuid
from pathlib import Path

import numpy as np

from ..errors import ParameterError

__all__ = [
    "create_store",
    "write_case",
    "read_records",
    "committed",
    "collect",
    "open_database",
    "SIGNALS",
    "MANIFEST",
]

SIGNALS = "signals.zarr"
MANIFEST = "manifest.json"
CASES = "cases"
TABLE = "cases.parquet"


def _atomic_write(path: Path, data: bytes) -> None:
    tmp = path.with_name(f".{path.name}.{uuid.uuid4().hex[:8]}.part")
    try:
        tmp.write_bytes(data)
        os.replace(tmp, path)
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise


def _version() -> str:
    from importlib.metadata import PackageNotFoundError, version

    try:
        return version("gearvib")
    except PackageNotFoundError:  # pragma: no cover - run from a source tree
        return "unknown"


def create_store(out: str | os.PathLike, spec) -> dict:
    """Create the folder of ``spec``'s database, or check that an existing one holds it.

    Parameters
    ----------
    out : path
        The database folder.
    spec : DatabaseSpec
        The sweep.

    Returns
    -------
    dict
        The manifest.

    Raises
    ------
    ParameterError
        If ``out`` is a file, or a folder of another spec's database.
    """
    import zarr

    __version__ = _version()
    folder = Path(out)
    if folder.exists() and not folder.is_dir():
        raise ParameterError("--out", str(folder), "a folder (a file of that name exists)")
    manifest_path = folder / MANIFEST
    if manifest_path.exists():
        manifest = json.loads(manifest_path.read_text())
        if manifest.get("spec_key") != spec.key:
            raise ParameterError(
                "--out",
                str(folder),
                f"a folder of this spec's database: it holds {manifest.get('name')!r} of another "
                "spec; use a new folder",
            )
        if manifest.get("gearvib_version") != __version__:
            raise ParameterError(
                "--out",
                str(folder),
                f"a folder of this gearvib's cases: it holds cases of gearvib "
                f"{manifest.get('gearvib_version')}, this is {__version__} (their physics may "
                "differ); use a new folder",
            )
        return manifest
    if folder.exists() and any(folder.iterdir()):
        raise ParameterError("--out", str(folder), "a new or empty folder, or this spec's database")
    # built under a temporary name and renamed: a run stopped here leaves no half a folder
    final = folder
    folder.parent.mkdir(parents=True, exist_ok=True)
    folder = folder.with_name(f".{folder.name}.{uuid.uuid4().hex[:8]}.part")
    folder.mkdir()
    (folder / CASES).mkdir()
    n = len(spec)
    channels = spec.channels
    manifest = {
        "name": spec.name,
        "gearvib_version": __version__,
        "spec_key": spec.key,
        "cases": n,
        "channels": channels,
        "samples": spec.samples,
        "fs": spec.fs,
        "dtype": "float32",
    }
    group = zarr.open_group(str(folder / SIGNALS), mode="w")
    group.attrs.update({"name": spec.name, "gearvib_version": __version__, "spec_key": spec.key})
    group.create_array(
        "signals",
        shape=(n, len(channels), spec.samples),
        chunks=(1, len(channels), spec.samples),
        dtype="float32",
        fill_value=float("nan"),
        compressors=None,  # measured noise hardly compresses (8 %), and a raw chunk is one write
        dimension_names=("case", "channel", "sample"),
        attributes={
            "fs": spec.fs,
            "channels": channels,
            "units": ["V" if c == "tacho" else "m/s^2" for c in channels],
            "long_name": "measured channels",
        },
    )
    _atomic_write(folder / "spec.json", spec.to_json().encode())
    _atomic_write(folder / MANIFEST, json.dumps(manifest, indent=1).encode())
    if final.exists():
        final.rmdir()  # the empty folder the user made
    os.replace(folder, final)
    return manifest


def record_path(out: str | os.PathLike, index: int) -> Path:
    """Where case ``index``'s record is committed in the database folder ``out``."""
    return Path(out) / CASES / f"{index:06d}.json"


def write_case(
    out: str | os.PathLike, index: int, signals: np.ndarray | None, record: dict
) -> None:
    """Commit one case: its signals' chunk, then its record (atomically).

    Parameters
    ----------
    out : path
        The database folder.
    index : int
        The case.
    signals : ndarray (channel, sample) or None
        Its channels (None for a failed case).
    record : dict
        Its labels, indicators and status (JSON-ready).
    """
    folder = Path(out)
    if signals is not None:
        path = folder.resolve() / SIGNALS / "signals"
        meta = os.stat(path / "zarr.json")  # a folder made anew at the same path: reopened
        array = _signals_array(str(path), meta.st_ino, meta.st_mtime_ns)
        data = np.asarray(signals, dtype=np.float32)
        if _raw_chunks(array) and data.shape == tuple(array.chunks[1:]):
            # the chunk as Zarr stores it uncompressed (its bytes, little-endian, at the key
            # the array's own encoding gives), written under a temporary name and renamed
            chunk = path / array.metadata.encode_chunk_key((index, 0, 0))
            chunk.parent.mkdir(parents=True, exist_ok=True)
            _atomic_write(chunk, data.astype("<f4", copy=False).tobytes())
        else:  # a store of another layout (an earlier, compressed one)
            array[index] = data
    _atomic_write(record_path(folder, index), json.dumps(record, default=_json).encode())


def _raw_chunks(array) -> bool:
    """Whether the array's chunks are plain little-endian float32 bytes (no compressor, no
    filter), one case a chunk: then a case's chunk is written as a file."""
    from zarr.codecs import BytesCodec

    try:
        codecs = array.metadata.codecs
        endian = str(getattr(codecs[0], "endian", "")).lower()
    except (AttributeError, IndexError):
        return False
    return (
        len(codecs) == 1
        and isinstance(codecs[0], BytesCodec)
        and "little" in endian
        and array.dtype == np.dtype("<f4")
        and array.chunks[0] == 1
        and len(array.chunks) == 3
    )


@functools.lru_cache(maxsize=4)
def _signals_array(path: str, inode: int, mtime: int):
    """The signals' Zarr array, opened once per process and store (each case writes its own
    chunk)."""
    import zarr

    return zarr.open_array(path, mode="r+")


def _json(v):
    if isinstance(v, np.generic):
        return v.item()
    raise TypeError(type(v).__name__)


def committed(out: str | os.PathLike) -> dict[int, str]:
    """The committed cases and their status (``"ok"`` or ``"failed"``).

    Parameters
    ----------
    out : path
        The database folder.

    Returns
    -------
    dict
        Case index -> status.
    """
    folder = Path(out) / CASES
    found = {}
    if not folder.is_dir():
        return found
    for p in folder.glob("[0-9]*.json"):
        try:
            found[int(p.stem)] = json.loads(p.read_text()).get("status", "ok")
        except (ValueError, OSError):  # pragma: no cover - a record is renamed whole
            continue
    return found


def read_records(out: str | os.PathLike) -> list[dict]:
    """Every committed case's record, in case order.

    Parameters
    ----------
    out : path
        The database folder.

    Returns
    -------
    list of dict
    """
    folder = Path(out) / CASES
    paths = sorted(folder.glob("[0-9]*.json"), key=lambda p: int(p.stem))
    return [json.loads(p.read_text()) for p in paths]


def _flatten(record: dict) -> dict:
    row = dict(record.get("labels", {}))
    row["status"] = record.get("status", "ok")
    row["error"] = record.get("error", "")
    row["wall_time"] = record.get("wall_time", math.nan)
    row["cpu_time"] = record.get("cpu_time", math.nan)
    row["pid"] = int(record.get("pid", 0))
    for k, v in record.get("indicators", {}).items():
        row[k] = math.nan if v is None else float(v)
    return row


def collect(out: str | os.PathLike):
    """Write ``cases.parquet`` from the committed records and return it as a table.

    Parameters
    ----------
    out : path
        The database folder.

    Returns
    -------
    pandas.DataFrame
        One row per committed case: labels, status, indicators.
    """
    import pandas as pd
    import pyarrow as pa
    import pyarrow.parquet as pq

    folder = Path(out)
    rows = [_flatten(r) for r in read_records(folder)]
    df = pd.DataFrame(rows)
    if len(df):
        df = df.sort_values("case").reset_index(drop=True)
    table = pa.Table.from_pandas(df, preserve_index=False)
    manifest = json.loads((folder / MANIFEST).read_text())
    table = table.replace_schema_metadata(
        {**(table.schema.metadata or {}), b"gearvib": json.dumps(manifest).encode()}
    )
    tmp = folder / f".{TABLE}.{uuid.uuid4().hex[:8]}.part"
    try:
        pq.write_table(table, tmp)
        os.replace(tmp, folder / TABLE)
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise
    return df


def _table(folder: Path):
    import pandas as pd

    path = folder / TABLE
    records = list((folder / CASES).glob("[0-9]*.json"))
    if path.exists():
        newest = max((p.stat().st_mtime_ns for p in records), default=0)
        if path.stat().st_mtime_ns >= newest:
            df = pd.read_parquet(path)
            if len(df) == len(records):
                return df
    return collect(folder)  # stale: cases committed (or retried) since it was written


def open_database(out: str | os.PathLike, *, failed: bool = False):
    """A database as an xarray Dataset: ``signals`` (case x channel x sample) with the labels and
    indicators as coordinates along ``case``; only its committed cases.

    Parameters
    ----------
    out : path
        The database folder.
    failed : bool
        Keep the failed cases too (their signals are NaN).

    Returns
    -------
    xarray.Dataset
        Lazily read signals (``time`` [s] and ``channel`` coordinates), the spec and manifest in
        its attributes.
    """
    import xarray as xr

    folder = Path(out)
    if not (folder / MANIFEST).is_file():
        raise ParameterError("DIR", str(folder), "a gearvib database folder (with manifest.json)")
    manifest = json.loads((folder / MANIFEST).read_text())
    df = _table(folder)
    ds = xr.open_zarr(str(folder / SIGNALS), consolidated=False, zarr_format=3)
    fs = float(manifest["fs"])
    ds = ds.assign_coords(
        channel=("channel", list(manifest["channels"])),
        time=("sample", np.arange(manifest["samples"]) / fs),
    )
    ds["time"].attrs["units"] = "s"
    if len(df):
        keep = df if failed else df[df["status"] == "ok"]
        ds = ds.isel(case=keep["case"].to_numpy())
        for col in keep.columns:
            ds = ds.assign_coords({col: ("case", keep[col].to_numpy())})
    else:
        ds = ds.isel(case=slice(0, 0))
    ds.attrs.update(
        {
            "name": manifest["name"],
            "gearvib_version": manifest["gearvib_version"],
            "fs": fs,
            "spec": (folder / "spec.json").read_text(),
        }
    )
    ds["signals"].attrs["sampling_rate"] = fs
    return ds
