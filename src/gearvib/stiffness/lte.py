"""Tip relief and the quasi-static loaded transmission error.

A profile modification removes material from the involute near the tip: the mate then meets the
relieved flank later, and that pair takes up its share of the load gradually instead of at
once. Along the line of action a relief of amount ``C_a`` starting where the contact radius is
``r_start`` opens a gap

    g(s) = C_a ((s - s_0) / (s_tip - s_0)) ** k      (k = 1 linear, 2 parabolic)

between the pair's flanks at positions ``s`` past ``s_0`` (towards the tip), zero before it.
The loaded transmission error at a pinion angle is the approach ``delta`` of the two gears along
the line of action under the normal force ``F = T_p / R_bp``: each pair in contact, of stiffness
``k_j`` and gap ``g_j``, carries ``k_j max(delta - g_j, 0)``, and these sum to F. Without relief
``delta = F / k_m``; the unloaded transmission error of the relief alone is the smallest gap of
the pairs in contact.

Contact outside the nominal windows: under load a pair closes before its nominal entry, at the
gear's tip corner against the pinion's flank, and after its exit, at the pinion's tip corner
against the gear's flank (the extension of the contact ratio under load). The corner's gap
(:func:`corner_gap`) is exact for sharp corners on involute flanks; its stiffness is taken as
the pair's own at that end of its window (an approximation: the corner contact's Hertzian and
bending compliance differ from the flank contact's). So a missing or broken tooth is carried by
its neighbours closing early and late, with the transmission error's jump of their gaps.

The dynamic model uses the same gaps (:func:`relief_span`, :func:`corner_gap`): a relieved or
extended pair carries load only when closed. Not modelled: a rounded tip corner, root relief.

References
----------
Harris, S. L. (1958). Dynamic loads on the teeth of spur gears. *Proc. Inst. Mech. Eng.*,
172(1), 87-112. https://doi.org/10.1243/PIME_PROC_1958_172_017_02 (the transmission error
against load for a given relief: its minimum at the design load).

Tavakoli, M. S., & Houser, D. R. (1986). Optimum profile modifications for the minimization of
static transmission errors of spur gears. *J. Mech. Trans. Autom. Des.*, 108(1), 86-94.
https://doi.org/10.1115/1.3260791
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ..errors import ParameterError, check_range

__all__ = [
    "TipRelief",
    "LoadedTransmissionError",
    "loaded_transmission_error",
    "corner_gap",
    "relief_span",
]

_SHAPES = {"linear": 1.0, "parabolic": 2.0}


@dataclass(frozen=True)
class TipRelief:
    """A tip relief of one gear's teeth.

    Attributes
    ----------
    amount : float
        Material removed at the tip along the line of action, C_a [m], in [0, 1 mm].
    start_radius : float or None
        Radius where the relief starts [m]; None: the gear's highest point of single tooth
        contact ("long relief", over the whole double-contact zone at its tip).
    shape : {"linear", "parabolic"}
        How the relief grows from its start to the tip.
    """

    amount: float
    start_radius: float | None = None
    shape: str = "linear"

    def __post_init__(self):
        check_range("amount", self.amount, 0.0, 1e-3, low_inclusive=True, unit="mm", scale=1e3)
        if self.shape not in _SHAPES:
            raise ParameterError("shape", self.shape, "'linear' or 'parabolic'")
        if self.start_radius is not None:
            check_range("start_radius", self.start_radius, 0.0, 10.0, unit="mm", scale=1e3)

    @classmethod
    def design(cls, mesh, torque: float, *, shape: str = "linear") -> TipRelief:
        """The usual sizing: the amount is one tooth pair's deflection at the design load,
        ``C_a = F / k_pair`` (F = T_p / R_bp, k_pair the pair's stiffness at the pitch point),
        over the long relief.

        Parameters
        ----------
        mesh : MeshStiffness
            The pair's mesh stiffness (its single pair along the path of contact).
        torque : float
            Design pinion torque [N m], > 0.
        shape : {"linear", "parabolic"}
            The relief's shape.
        """
        torque = check_range("torque", torque, 0.0, 1e5, high_inclusive=True, unit="N m")
        pair = _checked_mesh(mesh).pair
        sp = mesh.single_pair
        k_pitch = float(np.interp(pair.s_pitch, sp["s"], sp["stiffness"]))
        force = torque / pair.pinion.base_radius
        return cls(force / k_pitch, None, shape)

    @classmethod
    def from_text(
        cls, text: str, mesh=None, torque: float | None = None, *, name: str = "tip_relief"
    ):
        """A relief written as the CLI and the configuration take it: ``AMOUNT[:SHAPE]``,
        AMOUNT a length (``5um``) or ``design`` (:meth:`design` at ``torque``), SHAPE
        ``linear`` (default) or ``parabolic``.

        Parameters
        ----------
        text : str
            The relief, e.g. ``"design"``, ``"5um"``, ``"3um:parabolic"``.
        mesh : MeshStiffness, optional
            The pair's mesh stiffness (for ``design``).
        torque : float, optional
            The design pinion torque [N m] (for ``design``).
        name : str
            The name errors give the value (a flag or a configuration key).
        """
        from ..units import parse_quantity

        amount, _, shape = str(text).partition(":")
        shape = shape.strip() or "linear"
        if shape not in _SHAPES:
            raise ParameterError(
                name, text, "AMOUNT[:linear|:parabolic], AMOUNT a length or design"
            )
        try:
            if amount.strip().lower() == "design":
                return cls.design(mesh, torque, shape=shape)
            return cls(parse_quantity(amount, "length", name), shape=shape)
        except ParameterError as exc:
            raise ParameterError(name, text, exc.allowed) from None


def _contact_at_radius(pair, relief: TipRelief, on: str) -> float:
    """The LOA position [m] where ``on``'s contact radius is the relief's start radius."""
    gear = pair.pinion if on == "pinion" else pair.gear
    r, rb = relief.start_radius, gear.base_radius
    if not rb < r < gear.tip_radius:
        raise ParameterError(
            f"{on}_relief.start_radius",
            f"{r * 1e3:.4g} mm",
            f"a radius between the {on}'s base and tip radii "
            f"({rb * 1e3:.4g} .. {gear.tip_radius * 1e3:.4g} mm)",
        )
    along = math.sqrt(r * r - rb * rb)
    return along if on == "pinion" else pair.line_of_action_length - along


def _checked_mesh(mesh):
    """The mesh stiffness, or a named error for anything else."""
    if not all(hasattr(mesh, a) for a in ("pair", "pair_stiffness", "contact", "single_pair")):
        raise ParameterError("mesh", type(mesh).__name__, "a gearvib.MeshStiffness")
    return mesh


def relief_span(pair, relief: TipRelief, on: str) -> tuple[float, float, float]:
    """Where ``on``'s tip relief starts and where its tip is on the line of action [m], and
    the exponent of its shape: the pinion's tip is at the end of the path, the gear's at its
    start; by default the relief starts at the gear's highest point of single tooth contact,
    a base pitch from the other end of the path.

    Parameters
    ----------
    pair : GearPair
        The gear pair.
    relief : TipRelief
        The relief.
    on : {"pinion", "gear"}
        The relieved gear.
    """
    pb = pair.base_pitch
    tip = pair.s_end if on == "pinion" else pair.s_start
    if relief.start_radius is not None:
        start = _contact_at_radius(pair, relief, on)
    else:
        start = pair.s_start + pb if on == "pinion" else pair.s_end - pb
    return start, tip, _SHAPES[relief.shape]


def _relief_gap(pair, relief: TipRelief | None, s: np.ndarray, on: str) -> np.ndarray:
    """The gap [m] a gear's tip relief opens at LOA positions ``s`` (0 outside it;
    :func:`relief_span`)."""
    if relief is None or relief.amount == 0:
        return np.zeros_like(s)
    start, tip, k = relief_span(pair, relief, on)
    u = (s - start) / (tip - start)
    with np.errstate(invalid="ignore"):
        return np.where(u > 0, relief.amount * np.clip(u, 0.0, None) ** k, 0.0)


def corner_gap(rb_drive, rb_driven, centre, alpha_w, tip_radius, s_start, ds):
    """Gap [m] between a driven gear's tip corner and the driving flank, ``ds`` [m] before
    their nominal contact (the corner on the line of action at ``s_start`` from the driving
    base circle's tangency), measured as the driving gear's rotation still needed to close it,
    along the line of action.

    Every involute of the driving base circle is labelled by its unwound string length,
    ``xi(X) = sqrt(r^2 - rb^2) - rb (angle(X) + acos(rb / r))``: the normal distance between two
    involutes is the difference of their labels, and a rotation of the driving gear by ``d phi``
    moves its flank's label by ``rb d phi``. The flank's label at ``ds`` before contact is the
    corner's at contact less ``ds``; the corner itself has turned back about the driven gear's
    centre by ``ds / rb_driven``. The gap is ``xi(corner) - xi(flank)``: 0 at ``ds = 0``,
    growing as ``ds^2``.

    Parameters
    ----------
    rb_drive, rb_driven : float
        Base radii of the driving gear (whose flank) and the driven gear (whose tip) [m].
    centre : float
        Centre distance [m].
    alpha_w : float
        Working pressure angle [rad].
    tip_radius : float
        Tip radius of the driven gear [m].
    s_start : float
        Where the corner meets the line of action, from the driving base circle's tangency [m].
    ds : array_like
        How far before that [m], >= 0.
    """
    ds = np.asarray(ds, float)
    t1 = rb_drive * np.array([math.cos(alpha_w), math.sin(alpha_w)])
    u = np.array([math.sin(alpha_w), -math.cos(alpha_w)])
    c0 = t1 + s_start * u
    o2 = np.array([centre, 0.0])
    # the driven gear turns the other way round: back in time, its corner turns clockwise
    beta = -ds / rb_driven
    rel = c0 - o2
    cx = o2[0] + rel[0] * np.cos(beta) - rel[1] * np.sin(beta)
    cy = o2[1] + rel[0] * np.sin(beta) + rel[1] * np.cos(beta)

    def label(x, y):
        r = np.hypot(x, y)
        return np.sqrt(np.maximum(r * r - rb_drive**2, 0.0)) - rb_drive * (
            np.arctan2(y, x) + np.arccos(np.clip(rb_drive / r, -1.0, 1.0))
        )

    return label(cx, cy) - (label(c0[0], c0[1]) - ds)


def _extended_pairs(mesh, window: float):
    """Each pinion tooth's pair before its nominal entry and after its exit, within
    ``window`` [m] of the path's ends along the line of action: its gap [m] (the corner
    contact's) and its stiffness [N/m] (the pair's at the nearer end of its own window)."""
    pair = mesh.pair
    z1 = pair.pinion.teeth
    rbp, rbg = pair.pinion.base_radius, pair.gear.base_radius
    theta = np.asarray(mesh.angle, float)[:, None] - np.arange(z1) * pair.mesh_angle
    u = (theta + np.pi) % (2 * np.pi) - np.pi  # pinion rotation since the tooth's entry
    s = pair.s_start + rbp * u  # the tooth's contact on the line of action, were it extended
    k = np.asarray(mesh.pair_stiffness, float)
    inside = k > 0
    before = (s < pair.s_start) & (s > pair.s_start - window)
    after = (s > pair.s_end) & (s < pair.s_end + window)
    # the pair's own stiffness at the ends of its window (0 for a missing or broken tooth)
    k_in = np.zeros(z1)
    k_out = np.zeros(z1)
    for j in range(z1):
        rows = np.flatnonzero(inside[:, j])
        if rows.size:
            sj = s[rows, j]
            k_in[j] = k[rows[np.argmin(sj)], j]
            k_out[j] = k[rows[np.argmax(sj)], j]
    gap = np.full(s.shape, np.inf)
    a, alpha_w = pair.centre_distance, pair.operating_pressure_angle
    if before.any():
        gap[before] = corner_gap(
            rbp, rbg, a, alpha_w, pair.gear.tip_radius, pair.s_start, pair.s_start - s[before]
        )
    if after.any():  # the pinion's tip corner against the gear's flank, seen from the gear
        length = pair.line_of_action_length
        gap[after] = corner_gap(
            rbg, rbp, a, alpha_w, pair.pinion.tip_radius, length - pair.s_end, s[after] - pair.s_end
        )
    stiff = np.where(before, k_in[None, :], np.where(after, k_out[None, :], 0.0))
    return before, after, gap, stiff


@dataclass(frozen=True, eq=False)
class LoadedTransmissionError:
    """The quasi-static loaded transmission error over the rotation.

    Attributes
    ----------
    angle : ndarray (n,)
        Pinion angle [rad] (that of the mesh stiffness).
    te : ndarray (n,)
        Loaded transmission error: the approach along the line of action [m].
    unloaded : ndarray (n,)
        Unloaded transmission error of the relief: the smallest gap of the pairs in contact [m].
    load : ndarray (n, z1)
        Normal load of each pinion tooth's pair [N].
    torque : float
        Pinion torque [N m].
    pair : GearPair
        The gear pair.
    """

    angle: np.ndarray
    te: np.ndarray
    unloaded: np.ndarray
    load: np.ndarray
    torque: float
    pair: object = field(repr=False, default=None)

    @property
    def peak_to_peak(self) -> float:
        """Peak-to-peak of the loaded transmission error [m]."""
        return float(np.ptp(self.te))

    @property
    def pairs_loaded(self) -> np.ndarray:
        """Pairs carrying load at each angle."""
        return np.count_nonzero(self.load > 1e-9 * max(float(self.load.max()), 1e-300), axis=1)

    @property
    def contact_ratio(self) -> float:
        """Loaded contact ratio: the mean number of pairs carrying load over the rotation."""
        return float(np.mean(self.pairs_loaded))

    def plot(self, **kwargs) -> object:
        """The loaded TE and each pair's load (:func:`gearvib.plotting.stiffness.plot_loaded_te`).

        Parameters
        ----------
        **kwargs
            Forwarded (``mesh_periods``).
        """
        from ..plotting.stiffness import plot_loaded_te

        return plot_loaded_te(self, **kwargs)

    def summary(self) -> dict:
        """Peak-to-peak [m], mean [m], loaded contact ratio and torque [N m]."""
        return {
            "torque": self.torque,
            "peak_to_peak": self.peak_to_peak,
            "mean": float(np.mean(self.te)),
            "contact_ratio": self.contact_ratio,
        }


def loaded_transmission_error(
    mesh,
    torque: float,
    *,
    pinion_relief: TipRelief | None = None,
    gear_relief: TipRelief | None = None,
    extended: bool = True,
) -> LoadedTransmissionError:
    """The quasi-static loaded transmission error of a gear pair under a torque.

    At each pinion angle of ``mesh`` the approach ``delta`` solves
    ``sum_j k_j max(delta - g_j, 0) = T_p / R_bp`` over the pairs in contact (``g_j`` the gap
    both gears' tip reliefs open at the pair's contact): the pairs close in the order of their
    gaps, and ``delta`` is the first candidate that closes no further pair.

    Parameters
    ----------
    mesh : MeshStiffness
        The pair's mesh stiffness (:func:`gearvib.mesh_stiffness`; faults included).
    torque : float
        Pinion torque [N m], in [0, 1e5].
    pinion_relief, gear_relief : TipRelief, optional
        Tip relief of the pinion's and of the gear's teeth.
    extended : bool
        Let pairs carry load outside their nominal windows when they close (default): before
        its entry a pair touches at the gear's tip corner, after its exit at the pinion's
        (:func:`corner_gap`, the relief at that tip added), with its own stiffness at that end
        of its window; within a third of a base pitch of the path's ends. False: the nominal
        windows only.

    Returns
    -------
    LoadedTransmissionError

    Examples
    --------
    >>> import gearvib as gv
    >>> ms = gv.mesh_stiffness(gv.examples.reference_pair(), points_per_mesh=32)   # doctest: +SKIP
    >>> gv.loaded_transmission_error(ms, 20.0).peak_to_peak > 0                    # doctest: +SKIP
    True
    """
    torque = check_range(
        "torque", torque, 0.0, 1e5, low_inclusive=True, high_inclusive=True, unit="N m"
    )
    for name, r in (("pinion_relief", pinion_relief), ("gear_relief", gear_relief)):
        if r is not None and not isinstance(r, TipRelief):
            raise ParameterError(name, type(r).__name__, "a gearvib.TipRelief or None")
    pair = _checked_mesh(mesh).pair
    k = np.asarray(mesh.pair_stiffness, float)  # (n, z1)
    s = np.asarray(mesh.contact.position, float)
    active = k > 0
    s0 = np.where(active, s, pair.s_pitch)  # any position where no pair is in contact
    gap = _relief_gap(pair, pinion_relief, s0, "pinion") + _relief_gap(
        pair, gear_relief, s0, "gear"
    )
    big = np.inf
    gap = np.where(active, gap, big)
    if extended:
        before, after, corner, k_ext = _extended_pairs(mesh, pair.base_pitch / 3)
        # the corner is the tip: its relief is the relief's whole amount
        gear_tip = 0.0 if gear_relief is None else gear_relief.amount
        pinion_tip = 0.0 if pinion_relief is None else pinion_relief.amount
        use = (before | after) & ~active & (k_ext > 0)
        gap = np.where(use, corner + np.where(before, gear_tip, pinion_tip), gap)
        k = np.where(use, k_ext, k)
        active = active | use
    force = torque / pair.pinion.base_radius
    order = np.argsort(gap, axis=1)
    gs = np.take_along_axis(gap, order, axis=1)
    ks = np.take_along_axis(np.where(active, k, 0.0), order, axis=1)
    finite = np.isfinite(gs)
    with np.errstate(invalid="ignore"):  # inf gap times 0 stiffness: no pair
        gk = np.where(finite, gs * ks, 0.0)
    csum_k = np.cumsum(ks, axis=1)
    csum_gk = np.cumsum(gk, axis=1)
    with np.errstate(divide="ignore", invalid="ignore"):
        cand = (force + csum_gk) / csum_k  # delta with the first m + 1 pairs closed
    nxt = np.concatenate([gs[:, 1:], np.full((gs.shape[0], 1), big)], axis=1)
    ok = finite & (cand <= nxt) & (csum_k > 0)
    if not np.all(ok.any(axis=1)):
        raise ParameterError("mesh", "an angle with no pair in contact", "a pair in contact")
    first = np.argmax(ok, axis=1)
    delta = cand[np.arange(cand.shape[0]), first]
    unloaded = np.where(np.isfinite(gs[:, 0]), gs[:, 0], 0.0)
    load = np.where(
        active, k * np.clip(delta[:, None] - np.where(active, gap, 0.0), 0.0, None), 0.0
    )
    return LoadedTransmissionError(
        angle=np.asarray(mesh.angle, float),
        te=delta,
        unloaded=unloaded,
        load=load,
        torque=float(torque),
        pair=pair,
    )
