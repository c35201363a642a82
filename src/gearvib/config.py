"""TOML configuration of gear pairs (and, later, of simulations), validated with pydantic.

Quantities may carry units (``module = "2mm"``, ``pressure_angle = "20deg"``); bare numbers are SI,
except angles, which are degrees. Keys shared by both gears (module, pressure angle, face width,
material) may be given once in ``[pair]``. An unknown key is an error.

Example
-------
.. code-block:: toml

    [pair]
    module = "2mm"
    pressure_angle = "20deg"
    face_width = "20mm"

    [pinion]
    teeth = 23
    bore_radius = "10mm"
    mass = "0.22kg"
    inertia = 4.86e-5

    [gear]
    teeth = 84
    bore_radius = "25mm"

    [stiffness]
    points_per_mesh = 64
"""

from __future__ import annotations

import tomllib
import warnings
from pathlib import Path
from typing import Any

from pydantic import BaseModel, ConfigDict, ValidationError, field_validator, model_validator

from .errors import ParameterError, values_with_units
from .geometry import Gear, GearPair
from .materials import STEEL, Material
from .units import parse_quantity

__all__ = [
    "load_config",
    "pair_from_config",
    "ConfigFile",
    "fault_from_spec",
    "parse_fault",
    "faults_from_config",
]

Number = float | int | str

_DIMENSIONS = {
    "module": "length",
    "pressure_angle": "angle",
    "face_width": "length",
    "bore_radius": "length",
    "centre_distance": "length",
    "mass": "mass",
    "inertia": "inertia",
    "youngs_modulus": "pressure",
    "density": "density",
}


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


class MaterialConfig(_Strict):
    youngs_modulus: Number = STEEL.youngs_modulus
    poisson_ratio: float = STEEL.poisson_ratio
    density: Number = STEEL.density
    name: str = "custom"


class GearConfig(_Strict):
    teeth: int | None = None
    module: Number | None = None
    pressure_angle: Number | None = None
    face_width: Number | None = None
    addendum_coefficient: float = 1.0
    dedendum_coefficient: float = 1.25
    tip_radius_coefficient: float | None = None
    profile_shift: float = 0.0
    bore_radius: Number | None = None
    mass: Number | None = None
    inertia: Number | None = None
    material: MaterialConfig | None = None

    @field_validator("teeth", mode="before")
    @classmethod
    def _integer_teeth(cls, v: Any) -> Any:
        if isinstance(v, float) and not v.is_integer():
            raise ValueError("an integer in [5, 10000]")
        return v


class PairConfig(_Strict):
    module: Number | None = None
    pressure_angle: Number | None = None
    face_width: Number | None = None
    centre_distance: Number | None = None
    material: MaterialConfig | None = None


class StiffnessConfig(_Strict):
    points_per_mesh: int = 64
    revolutions: int | None = None  # None: one, or the hunting period with gear faults
    order: int | None = None


class SimulationConfig(_Strict):
    """``[simulation]``: ``gearvib simulate`` (quantities may carry units; see gearvib.dynamics)."""

    speed: Number = "1800rpm"
    torque: Number = "20N*m"
    duration: Number = "1s"
    fs: Number = "51200Hz"
    friction: float = 0.05
    mesh_damping_ratio: float = 0.07
    mesh_damping: Number | None = None
    support_stiffness: Number = 6.56e8
    support_damping: Number = 1.8e3
    backlash: Number | None = None
    step: Number | None = None
    oversample: int = 4
    channel: str = "dte"
    housing: dict[str, Any] | None = None
    # the measurement chain (gearvib.measurement): sensors, noise, tacho -> signal.csv
    sensors: list[str] | None = None
    noise_snr: Number | None = None
    noise_floor: Number | None = None
    tacho: str | int | None = None
    # manufacturing errors of both gears (gearvib.gear_errors): ISO 1328-1 grade, runout, seed
    grade: int | None = None
    runout: Number | None = None
    error_seed: int = 0
    # operating conditions that vary (gearvib.dynamics.Profile): speed may be "600rpm..1800rpm"
    speed_fluctuation: Number | None = None  # RMS relative: "1%" or 0.01
    load_fluctuation: Number | None = None
    fluctuation_band: Number = "2Hz"
    # tooth contact (gearvib.TipRelief; DynamicParameters.extended_contact)
    tip_relief: str | None = None  # "design", "5um", "3um:parabolic" on both gears
    contact_windows: str = "auto"  # auto, extended or nominal

    @model_validator(mode="before")
    @classmethod
    def _renamed_keys(cls, data: Any) -> Any:
        # ``signal`` named the channel until 0.1: read, with a DeprecationWarning
        if isinstance(data, dict) and "signal" in data:
            if "channel" in data:
                raise ValueError("channel only (signal is its deprecated name)")
            data = dict(data)
            data["channel"] = data.pop("signal")
            warnings.warn(
                "[simulation] signal is deprecated: write channel = "
                f"{data['channel']!r} (the channel of the response to summarise)",
                DeprecationWarning,
                stacklevel=2,
            )
        return data


class ConfigFile(_Strict):
    """The whole configuration file; sections that a command does not use are ignored by it.

    Attributes
    ----------
    pair : PairConfig
        ``[pair]``: the keys shared by both gears (module, pressure angle, face width, material)
        and the centre distance.
    pinion, gear : GearConfig
        ``[pinion]`` and ``[gear]``: each gear's keys; a gear without ``teeth`` is the reference
        pair's.
    stiffness : StiffnessConfig
        ``[stiffness]``: the mesh-stiffness grid (``points_per_mesh``, ``revolutions``,
        ``order``).
    faults : list of dict
        ``[[faults]]``: one table per fault, its ``type`` and its fields (see
        :func:`faults_from_config`).
    simulation : SimulationConfig
        ``[simulation]``: the operating point and model of ``gearvib simulate``.
    """

    pair: PairConfig = PairConfig()
    pinion: GearConfig = GearConfig()
    gear: GearConfig = GearConfig()
    stiffness: StiffnessConfig = StiffnessConfig()
    faults: list[dict[str, Any]] = []
    simulation: SimulationConfig = SimulationConfig()


def _one_line(exc: ValidationError, source: str, model: Any = None) -> ParameterError:
    """A pydantic error of ``model`` (default :class:`ConfigFile`) as one line naming the key."""
    err = exc.errors()[0]
    loc = ".".join(str(p) for p in err["loc"])
    if err["type"] == "extra_forbidden":
        return ParameterError(
            f"{source}: key {loc}",
            err.get("input"),
            "a known key: " + _known_keys(err["loc"], model),
        )
    msg = err["msg"].removeprefix("Value error, ")
    if msg.startswith("Input should be "):
        msg = msg.removeprefix("Input should be ")
    return ParameterError(f"{source}: {loc}", err.get("input"), msg)


def _known_keys(loc, model: Any = None) -> str:
    """The keys of ``model`` (default :class:`ConfigFile`) allowed where ``loc`` (a pydantic
    error location) points."""
    model = ConfigFile if model is None else model
    for part in loc[:-1]:
        field = model.model_fields.get(str(part)) if hasattr(model, "model_fields") else None
        if field is None:
            break
        ann = field.annotation
        candidates = [a for a in getattr(ann, "__args__", (ann,)) if hasattr(a, "model_fields")]
        if not candidates:
            break
        model = candidates[0]
    return (
        ", ".join(sorted(model.model_fields))
        if hasattr(model, "model_fields")
        else "see gearvib.config"
    )


def load_config(path: str | Path) -> ConfigFile:
    """Read and validate a TOML configuration file.

    Parameters
    ----------
    path : str or Path
        The TOML file.

    Returns
    -------
    ConfigFile
        The validated configuration.

    Raises
    ------
    ParameterError
        If the file does not exist, is not valid TOML or holds an unknown key or a wrong value.
    """
    p = Path(path)
    if not p.is_file():
        raise ParameterError("--config", str(p), "an existing TOML file")
    try:
        data = tomllib.loads(p.read_text(encoding="utf-8"))
    except (tomllib.TOMLDecodeError, UnicodeDecodeError) as exc:
        raise ParameterError("--config", p.name, f"a valid TOML file ({exc})") from None
    return parse_config(data, source=p.name)


def parse_config(data: dict[str, Any], source: str = "config") -> ConfigFile:
    """Validate a configuration given as a mapping (the parsed TOML)."""
    try:
        return ConfigFile.model_validate(data)
    except ValidationError as exc:
        raise _one_line(exc, source) from None


def _material(cfg: MaterialConfig | None, where: str) -> Material | None:
    if cfg is None:
        return None
    return Material(
        youngs_modulus=parse_quantity(cfg.youngs_modulus, "pressure", f"{where}.youngs_modulus"),
        poisson_ratio=cfg.poisson_ratio,
        density=parse_quantity(cfg.density, "density", f"{where}.density"),
        name=cfg.name,
    )


def _gear(cfg: GearConfig, shared: PairConfig, name: str, reference: Gear) -> Gear:
    kw: dict[str, Any] = {}
    if cfg.teeth is None:  # the reference gear: its bore, mass and inertia unless given
        kw.update(bore_radius=reference.bore_radius, mass=reference.mass, inertia=reference.inertia)
    for key in ("module", "pressure_angle", "face_width"):
        value, where = getattr(cfg, key), name
        if value is None:
            value, where = getattr(shared, key), "pair"
        if value is not None:
            kw[key] = parse_quantity(value, _DIMENSIONS[key], f"{where}.{key}")
    for key in ("bore_radius", "mass", "inertia"):
        value = getattr(cfg, key)
        if value is not None:
            kw[key] = parse_quantity(value, _DIMENSIONS[key], f"{name}.{key}")
    material = _material(cfg.material, f"{name}.material") or _material(
        shared.material, "pair.material"
    )
    if material is not None:
        kw["material"] = material
    kw.setdefault("module", 2e-3)
    return Gear(
        teeth=reference.teeth if cfg.teeth is None else cfg.teeth,
        addendum_coefficient=cfg.addendum_coefficient,
        dedendum_coefficient=cfg.dedendum_coefficient,
        tip_radius_coefficient=cfg.tip_radius_coefficient,
        profile_shift=cfg.profile_shift,
        name=name,
        **kw,
    )


@values_with_units()  # quantities typed with a unit: no bare-number SI hint
def pair_from_config(cfg: ConfigFile) -> GearPair:
    """The :class:`GearPair` a configuration describes.

    A gear whose ``teeth`` are not given is the reference pair's (23 or 84 teeth, with its bore,
    mass and inertia unless those are given); a gear with ``teeth`` takes :class:`Gear`'s
    defaults for what is not given.

    Parameters
    ----------
    cfg : ConfigFile
        The configuration (from :func:`load_config`); its ``[pair]``, ``[pinion]`` and ``[gear]``
        sections are used, their quantities parsed with their units.
    """
    from .examples import reference_pair

    ref = reference_pair()
    pinion = _gear(cfg.pinion, cfg.pair, "pinion", ref.pinion)
    gear = _gear(cfg.gear, cfg.pair, "gear", ref.gear)
    a = cfg.pair.centre_distance
    return GearPair(
        pinion,
        gear,
        centre_distance=None if a is None else parse_quantity(a, "length", "pair.centre_distance"),
    )


# -- faults ------------------------------------------------------------------------------------
_FAULT_DIMENSIONS = {
    "depth": "length",
    "length": "length",
    "width": "length",
    "radius": "length",
    "face_position": "length",
    "face_start": "length",
    "pit_length": "length",
    "pit_width": "length",
    "pit_depth": "length",
    "angle": "angle",
}
_FAULT_INTEGERS = {"tooth", "seed"}
_FAULT_STRINGS = {"gear", "shape"}
_FAULT_FLOATS = {"start", "area_fraction", "band"}


@values_with_units()  # quantities typed with a unit: no bare-number SI hint
def fault_from_spec(kind: str, fields: dict[str, Any], source: str = "fault"):
    """A fault from its type name and fields, with units allowed (``depth="1.5mm"``).

    ``kind`` is one of :data:`gearvib.stiffness.faults.FAULT_TYPES` (crack, pit, pitting, spall,
    chipping, broken, missing). Bare numbers are SI, except angles (degrees).

    Parameters
    ----------
    kind : str
        The fault's type name (case and surrounding spaces ignored).
    fields : dict
        The fault's fields by name (those of its class, but not ``pits``), as numbers or as
        strings with units (``"1.5mm"``, ``"45deg"``).
    source : str
        Where the fault was given (``"--fault"``, ``"faults[0]"``), for error messages.

    Returns
    -------
    ToothFault
        The fault.

    Raises
    ------
    ParameterError
        If the type or a field is unknown, a value is wrong or a required field is missing.
    """
    from .stiffness.faults import FAULT_TYPES

    cls = FAULT_TYPES.get(str(kind).strip().lower())
    if cls is None:
        raise ParameterError(f"{source} type", kind, "one of " + ", ".join(FAULT_TYPES))
    import dataclasses

    allowed = {f.name for f in dataclasses.fields(cls) if f.init} - {"pits"}
    kw: dict[str, Any] = {}
    for key, value in fields.items():
        if key not in allowed:
            raise ParameterError(
                f"{cls.kind}.{key}",
                value,
                "a field of " + cls.kind + ": " + ", ".join(sorted(allowed)),
            )
        name = f"{cls.kind}.{key}"
        if key in _FAULT_DIMENSIONS:
            kw[key] = parse_quantity(value, _FAULT_DIMENSIONS[key], name)
        elif key in _FAULT_INTEGERS:
            try:
                kw[key] = int(str(value))
            except ValueError:
                raise ParameterError(name, value, "an integer") from None
        elif key in _FAULT_FLOATS:
            kw[key] = parse_quantity(value, "none", name)
        else:
            kw[key] = str(value)
    required = [
        f.name
        for f in dataclasses.fields(cls)
        if f.init
        and f.default is dataclasses.MISSING
        and f.default_factory is dataclasses.MISSING
        and f.name not in kw
    ]
    if required:
        raise ParameterError(
            f"{cls.kind}.{required[0]}",
            None,
            f"a value: {cls.kind} needs {', '.join(required)}",
        )
    try:
        return cls(**kw)
    except ParameterError as exc:
        if source.startswith("--"):  # the flag the user typed, then the field
            raise ParameterError(f"{source} {exc.name}", exc.value, exc.allowed) from None
        raise


def parse_fault(text: str):
    """A fault from the CLI form ``crack:depth=1.5mm,angle=45deg,tooth=3``.

    Parameters
    ----------
    text : str
        The fault's type, a colon and its fields as comma-separated ``field=value`` pairs (values
        may carry units; see :func:`fault_from_spec`).

    Returns
    -------
    ToothFault
        The fault.
    """
    kind, _, rest = str(text).partition(":")
    fields: dict[str, str] = {}
    for item in filter(None, (p.strip() for p in rest.split(","))):
        key, eq, value = item.partition("=")
        if not eq:
            raise ParameterError("--fault", text, "kind:field=value,field=value")
        if key.strip() in fields:
            raise ParameterError(f"--fault {key.strip()}", text, "each field given once")
        fields[key.strip()] = value.strip()
    return fault_from_spec(kind, fields, source="--fault")


def faults_from_config(cfg: ConfigFile) -> list:
    """The faults of the ``[[faults]]`` tables (each with ``type = "crack"`` and its fields).

    Parameters
    ----------
    cfg : ConfigFile
        The configuration (from :func:`load_config`).

    Returns
    -------
    list of ToothFault
        The faults, in the order of the tables.
    """
    out = []
    for i, table in enumerate(cfg.faults):
        table = dict(table)
        kind = table.pop("type", None)
        if kind is None:
            raise ParameterError(f"faults[{i}].type", None, "a fault type (crack, pit, ...)")
        out.append(fault_from_spec(kind, table, source=f"faults[{i}]"))
    return out
