"""Where a simulation starts: the periodic steady state and the settling before the recording.

The transient is not simulated needlessly. For the linear model the periodic steady state over
one mesh period is solved directly (shooting with the monodromy matrix, ``x0 = Phi x0 + x_p``,
the rigid-body coordinate pinned, then one Newton step on the integrated residual, which leaves
it periodic to rounding), on the last mesh period of the stiffness period whose tooth pairs are
all identical to the median pair (a healthy stretch, :func:`healthy_mesh_period`); the model is
then integrated to the start of the next stiffness period, where the recording starts at pinion
angle 0. For a healthy pair this is the exact steady state and nothing is pre-integrated. Where
the mesh periods differ (a fault, a transmission error of fractional orders) Newton steps over
the whole stiffness period take that state to the steady state of the linear model
(:func:`plan_start`). When a fault's response might not have died out over one stiffness
period, or with backlash (nonlinear), whole stiffness periods are added until the slowest mode
of the mean system has decayed by ``settle_tolerance``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..errors import ParameterError
from . import _kernels as kn
from ._kernels import StepMaps
from .integrate import Schedule, kernel_args, run_kernel
from .model import DynamicModel

__all__ = ["StartPlan", "healthy_mesh_period", "steady_state", "plan_start", "START_CHOICES"]

#: The named starts of a simulation.
START_CHOICES = ("periodic", "static")
#: The longest settling [s of simulated time] a run plans by itself (``settle=None``): a model
#: whose slowest mode decays more slowly than that to ``settle_tolerance`` (a mode left without
#: damping) is refused, naming the decay, instead of integrating for hours. A linear model
#: settles by its mesh periods' maps (1e4 s in about 1 s), so its limit is that of an explicit
#: ``settle``; a model with backlash steps through every mesh period (about 12 simulated
#: seconds a second), so its limit is :data:`MAX_AUTO_SETTLE_STEPPED`. A mode that does not
#: decay at all is always refused.
MAX_AUTO_SETTLE = 1e5
MAX_AUTO_SETTLE_STEPPED = 1000.0


def healthy_mesh_period(model: DynamicModel, last: int | None = None) -> tuple[int, float]:
    """The last mesh period whose pairs in contact all match the median pair.

    Parameters
    ----------
    model : DynamicModel
        The assembled model.
    last : int, optional
        The latest mesh period accepted (when one at or before it is healthy).

    Returns
    -------
    mc : int
        The mesh period (the least faulty one when none is healthy).
    deviation : float
        The largest deviation of a pair from the median pair, relative to its peak.
    """
    mesh = model.mesh
    w = mesh.contact_stiffness
    med = np.median(w, axis=0)
    dev = np.abs(w - med).max(axis=1) / max(float(np.abs(med).max()), 1.0)
    nocc = w.shape[0]
    involved = dev[mesh.pairs_in_contact(np.arange(nocc))].max(axis=1)
    clean = np.nonzero(involved <= 1e-12)[0]
    if clean.size == nocc:
        return 0, float(dev.max())
    if last is not None and np.any(clean <= last):
        clean = clean[clean <= last]
    if clean.size:
        return int(clean[-1]), float(dev.max())
    return int(np.argmin(involved)), float(dev.max())


def steady_state(
    model: DynamicModel, schedule: Schedule, mc: int, *, maps: StepMaps | None = None
) -> np.ndarray:
    """Periodic state [q, q'] at the start of a mesh period of the linear model.

    Solves ``(I - Phi) x0 = x_p`` over that one mesh period (as if every mesh period were like
    it), with the rigid-body coordinate and its rate pinned at zero, then takes one Newton step
    on the integrated residual: the solve alone is accurate to about 1e-5 of a state's range
    only (its columns, displacements and velocities, differ by the natural frequencies), the
    step leaves the state periodic to rounding (1e-13).

    Parameters
    ----------
    model : DynamicModel
        The assembled model (taken as linear whatever its backlash).
    schedule : Schedule
        Its step grid.
    mc : int
        The mesh period.
    maps : StepMaps, optional
        :func:`~.integrate.step_maps` of the (linear) model and schedule: Phi is the product
        of their steps, and they integrate (the same steps as the direct kernel, to rounding).
    """
    return _steady_state(model, schedule, mc, maps)[0]


def _steady_state(model, schedule, mc, maps):
    """:func:`steady_state` and the monodromy matrix Phi of the mesh period."""
    n = model.n
    frc = kernel_args(model, forcing=True, linear=True)
    if maps is not None:
        phi = np.empty((2 * n, 2 * n))
        kn.mesh_period_matrix(maps, int(maps.cls[mc % maps.cls.size]), phi)
    else:
        hom = kernel_args(model, forcing=False, linear=True)
        phi = np.empty((2 * n, 2 * n))
        for j in range(2 * n):
            x = np.zeros(2 * n)
            x[j] = 1e-6  # linear: any size below the runaway guard (|q| < 1)
            run_kernel(model, schedule, x, mc, 1, args=hom)
            phi[:, j] = x / 1e-6
    x0 = np.zeros(2 * n)
    for _ in range(2):  # Newton from rest: the solve, then its step on the residual
        x = x0.copy()
        run_kernel(model, schedule, x, mc, 1, args=frc, maps=maps)
        x0 = _without_rigid(model, x0 + _periodic_solve(model, phi, x - x0))
    return x0, phi


def _periodic_solve(model: DynamicModel, phi: np.ndarray, b: np.ndarray) -> np.ndarray:
    """``x`` with ``(I - phi) x = b`` and the rigid-body coordinate and its rate zero.

    With a rigid-body mode ``I - phi`` is singular (its pair of multipliers 1): the system is
    bordered by the mode, ``[[I - phi, U], [R, 0]] [x, mu] = [b, 0]`` (R the rigid coordinate
    and rate of a state, U the mode, R U = I), square and regular, and solved by elimination on
    its equilibrated form (columns, then rows, scaled to unit largest entry), which keeps a
    DOF that the others do not drive (x without friction) exactly at rest."""
    n = model.n
    a = np.eye(2 * n) - phi
    if model.rigid_mode is not None:
        rho, u = _rigid(model)
        m = np.zeros((2 * n + 2, 2 * n + 2))
        m[: 2 * n, : 2 * n] = a
        m[:n, 2 * n] = u
        m[n : 2 * n, 2 * n + 1] = u
        m[2 * n, :n] = rho
        m[2 * n + 1, n : 2 * n] = rho
        a = m
        b = np.concatenate([b, [0.0, 0.0]])
    col = np.abs(a).max(axis=0)
    col[col == 0] = 1.0
    a = a / col
    row = np.abs(a).max(axis=1)
    row[row == 0] = 1.0
    x = np.linalg.solve(a / row[:, None], b / row) / col
    return _without_rigid(model, x[: 2 * n])


def _rigid(model: DynamicModel) -> tuple[np.ndarray, np.ndarray]:
    """``rho`` (the rigid-body coordinate is ``rho . q``) and the rigid mode ``u`` scaled to
    ``rho . u = 1``, as the linear kernel takes them."""
    phi = model.rigid_mode.astype(float)
    rho = model.mass @ phi
    return rho, phi / float(phi @ rho)


def _without_rigid(model: DynamicModel, x: np.ndarray) -> np.ndarray:
    """``x`` with its rigid-body coordinate and rate taken out along the rigid mode (to
    rounding: the integration keeps that rate, and the angles would drift with it)."""
    if model.rigid_mode is None:
        return x
    n = model.n
    rho, u = _rigid(model)
    x = x.copy()
    x[:n] -= float(rho @ x[:n]) * u
    x[n:] -= float(rho @ x[n:]) * u
    return x


def _periodic_orbit(model, schedule, x, mc, phi, maps, tolerance=1e-12, most=4):
    """The periodic state at the start of mesh period ``mc`` over the whole stiffness period,
    from ``x`` (:func:`steady_state` there) by Newton steps on the residual of one stiffness
    period, with the Jacobian that of the mesh period ``mc`` repeated (``phi`` to the power of
    the occurrences); (state, True) once a step's correction times the contraction that
    Jacobian estimates is below ``tolerance`` of the state, else (state, False) after ``most``
    steps."""
    nocc = model.mesh.occurrences
    n = model.n
    frc = kernel_args(model, forcing=True, linear=True)
    jac = np.linalg.matrix_power(phi, nocc)
    lam = np.sort(np.abs(np.linalg.eigvals(phi)))
    if model.rigid_mode is not None:
        lam = lam[:-2]  # the rigid-body rotation's pair, 1
    rate = 2.0 * float(lam[-1]) ** nocc if lam.size else 0.0
    for _ in range(most):
        y = x.copy()
        run_kernel(model, schedule, y, mc, nocc, args=frc, maps=maps)
        dx = _periodic_solve(model, jac, y - x)
        x = _without_rigid(model, x + dx)
        size = np.abs(x)
        size[:n] = np.maximum(size[:n], 1e-6 * size[:n].max())
        size[n:] = np.maximum(size[n:], 1e-6 * size[n:].max())
        if rate * float(np.max(np.abs(dx) / np.maximum(size, 1e-300))) <= tolerance:
            return x, True
        if not rate < 0.5:
            break
    return x, False


@dataclass(frozen=True, eq=False)
class StartPlan:
    """Where the integration starts, from what state, and where the recording starts.

    Parameters
    ----------
    x : ndarray (2 n,)
        State [q, q'] at the start of mesh period ``mc0``.
    mc0 : int
        Mesh period the integration starts at.
    mc_start : int
        Mesh period the recording's integration starts at (the filter's lead-in before
        ``mc_rec``).
    mc_rec : int
        Mesh period of the recording's first sample (pinion angle 0 of a stiffness period).
    settling_time : float
        Time integrated to settle before the recording (the filter's lead-in excluded) [s].
    exact : bool
        ``x`` is the periodic steady state to rounding (the periodic start of a linear model
        whose forcing repeats over the stiffness period): the record repeats from its start.
    """

    x: np.ndarray
    mc0: int
    mc_start: int
    mc_rec: int
    settling_time: float
    exact: bool = False


def _refuse_settle(tolerance: float, rate: float, decay: float, limit: float) -> None:
    """The one-line error of a model whose slowest mode would take more than ``limit`` seconds
    to decay to ``tolerance`` (at ``rate`` [1/s]), with what lets it run."""
    if rate > 0:
        why = f"decays at {rate:.3g} 1/s and would settle in {decay:.3g} s"
        low = f"{math.exp(-rate * limit):.3g}"
        allowed = f"[{low}, 1) for this model to settle within {limit:g} s"
    else:
        why = "does not decay" if rate == 0 else f"grows ({-rate:.3g} 1/s)"
        allowed = "none: no tolerance is reached"
    raise ParameterError(
        "settle_tolerance",
        tolerance,
        f"{allowed} (its slowest mode {why}); give settle in seconds, or damping to that mode "
        "(support_damping, mesh_damping_ratio, or a damper of a custom model)",
    )


def plan_start(
    model: DynamicModel,
    schedule: Schedule,
    *,
    start: str | np.ndarray,
    settle: float | None,
    settle_tolerance: float,
    margin: int,
    aperiodic: bool = False,
    maps: StepMaps | None = None,
) -> StartPlan:
    """Plan the start of a simulation: the initial state and the mesh periods to settle.

    The periodic start of a linear model whose forcing repeats over the stiffness period is
    its periodic steady state to rounding (``exact``): where the mesh periods differ (a fault,
    a transmission error of fractional orders) the state of the healthy mesh period is taken
    to the periodic state of the whole stiffness period by Newton steps
    (:func:`_periodic_orbit`), and the settling a fault adds integrates that steady state.

    Parameters
    ----------
    model : DynamicModel
        The assembled model.
    schedule : Schedule
        Its step grid.
    start : {"periodic", "static"} or ndarray
        The periodic steady state, the static deflection at angle 0 followed by settling, or an
        explicit state [q, q'] at angle 0.
    settle : float or None
        Time [s] to integrate before recording, rounded up to whole stiffness periods (None:
        what ``settle_tolerance`` needs; 0 with an explicit start).
    settle_tolerance : float
        Decay of the slowest mode required before recording, in (0, 1).
    margin : int
        Mesh periods the recording integrates before its first sample (the filter's lead-in).
    aperiodic : bool
        The forcing does not repeat over the stiffness period (a transmission error over the
        gears' hunting period): the periodic state is only a start, and the run settles.
    maps : StepMaps, optional
        :func:`~.integrate.step_maps` of the (linear) model and schedule, to integrate with.
    """
    n = model.n
    mesh = model.mesh
    nocc = mesh.occurrences
    t_mesh = mesh.mesh_angle / model.omega
    t_period = nocc * t_mesh
    nonlinear = mesh.backlash is not None
    healthy_dev = 0.0
    phi = None
    explicit = not isinstance(start, str)
    if explicit:
        x = np.asarray(start, dtype=float).ravel().copy()
        if x.size != 2 * n or not np.all(np.isfinite(x)):
            raise ParameterError("start", f"{x.size} values", f"{2 * n} finite values [q, q']")
        mc0 = 0
        mc_rec = 0 if settle is None else math.ceil(settle / t_period - 1e-9) * nocc
        if margin and mc_rec < margin:
            raise ParameterError(
                "antialias",
                True,
                "False with an explicit start state, or a "
                f"settle time of at least {margin * t_mesh:.3g} s",
            )
    else:
        if start == "periodic":
            mc0, healthy_dev = healthy_mesh_period(model, last=nocc - margin)
            x, phi = _steady_state(model, schedule, mc0, maps)
            needs = nonlinear or healthy_dev > 1e-12 or aperiodic
        else:
            mc0 = 0
            x = np.concatenate([model.static_deflection(0.0), np.zeros(n)])
            needs = True
        if settle is not None:
            extra = math.ceil(settle / t_period - 1e-9)
        elif needs:
            rate = model.decay_rate()
            decay = math.log(1.0 / settle_tolerance) / max(rate, 1e-300)
            limit = MAX_AUTO_SETTLE_STEPPED if nonlinear else MAX_AUTO_SETTLE
            if decay > limit:
                _refuse_settle(settle_tolerance, rate, decay, limit)
            extra = max(math.ceil(decay / t_period - 1e-9), 1 if start == "static" else 0)
            if start == "periodic" and not nonlinear and not aperiodic:
                # the fault's response has one stiffness period to die out before recording
                extra = max(extra - 1, 0)
        else:
            extra = 0
        mc_rec = (nocc if mc0 > 0 else 0) + extra * nocc
    settled_from = mc0
    if margin and mc_rec - margin < mc0:
        if (
            not explicit
            and mc0 == 0
            and healthy_dev <= 1e-12
            and start == "periodic"
            and not aperiodic
        ):
            mc0 = mc_rec - margin  # every mesh period alike: the periodic state holds anywhere
            settled_from = mc_rec  # the filter's lead-in is not settling
        else:
            mc_rec += nocc * math.ceil((mc0 + margin - mc_rec) / nocc)
    exact = False
    if phi is not None and not nonlinear and not aperiodic:
        if healthy_dev <= 1e-12 and _alike_error(model):
            exact = True  # every mesh period alike: the mesh period's state is the steady state
        else:
            x, exact = _periodic_orbit(model, schedule, x, mc0, phi, maps)
    return StartPlan(
        x=x,
        mc0=mc0,
        mc_start=mc_rec - margin,
        mc_rec=mc_rec,
        settling_time=max(mc_rec - settled_from, 0) * t_mesh,
        exact=exact,
    )


def _alike_error(model: DynamicModel) -> bool:
    """Whether the transmission error is the same in every mesh period (none, or of whole
    orders: mesh harmonics)."""
    ste = model.parameters.transmission_error
    if ste is None:
        return True
    orders = np.asarray(ste.orders, float)
    return bool(np.allclose(orders, np.round(orders), rtol=0, atol=1e-12))
