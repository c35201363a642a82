"""Where the commands write: the output folder checked before any work, and every file written
to a temporary name and renamed when complete, so that a failure (a full disk, Ctrl-C) leaves
no half-written file behind."""

from __future__ import annotations

import contextlib
import errno
import json
import math
import os
import shutil
import uuid
from collections.abc import Callable, Iterator
from pathlib import Path

import numpy as np

from ..errors import GearvibError, ParameterError

#: Errors of a full disk or a file size limit: one line naming the file.
NO_SPACE = (errno.ENOSPC, errno.EFBIG, errno.EDQUOT)


def status(message: str):
    """A spinner with ``message`` on stderr while a long step runs, when stderr is a terminal;
    nothing otherwise (pipes, files, tests).

    Parameters
    ----------
    message : str
        What is being done.
    """
    import sys

    if not sys.stderr.isatty():
        return contextlib.nullcontext()
    from rich.console import Console

    return Console(stderr=True).status(message, spinner="dots")


def prepare_folder(out: Path, flag: str = "--out") -> Path:
    """Make sure ``out`` is a folder the command can write to, before it computes anything.

    Parameters
    ----------
    out : Path
        The output folder (created with its parents when missing).
    flag : str
        The option that named it, for the error.

    Returns
    -------
    Path
        ``out``.
    """
    out = Path(out)
    if out.exists() and not out.is_dir():
        raise ParameterError(flag, str(out), "a folder (a file of that name exists)")
    try:
        out.mkdir(parents=True, exist_ok=True)
        probe = out / f".gearvib-{uuid.uuid4().hex[:8]}.probe"
        probe.write_bytes(b"")
        probe.unlink()
    except NotADirectoryError:
        raise ParameterError(flag, str(out), "a folder (a file stands in its path)") from None
    except OSError as exc:
        reason = exc.strerror or type(exc).__name__
        raise ParameterError(
            flag, str(out), f"a folder that can be written to ({reason})"
        ) from None
    return out


def _remove(path: Path) -> None:
    if path.is_dir() and not path.is_symlink():
        shutil.rmtree(path, ignore_errors=True)
    else:
        with contextlib.suppress(FileNotFoundError):
            path.unlink()


@contextlib.contextmanager
def written(path: Path) -> Iterator[Path]:
    """Write a file (or a folder, such as a Zarr store) under a temporary name beside ``path``
    and rename it to ``path`` when the block completes; on any failure remove what was written.

    Parameters
    ----------
    path : Path
        The file's final name.

    Yields
    ------
    Path
        The temporary name to write to (same folder and suffix).
    """
    path = Path(path)
    tmp = path.with_name(f".{path.stem}-{uuid.uuid4().hex[:8]}.part{path.suffix}")
    try:
        yield tmp
        if path.is_dir() and tmp.is_dir():
            _remove(path)  # a folder cannot replace a folder in one rename
        os.replace(tmp, path)
    except OSError as exc:
        _remove(tmp)
        if exc.errno in NO_SPACE:
            raise GearvibError(
                f"no space left to write {path} ({os.strerror(exc.errno).lower()})"
            ) from None
        raise
    except BaseException:
        _remove(tmp)
        raise


def write(path: Path, writer: Callable[[Path], object]) -> Path:
    """``writer(tmp)`` under :func:`written`; return ``path``.

    Parameters
    ----------
    path : Path
        The file's final name.
    writer : callable
        Writes the file given the temporary name.
    """
    with written(path) as tmp:
        writer(tmp)
    return Path(path)


def _finite(value, path: str, undefined: dict):
    if isinstance(value, np.floating):
        value = float(value)  # float32 and the like are not floats
    if isinstance(value, float) and not math.isfinite(value):
        undefined.setdefault(path, "not defined for this input (NaN or infinite)")
        return None
    if isinstance(value, dict):
        return {
            k: _finite(v, f"{path}.{k}" if path else str(k), undefined) for k, v in value.items()
        }
    if isinstance(value, (list, tuple)):
        return [_finite(v, f"{path}[{i}]", undefined) for i, v in enumerate(value)]
    return value


def json_text(payload) -> str:
    """``payload`` as strict JSON: a value that is not a finite number (an indicator undefined
    for the input, such as the kurtosis of a constant channel) is written ``null`` and named,
    with the reason, in an ``"undefined"`` mapping beside it (for a list of summaries, in each).

    Parameters
    ----------
    payload : dict or list of dict
        The summary (or summaries) to print.
    """

    def one(summary):
        undefined: dict[str, str] = dict(summary.get("undefined") or {})
        clean = _finite({k: v for k, v in summary.items() if k != "undefined"}, "", undefined)
        clean["undefined"] = undefined
        return clean

    data = [one(s) for s in payload] if isinstance(payload, list) else one(payload)
    return json.dumps(data, indent=2, allow_nan=False, default=_plain)


def _plain(value):
    """numpy scalars and paths as JSON values."""
    if hasattr(value, "item"):
        return value.item()
    return str(value)
