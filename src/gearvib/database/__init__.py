"""Fault databases: labelled sweeps of simulated cases, for training and testing diagnosis.

A TOML spec (:func:`load_spec`, :mod:`gearvib.database.spec`) names the pair, the faults with
their severities, the operating points, the gear-error grades, the noise and the sensors;
:func:`run` runs its cases on local processes or a Dask cluster, each committed atomically to
the database folder (signals in Zarr, labels and indicators in Parquet; a stopped run resumes
where it was); :func:`open` reads it back as an xarray Dataset, :class:`CaseDataset` as
PyTorch-style samples, and :func:`summary_table` / :func:`table3` summarise it.

Examples
--------
>>> import gearvib.database as gdb                                 # doctest: +SKIP
>>> spec = gdb.load_spec("reference-table3")                       # doctest: +SKIP
>>> gdb.run(spec, "table3-db")                                     # doctest: +SKIP
>>> ds = gdb.open("table3-db")                                     # doctest: +SKIP
"""

from __future__ import annotations

import os

import numpy as np

from .runner import RunSummary, case_indicators, run_case
from .runner import run_database as run
from .spec import PRESETS, SEVERITY_FIELDS, Case, DatabaseSpec, load_spec, parse_spec
from .store import collect, open_database
from .summary import TABLE3_STUDY, summary_table, table3

__all__ = [
    "load_spec",
    "parse_spec",
    "DatabaseSpec",
    "Case",
    "PRESETS",
    "SEVERITY_FIELDS",
    "run",
    "run_case",
    "RunSummary",
    "case_indicators",
    "open",
    "collect",
    "CaseDataset",
    "summary_table",
    "table3",
    "TABLE3_STUDY",
    "to_netcdf",
]


def open(out: str | os.PathLike, *, failed: bool = False):  # noqa: A001 - the package's reader
    """A database folder as an xarray Dataset (see :func:`~gearvib.database.store.open_database`).

    Parameters
    ----------
    out : path
        The database folder.
    failed : bool
        Keep the failed cases (NaN signals).

    Returns
    -------
    xarray.Dataset
    """
    return open_database(out, failed=failed)


def to_netcdf(out: str | os.PathLike, path: str | os.PathLike) -> None:
    """Export a database (its committed cases) to one NetCDF file.

    Parameters
    ----------
    out : path
        The database folder.
    path : path
        The NetCDF file to write (with the h5netcdf engine).
    """
    ds = open_database(out).load()
    for name in list(ds.coords):
        if ds[name].dtype == object:
            ds[name] = ds[name].astype(str)
    ds.to_netcdf(path, engine="h5netcdf")


class CaseDataset:
    """A database's cases as samples for PyTorch-style loaders (no torch needed).

    ``ds[i]`` is ``(signals, label)``: the case's channels, float32 ``(channel, sample)``, and
    its label: the index of its fault type in :attr:`classes` (``target="fault_type"``), or the
    value of another label column.

    Parameters
    ----------
    out : path
        The database folder.
    target : str
        The label column (default ``fault_type``).
    channels : sequence of str, optional
        The channels to return (default all).
    """

    def __init__(self, out, target: str = "fault_type", channels=None) -> None:
        self.dataset = open_database(out)
        if target not in self.dataset.coords:
            from ..errors import ParameterError

            raise ParameterError("target", target, "a label of the database")
        self.target = target
        if channels is not None:
            self.dataset = self.dataset.sel(channel=list(channels))
        values = self.dataset[target].values
        self.classes = None
        if target == "fault_type":  # the spec's fault types: the same indices in any part of it
            import json

            faults = json.loads(self.dataset.attrs["spec"])["faults"]
            self.classes = sorted({str(f.get("type", "")).strip().lower() for f in faults})
        elif values.dtype == object:
            self.classes = sorted({str(v) for v in values})
        self._signals = self.dataset["signals"]

    def __len__(self) -> int:
        return int(self.dataset.sizes["case"])

    def __getitem__(self, i: int):
        if not -len(self) <= i < len(self):
            raise IndexError(i)
        x = np.asarray(self._signals[i].values, dtype=np.float32)
        y = self.dataset[self.target].values[i]
        if self.classes is not None:
            y = self.classes.index(str(y))
        return x, y

    @property
    def labels(self):
        """The cases' labels and indicators as a table (pandas)."""
        import pandas as pd

        cols = {k: v.values for k, v in self.dataset.coords.items() if v.dims == ("case",)}
        return pd.DataFrame(cols).set_index("case")
