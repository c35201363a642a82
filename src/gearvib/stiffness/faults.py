"""Tooth faults: root cracks, pits, spalls, chipping, broken and missing teeth.

A fault is a small validated dataclass that says *what* is wrong with *which* tooth
(``gear="pinion"`` or ``"gear"``, ``tooth`` index). When the mesh stiffness is computed, each fault
is resolved against the gear pair into geometric primitives that act on the tooth's sections
(their area and second moment) and on its contact line (the face width that carries the load):

* a crack leaves part of each section above its start ineffective (Tian 2004; Wu et al. 2008);
* pits and spalls remove material under the flank over part of the face, and shorten the contact
  line while the contact point is on them (Liang et al. 2016; the study that gearvib
  implements, *Modeling and Fault Analysis of Spur Gear Dynamics*, section 2.3);
* chipping and broken teeth remove the tooth above a height over part (or all) of the face: the
  contact is lost where material is missing;
* a missing tooth never carries load.

Sections are evaluated exactly as unions of rectangular strips across the face: for each strip the
effective section spans from the unloaded flank (-h) to the smallest bound any fault imposes on the
loaded side, and A, the centroid and I follow from the strips (the parallel-axis terms of Liang et
al. come out of this exactly). Faults combine freely on one tooth, on several teeth, on both gears.

References
----------
Tian, X. (2004). *Dynamic simulation for system response of gearbox including localized gear
faults* (M.Sc. thesis). University of Alberta. https://doi.org/10.7939/R3J09W75V

Wu, S., Zuo, M. J., & Parey, A. (2008). Simulation of spur gear dynamics and estimation of fault
growth. *J. Sound Vib.*, 317(3-5), 608-624. https://doi.org/10.1016/j.jsv.2008.03.038

Chen, Z., & Shao, Y. (2011). Dynamic simulation of spur gear with tooth root crack propagating
along tooth width and crack depth. *Eng. Fail. Anal.*, 18(8), 2149-2164.
https://doi.org/10.1016/j.engfailanal.2011.07.006

Liang, X., Zhang, H., Liu, L., & Zuo, M. J. (2016). The influence of tooth pitting on the mesh
stiffness of a pair of external spur gears. *Mech. Mach. Theory*, 106, 1-15.
https://doi.org/10.1016/j.mechmachtheory.2016.08.005

ISO 6336-3:2019, the 30-degree tangent to the fillet as the critical root section (default crack
start).
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass, field
from functools import cached_property
from typing import ClassVar

import numpy as np

from ..errors import ParameterError, check_integer, check_range
from ..geometry import _gauss_legendre

__all__ = [
    "ToothFault",
    "as_faults",
    "RootCrack",
    "Pit",
    "Pitting",
    "Spall",
    "Chipping",
    "BrokenTooth",
    "MissingTooth",
    "FAULT_TYPES",
    "LIGAMENT_LIMIT",
]

#: Largest number of pit, spall or break edges at which the quadrature is split.
MAX_CUT_BREAKS = 16

#: Smallest ligament a crack may leave, as a fraction of the full section at the tooth tip. Below
#: it the cracked-section model is singular and the tooth should be modelled as broken.
LIGAMENT_LIMIT = 0.05

_DEG = math.pi / 180


# -- primitives: what faults become once placed on a gear ------------------------------------
@dataclass(frozen=True)
class _Cut:
    """Material removed under the loaded flank: sections with y in [y1, y2], face z in [z1, z2].

    ``depth`` is measured into the tooth from the flank (inf removes the strip's whole section);
    contacts with roll parameter in [t1, t2] lose the contact line over [z1, z2]. A circular cut
    (``radius`` > 0) is a disk of that radius centred at (arc s_c, z_c) in (profile arc, face)
    coordinates.
    """

    y1: float
    y2: float
    t1: float
    t2: float
    z1: float
    z2: float
    depth: float
    radius: float = 0.0
    s_c: float = 0.0
    z_c: float = 0.0
    base_radius: float = 0.0
    y_table: tuple = ()
    s_table: tuple = ()

    def z_breaks(self) -> list[float]:
        return [self.z1, self.z2]

    @property
    def smooth_in_z(self) -> bool:
        return self.radius > 0


@dataclass(frozen=True)
class _Crack:
    """A straight root crack starting at centreline height y0 (half-thickness h0) on the flank."""

    y0: float
    h0: float
    penetration: float  # q sin(nu) at the deepest point [m]
    z1: float
    z2: float
    shape: str
    phi0: float = math.nan  # fillet parameter of the start (a quadrature break)

    def z_breaks(self) -> list[float]:
        return [self.z1, self.z2]

    @property
    def smooth_in_z(self) -> bool:
        return self.shape != "uniform"

    def h_q(self, z):
        """Half-thickness coordinate of the crack tip across the face [m] (nan: no crack)."""
        zeta = (np.asarray(z, dtype=float) - self.z1) / (self.z2 - self.z1)
        inside = (zeta >= -1e-12) & (zeta <= 1 + 1e-12)
        zeta = np.clip(zeta, 0.0, 1.0)
        if self.shape == "uniform":
            f = np.ones_like(zeta)
        elif self.shape == "linear":
            f = 1.0 - zeta
        else:  # parabolic front (Chen & Shao 2011)
            f = np.sqrt(1.0 - zeta)
        return np.where(inside, self.h0 - self.penetration * f, np.nan)


@dataclass(frozen=True)
class _Missing:
    """No load is carried at all."""

    def z_breaks(self) -> list[float]:
        return []

    smooth_in_z = False


# -- user-level faults ------------------------------------------------------------------------
@dataclass(frozen=True, kw_only=True)
class ToothFault:
    """Base of all faults: which tooth of which gear carries it.

    Parameters
    ----------
    gear : {"pinion", "gear"}
        The gear whose tooth is faulty.
    tooth : int
        Index of the faulty tooth (0 is the pinion tooth that enters contact at angle 0; see
        :mod:`gearvib.geometry` for how gear teeth are numbered).
    """

    gear: str = "pinion"
    tooth: int = 0
    kind: ClassVar[str] = "fault"

    def __post_init__(self) -> None:
        if self.gear not in ("pinion", "gear"):
            raise ParameterError(f"{self.kind}.gear", self.gear, "'pinion' or 'gear'")
        object.__setattr__(self, "tooth", check_integer(f"{self.kind}.tooth", self.tooth, 0))

    def _primitives(self, pair) -> list:
        raise NotImplementedError

    def check_tooth(self, pair) -> None:
        """Raise :class:`~gearvib.ParameterError` unless ``tooth`` exists on the gear of ``pair``.

        Parameters
        ----------
        pair : GearPair
            The pair the fault is applied to.
        """
        z = getattr(pair, self.gear).teeth
        check_integer(f"{self.kind}.tooth", self.tooth, 0, z - 1)

    def label(self) -> str:
        """A short description for legends and tables."""
        return f"{self.kind} on {self.gear} tooth {self.tooth}"


def _face_extent(kind, gear, face_start, width):
    """Check a defect that runs from ``face_start`` across ``width`` (None: to the face's end)."""
    L = gear.face_width
    check_range(f"{kind}.face_start", face_start, 0.0, L, low_inclusive=True, unit="mm", scale=1e3)
    if width is None:
        return face_start, L
    check_range(
        f"{kind}.width",
        width,
        0.0,
        (L - face_start) * (1 + 1e-12),
        high_inclusive=True,
        unit="mm",
        scale=1e3,
    )
    return face_start, min(face_start + width, L)


def _face_range(kind, gear, width, centre):
    width_total = gear.face_width
    if width is None:
        width = width_total
    check_range(
        f"{kind}.width",
        width,
        0.0,
        width_total * (1 + 1e-12),
        high_inclusive=True,
        unit="mm",
        scale=1e3,
    )
    if centre is None:
        centre = 0.5 * width_total
    half = 0.5 * width
    check_range(
        f"{kind}.face_position",
        centre,
        half * (1 - 1e-12),
        (width_total - half) * (1 + 1e-12) + 1e-15,
        low_inclusive=True,
        high_inclusive=True,
        unit="mm",
        scale=1e3,
    )
    z1, z2 = centre - half, centre + half
    return max(z1, 0.0), min(z2, width_total)


def _arc(gear, t):
    """Arc length of the involute from the base circle at roll parameter t [m]."""
    return 0.5 * gear.base_radius * np.asarray(t) ** 2


def _t_of_arc(gear, s):
    return np.sqrt(2.0 * np.asarray(s) / gear.base_radius)


@dataclass(frozen=True, kw_only=True)
class RootCrack(ToothFault):
    """A straight root crack, through the face or part of it (Wu et al. 2008; Chen & Shao 2011).

    The crack starts on the loaded flank's fillet and runs into the tooth at ``angle`` to the tooth
    centreline, to ``depth``; its tip lies at half-thickness h_q = h_0 - depth sin(angle), h_0 the
    half-thickness at the start. Sections above the start with h_x > h_q keep only the part between
    the unloaded flank and the crack tip: A_x = (h_x + h_q) L, I_x = (h_x + h_q)^3 L / 12 (the
    study's first case, its section 2.2, reads (h_x + h_x) for 2 h_x). A crack past the centreline
    (h_q < 0) uses the same ligament h_x + h_q (the second case), down to a ligament of
    :data:`LIGAMENT_LIMIT` of the section at the tip; deeper cracks are refused: use
    :class:`BrokenTooth`. Contact, Hertz and foundation terms are unchanged (Wu et al. 2008).

    Parameters
    ----------
    gear : {"pinion", "gear"}
        The gear whose tooth is faulty.
    tooth : int
        Index of the faulty tooth (see :class:`ToothFault`).
    depth : float
        Crack depth q [m] at its deepest point on the face.
    angle : float
        Angle between the crack and the tooth centreline, nu [rad], in (0, 90 deg).
    start : float or None
        Where the crack starts on the fillet, as a fraction of the fillet from the root circle (0)
        to the form circle (1). ``None``: where the fillet's tangent makes 30 deg with the
        centreline (ISO 6336-3's critical section).
    width : float or None
        Extent of the crack across the face [m], from ``face_start``; ``None``: the whole face.
    face_start : float
        Where the crack front starts across the face, from one face end [m].
    shape : {"uniform", "linear", "parabolic"}
        Depth across the crack's extent: constant, falling linearly to zero, or a parabolic front
        q(z) = q0 sqrt(1 - z / width) (Chen & Shao 2011).
    """

    depth: float
    angle: float = 45 * _DEG
    start: float | None = None
    width: float | None = None
    face_start: float = 0.0
    shape: str = "uniform"
    kind: ClassVar[str] = "crack"

    def __post_init__(self) -> None:
        super().__post_init__()
        check_range("crack.depth", self.depth, 0.0, 0.05, unit="mm", scale=1e3)
        check_range("crack.angle", self.angle, 0.0, 90 * _DEG, unit="deg", scale=1 / _DEG)
        if self.start is not None:
            check_range(
                "crack.start", self.start, 0.0, 1.0, low_inclusive=True, high_inclusive=True
            )
        if self.shape not in ("uniform", "linear", "parabolic"):
            raise ParameterError("crack.shape", self.shape, "'uniform', 'linear' or 'parabolic'")
        check_range(
            "crack.face_start", self.face_start, 0.0, 2.0, low_inclusive=True, unit="mm", scale=1e3
        )

    def label(self) -> str:
        return f"crack {self.depth * 1e3:g} mm at {self.angle / _DEG:g} deg"

    def start_parameter(self, gear) -> float:
        """Fillet parameter phi of the crack start.

        Parameters
        ----------
        gear : Gear
            The cracked gear (its generated fillet).

        Returns
        -------
        float
            The rolling angle phi of the generating rack at the crack start [rad].
        """
        prof = gear.profile
        if self.start is None:
            return critical_fillet_parameter(gear)
        return prof.phi_root + self.start * (prof.phi_form - prof.phi_root)

    def start_point(self, gear) -> tuple[float, float]:
        """Half-thickness and centreline coordinate of the crack start [m].

        Parameters
        ----------
        gear : Gear
            The cracked gear.
        """
        h, y = gear.profile.fillet_point(self.start_parameter(gear))
        return float(h), float(y)

    def _primitives(self, pair) -> list:
        gear = getattr(pair, self.gear)
        h0, y0 = self.start_point(gear)
        z1, z2 = _face_extent("crack", gear, self.face_start, self.width)
        penetration = self.depth * math.sin(self.angle)
        h_tip = gear.tip_half_thickness
        h_q = h0 - penetration
        ligament = (h_tip + h_q) / (2 * h_tip)
        if ligament < LIGAMENT_LIMIT:
            q_max = (h0 + h_tip * (1 - 2 * LIGAMENT_LIMIT)) / math.sin(self.angle)
            raise ParameterError(
                "crack.depth",
                round(self.depth * 1e3, 6),
                f"a depth below {q_max * 1e3:.3f} mm at {self.angle / _DEG:g} deg on this tooth "
                "(a deeper crack leaves no ligament: give it as a BrokenTooth)",
            )
        return [_Crack(y0, h0, penetration, z1, z2, self.shape, self.start_parameter(gear))]


@functools.lru_cache(maxsize=256)
def critical_fillet_parameter(gear) -> float:
    """Fillet parameter where the tangent makes 30 deg with the tooth centreline (ISO 6336-3)."""
    prof = gear.profile
    phi = np.linspace(prof.phi_root, prof.phi_form, 2001)
    h, y = prof.fillet_point(phi)
    dh, dy = np.gradient(h, phi), np.gradient(y, phi)
    angle = np.arctan2(np.abs(dh), np.abs(dy))  # angle of the tangent to the centreline
    # on an undercut tooth only the part below the neck, where the tooth narrows outwards
    angle = np.where(dh * dy < 0, angle, np.inf)
    i = int(np.argmin(np.abs(angle - 30 * _DEG)))
    return float(phi[i])


@dataclass(frozen=True, kw_only=True)
class Pit(ToothFault):
    """One pit under the loaded flank, rectangular or circular (Liang et al. 2016).

    Parameters
    ----------
    gear : {"pinion", "gear"}
        The gear whose tooth is faulty.
    tooth : int
        Index of the faulty tooth (see :class:`ToothFault`).
    length : float
        Extent along the profile [m] (arc length of the involute); for a circular pit, its diameter.
    width : float
        Extent across the face [m] (ignored for a circular pit).
    depth : float
        Depth into the tooth [m].
    radius : float or None
        Radius on the gear of the pit's centre [m]; ``None``: the pitch circle.
    face_position : float or None
        Centre of the pit across the face, from one face end [m]; ``None``: mid-face.
    shape : {"rectangular", "circular"}
        A rectangle ``length`` x ``width`` on the flank, or a circle of diameter ``length``.
    """

    length: float
    width: float
    depth: float
    radius: float | None = None
    face_position: float | None = None
    shape: str = "rectangular"
    kind: ClassVar[str] = "pit"

    def __post_init__(self) -> None:
        super().__post_init__()
        k = self.kind
        check_range(f"{k}.length", self.length, 0.0, 0.1, unit="mm", scale=1e3)
        if self.shape == "rectangular":
            check_range(f"{k}.width", self.width, 0.0, 2.0, unit="mm", scale=1e3)
        elif self.shape != "circular":
            raise ParameterError(f"{k}.shape", self.shape, "'rectangular' or 'circular'")
        check_range(f"{k}.depth", self.depth, 0.0, 0.05, unit="mm", scale=1e3)

    def label(self) -> str:
        return f"{self.kind} {self.length * 1e3:g} x {self.width * 1e3:g} x {self.depth * 1e3:g} mm"

    def _primitives(self, pair) -> list:
        gear = getattr(pair, self.gear)
        k = self.kind
        r = gear.pitch_radius if self.radius is None else self.radius
        lo_r = _lowest_contact_radius(pair, self.gear)
        check_range(
            f"{k}.radius",
            r,
            lo_r,
            gear.tip_radius,
            low_inclusive=True,
            high_inclusive=True,
            unit="mm",
            scale=1e3,
        )
        t_c = float(gear.roll_parameter(r))
        s_c = float(_arc(gear, t_c))
        s1, s2 = s_c - 0.5 * self.length, s_c + 0.5 * self.length
        s_lo, s_hi = float(_arc(gear, gear.profile.t_form)), float(_arc(gear, gear.profile.t_tip))
        if s1 < s_lo - 1e-12 or s2 > s_hi + 1e-12:
            raise ParameterError(
                f"{k}.length",
                round(self.length * 1e3, 6),
                f"a length that keeps the {k} on the involute ({(s_c - s_lo) * 2e3:.3f} mm "
                f"towards the root and {(s_hi - s_c) * 2e3:.3f} mm towards the tip at radius "
                f"{r * 1e3:.3f} mm)",
            )
        t1, t2 = float(_t_of_arc(gear, max(s1, s_lo))), float(_t_of_arc(gear, min(s2, s_hi)))
        prof = gear.profile
        h1, y1 = prof.involute_point(t1)
        h2, y2 = prof.involute_point(t2)
        if self.depth >= float(min(h1, h2)) * 2:
            raise ParameterError(
                f"{k}.depth",
                round(self.depth * 1e3, 6),
                f"a depth below the tooth thickness there ({float(min(h1, h2)) * 2e3:.3f} mm)",
            )
        if self.shape == "circular":
            half = 0.5 * self.length
            z1, z2 = _face_range(k, gear, self.length, self.face_position)
            tt = np.linspace(t1, t2, 33)
            yt = prof.involute_point(tt)[1]
            return [
                _Cut(
                    float(y1),
                    float(y2),
                    t1,
                    t2,
                    z1,
                    z2,
                    self.depth,
                    radius=half,
                    s_c=s_c,
                    z_c=0.5 * (z1 + z2),
                    base_radius=gear.base_radius,
                    y_table=tuple(yt),
                    s_table=tuple(_arc(gear, tt)),
                )
            ]
        z1, z2 = _face_range(k, gear, self.width, self.face_position)
        return [_Cut(float(y1), float(y2), t1, t2, z1, z2, self.depth)]


@dataclass(frozen=True, kw_only=True)
class Spall(Pit):
    """A large surface defect: a rectangular pit that may cover the whole face (default).

    Where it covers the whole contact line, the pair loses contact while the contact point is on it.

    Parameters
    ----------
    gear : {"pinion", "gear"}
        The gear whose tooth is faulty.
    tooth : int
        Index of the faulty tooth (see :class:`ToothFault`).
    length : float
        Extent along the profile [m] (arc length of the involute); for a circular spall, its
        diameter.
    width : float or None
        Extent across the face [m]; ``None``: the whole face (then always rectangular).
    depth : float
        Depth into the tooth [m].
    radius : float or None
        Radius on the gear of the spall's centre [m]; ``None``: the pitch circle.
    face_position : float or None
        Centre of the spall across the face, from one face end [m]; ``None``: mid-face.
    shape : {"rectangular", "circular"}
        As for :class:`Pit`.
    """

    width: float | None = None  # type: ignore[assignment]
    kind: ClassVar[str] = "spall"

    def __post_init__(self) -> None:
        if self.width is None:
            object.__setattr__(self, "width", math.inf)
        ToothFault.__post_init__(self)
        check_range("spall.length", self.length, 0.0, 0.1, unit="mm", scale=1e3)
        if not math.isinf(self.width):
            check_range("spall.width", self.width, 0.0, 2.0, unit="mm", scale=1e3)
        check_range("spall.depth", self.depth, 0.0, 0.05, unit="mm", scale=1e3)

    def _primitives(self, pair) -> list:
        if math.isinf(self.width):
            full = Pit(
                length=self.length,
                width=getattr(pair, self.gear).face_width,
                depth=self.depth,
                radius=self.radius,
                gear=self.gear,
                tooth=self.tooth,
            )
            return full._primitives(pair)
        return super()._primitives(pair)

    def label(self) -> str:
        w = "full face" if math.isinf(self.width) else f"{self.width * 1e3:g} mm"
        return f"spall {self.length * 1e3:g} mm x {w} x {self.depth * 1e3:g} mm"


@dataclass(frozen=True, kw_only=True)
class Pitting(ToothFault):
    """Several pits on one tooth: given explicitly, or placed to cover an area fraction.

    With ``area_fraction``, rectangular pits of ``pit_length`` x ``pit_width`` x ``pit_depth`` are
    placed at random, without overlap, within ``band`` (a fraction of the active profile centred on
    the pitch point) until they cover that fraction of the active flank's area; ``seed`` makes the
    placement reproducible.

    Parameters
    ----------
    gear : {"pinion", "gear"}
        The gear whose tooth is faulty.
    tooth : int
        Index of the faulty tooth (see :class:`ToothFault`).
    pits : sequence of Pit
        The pits, placed explicitly (each moved to this fault's gear and tooth); used when
        ``area_fraction`` is ``None``.
    area_fraction : float or None
        Fraction of the active flank's area to cover with placed pits, in (0, 0.6].
    seed : int
        Seed of the random placement.
    pit_length, pit_width, pit_depth : float
        Size of each placed pit: along the profile, across the face and into the tooth [m].
    band : float
        Part of the active profile, centred on the pitch point, in which pits are placed, as a
        fraction of its length, in (0, 1].
    """

    pits: tuple[Pit, ...] = ()
    area_fraction: float | None = None
    seed: int = 0
    pit_length: float = 0.5e-3
    pit_width: float = 1.0e-3
    pit_depth: float = 0.2e-3
    band: float = 0.5
    kind: ClassVar[str] = "pitting"

    def __post_init__(self) -> None:
        super().__post_init__()
        object.__setattr__(self, "pits", tuple(self.pits))
        if self.area_fraction is None and not self.pits:
            raise ParameterError(
                "pitting.area_fraction", None, "a fraction in (0, 0.6] or a list of pits"
            )
        if self.area_fraction is not None:
            check_range("pitting.area_fraction", self.area_fraction, 0.0, 0.6, high_inclusive=True)
        check_range("pitting.band", self.band, 0.0, 1.0, high_inclusive=True)
        object.__setattr__(self, "seed", check_integer("pitting.seed", self.seed, 0))
        for name in ("pit_length", "pit_width", "pit_depth"):
            check_range(f"pitting.{name}", getattr(self, name), 0.0, 0.05, unit="mm", scale=1e3)

    def label(self) -> str:
        if self.area_fraction is not None:
            return f"pitting {self.area_fraction * 100:g} % area"
        return f"pitting, {len(self.pits)} pits"

    def placed_pits(self, pair) -> tuple[Pit, ...]:
        """The pits, placed for ``pair`` when an area fraction is given (reproducible from seed).

        Parameters
        ----------
        pair : GearPair
            The pair whose gear carries the pits (it sets the active flank).
        """
        cache = self.__dict__.setdefault("_placed", {})
        key = id(pair)
        if key not in cache or cache[key][0] is not pair:
            cache[key] = (pair, self._place(pair))
        return cache[key][1]

    def _place(self, pair) -> tuple[Pit, ...]:
        if self.area_fraction is None:
            return tuple(
                p
                if (p.gear, p.tooth) == (self.gear, self.tooth)
                else Pit(**{**_fields(p), "gear": self.gear, "tooth": self.tooth})
                for p in self.pits
            )
        gear = getattr(pair, self.gear)
        t_lo = float(gear.roll_parameter(_lowest_contact_radius(pair, self.gear)))
        s_lo, s_hi = float(_arc(gear, t_lo)), float(_arc(gear, gear.profile.t_tip))
        t_p = float(gear.roll_parameter(gear.pitch_radius))
        s_p = float(_arc(gear, t_p))
        span = self.band * (s_hi - s_lo)
        a = max(s_lo + 0.5 * self.pit_length, s_p - 0.5 * span)
        b = min(s_hi - 0.5 * self.pit_length, s_p + 0.5 * span)
        L = gear.face_width
        if b <= a or self.pit_width > L:
            raise ParameterError("pitting.band", self.band, "a band wide enough for one pit")
        target = self.area_fraction * (s_hi - s_lo) * L
        if target > (b - a + self.pit_length) * L * 0.9:
            raise ParameterError(
                "pitting.area_fraction",
                self.area_fraction,
                f"at most {0.9 * (b - a + self.pit_length) / (s_hi - s_lo):.3f} for this band "
                "(widen the band)",
            )
        rng = np.random.default_rng(self.seed)
        placed: list[tuple[float, float]] = []
        area, tries = 0.0, 0
        while area < target and tries < 200000:
            tries += 1
            s = rng.uniform(a, b)
            z = rng.uniform(0.5 * self.pit_width, L - 0.5 * self.pit_width)
            if any(
                abs(s - s0) < self.pit_length and abs(z - z0) < self.pit_width for s0, z0 in placed
            ):
                continue
            placed.append((s, z))
            area += self.pit_length * self.pit_width
        if area < target:
            raise ParameterError(
                "pitting.area_fraction",
                self.area_fraction,
                "a fraction the band can hold without overlapping pits",
            )
        pits = []
        for s, z in placed:
            r = float(np.hypot(gear.base_radius, gear.base_radius * _t_of_arc(gear, s)))
            pits.append(
                Pit(
                    length=self.pit_length,
                    width=self.pit_width,
                    depth=self.pit_depth,
                    radius=r,
                    face_position=z,
                    gear=self.gear,
                    tooth=self.tooth,
                )
            )
        return tuple(pits)

    def _primitives(self, pair) -> list:
        cache = self.__dict__.setdefault("_prims", {})
        if id(pair) not in cache or cache[id(pair)][0] is not pair:
            out = []
            for p in self.placed_pits(pair):
                out.extend(p._primitives(pair))
            cache[id(pair)] = (pair, out)
        return list(cache[id(pair)][1])


def _fields(obj) -> dict:
    from dataclasses import fields

    return {f.name: getattr(obj, f.name) for f in fields(obj)}


@dataclass(frozen=True, kw_only=True)
class BrokenTooth(ToothFault):
    """The tooth broken off above a radius, over the whole face or part of it.

    Parameters
    ----------
    gear : {"pinion", "gear"}
        The gear whose tooth is faulty.
    tooth : int
        Index of the faulty tooth (see :class:`ToothFault`).
    radius : float or None
        Radius of the fracture plane on the gear [m]; ``None``: at the root circle (the whole tooth
        is gone, as :class:`MissingTooth`).
    width : float or None
        Extent of the break across the face [m], from ``face_start``; ``None``: the whole face.
    face_start : float
        Where the break starts across the face [m].
    """

    radius: float | None = None
    width: float | None = None
    face_start: float = 0.0
    kind: ClassVar[str] = "broken"

    def __post_init__(self) -> None:
        super().__post_init__()
        if self.width is not None:
            check_range(f"{self.kind}.width", self.width, 0.0, 2.0, unit="mm", scale=1e3)
        if self.radius is not None:  # against the gear's own radii when the pair is known
            check_range(f"{self.kind}.radius", self.radius, 0.0, 10.0, unit="mm", scale=1e3)
        check_range(
            f"{self.kind}.face_start",
            self.face_start,
            0.0,
            2.0,
            low_inclusive=True,
            unit="mm",
            scale=1e3,
        )

    def label(self) -> str:
        where = "root" if self.radius is None else f"r = {self.radius * 1e3:g} mm"
        return f"{self.kind} tooth at {where}"

    def _primitives(self, pair) -> list:
        return self._break(pair, self.radius, self.width)

    def _break(self, pair, radius, width) -> list:
        gear = getattr(pair, self.gear)
        k = self.kind
        L = gear.face_width
        z1, z2 = _face_extent(k, gear, self.face_start, width)
        width = z2 - z1
        if radius is None:
            if width >= L * (1 - 1e-12):
                return [_Missing()]
            y_cut, t_cut = -math.inf, -math.inf
        else:
            check_range(
                f"{k}.radius",
                radius,
                gear.form_radius,
                gear.tip_radius,
                low_inclusive=True,
                unit="mm",
                scale=1e3,
            )
            t_cut = float(gear.roll_parameter(radius))
            y_cut = float(gear.profile.involute_point(t_cut)[1])
        return [_Cut(y_cut, math.inf, t_cut, math.inf, z1, z2, math.inf)]


@dataclass(frozen=True, kw_only=True)
class Chipping(BrokenTooth):
    """A chipped tip corner: the tooth missing above ``radius`` over ``width`` from a face end.

    Defaults: a quarter of the face width, above the radius halfway between pitch and tip circles.

    Parameters
    ----------
    gear : {"pinion", "gear"}
        The gear whose tooth is faulty.
    tooth : int
        Index of the faulty tooth (see :class:`ToothFault`).
    radius : float or None
        Radius of the fracture plane on the gear [m]; ``None``: halfway between the pitch and the
        tip circle.
    width : float or None
        Extent of the chip across the face [m], from ``face_start``; ``None``: a quarter of the face
        width.
    face_start : float
        Where the chip starts across the face, from one face end [m].
    """

    kind: ClassVar[str] = "chipping"

    def _primitives(self, pair) -> list:
        gear = getattr(pair, self.gear)
        radius = self.radius
        if radius is None:
            radius = 0.5 * (gear.pitch_radius + gear.tip_radius)
        width = 0.25 * gear.face_width if self.width is None else self.width
        return self._break(pair, radius, width)

    def label(self) -> str:
        return "chipped tip corner"


@dataclass(frozen=True, kw_only=True)
class MissingTooth(ToothFault):
    """The tooth is missing: its pair carries no load.

    Parameters
    ----------
    gear : {"pinion", "gear"}
        The gear whose tooth is faulty.
    tooth : int
        Index of the faulty tooth (see :class:`ToothFault`).
    """

    kind: ClassVar[str] = "missing"

    def label(self) -> str:
        return f"missing {self.gear} tooth {self.tooth}"

    def _primitives(self, pair) -> list:
        return [_Missing()]


#: Fault names for the CLI and TOML configs.
def as_faults(faults) -> tuple[ToothFault, ...]:
    """The faults as a tuple: one fault, or a sequence of them (None: none).

    Parameters
    ----------
    faults : ToothFault, sequence of ToothFault or None
        What the user gave as ``faults=``.

    Returns
    -------
    tuple of ToothFault

    Raises
    ------
    ParameterError
        If ``faults`` is neither, or an item is not a fault.
    """
    if faults is None:
        return ()
    if isinstance(faults, ToothFault):
        return (faults,)
    if isinstance(faults, (str, bytes)) or not hasattr(faults, "__iter__"):
        raise ParameterError("faults", faults, "a fault or a sequence of faults")
    faults = tuple(faults)
    for i, f in enumerate(faults):
        if not isinstance(f, ToothFault):
            raise ParameterError(f"faults[{i}]", f, "a gearvib fault (RootCrack, Pit, ...)")
    return faults


FAULT_TYPES: dict[str, type[ToothFault]] = {
    "crack": RootCrack,
    "pit": Pit,
    "pitting": Pitting,
    "spall": Spall,
    "chipping": Chipping,
    "broken": BrokenTooth,
    "missing": MissingTooth,
}


@functools.lru_cache(maxsize=4096)
def _profile_locations(gear, half_thickness: float) -> tuple[tuple[str, float], ...]:
    """Where on the profile the half-thickness equals ``half_thickness``: (part, parameter) pairs.

    The involute narrows monotonically to the tip; an undercut fillet narrows to a neck and widens
    again up to the form circle, so it may hold two such points.
    """
    from scipy.optimize import brentq

    prof = gear.profile
    out = []
    for part, lo, hi, point in (
        ("fillet", prof.phi_root, prof.phi_form, prof.fillet_point),
        ("involute", prof.t_form, prof.t_tip, prof.involute_point),
    ):
        grid = np.linspace(lo, hi, 65 if part == "fillet" else 2)
        dh = np.asarray(point(grid)[0], dtype=float) - half_thickness
        for i in np.flatnonzero(dh[:-1] * dh[1:] < 0):
            value = brentq(
                lambda v, f=point: float(f(v)[0]) - half_thickness,
                grid[i],
                grid[i + 1],
                xtol=1e-15,
            )
            out.append((part, float(value)))
    return tuple(out)


def _lowest_contact_radius(pair, which: str) -> float:
    if which == "pinion":
        return float(pair.pinion_radius(pair.s_start))
    return float(pair.gear_radius(pair.s_end))


# -- evaluation ---------------------------------------------------------------------------------
@dataclass(frozen=True)
class FaultyTooth:
    """The primitives on one tooth and its face strips, ready to evaluate sections and contact."""

    primitives: tuple
    face_width: float
    z: np.ndarray = field(repr=False)
    wz: np.ndarray = field(repr=False)
    face_overlap: tuple[float, float] | None = None  # the part of the face that meets the mate

    @property
    def missing(self) -> bool:
        return any(isinstance(p, _Missing) for p in self.primitives)

    @classmethod
    def build(cls, primitives, face_width: float, order: int = 8, face_overlap=None) -> FaultyTooth:
        """Strips across the face from the faults' edges (and those of ``face_overlap``, the
        part of the face that meets the mate)."""
        breaks = {0.0, face_width}
        if face_overlap is not None:
            breaks.update(b for b in face_overlap if 0.0 < b < face_width)
        smooth = []
        for p in primitives:
            for zb in p.z_breaks():
                if 0.0 < zb < face_width:
                    breaks.add(zb)
            if p.smooth_in_z:
                smooth.append(p)
        edges = sorted(breaks)
        xg, wg = _gauss_legendre(order)
        zs, ws = [], []
        for a, b in zip(edges[:-1], edges[1:], strict=True):
            if b - a <= 1e-15:
                continue
            varies = any(p.z1 < b and p.z2 > a for p in smooth)
            if varies:
                zs.append(0.5 * (b - a) * xg + 0.5 * (a + b))
                ws.append(0.5 * (b - a) * wg)
            else:
                zs.append(np.array([0.5 * (a + b)]))
                ws.append(np.array([b - a]))
        return cls(
            tuple(primitives),
            face_width,
            np.concatenate(zs),
            np.concatenate(ws),
            None if face_overlap is None else (float(face_overlap[0]), float(face_overlap[1])),
        )

    def quadrature_breaks(self, gear) -> tuple[list[float], list[float]]:
        """Fillet parameters and roll parameters where this tooth's sections jump or kink."""
        fillet, involute, cuts = [], [], []
        for p in self.primitives:
            if isinstance(p, _Crack):
                if math.isfinite(p.phi0):
                    fillet.append(p.phi0)
                h_q = p.h0 - p.penetration  # deepest crack tip: sections switch back above it
                if h_q > 0:
                    for part, value in _profile_locations(gear, h_q):
                        (fillet if part == "fillet" else involute).append(value)
            elif isinstance(p, _Cut):
                cuts.extend(v for v in (p.t1, p.t2) if math.isfinite(v))
        # Each break costs a segment of nodes: for many small pits (area-fraction pitting) the
        # rule is left unsplit at their edges (their steps are small; about 1e-3 relative).
        if len(cuts) <= MAX_CUT_BREAKS:
            involute.extend(cuts)
        return fillet, involute

    def _strips(self, p: _Cut) -> slice:
        eps = 1e-12 * self.face_width
        lo = int(np.searchsorted(self.z, p.z1 - eps, side="left"))
        hi = int(np.searchsorted(self.z, p.z2 + eps, side="right"))
        return slice(lo, hi)

    def sections(self, y, h, node_order=None):
        """Area [m^2] and second moment [m^4] at nodes (y, h) of shape (n, q).

        Only the nodes that some fault reaches are evaluated strip by strip; the others keep the
        full rectangular section. ``node_order`` (optional) sorts the flattened nodes by y.
        """
        z, wz = self.z, self.wz
        flat_y, flat_h = y.ravel(), h.ravel()
        if node_order is None:
            node_order = np.argsort(flat_y, kind="stable")
        sorted_y = flat_y[node_order]
        if z.size == 1 and not any(isinstance(p, _Cut) and p.radius > 0 for p in self.primitives):
            return self._uniform_sections(flat_y, flat_h, node_order, sorted_y, h.shape)
        if self._disjoint_pits:
            return self._pit_sections(flat_h, node_order, sorted_y, h.shape)
        # which nodes each primitive reaches
        reach = []
        touched = np.zeros(flat_y.size, dtype=bool)
        for p in self.primitives:
            if isinstance(p, _Crack):
                nodes = node_order[np.searchsorted(sorted_y, p.y0, side="left") :]
            elif isinstance(p, _Cut):
                lo = np.searchsorted(sorted_y, p.y1, side="left")
                hi = np.searchsorted(sorted_y, p.y2, side="right")
                nodes = node_order[lo:hi]
            else:
                continue
            reach.append((p, nodes))
            touched[nodes] = True
        area = 2.0 * flat_h * self.face_width
        second = (2.0 * flat_h) ** 3 * self.face_width / 12.0
        sub = np.flatnonzero(touched)
        if sub.size:
            row = np.full(flat_y.size, -1, dtype=np.int64)
            row[sub] = np.arange(sub.size)
            hs = flat_h[sub]
            right = np.repeat(hs[:, None], z.size, axis=1)
            for p, nodes in reach:
                r = row[nodes]
                if isinstance(p, _Crack):
                    hq = p.h_q(z)  # (s,), nan outside the crack's extent
                    block = right[r]
                    hit = ~np.isnan(hq) & (hs[r, None] > hq)
                    right[r] = np.where(hit, np.minimum(block, hq), block)
                elif p.radius > 0:
                    inside = self._inside_disk(p, flat_y[nodes], z)
                    bound = hs[r, None] - p.depth
                    right[r] = np.where(inside, np.minimum(right[r], bound), right[r])
                else:
                    strips = self._strips(p)
                    bound = hs[r] - p.depth if math.isfinite(p.depth) else -hs[r]
                    right[r, strips] = np.minimum(right[r, strips], bound[:, None])
            # strips span [-h, right]: thickness t = right + h, centroid offset (right - h) / 2
            hh = hs[:, None]
            thick = np.maximum(right + hh, 0.0)
            mid = 0.5 * (right - hh) * (thick > 0)
            a = thick @ wz
            first = (thick * mid) @ wz
            own = (thick * thick * thick) @ wz / 12.0
            with np.errstate(invalid="ignore", divide="ignore"):
                c = np.where(a > 0, first / a, 0.0)
            area[sub] = a
            second[sub] = own + (thick * mid * mid) @ wz - a * c * c
        return area.reshape(h.shape), second.reshape(h.shape)

    @cached_property
    def _disjoint_pits(self) -> bool:
        """Only rectangular pits of finite depth that do not overlap one another (as placed by
        :class:`Pitting`): then each section is the full one less disjoint rectangles."""
        cuts = self.primitives
        if not cuts or not all(
            isinstance(p, _Cut) and p.radius == 0 and math.isfinite(p.depth) and math.isfinite(p.y2)
            for p in cuts
        ):
            return False
        y1 = np.array([p.y1 for p in cuts])
        y2 = np.array([p.y2 for p in cuts])
        z1 = np.array([p.z1 for p in cuts])
        z2 = np.array([p.z2 for p in cuts])
        overlap = (
            (y1[:, None] < y2[None, :])
            & (y1[None, :] < y2[:, None])
            & (z1[:, None] < z2[None, :])
            & (z1[None, :] < z2[:, None])
        )
        np.fill_diagonal(overlap, False)
        return not overlap.any()

    def _covering_sums(self, sorted_keys, lo_keys, hi_keys, weights):
        """For keys sorted ascending: sum of ``weights`` (k, c) over the cuts whose closed range
        [lo, hi] holds each key (difference arrays, no loop over the cuts)."""
        lo = np.searchsorted(sorted_keys, lo_keys, side="left")
        hi = np.searchsorted(sorted_keys, hi_keys, side="right")
        if lo.size <= 8:  # a few cuts: add over their slices
            out = np.zeros((weights.shape[0], sorted_keys.size))
            for c in range(lo.size):
                out[:, lo[c] : hi[c]] += weights[:, c : c + 1]
            return out
        acc = np.zeros((weights.shape[0], sorted_keys.size + 1))
        for row, wts in enumerate(weights):
            np.add.at(acc[row], lo, wts)
            np.add.at(acc[row], hi, -wts)
        return np.cumsum(acc[:, :-1], axis=1)

    def _pit_sections(self, h, node_order, sorted_y, shape):
        """Full section less disjoint rectangles w x d under the flank: exact moments."""
        cuts = self.primitives
        w = np.array([p.z2 - p.z1 for p in cuts])
        d = np.array([p.depth for p in cuts])
        sums = self._covering_sums(
            sorted_y,
            np.array([p.y1 for p in cuts]),
            np.array([p.y2 for p in cuts]),
            np.stack([w * d, w * d * d, w * d**3]),
        )
        p1, p2, p3 = (np.empty_like(h) for _ in range(3))
        p1[node_order], p2[node_order], p3[node_order] = sums
        width = self.face_width
        # removed rectangles span [h - d, h]: area w d, centroid h - d / 2, own w d^3 / 12
        area = 2.0 * h * width - p1
        first = -(h * p1 - 0.5 * p2)
        second0 = (2.0 * h) ** 3 * width / 12.0 - (h * h * p1 - h * p2 + p3 / 3.0)
        second = second0 - first * first / area
        return area.reshape(shape), second.reshape(shape)

    def _uniform_sections(self, y, h, node_order, sorted_y, shape):
        """Sections when every fault spans the whole face (one strip): one rectangle each."""
        right = h.copy()
        for p in self.primitives:
            if isinstance(p, _Crack):
                hq = float(p.h_q(self.z)[0])
                nodes = node_order[np.searchsorted(sorted_y, p.y0, side="left") :]
                cut = nodes[h[nodes] > hq]
                right[cut] = np.minimum(right[cut], hq)
            elif isinstance(p, _Cut):
                lo = np.searchsorted(sorted_y, p.y1, side="left")
                hi = np.searchsorted(sorted_y, p.y2, side="right")
                nodes = node_order[lo:hi]
                bound = h[nodes] - p.depth if math.isfinite(p.depth) else -h[nodes]
                right[nodes] = np.minimum(right[nodes], bound)
        thick = np.maximum(right + h, 0.0)
        width = self.face_width
        return (thick * width).reshape(shape), (thick * thick * thick * (width / 12.0)).reshape(
            shape
        )

    @staticmethod
    def _inside_disk(p: _Cut, y, z):
        """Nodes at ``y`` (within the disk's y-range) by strips at ``z``: inside the disk?"""
        s = np.interp(y, p.y_table, p.s_table)
        return (s[..., None] - p.s_c) ** 2 + (z - p.z_c) ** 2 <= p.radius**2

    def contact_width(self, t_contact):
        """Length of the contact line that is still there, at roll parameters ``t_contact`` [m]."""
        t = np.asarray(t_contact, dtype=float)
        if self.missing:
            return np.zeros_like(t)
        monotone = t.ndim == 1 and bool(np.all(np.diff(t) >= 0))
        if monotone and self._disjoint_pits:
            a, b = self.face_overlap if self.face_overlap is not None else (0.0, self.face_width)
            lost = np.array([max(0.0, min(p.z2, b) - max(p.z1, a)) for p in self.primitives])
            lost_at = self._covering_sums(
                t,
                np.array([p.t1 for p in self.primitives]),
                np.array([p.t2 for p in self.primitives]),
                lost[None, :],
            )[0]
            return np.maximum((b - a) - lost_at, 0.0)
        z, wz = self.z, self.wz
        present = np.ones(t.shape + z.shape, dtype=bool)
        for p in self.primitives:
            if isinstance(p, _Cut):
                on_t = (t >= p.t1) & (t <= p.t2)
                if not on_t.any():
                    continue
                if p.radius > 0:
                    s = 0.5 * p.base_radius * t**2
                    on = on_t[..., None] & (
                        (s[..., None] - p.s_c) ** 2 + (z - p.z_c) ** 2 <= p.radius**2
                    )
                    present &= ~on
                elif monotone:
                    lo = np.searchsorted(t, p.t1, side="left")
                    hi = np.searchsorted(t, p.t2, side="right")
                    present[lo:hi, self._strips(p)] = False
                else:
                    present[on_t, self._strips(p)] = False
        if self.face_overlap is not None:
            present &= (z >= self.face_overlap[0]) & (z <= self.face_overlap[1])
        return np.sum(wz * present, axis=-1)
