r"""The lumped-parameter bending-torsion model of a spur gear pair, assembled from components.

Coordinates and signs (the convention, stated once)
--------------------------------------------------

::

                       y (along the line of action, LOA)
                       ^
                       |            T2 . . . . . o O2  gear centre (x_g, y_g)
          pinion       |           /              theta_g > 0 in the gear's own
          turning      |  P  contact point         turning sense (clockwise here)
          sense        | /  (distance s from T1)
       (ccw) theta_p   |/
       O1 o . . . . . T1 ----------------------> x (normal to the LOA, from O1 towards the LOA)
       pinion centre (x_p, y_p)

The same frame drawn to scale: ``docs/figures/model_convention.png``
(:func:`gearvib.plotting_dynamics.plot_model`, ``python examples/model_figure.py``).

``y`` runs along the line of action from the pinion's base-circle tangency point T1 towards
the gear's, T2; ``x`` is normal to it, pointing from the pinion centre O1 towards the LOA; both
rotations are measured in each gear's own turning sense (pinion drives). The mesh deflection
(compression of the mesh spring) is

.. math:: \delta = v^T q = y_p - y_g + R_{bp}\,\theta_p - R_{bg}\,\theta_g,

and every generalised force is derived from the mesh potential :math:`U = k_m \delta^2 / 2` and
the dissipation :math:`D = c_m \dot\delta^2 / 2` (:math:`Q_i = -\partial U / \partial q_i`), so
with :math:`F_p = k_m (\delta - e) + c_m (\dot\delta - \dot e)`:

.. math::

    m_p \ddot y_p + \dots &= -F_p, & I_p \ddot\theta_p &= T_p - R_{bp} F_p + M_{fp}, \\
    m_g \ddot y_g + \dots &= +F_p, & I_g \ddot\theta_g &= R_{bg} F_p - T_g + M_{fg}.

The reference study prints :math:`y = y_p + R_{bp}\theta_p - y_g + R_{bg}\theta_g` with
:math:`I_g\ddot\theta_g = -T_g + F_p R_{bg}`; taken together these give the gear's torsion a
negative mesh stiffness (see ``PHYSICS.md``). Here the gear angle enters :math:`\delta` with a
minus sign, which is the same physics with :math:`\theta_g` in the gear's turning sense.

Friction. Each pair in contact carries the normal load :math:`N_j = F_p k_j / k_m` (the load
shared in proportion to the pair stiffnesses). The pinion flank slides relative to the gear flank
with velocity :math:`\Omega_g (L - s_j) - \Omega_p s_j` along ``x``, which changes sign at the
pitch point: the friction force on the pinion is :math:`+f N_j \operatorname{sgn}(H_j)` along
``x`` (:math:`H_j = s_j - s_{pitch}`, positive past the pitch point towards the pinion tip), the
opposite on the gear. Its moment arms are the distances along the LOA from each base-circle
tangency point to the contact point, :math:`s_j = R_{bp}\tan\alpha_w + H_j` for the pinion and
:math:`L - s_j = R_{bg}\tan\alpha_w - H_j` for the gear, so that

.. math::

    M_{fp} = -\sum_j f N_j \operatorname{sgn}(H_j)\,(R_{bp}\tan\alpha_w + H_j), \qquad
    M_{fg} = +\sum_j f N_j \operatorname{sgn}(H_j)\,(R_{bg}\tan\alpha_w - H_j),

each by virtual work of the friction force at the contact point. The friction power
:math:`\Omega_p M_{fp} + \Omega_g M_{fg}` is :math:`-\sum f N_j |v_{s,j}| \le 0`. (The reference
study writes :math:`F_f (R_{bp}\tan\beta - H)` for the pinion; its H runs the other way and its
moment sign is not derived.) Friction acts on the drive flank only; its direction is taken from
the nominal sliding velocity (the vibratory velocities are negligible beside it).

Rigid-body rotation. The torsional pair has a rigid-body mode :math:`\varphi_r`
(:math:`\theta_p = 1/R_{bp}, \theta_g = 1/R_{bg}`) that neither stiffness nor damping restrains.
The driving motor is modelled as holding the nominal speed: the input torque is
:math:`T_p + \lambda(t)` with :math:`\lambda` chosen at every instant so that the rigid-body
modal acceleration :math:`\varphi_r^T M \ddot q` is zero. Without friction :math:`\lambda = 0`
exactly (the load torque balances the input torque, :math:`T_g = T_p R_{bg}/R_{bp}`); with
friction it supplies the friction losses. The vibratory coordinates then never drift.

Mesh stiffness. :math:`k_m` is taken from a :class:`~gearvib.stiffness.MeshStiffness` (faults
included) at the nominal pinion angle :math:`\theta = \Omega t` (constant speed; the torsional
vibration, micro-radians, is negligible beside the table's resolution). Each tooth pair's
stiffness is interpolated linearly between the table's nodes inside its own contact window, whose
ends (entry at the gear tip, exit at the pinion tip) are taken from the geometry exactly, so the
jumps of :math:`k_m` fall on the exact single/double contact boundaries rather than on table
nodes. The integrator puts a step boundary on every table node and on every jump (see
:mod:`gearvib.dynamics.integrate`).

References
----------
Kahraman, A., & Singh, R. (1991). Interactions between time-varying mesh stiffness and clearance
non-linearities in a geared system. *J. Sound Vib.*, 146(1), 135-156.
https://doi.org/10.1016/0022-460X(91)90527-Q

Chaari, F., Fakhfakh, T., & Haddar, M. (2009). Analytical modelling of spur gear tooth crack and
influence on gearmesh stiffness. *Eur. J. Mech. A/Solids*, 28(3), 461-468.
https://doi.org/10.1016/j.euromechsol.2008.07.007

Tian, X. (2004). *Dynamic simulation for system response of gearbox including localized gear
faults*. MSc thesis, University of Alberta. https://doi.org/10.7939/R3B56D81F

Yang, D. C. H., & Lin, J. Y. (1987). Hertzian damping, tooth friction and bending elasticity in
gear impact dynamics. *J. Mech. Transm. Autom. Des.*, 109(2), 189-196.
https://doi.org/10.1115/1.3267437

Vaishya, M., & Singh, R. (2001). Analysis of periodically varying gear mesh systems with
Coulomb friction using Floquet theory. *J. Sound Vib.*, 243(3), 525-545.
https://doi.org/10.1006/jsvi.2000.3419
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Sequence
from dataclasses import dataclass, field, replace

import numpy as np

from ..errors import ParameterError, check_range
from ..geometry import GearPair

__all__ = [
    "DynamicParameters",
    "Housing",
    "StaticTransmissionError",
    "RigidBody",
    "SpringDamper",
    "GearMesh",
    "DynamicModel",
    "build_model",
    "assemble",
    "LITERATURE_DEFAULTS",
    "ContactLossWarning",
]


class ContactLossWarning(UserWarning):
    """The model was switched to contact loss because no tooth pair carries load somewhere."""


#: Literature values used as defaults, with where they come from.
LITERATURE_DEFAULTS = {
    "support_stiffness": (
        6.56e8,
        "N/m",
        "bearing stiffness of small test-rig pairs, quoted in PHYSICS.md (papers not seen)",
    ),
    "support_damping": (
        1.8e3,
        "N s/m",
        "bearing damping of small test-rig pairs, quoted in PHYSICS.md (papers not seen)",
    ),
    "friction": (
        0.05,
        "",
        "equivalent friction coefficient, 0.03 to 0.1 in the literature "
        "(PHYSICS.md; Vaishya & Singh 2001)",
    ),
    "mesh_damping_ratio": (
        0.07,
        "",
        "mesh damping ratio, 0.03 to 0.17 in the literature (Kahraman & Singh 1991)",
    ),
}


@dataclass(frozen=True)
class StaticTransmissionError:
    """Static transmission error (profile error) excitation, periodic in the mesh cycle.

    ``e(theta) = sum_k amplitudes[k] cos((k + 1) z1 theta + phases[k])`` along the line of action,
    with ``theta`` the pinion angle: harmonic k + 1 of the mesh frequency. The mesh force becomes
    ``k_m (delta - e) + c_m (delta' - e')``.

    Parameters
    ----------
    amplitudes : sequence of float
        Amplitude of each mesh harmonic [m] (>= 0, below 1 mm).
    phases : sequence of float, optional
        Phase of each harmonic [rad] (default 0).
    """

    amplitudes: tuple[float, ...] = ()
    phases: tuple[float, ...] = ()

    def __post_init__(self) -> None:
        amps = tuple(float(a) for a in np.atleast_1d(self.amplitudes))
        for i, a in enumerate(amps):
            check_range(
                f"transmission_error.amplitudes[{i}]", a, 0.0, 1e-3, low_inclusive=True, unit="m"
            )
        ph = tuple(float(p) for p in np.atleast_1d(self.phases)) if len(self.phases) else ()
        if ph and len(ph) != len(amps):
            raise ParameterError(
                "transmission_error.phases", ph, f"{len(amps)} phases, one per amplitude"
            )
        object.__setattr__(self, "amplitudes", amps)
        object.__setattr__(self, "phases", ph or (0.0,) * len(amps))

    def arrays(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Amplitudes [m], harmonic orders and phases [rad] as arrays (for the kernels)."""
        n = len(self.amplitudes)
        return (
            np.array(self.amplitudes, float),
            np.arange(1, n + 1, dtype=float),
            np.array(self.phases, float),
        )

    def value(self, angle, teeth: int) -> np.ndarray:
        """e [m] at pinion angles ``angle`` [rad] for a pinion of ``teeth`` teeth."""
        a, o, p = self.arrays()
        th = np.asarray(angle, float)[..., None]
        return np.sum(a * np.cos(o * teeth * th + p), axis=-1)


@dataclass(frozen=True)
class Housing:
    """A housing (or bearing pedestal) carrying both gears' supports: x and y DOFs ``x_h, y_h``.

    The gears' supports connect each gear centre to the housing instead of to the ground; the
    housing sits on its own mounts to the ground. Its acceleration is what an accelerometer on
    the casing measures. The defaults are illustrative for a small test-rig gearbox; identify
    them from an impact test (FRF updating) for a real rig.

    Parameters
    ----------
    mass : float
        Housing mass taking part in the motion [kg] (default 5 kg).
    stiffness : float or (float, float)
        Mount stiffness to the ground in x and y [N/m] (default 1e8).
    damping : float or (float, float)
        Mount damping in x and y [N s/m] (default 2e3).
    """

    mass: float = 5.0
    stiffness: float | tuple[float, float] = 1.0e8
    damping: float | tuple[float, float] = 2.0e3

    def __post_init__(self) -> None:
        check_range("housing.mass", self.mass, 0.0, 1e5, unit="kg")
        k = _pair_of(self.stiffness, "housing.stiffness")
        c = _pair_of(self.damping, "housing.damping")
        for i, v in enumerate(k):
            check_range(f"housing.stiffness[{'xy'[i]}]", v, 0.0, 1e13, unit="N/m")
        for i, v in enumerate(c):
            check_range(
                f"housing.damping[{'xy'[i]}]", v, 0.0, 1e8, low_inclusive=True, unit="N s/m"
            )
        object.__setattr__(self, "stiffness", k)
        object.__setattr__(self, "damping", c)


def _pair_of(value, name: str) -> tuple[float, float]:
    if np.ndim(value) == 0:
        return (float(value), float(value))
    v = tuple(float(x) for x in value)
    if len(v) != 2:
        raise ParameterError(name, value, "one number or (x, y)")
    return v


@dataclass(frozen=True)
class DynamicParameters:
    """Parameters of the dynamic model besides the gears' geometry, masses and inertias.

    Defaults are literature values (:data:`LITERATURE_DEFAULTS`): support stiffness 6.56e8 N/m
    and damping 1.8e3 N s/m (quoted in PHYSICS.md, papers not seen), friction coefficient 0.05,
    mesh damping ratio 0.07.

    Parameters
    ----------
    support_stiffness : float or (float, float)
        Bearing stiffness of both gears in x and y [N/m], > 0.
    support_damping : float or (float, float)
        Bearing damping of both gears in x and y [N s/m], >= 0.
    pinion_support, gear_support : (kx, ky, cx, cy) or None
        Per-gear overrides [N/m, N/m, N s/m, N s/m].
    friction : float
        Equivalent Coulomb friction coefficient f in [0, 0.5].
    mesh_damping_ratio : float
        Mesh damping ratio zeta in [0, 1), used when ``mesh_damping`` is None:
        ``c_m = 2 zeta sqrt(k_mean m_e)``, ``m_e = I_p I_g / (R_bp^2 I_g + R_bg^2 I_p)``.
    mesh_damping : float or None
        Mesh damping c_m [N s/m] given as a value (overrides the ratio).
    backlash : float or None
        ``None``: linear mesh (no contact loss; the contact-loss flag marks where the mesh force
        would pull). A value b >= 0 [m, along the LOA]: the teeth separate when the deflection
        drops below zero and the mesh force is zero until the back flanks meet at ``-b``
        (Kahraman & Singh 1991); ``math.inf`` never meets the back flank. A contact force
        never pulls (the damping term is clipped at zero). Where k_m is 0 (no pair in contact:
        a missing or broken tooth) the mesh force is 0; such a mesh with ``None`` here is run
        with ``math.inf`` and a :class:`ContactLossWarning`.
    transmission_error : StaticTransmissionError or None
        Static transmission error excitation.
    housing : Housing or None
        Add a housing carrying both supports.
    """

    support_stiffness: float | tuple[float, float] = 6.56e8
    support_damping: float | tuple[float, float] = 1.8e3
    pinion_support: tuple[float, float, float, float] | None = None
    gear_support: tuple[float, float, float, float] | None = None
    friction: float = 0.05
    mesh_damping_ratio: float = 0.07
    mesh_damping: float | None = None
    backlash: float | None = None
    transmission_error: StaticTransmissionError | None = None
    housing: Housing | None = None

    def __post_init__(self) -> None:
        k = _pair_of(self.support_stiffness, "support_stiffness")
        c = _pair_of(self.support_damping, "support_damping")
        object.__setattr__(self, "support_stiffness", k)
        object.__setattr__(self, "support_damping", c)
        for name in ("pinion_support", "gear_support"):
            v = getattr(self, name)
            if v is not None:
                v = tuple(float(x) for x in v)
                if len(v) != 4:
                    raise ParameterError(name, v, "(kx, ky, cx, cy) in N/m and N s/m")
                object.__setattr__(self, name, v)
        for name, (kx, ky, cx, cy) in self.supports().items():
            for d, kv in zip("xy", (kx, ky), strict=True):
                check_range(f"{name}.stiffness_{d}", kv, 0.0, 1e13, unit="N/m")
            for d, cv in zip("xy", (cx, cy), strict=True):
                check_range(f"{name}.damping_{d}", cv, 0.0, 1e8, low_inclusive=True, unit="N s/m")
        check_range("friction", self.friction, 0.0, 0.5, low_inclusive=True, high_inclusive=True)
        check_range("mesh_damping_ratio", self.mesh_damping_ratio, 0.0, 1.0, low_inclusive=True)
        if self.mesh_damping is not None:
            check_range(
                "mesh_damping", self.mesh_damping, 0.0, 1e8, low_inclusive=True, unit="N s/m"
            )
        if self.backlash is not None and not (
            isinstance(self.backlash, (int, float))
            and (self.backlash >= 0 or self.backlash == math.inf)
            and not math.isnan(self.backlash)
        ):
            raise ParameterError("backlash", self.backlash, "None, a length >= 0 m, or inf")
        if self.backlash is not None and math.isfinite(self.backlash) and self.backlash > 1e-2:
            raise ParameterError("backlash", self.backlash, "a length in [0, 0.01] m, or inf")
        if self.transmission_error is not None and not isinstance(
            self.transmission_error, StaticTransmissionError
        ):
            raise ParameterError(
                "transmission_error", self.transmission_error, "a StaticTransmissionError or None"
            )
        if self.housing is not None and not isinstance(self.housing, Housing):
            raise ParameterError("housing", self.housing, "a Housing or None")

    def supports(self) -> dict[str, tuple[float, float, float, float]]:
        """(kx, ky, cx, cy) of each gear's support."""
        k, c = self.support_stiffness, self.support_damping
        base = (k[0], k[1], c[0], c[1])
        return {
            "pinion_support": self.pinion_support or base,
            "gear_support": self.gear_support or base,
        }

    def replace(self, **changes) -> DynamicParameters:
        """A copy with some fields changed (validated again)."""
        return replace(self, **changes)


# -- components ------------------------------------------------------------------------------


@dataclass(frozen=True)
class RigidBody:
    """A rigid body: a diagonal mass matrix on its DOFs (masses [kg] or inertias [kg m^2])."""

    dofs: tuple[str, ...]
    masses: tuple[float, ...]

    def matrices(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        n = len(self.dofs)
        return np.diag(np.asarray(self.masses, float)), np.zeros((n, n)), np.zeros((n, n))


@dataclass(frozen=True)
class SpringDamper:
    """Springs and dampers between DOFs ``a[i]`` and ``b[i]`` (or the ground when ``b`` is None).

    ``stiffness[i]`` [N/m] and ``damping[i]`` [N s/m] act on the relative displacement
    ``q[a[i]] - q[b[i]]``.
    """

    a: tuple[str, ...]
    b: tuple[str, ...] | None
    stiffness: tuple[float, ...]
    damping: tuple[float, ...]

    @property
    def dofs(self) -> tuple[str, ...]:
        return self.a + (self.b or ())

    def matrices(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        na = len(self.a)
        n = len(self.dofs)
        m, c, k = np.zeros((n, n)), np.zeros((n, n)), np.zeros((n, n))
        for i in range(na):
            k[i, i] += self.stiffness[i]
            c[i, i] += self.damping[i]
            if self.b is not None:
                j = na + i
                k[j, j] += self.stiffness[i]
                k[i, j] -= self.stiffness[i]
                k[j, i] -= self.stiffness[i]
                c[j, j] += self.damping[i]
                c[i, j] -= self.damping[i]
                c[j, i] -= self.damping[i]
        return m, c, k


def assemble(components: Sequence, dofs: Sequence[str]) -> tuple[np.ndarray, ...]:
    """Assemble the global M, C, K from components that each provide ``dofs`` and ``matrices()``.

    Parameters
    ----------
    components : sequence
        Objects with a ``dofs`` tuple of DOF names and ``matrices() -> (M, C, K)`` on those DOFs.
    dofs : sequence of str
        The global DOF order.
    """
    index = {d: i for i, d in enumerate(dofs)}
    n = len(dofs)
    mg, cg, kg = np.zeros((n, n)), np.zeros((n, n)), np.zeros((n, n))
    for comp in components:
        try:
            idx = np.array([index[d] for d in comp.dofs])
        except KeyError as exc:
            raise ParameterError("component dofs", comp.dofs, f"names among {tuple(dofs)}") from exc
        m, c, k = comp.matrices()
        mg[np.ix_(idx, idx)] += m
        cg[np.ix_(idx, idx)] += c
        kg[np.ix_(idx, idx)] += k
    return mg, cg, kg


@dataclass(frozen=True, eq=False)
class GearMesh:
    """The time-varying mesh between the pinion and the gear, with friction.

    Holds each pinion tooth pair's stiffness over its contact window, taken from a
    :class:`~gearvib.stiffness.MeshStiffness`, and the geometry of the path of contact.

    Attributes
    ----------
    dofs : tuple of str
        ``(x_p, y_p, theta_p, x_g, y_g, theta_g)``.
    windows : ndarray (n_occ, m_last + 1)
        Stiffness [N/m] of tooth pair n (the n-th pair to enter contact over the stiffness period)
        at local angles 0, delta, ..., m_last delta after its entry.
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
    windows: np.ndarray
    damping: float
    friction: float
    backlash: float | None
    teeth: int

    @property
    def loa_vector(self) -> np.ndarray:
        """dδ/dq on ``dofs``: (0, 1, R_bp, 0, -1, -R_bg)."""
        return np.array([0.0, 1.0, self.base_radius_pinion, 0.0, -1.0, -self.base_radius_gear])

    @property
    def occurrences(self) -> int:
        return int(self.windows.shape[0])

    @property
    def period_angle(self) -> float:
        """Pinion angle over which the mesh repeats [rad]."""
        return self.occurrences * self.mesh_angle

    def break_angles(self) -> np.ndarray:
        """Where k_m or the friction direction jumps, as offsets in [0, mesh_angle) [rad]."""
        pts = [0.0, math.fmod(self.exit_angle, self.mesh_angle)]
        if self.friction > 0:
            pitch = (self.s_pitch - self.s_start) / self.base_radius_pinion
            if 0 < pitch < self.exit_angle:
                pts.append(math.fmod(pitch, self.mesh_angle))
        return np.unique(np.array(pts))

    def matrices(self, stiffness: float = 0.0):
        """M, C, K of the mesh with a constant stiffness [N/m] (for modal analysis), frictionless."""
        v = self.loa_vector
        vv = np.outer(v, v)
        return np.zeros((6, 6)), self.damping * vv, stiffness * vv


def _windows_from(ms, pair: GearPair) -> tuple[np.ndarray, float, float, int]:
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
            "mesh", f"{ppm} points per mesh", "at least 2 nodes per contact window"
        )
    nocc = z1 * rev
    occ = np.arange(nocc)[:, None]
    m = np.arange(m_last + 1)[None, :]
    rows = (occ * ppm + m) % n
    cols = np.broadcast_to(occ % z1, rows.shape)
    windows = np.asarray(ms.pair_stiffness, float)[rows, cols]
    if not np.all(np.isfinite(windows)) or np.any(windows < 0):
        raise ParameterError("mesh.pair_stiffness", "negative or NaN", "finite values >= 0 N/m")
    return np.ascontiguousarray(windows), delta, exit_angle, ppm


# -- the assembled model ---------------------------------------------------------------------

PAIR_DOFS = ("x_p", "y_p", "theta_p", "x_g", "y_g", "theta_g")
HOUSING_DOFS = ("x_h", "y_h")
DOF_UNITS = {
    "x_p": "m",
    "y_p": "m",
    "theta_p": "rad",
    "x_g": "m",
    "y_g": "m",
    "theta_g": "rad",
    "x_h": "m",
    "y_h": "m",
}


@dataclass(frozen=True, eq=False)
class DynamicModel:
    """The assembled model ``M q'' + C q' + K(t) q = F(t)`` of a gear pair at a given speed and load.

    ``C`` and ``K`` here are the constant parts (supports, housing); the mesh adds
    ``F_p (-v + f w(t))`` with ``F_p = k_m(t) (v.q - e) + c_m (v.q' - e')`` (or its backlash
    form), see the module docstring.

    Attributes
    ----------
    dofs : tuple of str
        DOF names in order.
    mass, damping, stiffness : ndarray (n, n)
        Constant M, C, K [SI].
    force : ndarray (n,)
        Constant external generalised forces (T_p on theta_p, -T_g on theta_g) [N or N m].
    mesh : GearMesh
    omega : float
        Pinion speed [rad/s].
    torque : float
        Pinion torque T_p [N m]; the load torque is T_g = T_p R_bg / R_bp.
    rigid_mode : ndarray (n,) or None
        The rigid-body rotation held at zero modal acceleration by the motor.
    drive_dof : int
        Index of the DOF the motor's corrective torque acts on (theta_p).
    """

    dofs: tuple[str, ...]
    mass: np.ndarray
    damping: np.ndarray
    stiffness: np.ndarray
    force: np.ndarray
    mesh: GearMesh
    mesh_index: np.ndarray
    omega: float
    torque: float
    load_torque: float
    rigid_mode: np.ndarray | None
    drive_dof: int
    pair: GearPair
    parameters: DynamicParameters
    mesh_stiffness: object = field(repr=False, default=None)

    @property
    def n(self) -> int:
        return len(self.dofs)

    @property
    def loa_vector(self) -> np.ndarray:
        """v with δ = v.q, on all DOFs."""
        v = np.zeros(self.n)
        v[self.mesh_index] = self.mesh.loa_vector
        return v

    def sampled_stiffness(self) -> np.ndarray:
        """k_m [N/m] of the model on the table's nodes over one stiffness period (right limits)."""
        from .integrate import mesh_terms

        n = int(round(self.mesh.period_angle / self.mesh.delta))
        return mesh_terms(self, np.arange(n) * self.mesh.delta, side=1)[0]

    @property
    def mean_mesh_stiffness(self) -> float:
        """Mean of k_m over the stiffness period, on the table's nodes [N/m]."""
        return float(np.mean(self.sampled_stiffness()))

    def linear_matrices(self, stiffness: float | None = None) -> tuple[np.ndarray, ...]:
        """M, C, K of the frictionless model with a constant mesh stiffness (default: the mean)."""
        k = self.mean_mesh_stiffness if stiffness is None else float(stiffness)
        v = self.loa_vector
        vv = np.outer(v, v)
        return self.mass, self.damping + self.mesh.damping * vv, self.stiffness + k * vv

    def eigenfrequencies(self, stiffness: float | None = None) -> np.ndarray:
        """Undamped natural frequencies [Hz] with a constant mesh stiffness (default the mean).

        The rigid-body rotation (0 Hz) is left out.
        """
        from scipy.linalg import eigh

        m, _, k = self.linear_matrices(stiffness)
        w2 = eigh(k, m, eigvals_only=True)
        scale = max(float(np.max(np.abs(w2))), 1.0)
        w2 = w2[w2 > 1e-9 * scale]
        return np.sqrt(w2) / (2 * math.pi)

    def decay_rate(self) -> float:
        """Slowest modal decay rate sigma [1/s] of the mean-stiffness damped model (no rigid mode)."""
        m, c, k = self.linear_matrices()
        n = self.n
        minv = np.linalg.inv(m)
        a = np.zeros((2 * n, 2 * n))
        a[:n, n:] = np.eye(n)
        a[n:, :n] = -minv @ k
        a[n:, n:] = -minv @ c
        lam = np.linalg.eigvals(a)
        scale = max(np.abs(lam).max(), 1.0)
        lam = lam[np.abs(lam) > 1e-7 * scale]
        return float(np.min(-lam.real)) if lam.size else math.inf

    def static_deflection(self, angle: float = 0.0) -> np.ndarray:
        """Static displacements q [SI] under the load at pinion angle ``angle`` [rad].

        Solves ``K0 q + k_m(theta) v (v.q - e) - f k_m (v.q - e) w = F + lambda e_drive`` with the
        rigid-body coordinate fixed at zero (friction included, damping irrelevant).
        """
        from .integrate import mesh_terms

        k, a, bp, bg, e, _ = mesh_terms(self, np.array([angle]), side=1)
        if not k[0] > 0:
            raise ParameterError(
                "angle",
                angle,
                "a pinion angle with a tooth pair in contact: the mesh "
                "stiffness is 0 there, so there is no static deflection under load",
            )
        g = self.mesh_force_vector(a[0], bp[0], bg[0])
        v = self.loa_vector
        n = self.n
        # F_p = k (v.q - e);  K0 q - F_p g = F0 + lambda e_d ;  phi^T M q = 0
        kk = self.stiffness - k[0] * np.outer(g, v)
        rhs = self.force - k[0] * e[0] * g
        if self.rigid_mode is None:
            return np.linalg.solve(kk, rhs)
        aug = np.zeros((n + 1, n + 1))
        aug[:n, :n] = kk
        aug[:n, n] = -np.eye(n)[self.drive_dof]
        aug[n, :n] = self.rigid_mode @ self.mass
        sol = np.linalg.solve(aug, np.append(rhs, 0.0))
        return sol[:n]

    def mesh_force_vector(self, a: float, bp: float, bg: float) -> np.ndarray:
        """Generalised force per unit mesh force, ``-v + f w`` [-, m], on all DOFs."""
        g = -self.loa_vector
        f = self.mesh.friction
        ixp, _, itp, ixg, _, itg = self.mesh_index
        g[ixp] += f * a
        g[ixg] -= f * a
        g[itp] -= f * bp
        g[itg] += f * bg
        return g


def build_model(
    pair: GearPair,
    mesh,
    *,
    speed_rpm: float = 1800.0,
    torque: float = 20.0,
    parameters: DynamicParameters | None = None,
) -> DynamicModel:
    """Assemble the bending-torsion model of ``pair`` from its components.

    Parameters
    ----------
    pair : GearPair
        The gear pair; masses and inertias from ``Gear.mass_value`` / ``inertia_value``.
    mesh : MeshStiffness
        Mesh stiffness over the rotation (faults included), from :func:`gearvib.mesh_stiffness`.
    speed_rpm : float
        Pinion speed [rpm], in (0, 1e5].
    torque : float
        Pinion (input) torque T_p [N m], in [0, 1e5]; the load torque is ``T_p R_bg / R_bp``.
    parameters : DynamicParameters, optional
        Supports, friction, damping, backlash, transmission error, housing.

    Returns
    -------
    DynamicModel

    References
    ----------
    Kahraman & Singh (1991), https://doi.org/10.1016/0022-460X(91)90527-Q; the reference study,
    section 1.
    """
    if not isinstance(pair, GearPair):
        raise ParameterError("pair", type(pair).__name__, "a gearvib.GearPair")
    speed_rpm = check_range("speed_rpm", speed_rpm, 0.0, 1e5, high_inclusive=True, unit="rpm")
    torque = check_range(
        "torque", torque, 0.0, 1e5, low_inclusive=True, high_inclusive=True, unit="N m"
    )
    params = DynamicParameters() if parameters is None else parameters
    if not isinstance(params, DynamicParameters):
        raise ParameterError("parameters", type(params).__name__, "a DynamicParameters")
    if getattr(mesh, "pair", None) is not None and mesh.pair is not pair:
        same = (mesh.pair.pinion.teeth, mesh.pair.gear.teeth) == (
            pair.pinion.teeth,
            pair.gear.teeth,
        )
        if not same:
            raise ParameterError("mesh", "another pair", "a MeshStiffness of the same gear pair")
    p, g = pair.pinion, pair.gear
    mp, mg = (
        check_range("pinion.mass", p.mass_value, 0.0, unit="kg"),
        check_range("gear.mass", g.mass_value, 0.0, unit="kg"),
    )
    ip, ig = (
        check_range("pinion.inertia", p.inertia_value, 0.0, unit="kg m^2"),
        check_range("gear.inertia", g.inertia_value, 0.0, unit="kg m^2"),
    )
    rbp, rbg = p.base_radius, g.base_radius
    kmin = float(np.min(mesh.stiffness))
    if not kmin >= 0:
        raise ParameterError("mesh.stiffness", kmin, "a finite mesh stiffness >= 0 N/m")
    if not float(np.max(mesh.stiffness)) > 0:
        raise ParameterError("mesh.stiffness", 0.0, "a mesh stiffness > 0 N/m somewhere")
    if kmin == 0 and params.backlash is None:
        # No pair in contact over part of the cycle (a missing or broken tooth): a linear mesh
        # would let the teeth pull on re-engagement. Contact loss is the only sound model.
        warnings.warn(
            "the mesh stiffness drops to 0 (no tooth pair in contact over part of the cycle): "
            "contact loss enabled with one-sided contact (backlash=inf); pass backlash= to set "
            "the back-flank clearance",
            ContactLossWarning,
            stacklevel=2,
        )
        params = replace(params, backlash=math.inf)
    windows, delta, exit_angle, _ = _windows_from(mesh, pair)
    k_mean = float(np.mean(mesh.stiffness))
    if params.mesh_damping is not None:
        c_m = float(params.mesh_damping)
    else:
        m_e = ip * ig / (rbp**2 * ig + rbg**2 * ip)
        c_m = 2.0 * params.mesh_damping_ratio * math.sqrt(k_mean * m_e)
    gmesh = GearMesh(
        dofs=PAIR_DOFS,
        base_radius_pinion=rbp,
        base_radius_gear=rbg,
        mesh_angle=pair.mesh_angle,
        delta=delta,
        exit_angle=exit_angle,
        s_start=pair.s_start,
        s_pitch=pair.s_pitch,
        line_length=pair.line_of_action_length,
        windows=windows,
        damping=c_m,
        friction=float(params.friction),
        backlash=params.backlash,
        teeth=p.teeth,
    )
    sup = params.supports()
    ground = None if params.housing is None else HOUSING_DOFS
    components: list = [
        RigidBody(("x_p", "y_p", "theta_p"), (mp, mp, ip)),
        RigidBody(("x_g", "y_g", "theta_g"), (mg, mg, ig)),
        SpringDamper(("x_p", "y_p"), ground, sup["pinion_support"][:2], sup["pinion_support"][2:]),
        SpringDamper(("x_g", "y_g"), ground, sup["gear_support"][:2], sup["gear_support"][2:]),
    ]
    dofs = PAIR_DOFS
    if params.housing is not None:
        h = params.housing
        dofs = PAIR_DOFS + HOUSING_DOFS
        components += [
            RigidBody(HOUSING_DOFS, (h.mass, h.mass)),
            SpringDamper(HOUSING_DOFS, None, h.stiffness, h.damping),
        ]
    m_, c_, k_ = assemble(components, dofs)
    index = {d: i for i, d in enumerate(dofs)}
    mesh_index = np.array([index[d] for d in PAIR_DOFS], dtype=np.int64)
    load = torque * rbg / rbp
    f0 = np.zeros(len(dofs))
    f0[index["theta_p"]] = torque
    f0[index["theta_g"]] = -load
    rigid = np.zeros(len(dofs))
    rigid[index["theta_p"]] = 1.0 / rbp
    rigid[index["theta_g"]] = 1.0 / rbg
    scale_k = np.abs(k_).max() + k_mean
    if np.abs(k_ @ rigid).max() > 1e-9 * scale_k or np.abs(c_ @ rigid).max() > 1e-9 * (
        np.abs(c_).max() + c_m + 1.0
    ):
        rigid = None  # something holds the rotation: no rigid-body mode to pin
    return DynamicModel(
        dofs=dofs,
        mass=m_,
        damping=c_,
        stiffness=k_,
        force=f0,
        mesh=gmesh,
        mesh_index=mesh_index,
        omega=speed_rpm * 2 * math.pi / 60.0,
        torque=torque,
        load_torque=load,
        rigid_mode=rigid,
        drive_dof=index["theta_p"],
        pair=pair,
        parameters=params,
        mesh_stiffness=mesh,
    )
