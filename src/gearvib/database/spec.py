r"""Sweep specifications: what a fault database holds, read from TOML and checked before a case runs.

A spec names the gear pair (the ``[pair]``, ``[pinion]`` and ``[gear]`` tables of a gearvib
configuration), the record, the operating points, the measurement chain and the faults with
their severities. :func:`load_spec` reads it; :meth:`DatabaseSpec.cases` lists the cases, each
labelled with every parameter that produced it.

.. code-block:: toml

    name = "cracks and pitting"
    seed = 1
    preset = "reference-table3"      # optional: start from a preset, the keys here override it

    [record]
    duration = "1s"
    fs = "51200Hz"

    [sampling]
    method = "grid"                  # or "lhs": Latin hypercube over the ranges
    samples = 20                     # lhs: points per fault entry
    repeats = 1                      # each case again with other seeds (errors, noise, pits)

    [operating]
    speed = ["1500rpm", "1800rpm"]   # a list (crossed), or a range "1200rpm..1800rpm" (lhs)
    torque = ["20N*m"]
    grade = ["ideal", 6]             # ISO 1328-1 grade of both gears' errors, or ideal gears
    noise_snr = ["none", "20dB"]     # white noise on every channel

    [measurement]
    sensors = ["pinion-y"]           # gearvib.measurement sensors: housing-y, pinion-x, ...
    tacho = "once"                   # optional: a once-per-revolution tacho channel

    [[faults]]
    type = "healthy"

    [[faults]]
    type = "crack"                   # crack, pit, pitting, spall, chipping, broken, missing
    severity = "depth"               # the field varied (default per type)
    values = ["0.5mm", "1.5mm", "3mm"]   # grid; or range = ["0.5mm", "3mm"] for lhs
    angle = "45deg"                  # the other fields, fixed
    gear = "pinion"
    tooth = 0

Grid sampling crosses every list: repeat x grade x noise x fault entry x severity x speed x
torque, in that order (the cases of one gearbox are consecutive). A repeat is another gearbox:
its gears' errors are drawn anew (the same for all its faults, so that a fault's effect is read
against the same gears); the noise is drawn anew for every case. Latin hypercube sampling (``method = "lhs"``) draws ``samples`` points per fault entry
over its severity range and the operating ranges (``"a..b"``), seeded by ``seed``; the lists are
still crossed with them.

The seeds come from ``seed`` alone (:class:`numpy.random.SeedSequence`): a gearbox's errors from
its grade and repeat, a case's noise and random pits from its index. So the same spec gives the
same arrays whatever the number of workers and the order in which cases finish.
"""

from __future__ import annotations

import copy
import hashlib
import json
import math
import tomllib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from pydantic import BaseModel, ConfigDict, ValidationError, field_validator

from ..config import _one_line
from ..errors import ParameterError
from ..units import parse_quantity

__all__ = [
    "DatabaseSpec",
    "Case",
    "load_spec",
    "parse_spec",
    "PRESETS",
    "SEVERITY_FIELDS",
]

#: The field a fault type's severity varies by default, with its dimension and unit of display.
SEVERITY_FIELDS: dict[str, tuple[str | None, str, str]] = {
    "healthy": (None, "none", ""),
    "crack": ("depth", "length", "mm"),
    "pit": ("length", "length", "mm"),
    "pitting": ("area_fraction", "fraction", "%"),
    "spall": ("length", "length", "mm"),
    "chipping": ("width", "length", "mm"),
    "broken": ("radius", "length", "mm"),
    "missing": (None, "none", ""),
}
_DISPLAY = {"mm": 1e3, "%": 100.0, "": 1.0, "um": 1e6}

#: Presets: spec tables a spec may start from (``preset = "reference-table3"``).
PRESETS: dict[str, dict[str, Any]] = {
    # the study's Table 3 (section 4.3): healthy; root cracks of 0.5, 1.5 and 3.0 mm at
    # 45 deg; pitting of 5, 15 and 30 % of the flank; the reference pair at 1800 rpm, 20 N m,
    # one second at 51.2 kHz of the pinion bearing's y acceleration
    "reference-table3": {
        "name": "reference-table3",
        "record": {"duration": "1s", "fs": "51200Hz"},
        "operating": {"speed": ["1800rpm"], "torque": ["20N*m"]},
        "measurement": {"sensors": ["pinion-y"]},
        "faults": [
            {"type": "healthy"},
            {"type": "crack", "values": ["0.5mm", "1.5mm", "3mm"], "angle": "45deg"},
            {"type": "pitting", "values": ["5%", "15%", "30%"], "seed": 1},
        ],
    },
}


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


Value = float | int | str


class RecordSpec(_Strict):
    duration: Value = "1s"
    fs: Value = "51200Hz"
    points_per_mesh: int = 64
    oversample: int = 4


class SamplingSpec(_Strict):
    method: str = "grid"
    samples: int = 10
    repeats: int = 1

    @field_validator("method")
    @classmethod
    def _method(cls, v: str) -> str:
        if v not in ("grid", "lhs"):
            raise ValueError("grid or lhs")
        return v


class OperatingSpec(_Strict):
    speed: list[Value] | str = ["1800rpm"]
    torque: list[Value] | str = ["20N*m"]
    grade: list[Value] = ["ideal"]
    noise_snr: list[Value] = ["none"]


class MeasurementSpec(_Strict):
    sensors: list[str] = ["pinion-y"]
    tacho: str | int | None = None


class AnalysisSpec(_Strict):
    shafts: list[str] = ["pinion"]
    sidebands: int = 3
    harmonics: int = 10


class SpecFile(_Strict):
    name: str = "database"
    seed: int = 0
    preset: str | None = None
    pair: dict[str, Any] = {}
    pinion: dict[str, Any] = {}
    gear: dict[str, Any] = {}
    record: RecordSpec = RecordSpec()
    sampling: SamplingSpec = SamplingSpec()
    operating: OperatingSpec = OperatingSpec()
    measurement: MeasurementSpec = MeasurementSpec()
    analysis: AnalysisSpec = AnalysisSpec()
    simulation: dict[str, Any] = {}
    faults: list[dict[str, Any]] = [{"type": "healthy"}]


@dataclass(frozen=True)
class Case:
    """One case of a database: its index, its labels and what :func:`run_case` needs.

    Attributes
    ----------
    index : int
        Its place in the database (the Zarr store's ``case`` index).
    labels : dict
        Fault type, severity (SI and as displayed), fault gear and tooth, speed [rpm], torque
        [N m], gear-error grade (-1: ideal), noise SNR [dB] (inf: none), repeat, seed, and the
        fault's fields as JSON.
    fault : dict or None
        The fault's type and fields (units allowed), None when healthy.
    seed : int
        The case's own seed (errors, noise, random pitting).
    """

    index: int
    labels: dict
    fault: dict | None
    seed: int


@dataclass(frozen=True)
class DatabaseSpec:
    """A checked sweep specification (:func:`load_spec`).

    Attributes
    ----------
    data : SpecFile
        The validated tables (the preset merged in).
    text : str
        The spec as TOML-ready JSON of ``data``, stored with the database.
    source : str
        Where it was read from (for messages).
    """

    data: SpecFile
    source: str = "spec"
    _cases: list = field(default_factory=list, compare=False, repr=False)

    @property
    def name(self) -> str:
        """The database's name."""
        return self.data.name

    @property
    def duration(self) -> float:
        """Seconds per case [s]."""
        return parse_quantity(self.data.record.duration, "time", "record.duration")

    @property
    def fs(self) -> float:
        """Sampling rate [Hz]."""
        return parse_quantity(self.data.record.fs, "frequency", "record.fs")

    @property
    def samples(self) -> int:
        """Samples per channel per case."""
        return int(round(self.duration * self.fs))

    @property
    def channels(self) -> list[str]:
        """The channels of every case: one per sensor, then ``tacho`` if asked."""
        from ..measurement import parse_sensor

        names = [parse_sensor(s).label for s in self.data.measurement.sensors]
        if self.data.measurement.tacho is not None:
            names.append("tacho")
        return names

    def to_json(self) -> str:
        """The spec's tables as JSON (stored with the database)."""
        return json.dumps(self.data.model_dump(mode="json"), sort_keys=True)

    @property
    def key(self) -> str:
        """A fingerprint of the spec (20 hex digits): a folder holds one spec's cases."""
        return hashlib.sha256(self.to_json().encode()).hexdigest()[:20]

    def pair(self):
        """The gear pair (the reference pair where the spec gives no pair)."""
        from ..config import pair_from_config, parse_config

        cfg = parse_config(
            {"pair": self.data.pair, "pinion": self.data.pinion, "gear": self.data.gear},
            source=self.source,
        )
        return pair_from_config(cfg)

    def cases(self) -> list[Case]:
        """Every case, in the database's order."""
        if not self._cases:
            self._cases.extend(_enumerate(self))
        return list(self._cases)

    def __len__(self) -> int:
        return len(self.cases())


def _percent(value, name: str) -> float:
    text = str(value).strip()
    if text.endswith("%"):
        try:
            return float(text[:-1]) / 100.0
        except ValueError:
            raise ParameterError(name, value, "a fraction: 0.05 or 5%") from None
    return parse_quantity(value, "none", name)


def _quantity(value, dimension: str, name: str) -> float:
    if dimension == "fraction":
        return _percent(value, name)
    return parse_quantity(value, dimension, name)


def _db(value, name: str) -> float:
    text = str(value).strip().lower()
    if text in ("none", "inf", "off"):
        return math.inf
    try:
        return float(text.removesuffix("db"))
    except ValueError:
        raise ParameterError(name, value, "an SNR in dB (20dB) or none") from None


def _grade(value, name: str) -> int:
    if str(value).strip().lower() in ("ideal", "none", "-1"):
        return -1
    try:
        g = int(str(value))
    except ValueError:
        raise ParameterError(name, value, "an ISO 1328-1 grade 1..11 or ideal") from None
    if not 1 <= g <= 11:
        raise ParameterError(name, value, "an ISO 1328-1 grade 1..11 or ideal")
    return g


def _axis(values, dimension: str, name: str) -> tuple[list[float], tuple[float, float] | None]:
    """A list of values, or a range ``"a..b"`` (for lhs)."""
    if isinstance(values, str):
        lo, sep, hi = values.partition("..")
        if not sep:
            return [_quantity(values, dimension, name)], None
        a, b = _quantity(lo, dimension, name), _quantity(hi, dimension, name)
        if not b > a:
            raise ParameterError(name, values, "a range low..high with high > low")
        return [], (a, b)
    if not values:
        raise ParameterError(name, values, "at least one value")
    return [_quantity(v, dimension, name) for v in values], None


_SEVERITY_DIMENSIONS = {"length": ("length", "mm"), "angle": ("angle", "deg")}


def _si_text(value: float, dim: str):
    """A severity in SI as :func:`~gearvib.config.fault_from_spec` reads it back exactly."""
    if dim == "length":
        return f"{value!r}m"
    if dim == "angle":
        return f"{value!r}rad"
    if dim == "integer":
        return int(value)
    return float(value)


def _check_fault(pair, kind: str, fields: dict, name: str, shown: str, sev_field: str | None):
    from ..config import fault_from_spec
    from ..stiffness import mesh_stiffness

    try:
        fault = fault_from_spec(kind, dict(fields), source=name)
        mesh_stiffness(pair, points_per_mesh=8, faults=[fault])
    except ParameterError as exc:
        what = f"{kind} {sev_field}" if sev_field else kind
        raise ParameterError(
            f"{name} ({what})", shown, f"a {kind} the pair can have: {exc.name} {exc.allowed}"
        ) from None


def _fault_entries(spec: DatabaseSpec, pair) -> list[dict]:
    """Each [[faults]] entry checked: type, severity field, values or range, fixed fields; every
    severity built on the pair so that an impossible one fails here, before any case runs."""
    from ..config import _FAULT_DIMENSIONS, _FAULT_FLOATS, _FAULT_INTEGERS

    lhs = spec.data.sampling.method == "lhs"
    entries = []
    if not spec.data.faults:
        raise ParameterError("faults", [], 'at least one [[faults]] table (type = "healthy")')
    for i, raw in enumerate(spec.data.faults):
        where = f"faults[{i}]"
        table = dict(raw)
        kind = str(table.pop("type", "")).strip().lower()
        if kind not in SEVERITY_FIELDS:
            raise ParameterError(
                f"{where}.type", kind or None, "one of " + ", ".join(SEVERITY_FIELDS)
            )
        default_field, dim, unit = SEVERITY_FIELDS[kind]
        sev_field = table.pop("severity", default_field)
        values = table.pop("values", None)
        rng = table.pop("range", None)
        if kind in ("healthy", "missing"):
            if values is not None or rng is not None:
                raise ParameterError(
                    f"{where}.values", values if values is not None else rng,
                    f"none: {kind} has no severity",
                )  # fmt: skip
            if kind == "healthy" and table:
                key = next(iter(table))
                raise ParameterError(f"{where}.{key}", table[key], "no fields for healthy")
            if kind == "missing":
                _check_fault(pair, kind, table, where, "missing", None)
            entries.append(
                {"type": kind, "field": None, "dim": "none", "values": [math.nan], "range": None,
                 "fixed": table, "unit": "", "entry": i}
            )  # fmt: skip
            continue
        if sev_field != default_field:
            if sev_field in _FAULT_DIMENSIONS:
                dim, unit = _SEVERITY_DIMENSIONS[_FAULT_DIMENSIONS[sev_field]]
            elif sev_field == "area_fraction":
                dim, unit = "fraction", "%"
            elif sev_field in _FAULT_INTEGERS:
                dim, unit = "integer", ""
            elif sev_field in _FAULT_FLOATS:
                dim, unit = "none", ""
            else:
                raise ParameterError(f"{where}.severity", sev_field, "a numeric field of " + kind)
        if sev_field in table:
            raise ParameterError(
                f"{where}.{sev_field}", table[sev_field], "given by values (or range) only"
            )
        if (values is None) == (rng is None):
            raise ParameterError(
                f"{where}.values", None, "either values = [...] (grid) or range = [low, high] (lhs)"
            )
        qdim = "none" if dim == "integer" else dim
        if rng is not None:
            if not lhs:
                raise ParameterError(f"{where}.range", rng, 'values = [...] with method = "grid"')
            if dim == "integer":
                raise ParameterError(f"{where}.range", rng, f"values = [...] for {sev_field}")
            if not (isinstance(rng, list) and len(rng) == 2):
                raise ParameterError(f"{where}.range", rng, "[low, high]")
            lo, hi = (_quantity(v, qdim, f"{where}.range") for v in rng)
            if not hi > lo:
                raise ParameterError(f"{where}.range", rng, "[low, high] with high > low")
            sev, span = [], (lo, hi)
            checks = [(f"{where}.range", lo), (f"{where}.range", hi)]
        else:
            if not isinstance(values, list) or not values:
                raise ParameterError(f"{where}.values", values, "a non-empty list")
            sev = [_quantity(v, qdim, f"{where}.values[{k}]") for k, v in enumerate(values)]
            if dim == "integer":
                sev = [float(int(v)) for v in sev]
            span = None
            checks = [(f"{where}.values[{k}]", v) for k, v in enumerate(sev)]
        for name, v in checks:
            shown = f"{_display(v, dim, unit)}".strip()
            _check_fault(pair, kind, {**table, sev_field: _si_text(v, dim)}, name, shown, sev_field)
        entries.append(
            {"type": kind, "field": sev_field, "dim": dim, "values": sev, "range": span,
             "fixed": table, "unit": unit, "entry": i}
        )  # fmt: skip
    return entries


def _display(v: float, dim: str, unit: str) -> str:
    if dim == "angle":
        return f"{math.degrees(v):.4g} deg"
    if dim == "integer":
        return f"{int(v)}"
    return f"{v * _DISPLAY.get(unit, 1.0):.4g} {unit}".strip()


def _check_run(spec: DatabaseSpec, speeds, speed_range) -> None:
    """The record, measurement, analysis and simulation tables, against what a case needs."""
    from ..errors import check_integer, check_range
    from ..measurement import parse_sensor

    d = spec.data
    if d.seed < 0:
        raise ParameterError("seed", d.seed, "an integer >= 0")
    if not 0.01 <= spec.duration <= 3600:
        raise ParameterError("record.duration", d.record.duration, "0.01 s to 1 h")
    if not 1000 <= spec.fs <= 1e7:
        raise ParameterError("record.fs", d.record.fs, "1 kHz to 10 MHz")
    check_integer("record.points_per_mesh", d.record.points_per_mesh, 8, 4096)
    from ..dynamics.recording import OVERSAMPLE_CHOICES

    if d.record.oversample not in OVERSAMPLE_CHOICES:
        raise ParameterError(
            "record.oversample", d.record.oversample, ", ".join(map(str, OVERSAMPLE_CHOICES))
        )
    if not d.measurement.sensors:
        raise ParameterError("measurement.sensors", [], "at least one sensor")
    labels = []
    for k, text in enumerate(d.measurement.sensors):
        try:
            sensor = parse_sensor(text)
        except ParameterError as exc:
            raise ParameterError(f"measurement.sensors[{k}]", text, exc.allowed) from None
        if sensor.location == "housing":
            raise ParameterError(
                f"measurement.sensors[{k}]", text, "a bearing sensor (pinion-x, pinion-y, "
                "gear-x, gear-y): a database's model has no housing",
            )  # fmt: skip
        if sensor.label in labels:
            raise ParameterError(f"measurement.sensors[{k}]", text, "each sensor once")
        labels.append(sensor.label)
    tacho = d.measurement.tacho
    if tacho is not None and tacho != "once":
        try:
            lines = int(tacho)
        except (TypeError, ValueError):
            lines = 0
        if isinstance(tacho, str) or not 1 <= lines <= 100000:
            raise ParameterError(
                "measurement.tacho", tacho, '"once" or an encoder of 1 to 100000 lines'
            )
    if not d.analysis.shafts and d.analysis.shafts != []:
        raise ParameterError("analysis.shafts", d.analysis.shafts, "pinion and/or gear")
    for sh in d.analysis.shafts:
        if sh not in ("pinion", "gear"):
            raise ParameterError("analysis.shafts", sh, "pinion and/or gear")
    check_integer("analysis.sidebands", d.analysis.sidebands, 1, 100)
    check_integer("analysis.harmonics", d.analysis.harmonics, 1, 100)
    # the slowest shaft analysed turns at least twice in a record
    slowest = min(speeds) if speeds else speed_range[0]
    pair = None
    if "gear" in d.analysis.shafts:
        pair = spec.pair()
        slowest *= pair.pinion.teeth / pair.gear.teeth
    revs = slowest / 60.0 * spec.duration
    if revs < 2:
        check_range(
            "record.duration", spec.duration, 2 * 60.0 / slowest, unit="s", low_inclusive=True
        )
    _simulation_overrides(spec)


def _enumerate(spec: DatabaseSpec) -> list[Case]:
    import itertools
    import warnings

    from scipy.stats import qmc

    from ..stiffness.energy import FittedRangeWarning

    d = spec.data
    lhs = d.sampling.method == "lhs"
    speeds, speed_range = _axis(d.operating.speed, "speed", "operating.speed")
    torques, torque_range = _axis(d.operating.torque, "torque", "operating.torque")
    speeds = [v * 60 / (2 * math.pi) for v in speeds]  # rpm
    if speed_range is not None:
        speed_range = tuple(v * 60 / (2 * math.pi) for v in speed_range)
    for name, vals, span in (
        ("operating.speed", speeds, speed_range),
        ("operating.torque", torques, torque_range),
    ):
        for x in [*vals, *(span or ())]:
            if not x > 0:
                raise ParameterError(name, x, "> 0")
        if span is not None and not lhs:
            raise ParameterError(
                name,
                getattr(d.operating, name.split(".")[1]),
                'a list of values with method = "grid" (a range "a..b" needs method = "lhs")',
            )
    for name, vals in (
        ("operating.grade", d.operating.grade),
        ("operating.noise_snr", d.operating.noise_snr),
    ):
        if not vals:
            raise ParameterError(name, [], "at least one value")
    grades = [_grade(g, f"operating.grade[{k}]") for k, g in enumerate(d.operating.grade)]
    snrs = [_db(s, f"operating.noise_snr[{k}]") for k, s in enumerate(d.operating.noise_snr)]
    for k, v in enumerate(snrs):
        if not (math.isinf(v) and v > 0) and not -20 <= v <= 200:
            raise ParameterError(f"operating.noise_snr[{k}]", v, "-20 to 200 dB, or none")
    repeats = d.sampling.repeats
    if not 1 <= repeats <= 100000:
        raise ParameterError("sampling.repeats", repeats, "1 to 100000")
    n = d.sampling.samples
    if lhs and not 1 <= n <= 1000000:
        raise ParameterError("sampling.samples", n, "1 to 1000000")
    _check_run(spec, speeds, speed_range)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", FittedRangeWarning)
        entries = _fault_entries(spec, spec.pair())

    shared = lhs and bool(speed_range or torque_range)
    operating = [(None, v, t) for v, t in itertools.product(speeds, torques)]
    if shared:
        # the operating points drawn once and shared by every fault entry (a healthy baseline
        # at each); each entry's severities drawn apart and paired with them
        dims = [r for r in (speed_range, torque_range) if r is not None]
        sampler = qmc.LatinHypercube(d=len(dims), seed=np.random.default_rng([d.seed, 0]))
        pts = qmc.scale(sampler.random(n), [r[0] for r in dims], [r[1] for r in dims])
        operating = []
        for k, p in enumerate(pts.tolist()):
            it = iter(p)
            spd = next(it) if speed_range else None
            trq = next(it) if torque_range else None
            for v_ in [spd] if spd is not None else speeds:
                for t_ in [trq] if trq is not None else torques:
                    operating.append((k, v_, t_))
    rows = []
    for e in entries:
        if e["range"] is not None:
            sampler = qmc.LatinHypercube(d=1, seed=np.random.default_rng([d.seed, 1, e["entry"]]))
            sev = qmc.scale(sampler.random(n), [e["range"][0]], [e["range"][1]])[:, 0].tolist()
            if shared:
                rows += [(e, sev[k], v_, t_) for k, v_, t_ in operating]
            else:
                rows += [(e, s_, v_, t_) for s_ in sev for _, v_, t_ in operating]
        else:
            rows += [(e, s_, v_, t_) for s_ in e["values"] for _, v_, t_ in operating]
    cases = []
    index = 0
    # the repeat outermost: the cases of one gearbox (its errors) are consecutive
    for rep, grade, snr, (e, sev, rpm, torque) in itertools.product(
        range(repeats), grades, snrs, rows
    ):
        seed = int(np.random.SeedSequence([d.seed, index]).generate_state(1)[0])
        fault = None
        fields = {}
        if e["type"] != "healthy":
            fields = dict(e["fixed"])
            if e["field"] is not None:
                fields[e["field"]] = _si_text(float(sev), e["dim"])
            if e["type"] == "pitting" and "seed" not in fields:
                # the pits of a gearbox's entry: the same at every speed, load and noise
                pits = np.random.SeedSequence([d.seed, 2, rep, e["entry"]])
                fields["seed"] = int(pits.generate_state(1)[0] % 2**31)
            fault = {"type": e["type"], **fields}
        labels = {
            "case": index,
            "fault_entry": e["entry"],
            "fault_type": e["type"],
            "severity_field": e["field"] or "",
            "severity": float(sev) if e["field"] else (0.0 if e["type"] == "healthy" else 1.0),
            "severity_display": _display(float(sev), e["dim"], e["unit"]) if e["field"] else "-",
            "fault_gear": str(fields.get("gear", "pinion")) if fault else "",
            "fault_tooth": int(fields.get("tooth", 0)) if fault else -1,
            "speed_rpm": float(rpm),
            "torque": float(torque),
            "grade": int(grade),
            "snr_db": float(snr),
            "repeat": int(rep),
            "seed": seed,
            "fault": _fault_label(fault),
        }
        cases.append(Case(index=index, labels=labels, fault=fault, seed=seed))
        index += 1
    return cases


def _fault_label(fault: dict | None) -> str:
    """The fault's fields in SI units (angles in rad), as JSON."""
    if fault is None:
        return "null"
    import dataclasses

    from ..config import fault_from_spec

    fields = dict(fault)
    obj = fault_from_spec(fields.pop("type"), fields, source="fault")
    out = {"type": fault["type"]}
    for f in dataclasses.fields(obj):
        if f.init and f.name != "pits":
            out[f.name] = getattr(obj, f.name)
    return json.dumps(out, sort_keys=True, default=str)


def _simulation_overrides(spec: DatabaseSpec) -> dict:
    from ..units import parse_quantity

    dims = {
        "friction": "none",
        "mesh_damping_ratio": "none",
        "mesh_damping": "damping",
        "support_stiffness": "stiffness",
        "support_damping": "damping",
        "backlash": "length",
    }
    out = {}
    for k, v in spec.data.simulation.items():
        if k not in dims:
            raise ParameterError(f"simulation.{k}", v, "a known key: " + ", ".join(sorted(dims)))
        out[k] = parse_quantity(v, dims[k], f"simulation.{k}")
    return out


def _merge(base: dict, over: dict) -> dict:
    out = copy.deepcopy(base)
    for k, v in over.items():
        if isinstance(v, dict) and isinstance(out.get(k), dict):
            out[k] = _merge(out[k], v)
        else:
            out[k] = copy.deepcopy(v)
    return out


def parse_spec(data: dict[str, Any], source: str = "spec") -> DatabaseSpec:
    """A spec from its tables (the parsed TOML), checked: every case is listed and every
    severity built on the pair, so that a wrong spec fails before any case runs.

    Parameters
    ----------
    data : dict
        The spec's tables (see the module's description).
    source : str
        Where it came from, for messages.

    Returns
    -------
    DatabaseSpec
    """
    data = dict(data)
    preset = data.get("preset")
    if preset is not None:
        if preset not in PRESETS:
            raise ParameterError(f"{source}: preset", preset, "one of " + ", ".join(PRESETS))
        data = _merge(PRESETS[preset], data)
    try:
        parsed = SpecFile.model_validate(data)
    except ValidationError as exc:
        raise _one_line(exc, source, SpecFile) from None
    spec = DatabaseSpec(parsed, source=source)
    try:
        spec.cases()
    except ParameterError as exc:
        if exc.name.startswith(source):
            raise
        raise ParameterError(f"{source}: {exc.name}", exc.value, exc.allowed) from None
    return spec


def load_spec(path: str | Path) -> DatabaseSpec:
    """Read and check a sweep spec from a TOML file, or name a preset (``reference-table3``).

    Parameters
    ----------
    path : str or Path
        A TOML file, or the name of a preset in :data:`PRESETS`.

    Returns
    -------
    DatabaseSpec

    Raises
    ------
    ParameterError
        For a missing file, invalid TOML, an unknown key, an unknown fault type or an
        impossible severity, naming it.
    """
    if str(path) in PRESETS and not Path(path).exists():
        return parse_spec({"preset": str(path)}, source=str(path))
    p = Path(path)
    if not p.is_file():
        raise ParameterError(
            "SPEC", str(p), "an existing TOML file or a preset: " + ", ".join(PRESETS)
        )
    try:
        data = tomllib.loads(p.read_text(encoding="utf-8"))
    except (tomllib.TOMLDecodeError, UnicodeDecodeError) as exc:
        raise ParameterError("SPEC", p.name, f"a valid TOML file ({exc})") from None
    return parse_spec(data, source=p.name)
