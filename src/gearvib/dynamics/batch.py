"""Many simulations on all cores: :func:`simulate_batch`, with resumable output to a folder.

Each case is a mapping of :func:`~gearvib.dynamics.simulate` keywords. The compiled kernels
release the GIL, so a thread pool runs the integrations in parallel. With an output folder every
finished case is written atomically, with a fingerprint of its keywords (:func:`case_key`), so a
stopped batch resumes where it was and a folder of another batch is refused.
"""

from __future__ import annotations

import dataclasses
import hashlib
import os
import threading
from collections.abc import Mapping, Sequence
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import numpy as np

from ..errors import ParameterError, check_integer
from .simulation import simulate

__all__ = ["simulate_batch", "case_key", "fingerprint"]


_NETCDF_LOCK = threading.Lock()


def fingerprint(value, h, depth: int = 0) -> None:
    """Feed a stable description of a value into a hash.

    Parameters
    ----------
    value : object
        Numbers, strings, arrays, dataclasses (GearPair, MeshStiffness, faults, parameters) and
        containers of them.
    h : hashlib hash
        The hash to update.
    depth : int
        Nesting depth reached (deeper than 8: only the type is fed).
    """
    if depth > 8:
        h.update(repr(type(value)).encode())
        return
    if isinstance(value, np.ndarray):
        h.update(str(value.dtype).encode() + str(value.shape).encode())
        h.update(np.ascontiguousarray(value).tobytes())
    elif dataclasses.is_dataclass(value) and not isinstance(value, type):
        h.update(type(value).__qualname__.encode())
        for f in dataclasses.fields(value):
            h.update(f.name.encode())
            fingerprint(getattr(value, f.name), h, depth + 1)
    elif isinstance(value, Mapping):
        for k in sorted(value, key=str):
            h.update(str(k).encode())
            fingerprint(value[k], h, depth + 1)
    elif isinstance(value, (list, tuple)):
        h.update(b"[")
        for v in value:
            fingerprint(v, h, depth + 1)
        h.update(b"]")
    else:
        h.update(repr(value).encode())


def case_key(case: Mapping) -> str:
    """A fingerprint of a case's :func:`simulate` keywords (the file attribute ``case_key``).

    Parameters
    ----------
    case : mapping
        Keywords of :func:`~gearvib.dynamics.simulate`.

    Returns
    -------
    str
        20 hexadecimal digits of a SHA-256 of the keywords' values.
    """
    h = hashlib.sha256()
    fingerprint(dict(case), h)
    return h.hexdigest()[:20]


def simulate_batch(
    cases: Sequence[Mapping],
    *,
    workers: int | None = None,
    out: str | os.PathLike | None = None,
    **common,
) -> list:
    """Simulate many parameter sets on all cores (for databases).

    Each case is a mapping of :func:`simulate` keywords, merged over ``common``. The compiled
    kernels release the GIL, so a thread pool runs the integrations in parallel; the cheap
    Python preparation of each case overlaps with the others' integration.

    Parameters
    ----------
    cases : sequence of mapping
        Keywords of :func:`simulate` for each case.
    workers : int, optional
        Threads (default: all cores, ``os.cpu_count()``).
    out : path, optional
        A folder to write each case to as soon as it is finished, as ``case-00000.nc`` (NetCDF,
        written to a temporary name and renamed, so a file is either whole or absent). Cases
        whose file exists are not simulated again: a batch that was stopped (Ctrl-C, a killed
        job) resumes where it was and loses nothing it had finished. Each file carries a
        fingerprint of its case's keywords (attribute ``case_key``); a file of the same name
        from other parameters stops the batch with an error instead of being returned.
    **common
        Keywords shared by all cases.

    Returns
    -------
    list of Response, or of paths with ``out``
        In the order of ``cases``.
    """
    cases = list(cases)
    for i, c in enumerate(cases):
        if not isinstance(c, Mapping):
            raise ParameterError(
                f"cases[{i}]", type(c).__name__, "a mapping of simulate() keywords"
            )
    if workers is None:
        workers = os.cpu_count() or 1
    workers = check_integer("workers", workers, 1, 4096)
    if not cases:
        return []
    folder = None
    if out is not None:
        folder = Path(out)
        if folder.exists() and not folder.is_dir():
            raise ParameterError("out", str(folder), "a folder (a file of that name exists)")
        folder.mkdir(parents=True, exist_ok=True)

    def one(item):
        i, c = item
        kw = {**common, **c}
        if folder is None:
            return simulate(**kw)
        path = folder / f"case-{i:05d}.nc"
        key = case_key(kw)
        if path.exists():
            import xarray as xr

            with _NETCDF_LOCK, xr.open_dataset(path) as old:
                found = old.attrs.get("case_key")
            if found != key:
                raise ParameterError(
                    "out",
                    str(folder),
                    f"a folder of this batch's results: {path.name} there holds case {i} with "
                    "other parameters (another batch); use a new folder or remove that one",
                )
            return path
        ds = simulate(**kw).to_xarray()
        ds.attrs["case"] = i
        ds.attrs["case_key"] = key
        tmp = folder / f".case-{i:05d}.nc.part"
        with _NETCDF_LOCK:  # the netCDF/HDF5 libraries are not thread-safe
            encoded = bytes(ds.to_netcdf())  # in memory: a full disk is a plain OSError
        try:
            tmp.write_bytes(encoded)
            os.replace(tmp, path)
        except BaseException:
            tmp.unlink(missing_ok=True)
            raise
        return path

    items = list(enumerate(cases))
    if workers == 1 or len(cases) == 1:
        return [one(item) for item in items]
    pool = ThreadPoolExecutor(max_workers=workers)
    try:
        results = list(pool.map(one, items))
    except BaseException:
        # stopped (Ctrl-C) or failed: drop the cases not started; those running finish and
        # are written, so a rerun with the same ``out`` resumes after them
        pool.shutdown(wait=True, cancel_futures=True)
        raise
    pool.shutdown(wait=True)
    return results
