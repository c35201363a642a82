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
(:func:`gearvib.plotting.plot_model`, ``python examples/model_figure.py``).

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

The study this model follows (*Modeling and Fault Analysis of Spur Gear Dynamics*, section 1)
prints :math:`y = y_p + R_{bp}\theta_p - y_g + R_{bg}\theta_g` with
:math:`I_g\ddot\theta_g = -T_g + F_p R_{bg}`; taken together these give the gear's torsion a
negative mesh stiffness (the :math:`\theta_g` term of :math:`R_{bg} F_p` is
:math:`+k_m R_{bg}^2 \theta_g`). Here the gear angle enters :math:`\delta` with a minus sign,
which is the same physics with :math:`\theta_g` in the gear's turning sense.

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
:math:`\Omega_p M_{fp} + \Omega_g M_{fg}` is :math:`-\sum f N_j |v_{s,j}| \le 0`. (The study
writes :math:`F_f (R_{bp}\tan\beta - H)` for the pinion; its H runs the other way and its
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
stiffness is interpolated linearly between the table's nodes inside its own contact interval, whose
ends (entry at the gear tip, exit at the pinion tip) are taken from the geometry exactly, so the
jumps of :math:`k_m` fall on the exact single/double contact boundaries rather than on table
nodes. The integrator puts a step boundary on every table node and on every jump (see
:mod:`gearvib.dynamics.integrate`). Where a missing or broken tooth leaves no pair in its window
over part of the cycle, the pairs may also touch beyond their windows, at the tip corners, once
the deflection closes the corner's gap (:func:`gearvib.stiffness.lte.corner_gap`; stiffness the
pair's at that end of its window; friction neglected for them): the neighbours carry the load,
as :func:`gearvib.loaded_transmission_error` computes quasi-statically.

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
from dataclasses import dataclass, field, replace
from functools import cached_property

import numpy as np
from scipy.linalg import eigh

from ..errors import ParameterError, check_range
from ..geometry import GearPair
from . import _kernels as kn
from .components import Bearing, RigidBody, SpringDamper, assemble
from .mesh import PAIR_DOFS, GearMesh, contact_force, gear_mesh
from .parameters import DynamicParameters

__all__ = [
    "DynamicModel",
    "build_model",
    "ContactLossWarning",
    "PAIR_DOFS",
    "HOUSING_DOFS",
    "DOF_UNITS",
    "support_components",
    "housing_components",
]


class ContactLossWarning(UserWarning):
    """The model was switched to contact loss because no tooth pair carries load somewhere."""


# -- the assembled model ---------------------------------------------------------------------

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
    mesh_index : ndarray of int (6,)
        Indices of x_p, y_p, theta_p, x_g, y_g, theta_g among ``dofs``.
    load_torque : float
        Gear (load) torque T_g [N m].
    pair : GearPair
        The gear pair.
    parameters : DynamicParameters
        The parameters the model was built with.
    mesh_stiffness : MeshStiffness or None
        The mesh stiffness the mesh was taken from (faults included).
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

    def mesh_terms(
        self, angle, side: int = 1, ste_offset: float = 0.0, relieved: bool = True
    ) -> tuple[np.ndarray, ...]:
        """The mesh terms at pinion angles, as the kernels evaluate them.

        Parameters
        ----------
        angle : array_like
            Pinion angles from the start of the stiffness period [rad].
        side : {1, -1}
            The right (+1) or left (-1) limit at jumps.
        ste_offset : float
            Pinion angle [rad] added for the transmission error, which the kernels take at the
            absolute angle from the start of the integration (it need not repeat over the
            stiffness period).
        relieved : bool
            Leave out the pairs a tip relief opens, as the kernels do (they carry load once
            closed); False: every pair in its window counts in k_m.

        Returns
        -------
        k, A, B_p, B_g, e, e_rate : ndarray
            k_m [N/m], the friction weights (A, B_p [m], B_g [m]), the static transmission error
            e [m] and its rate [m/s].
        """
        th = np.asarray(angle, float)
        vals = self.mesh.evaluate(th, side, relieved)
        ste = self.parameters.transmission_error
        if ste is not None:
            amp, order, phase = ste.arrays()
            flat = np.ascontiguousarray(th.ravel() + float(ste_offset))
            z1 = float(self.mesh.teeth)
            step = float(flat[1] - flat[0]) if flat.size > 2 else 0.0
            uniform = step > 0 and np.allclose(
                np.diff(flat), step, rtol=1e-12, atol=1e-12 * abs(flat).max()
            )
            if uniform:  # the samples of a constant speed: phasors, not a cosine each
                e, ep = kn.ste_series_uniform(amp, order, phase, z1, flat[0], step, flat.size)
            else:
                e, ep = kn.ste_series_many(amp, order, phase, z1, flat)
            e, ed = e.reshape(th.shape), (ep * self.omega).reshape(th.shape)
        else:
            e, ed = np.zeros_like(th), np.zeros_like(th)
        return vals[:, 0], vals[:, 1], vals[:, 2], vals[:, 3], e, ed

    def mesh_force(self, stiffness, deflection, rate) -> np.ndarray:
        """The mesh force F_p [N] by the kernels' contact law (:func:`.mesh.contact_force`).

        Parameters
        ----------
        stiffness : array_like
            k_m [N/m].
        deflection : array_like
            Mesh deflection less the transmission error [m].
        rate : array_like
            Its rate [m/s].
        """
        return contact_force(self.mesh, stiffness, deflection, rate)

    def sampled_stiffness(self) -> np.ndarray:
        """k_m [N/m] of the model on the table's nodes over one stiffness period (right limits)."""
        return self._node_stiffness.copy()

    @cached_property
    def _node_stiffness(self) -> np.ndarray:
        """:meth:`sampled_stiffness`, evaluated once (a run asks for it and its mean several
        times: the step grid, the decay rate, the metadata)."""
        n = int(round(self.mesh.period_angle / self.mesh.delta))
        # the mesh alone (mesh_terms would also sum the transmission error's series)
        k = self.mesh.evaluate(np.arange(n) * self.mesh.delta, 1)[:, 0]
        k.flags.writeable = False
        return k

    @cached_property
    def mean_mesh_stiffness(self) -> float:
        """Mean of k_m over the stiffness period, on the table's nodes [N/m]."""
        return float(np.mean(self._node_stiffness))

    def linear_matrices(self, stiffness: float | None = None) -> tuple[np.ndarray, ...]:
        """M, C, K of the frictionless model with a constant mesh stiffness.

        Parameters
        ----------
        stiffness : float, optional
            Mesh stiffness [N/m] (default: the mean over the stiffness period).
        """
        k = self.mean_mesh_stiffness if stiffness is None else float(stiffness)
        v = self.loa_vector
        vv = np.outer(v, v)
        return self.mass, self.damping + self.mesh.damping * vv, self.stiffness + k * vv

    def eigenfrequencies(self, stiffness: float | None = None) -> np.ndarray:
        """Undamped natural frequencies [Hz] with a constant mesh stiffness.

        The rigid-body rotation (0 Hz) is left out.

        Parameters
        ----------
        stiffness : float, optional
            Mesh stiffness [N/m] (default: the mean over the stiffness period).
        """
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
        """Static displacements q [SI] under the load.

        Solves ``K0 q + k_m(theta) v (v.q - e) - f k_m (v.q - e) w = F + lambda e_drive`` with the
        rigid-body coordinate fixed at zero (friction included, damping irrelevant).

        Parameters
        ----------
        angle : float
            Pinion angle [rad] from the start of the stiffness period.
        """
        # the linear mesh of every pair in its window (a tip relief's gaps left out)
        k, a, bp, bg, e, _ = self.mesh_terms(np.array([angle]), side=1, relieved=False)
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
        """Generalised force per unit mesh force, ``-v + f w`` [-, m], on all DOFs.

        Parameters
        ----------
        a : float
            Friction weight A, the load-weighted sign of the sliding (dimensionless).
        bp, bg : float
            Friction moment arms B_p, B_g [m].
        """
        g = -self.loa_vector
        f = self.mesh.friction
        ixp, _, itp, ixg, _, itg = self.mesh_index
        g[ixp] += f * a
        g[ixg] -= f * a
        g[itp] -= f * bp
        g[itg] += f * bg
        return g


def support_components(params: DynamicParameters) -> list[Bearing]:
    """The two gears' bearing supports as components (on the ground or on the housing).

    The one place the supports enter the model: :func:`build_model` and the FRF models of
    :mod:`gearvib.updating` both take them from here.

    Parameters
    ----------
    params : DynamicParameters

    Returns
    -------
    list of Bearing
        The pinion's, then the gear's.
    """
    ground = None if params.housing is None else HOUSING_DOFS
    out = []
    for name, dofs in (("pinion_support", ("x_p", "y_p")), ("gear_support", ("x_g", "y_g"))):
        s = params.support_of(name)
        out.append(Bearing(dofs, ground, s.stiffness_matrix, s.damping_matrix))
    return out


def housing_components(params: DynamicParameters) -> list:
    """The housing's rigid body and its mounts to the ground (none without a housing).

    Parameters
    ----------
    params : DynamicParameters

    Returns
    -------
    list
        A :class:`RigidBody` and a :class:`SpringDamper` on ``x_h, y_h``, or nothing.
    """
    h = params.housing
    if h is None:
        return []
    return [
        RigidBody(HOUSING_DOFS, (h.mass, h.mass)),
        SpringDamper(HOUSING_DOFS, None, h.stiffness, h.damping),
    ]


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
    Kahraman & Singh (1991), https://doi.org/10.1016/0022-460X(91)90527-Q; *Modeling and Fault
    Analysis of Spur Gear Dynamics*, section 1.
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
    relieved = any(
        r is not None and r.amount > 0 for r in (params.pinion_relief, params.gear_relief)
    )
    if relieved and params.backlash is None:
        # a relief opens gaps that the load closes: a one-sided contact law
        params = replace(params, backlash=math.inf)
    k_mean = float(np.mean(mesh.stiffness))
    if params.mesh_damping is not None:
        c_m = float(params.mesh_damping)
    else:
        m_e = ip * ig / (rbp**2 * ig + rbg**2 * ip)
        c_m = 2.0 * params.mesh_damping_ratio * math.sqrt(k_mean * m_e)
    # a missing or broken tooth leaves no pair in its window over part of the cycle: its
    # neighbours touch beyond theirs, at the tip corners, and carry the load
    gmesh = gear_mesh(
        pair,
        mesh,
        damping=c_m,
        friction=float(params.friction),
        backlash=params.backlash,
        extended=(kmin == 0 or relieved)
        if params.extended_contact is None
        else params.extended_contact,
        pinion_relief=params.pinion_relief,
        gear_relief=params.gear_relief,
    )
    components: list = [
        RigidBody(("x_p", "y_p", "theta_p"), (mp, mp, ip)),
        RigidBody(("x_g", "y_g", "theta_g"), (mg, mg, ig)),
        *support_components(params),
    ]
    dofs = PAIR_DOFS if params.housing is None else PAIR_DOFS + HOUSING_DOFS
    components += housing_components(params)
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
