"""The ``gearvib`` command line: a thin layer over the Python API.

Each sub-command lives in its own module of this package and registers itself through a
``register(app)`` function; :data:`COMMAND_MODULES` lists them. Every command runs on the embedded
default when given no arguments, and ``--json`` prints a machine-readable summary on stdout.

Errors in the user's input are printed as one line on stderr and the process exits with status 2,
without a traceback: gearvib's own errors (:class:`gearvib.errors.GearvibError`, among them
:class:`~gearvib.errors.ParameterError` for a wrong value or a bad config file), a file that
cannot be read or written, a usage error of the command line, and a missing optional dependency
(the message names the extra to install). Any other exception is a bug: it propagates with its
traceback (exit status 1).
"""

from __future__ import annotations

import importlib
import sys

import typer

from ..errors import GearvibError, values_with_units

COMMAND_MODULES: tuple[str, ...] = (
    "stiffness",
    "analyze",
    "simulate",
    "info",
    "calibrate",
    "database",
    "demo",
    "report",
    "compare",
)

#: Optional dependencies (top-level module names) -> the extra of gearvib that installs them.
OPTIONAL_DEPENDENCIES: dict[str, str] = {
    "zarr": "data",
    "numcodecs": "data",
    "pyarrow": "data",
    "h5netcdf": "data",
    "pyuff": "io",
    "nptdms": "io",
    "pymatreader": "io",
    "soundfile": "io",
    "h5py": "io",
    "dask": "dist",
    "distributed": "dist",
    "jinja2": "report",
}

#: Errors of files named by the user: one line, not a traceback.
FILE_ERRORS = (
    FileNotFoundError,
    FileExistsError,
    IsADirectoryError,
    NotADirectoryError,
    PermissionError,
)

app = typer.Typer(
    name="gearvib",
    help="Spur-gear vibration: mesh stiffness, faults, dynamics and condition indicators.",
    no_args_is_help=True,
    add_completion=False,
    pretty_exceptions_enable=False,
    context_settings={"help_option_names": ["-h", "--help"]},
)


def _version(value: bool) -> None:
    if value:
        from .. import __version__

        typer.echo(f"gearvib {__version__}")
        raise typer.Exit()


@app.callback()
def _root(
    version: bool = typer.Option(
        False,
        "--version",
        "-V",
        callback=_version,
        is_eager=True,
        help="Print the version and exit.",
    ),
) -> None:
    """gearvib: spur-gear vibration simulation and gear condition indicators."""


for _name in COMMAND_MODULES:
    importlib.import_module(f"{__name__}.{_name}").register(app)


def _usage_errors() -> tuple[type[Exception], ...]:
    """Click's base exception (usage errors, bad option values): recent typer vendors its own
    click as ``typer._click``, older versions use click itself."""
    found = []
    for module in ("typer._click.exceptions", "click.exceptions"):
        try:
            found.append(importlib.import_module(module).ClickException)
        except (ImportError, AttributeError):
            continue
    return tuple(found)


USAGE_ERRORS = _usage_errors()


def _missing_module(exc: BaseException | None) -> str:
    """The top-level name of the module whose import failed (libraries such as xarray re-raise
    the ``ModuleNotFoundError`` of an optional dependency as an ``ImportError`` of their own)."""
    while exc is not None:
        if isinstance(exc, ImportError) and exc.name:
            return exc.name.partition(".")[0]
        exc = exc.__cause__ or exc.__context__
    return ""


def fail(message: str, status: int = 2) -> None:
    """Print one line on stderr and exit with ``status``."""
    typer.echo(f"gearvib: error: {message}", err=True)
    raise SystemExit(status)


def main(argv: list[str] | None = None) -> None:
    """Console-script entry point: run the app, turning input errors into one-line messages.

    Only the user's errors are caught (see the module docstring); a bug's exception propagates.
    """
    try:
        with values_with_units():
            status = app(args=argv, prog_name="gearvib", standalone_mode=False)
    except (GearvibError, *FILE_ERRORS) as exc:
        fail(str(exc))
    except ImportError as exc:
        extra = OPTIONAL_DEPENDENCIES.get(_missing_module(exc))
        if extra is None:  # a missing part of gearvib or of a required dependency: a bug
            raise
        fail(f"{exc} (an optional dependency: pip install 'gearvib[{extra}]')")
    except (KeyboardInterrupt, typer.Abort):
        typer.echo("gearvib: interrupted", err=True)
        raise SystemExit(130) from None
    except USAGE_ERRORS as exc:
        message = exc.format_message()
        if not message:  # "gearvib" alone: the help was shown
            raise SystemExit(0) from None
        fail(message)
    if status == 130:  # typer turns a KeyboardInterrupt into Exit(130)
        typer.echo("gearvib: interrupted", err=True)
    if isinstance(status, int) and status:  # typer.Exit(code) inside a command
        raise SystemExit(status)


if __name__ == "__main__":  # pragma: no cover
    main(sys.argv[1:])
