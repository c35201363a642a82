r"""The time-varying mesh: each tooth pair's stiffness over its contact interval, the contact law
and the mesh terms outside the compiled kernels.

A pair's *contact interval* is the pinion angle from its entry (at the gear's tip) to its exit
(at the pinion's tip), ``exit_angle = length_of_action / R_bp`` long; a new pair enters every
mesh period, so the pairs in contact during mesh period ``m`` are those that entered ``d`` mesh
periods before, ``d * mesh_angle < exit_angle`` (:meth:`GearMesh.contact_offsets`). Each pair's
stiffness is interpolated linearly between the nodes of the mesh-stiffness table inside its own
contact interval, so the jumps of k_m fall on the exact single/double contact boundaries.

The contact law and the mesh evaluation are compiled once (:mod:`gearvib.dynamics._kernels`)
and this module runs the same code over arrays for the NumPy side (the recorded mesh force,
the model's sampled stiffness, the static deflection).

References
----------
Kahraman, A., & Singh, R. (1991). Interactions between time-varying mesh stiffness and clearance
non-linearities in a geared system. *J. Sound Vib.*, 146(1), 135-156.
https://doi.org/10.1016/0022-460X(91)90527-Q
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ..errors import ParameterError
from ..geometry import GearPair
from . import _kernels as kn

__all__ = ["GearMesh", "contact_force", "gear_mesh", "PAIR_DOFS"]

#: The DOFs the mesh acts on, in the order of :attr:`GearMesh.loa_vector`.
PAIR_DOFS = ("x_p", "y_p", "theta_p", "x_g", "y_g", "theta_g")


@dataclass(frozen=True, eq=False)
class GearMesh:
    """The time-varying mesh between the pinion and the gear, with friction.

    Holds each pinion tooth pair's stiffness over its contact interval, taken from a
    :class:`~gearvib.stiffness.MeshStiffness`, and the geometry of the path of contact.

    Parameters
    ----------
    dofs : tuple of str
        ``(x_p, y_p, theta_p, x_g, y_g, theta_g)``.
    base_radius_pinion, base_radius_gear : float
        Base radii R_bp, R_bg [m].
    mesh_angle : float
        Pinion angle of one mesh period, 2 pi / z1 [rad].
    delta : float
        Node spacing of the stiffness table [rad].
    exit_angle : float
        Pinion angle from a pair's entry to its exit [rad].
    s_start, s_pitch : float
        Distance along the line of action from T1 to the start of contact and to the pitch
        point [m].
    line_length : float
        Length T1 T2 of the line of action between the base-circle tangency points [m].
    contact_stiffness : ndarray (n_occ, m_last + 1)
        Stiffness [N/m] of tooth pair n (the n-th pair to enter contact over the stiffness
        period) at local angles 0, delta, ..., m_last delta after its entry.
    damping : float
        Mesh damping c_m [N s/m].
    friction : float
        Friction coefficient.
    backlash : float or None
        Backlash [m] (None: linear mesh), see :class:`~gearvib.dynamics.DynamicParameters`.
    teeth : int
        Pinion teeth z1.
    ext_angle : float
        How far beyond each end of its window a pair may touch [rad] (0: the nominal windows).
    gap_in, gap_out : ndarray
        The corner contact's gap [m] at local angles 0, delta, ... before the entry and after
        the exit.
    k_in, k_out : ndarray
        Each occurrence's stiffness at the start and the end of its window [N/m].
    relief : ndarray (8,)
        The tip reliefs along the line of action: the pinion's amount [m], start and tip
        positions [m] and exponent, then the gear's (zeros: none; :func:`gear_mesh`).
    """

    dofs: tuple[str, ...]
    base_radius_pinion: float
    base_radius_gear: float
    mesh_angle: float
    delta: float
    exit_angle: float
    s_start: float
    s_pitch: float
    line_length: float
    contact_stiffness: np.ndarray
    damping: float
    friction: float
    backlash: float | None
    teeth: int
    ext_angle: float = 0.0
    gap_in: np.ndarray = field(default_factory=lambda: np.zeros(2))
    gap_out: np.ndarray = field(default_factory=lambda: np.zeros(2))
    k_in: np.ndarray = field(default_factory=lambda: np.zeros(1))
    k_out: np.ndarray = field(default_factory=lambda: np.zeros(1))
    relief: np.ndarray = field(default_factory=lambda: np.zeros(8))

    @property
    def relieved(self) -> bool:
        """Whether a tip relief opens gaps in the windows."""
        return bool(self.relief[0] > 0 or self.relief[4] > 0)

    @property
    def gapped(self) -> bool:
        """Whether some pairs carry load only once the deflection closes a gap (beyond their
        windows or under a relief): the force is not k_m times the deflection."""
        return self.ext_angle > 0 or self.relieved

    @property
    def loa_vector(self) -> np.ndarray:
        """dδ/dq on ``dofs``: (0, 1, R_bp, 0, -1, -R_bg)."""
        return np.array([0.0, 1.0, self.base_radius_pinion, 0.0, -1.0, -self.base_radius_gear])

    @property
    def occurrences(self) -> int:
        """Pairs entering contact over the stiffness period (its mesh periods)."""
        return int(self.contact_stiffness.shape[0])

    @property
    def period_angle(self) -> float:
        """Pinion angle over which the mesh repeats [rad]."""
        return self.occurrences * self.mesh_angle

    @property
    def nodes_per_mesh(self) -> int:
        """Nodes of the stiffness table in one mesh period."""
        return int(round(self.mesh_angle / self.delta))

    def contact_offsets(self) -> np.ndarray:
        """The ``d`` for which the pair that entered ``d`` mesh periods before a mesh period is in
        contact during it (``d * mesh_angle < exit_angle``), ascending."""
        d = np.arange(int(self.exit_angle / self.mesh_angle) + 2)
        return d[d * self.mesh_angle < self.exit_angle]

    def pairs_in_contact(self, mc) -> np.ndarray:
        """The pairs (rows of :attr:`contact_stiffness`) in contact during mesh period(s) ``mc``.

        Parameters
        ----------
        mc : int or array_like of int
            Mesh periods, counted from the start of the stiffness period.

        Returns
        -------
        ndarray of int
            Shape ``(*shape(mc), len(contact_offsets()))``.
        """
        return (np.asarray(mc)[..., None] - self.contact_offsets()) % self.occurrences

    def mesh_period_classes(self) -> tuple[np.ndarray, np.ndarray]:
        """Classes of mesh periods whose pairs in contact have the same stiffness.

        Returns
        -------
        cls : ndarray of int (occurrences,)
            Class of each mesh period of the stiffness period.
        first : ndarray of int
            One mesh period of each class (its first).
        """
        w = np.ascontiguousarray(self.contact_stiffness)
        rows: dict[bytes, int] = {}
        row = np.array([rows.setdefault(w[i].tobytes(), len(rows)) for i in range(w.shape[0])])
        keys = row[self.pairs_in_contact(np.arange(self.occurrences))]
        seen: dict[tuple, int] = {}
        cls = np.empty(self.occurrences, dtype=np.int64)
        first = []
        for i, key in enumerate(map(tuple, keys.tolist())):
            j = seen.get(key)
            if j is None:
                j = seen[key] = len(first)
                first.append(i)
            cls[i] = j
        return cls, np.array(first, dtype=np.int64)

    def break_angles(self) -> np.ndarray:
        """Where k_m or the friction direction jumps, as offsets in [0, mesh_angle) [rad]."""
        pts = [0.0, math.fmod(self.exit_angle, self.mesh_angle)]
        if self.friction > 0:
            pitch = (self.s_pitch - self.s_start) / self.base_radius_pinion
            if 0 < pitch < self.exit_angle:
                pts.append(math.fmod(pitch, self.mesh_angle))
        return np.unique(np.array(pts))

    def matrices(self, stiffness: float = 0.0):
        """M, C, K of the frictionless mesh with a constant stiffness (for modal analysis).

        Parameters
        ----------
        stiffness : float
            Mesh stiffness [N/m].
        """
        v = self.loa_vector
        vv = np.outer(v, v)
        return np.zeros((6, 6)), self.damping * vv, stiffness * vv

    def kernel_backlash(self, linear: bool = False) -> float:
        """The backlash as the kernels take it.

        Parameters
        ----------
        linear : bool
            Take the mesh as linear whatever its backlash.

        Returns
        -------
        float
            The backlash [m]; :data:`~._kernels.LINEAR` for the linear mesh,
            :data:`~._kernels.NO_BACK_FLANK` for an infinite backlash.
        """
        bl = self.backlash
        if bl is None or linear:
            return kn.LINEAR
        return kn.NO_BACK_FLANK if math.isinf(bl) else float(bl)

    def kernel_args(self, linear: bool = False) -> kn.MeshArgs:
        """The mesh as the compiled kernels take it.

        Parameters
        ----------
        linear : bool
            Leave the tip reliefs out (every pair in its window counts in k_m): the linear
            model that the periodic start and the static deflection solve.
        """
        return kn.MeshArgs(
            contact_stiffness=self.contact_stiffness,
            last_node=self.contact_stiffness.shape[1] - 1,
            delta=self.delta,
            exit_angle=self.exit_angle,
            mesh_angle=self.mesh_angle,
            s_start=self.s_start,
            s_pitch=self.s_pitch,
            rbp=self.base_radius_pinion,
            line_length=self.line_length,
            ext_angle=float(self.ext_angle),
            gap_in=np.ascontiguousarray(self.gap_in, dtype=float),
            gap_out=np.ascontiguousarray(self.gap_out, dtype=float),
            k_in=np.ascontiguousarray(self.k_in, dtype=float),
            k_out=np.ascontiguousarray(self.k_out, dtype=float),
            relief=np.zeros(8) if linear else np.ascontiguousarray(self.relief, dtype=float),
        )

    def evaluate(self, angle, side: int = 1, relieved: bool = True) -> np.ndarray:
        """k_m and the friction weights at pinion angles, as the kernels evaluate them.

        Parameters
        ----------
        angle : array_like
            Pinion angles from the start of the stiffness period [rad].
        side : {1, -1}
            The right (+1) or left (-1) limit at jumps.
        relieved : bool
            Leave out the pairs a tip relief opens (as the kernels do, which add them once
            closed); False: every pair in its window.

        Returns
        -------
        ndarray (n, 4)
            Columns k_m [N/m] and the friction weights A, B_p [m], B_g [m].
        """
        th = np.asarray(angle, float)
        mc = np.floor(th / self.mesh_angle + 1e-12).astype(np.int64)
        phi = th - mc * self.mesh_angle
        phi = np.clip(phi, 0.0, self.mesh_angle)
        mcm = np.mod(mc, self.occurrences).astype(np.int64)
        return kn.mesh_eval_many(self.kernel_args(not relieved), mcm, phi, float(side))


def extended_contact_force(mesh: GearMesh, angle, stiffness, deflection, rate) -> np.ndarray:
    """The contact law with the pairs beyond their windows (a mesh built ``extended``) at
    pinion angles ``angle``: the mesh force F_p [N].

    Parameters
    ----------
    mesh : GearMesh
        The mesh (its extension, damping and backlash).
    angle : array_like
        Pinion angles from the start of the stiffness period [rad].
    stiffness : array_like
        k_m of the pairs in their windows [N/m].
    deflection : array_like
        Mesh deflection less the transmission error [m].
    rate : array_like
        Its rate [m/s].
    """
    th = np.asarray(angle, float)
    mc = np.floor(th / mesh.mesh_angle + 1e-12).astype(np.int64)
    phi = np.clip(th - mc * mesh.mesh_angle, 0.0, mesh.mesh_angle)
    mcm = np.mod(mc, mesh.occurrences).astype(np.int64)
    k, d, dd = (np.ascontiguousarray(v, dtype=float) for v in (stiffness, deflection, rate))
    return kn.contact_force_ext_many(
        mesh.kernel_args(), mcm, phi, k, d, dd, float(mesh.damping), mesh.kernel_backlash()
    )


def contact_force(mesh: GearMesh, stiffness, deflection, rate) -> np.ndarray:
    """The contact law of the kernels over arrays: the mesh force F_p [N].

    Parameters
    ----------
    mesh : GearMesh
        Gives the mesh damping and the backlash.
    stiffness : array_like
        k_m [N/m].
    deflection : array_like
        Mesh deflection less the transmission error [m].
    rate : array_like
        Its rate [m/s].
    """
    k, d, dd = (np.ascontiguousarray(v, dtype=float) for v in (stiffness, deflection, rate))
    return kn.contact_force_many(k, d, dd, float(mesh.damping), mesh.kernel_backlash())


def _contact_stiffness(ms, pair: GearPair) -> tuple[np.ndarray, float, float]:
    """Each pair's stiffness over its contact interval from a MeshStiffness; the node spacing
    and the exit angle [rad]."""
    z1 = pair.pinion.teeth
    rev = int(ms.revolutions)
    n = ms.angle.size
    if n % (z1 * rev) != 0:
        raise ParameterError("mesh", f"{n} angles", f"a multiple of z1 * revolutions = {z1 * rev}")
    ppm = n // (z1 * rev)
    delta = pair.mesh_angle / ppm
    if not np.allclose(ms.angle, np.arange(n) * delta, rtol=0, atol=1e-9 * delta * n):
        raise ParameterError("mesh.angle", "non-uniform", "the uniform grid of mesh_stiffness()")
    exit_angle = pair.length_of_action / pair.pinion.base_radius
    m_last = int(math.floor(exit_angle / delta + 1e-9))
    if m_last < 1:
        raise ParameterError(
            "mesh", f"{ppm} points per mesh", "at least 2 nodes per contact interval"
        )
    nocc = z1 * rev
    occ = np.arange(nocc)[:, None]
    m = np.arange(m_last + 1)[None, :]
    rows = (occ * ppm + m) % n
    cols = np.broadcast_to(occ % z1, rows.shape)
    table = np.asarray(ms.pair_stiffness, float)[rows, cols]
    if not np.all(np.isfinite(table)) or np.any(table < 0):
        raise ParameterError("mesh.pair_stiffness", "negative or NaN", "finite values >= 0 N/m")
    return np.ascontiguousarray(table), delta, exit_angle


#: How far beyond each end of its window a pair may touch, in base pitches (as
#: :func:`gearvib.loaded_transmission_error`).
EXTENSION = 1.0 / 3.0


def _relief_args(pair: GearPair, pinion_relief, gear_relief) -> np.ndarray:
    """The reliefs as the kernels take them (:func:`~._kernels.relief_gap`)."""
    from ..stiffness.lte import relief_span

    out = np.zeros(8)
    for i, (relief, on) in enumerate(((pinion_relief, "pinion"), (gear_relief, "gear"))):
        if relief is not None and relief.amount > 0:
            start, tip, exponent = relief_span(pair, relief, on)
            out[4 * i : 4 * i + 4] = (relief.amount, start, tip, exponent)
    return out


def _extension(pair: GearPair, table: np.ndarray, delta: float, relief: np.ndarray) -> dict:
    """The corner contacts beyond each window's ends: the gap tables (a relieved tip's
    corner further by the relief's amount) and edge stiffness."""
    from ..stiffness.lte import corner_gap

    rbp, rbg = pair.pinion.base_radius, pair.gear.base_radius
    ext = EXTENSION * pair.base_pitch / rbp
    nodes = int(math.ceil(ext / delta)) + 2
    ds = np.arange(nodes) * delta * rbp
    a, aw = pair.centre_distance, pair.operating_pressure_angle
    gap_in = corner_gap(rbp, rbg, a, aw, pair.gear.tip_radius, pair.s_start, ds)
    gap_out = corner_gap(
        rbg, rbp, a, aw, pair.pinion.tip_radius, pair.line_of_action_length - pair.s_end, ds
    )
    return {
        "ext_angle": ext,
        "gap_in": np.ascontiguousarray(gap_in + relief[4]),
        "gap_out": np.ascontiguousarray(gap_out + relief[0]),
        "k_in": np.ascontiguousarray(table[:, 0]),
        "k_out": np.ascontiguousarray(table[:, -1]),
    }


def gear_mesh(
    pair: GearPair,
    ms,
    *,
    damping: float,
    friction: float,
    backlash: float | None,
    extended: bool = False,
    pinion_relief=None,
    gear_relief=None,
) -> GearMesh:
    """The :class:`GearMesh` of ``pair`` from its mesh stiffness.

    Parameters
    ----------
    pair : GearPair
        The gear pair.
    ms : MeshStiffness
        Its mesh stiffness over the rotation (faults included).
    damping : float
        Mesh damping c_m [N s/m].
    friction : float
        Friction coefficient.
    backlash : float or None
        Backlash [m], or None for the linear mesh.
    extended : bool
        Let pairs touch beyond their windows, at the tip corners, when they close (a
        nonlinear contact: with ``backlash``).
    pinion_relief, gear_relief : TipRelief or None
        Tip reliefs: each pair carries load only once the deflection closes the gap they open
        at its contact (a nonlinear contact: with ``backlash``), as in
        :func:`gearvib.loaded_transmission_error`.
    """
    table, delta, exit_angle = _contact_stiffness(ms, pair)
    relief = _relief_args(pair, pinion_relief, gear_relief)
    more = _extension(pair, table, delta, relief) if extended else {}
    return GearMesh(
        dofs=PAIR_DOFS,
        base_radius_pinion=pair.pinion.base_radius,
        base_radius_gear=pair.gear.base_radius,
        mesh_angle=pair.mesh_angle,
        delta=delta,
        exit_angle=exit_angle,
        s_start=pair.s_start,
        s_pitch=pair.s_pitch,
        line_length=pair.line_of_action_length,
        contact_stiffness=table,
        damping=damping,
        friction=friction,
        backlash=backlash,
        teeth=pair.pinion.teeth,
        relief=relief,
        **more,
    )
