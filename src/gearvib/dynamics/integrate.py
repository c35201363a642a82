r"""Compiled fixed-step integration of the gear-pair model (numba, cached).

The scheme is the classical fourth-order Runge-Kutta method on a grid of pinion angles (time is
``theta / Omega`` at the nominal speed). The grid is built once per mesh period and repeated:

* a step boundary on every node of the mesh-stiffness table (each pair's stiffness is linear
  between nodes, so its kinks fall on step boundaries);
* a step boundary on every jump: a pair entering contact (the mesh period's start), a pair leaving
  it (``exit = length_of_action / R_bp`` after its entry) and, with friction, a pair crossing the
  pitch point. At a jump the step before it sees the left limit and the step after it the right
  limit, so RK4 keeps its fourth order across the single/double contact boundaries;
* each interval between boundaries split into equal steps no longer than
  ``step_factor / omega_max``, where ``omega_max`` is the highest natural frequency of the model
  with the largest mesh stiffness, and short enough that the mesh stiffness changes by at most
  5 % of its mean within a step (the stiffness's fastest change).

The undamped RK4 scheme is stable for ``omega h < 2 sqrt(2)``; a user step must keep
``omega_max h <= 2.5``. Output is resampled on the fly to the requested rate by cubic Hermite
interpolation of the displacements (from q, q') and of the velocities (from q', q''); the
accelerations are the derivative of the latter.

Two kernels (:mod:`gearvib.dynamics._kernels`) take the same steps. ``kernel`` evaluates the equations of motion four times a
step and serves every model, the nonlinear one (backlash, contact loss) included. For the linear
model each RK4 step is an affine map of the state, ``x' = P x + r``, fixed by the mesh terms at
the step's start, middle and end; a mesh period's maps depend only on which stiffness-table rows
its pairs use, so a healthy pair has one set of maps for all its mesh periods and a tooth fault
adds the few mesh periods its tooth is in contact in
(:meth:`~gearvib.dynamics.mesh.GearMesh.mesh_period_classes`). :func:`step_maps` builds them
once per run and ``kernel_linear`` then takes a step as one
(2n x 2n) matrix-vector product, several times faster than the direct kernel on the
study's pair, with the same result to rounding (tests/dynamics/test_step_maps.py).

A long record of the linear model takes its mesh periods side by side
(``kernel_linear_blocked``, :data:`BLOCKED`): each class's whole mesh period is one affine map
of its start state and the period's transmission-error coefficients (:func:`period_maps`), so
the start states of all the record's mesh periods come first, a small product each, and the
steps inside them then run for all the mesh periods of a class at once, the loops along the
periods (which vectorises, where one period after the other is a chain of dependent products).
The record is the sequential kernel's to 2e-11 of a channel's range
(tests/dynamics/test_blocked.py). The step maps of the last classes built are kept by a digest
of what they are made from (:data:`CLASS_CACHE_SIZE`): a sweep's repeats and noise levels of
one case share them.

References
----------
Hairer, E., Norsett, S. P., & Wanner, G. (1993). *Solving Ordinary Differential Equations I*,
2nd ed., Springer, section II.1 and II.6 (dense output). https://doi.org/10.1007/978-3-540-78862-1
"""

from __future__ import annotations

import collections
import hashlib
import math
import threading
from typing import NamedTuple

import numpy as np
from scipy.linalg import eigh

from ..errors import GearvibError, ParameterError
from . import _kernels as kn
from ._kernels import KernelArgs, StepMaps
from .model import DynamicModel

__all__ = [
    "IntegrationError",
    "Schedule",
    "make_schedule",
    "check_step_factor",
    "highest_frequency",
    "kernel_args",
    "KernelArgs",
    "StepMaps",
    "step_maps",
    "step_map_bytes",
    "maps_for",
    "PeriodStore",
    "period_maps",
    "period_store",
    "period_store_bytes",
    "run_kernel",
    "STABILITY_LIMIT",
    "DEFAULT_STEP_FACTOR",
]

#: Largest omega_max * h accepted for a user-given step (RK4 is stable below 2 sqrt(2)).
STABILITY_LIMIT = 2.5
#: Default omega_max * h: converged to better than 1e-3 of the peak-to-peak DTE on the study's
#: pair (tests/dynamics/test_integrate.py, benchmarks/bench_dynamics.py).
DEFAULT_STEP_FACTOR = 0.5
#: Most RK4 steps one mesh period may take (the default takes a few hundred): a smaller step
#: would take hours and more memory than the machine has, and is refused.
MAX_STEPS_PER_MESH = 100_000
#: Largest change of k_m within one step, relative to its mean.
MAX_STIFFNESS_CHANGE = 0.05


class IntegrationError(GearvibError, ArithmeticError):
    """The integration produced a non-finite or runaway state."""


class Schedule:
    """The step grid over one mesh period: start offsets, lengths [rad] and jump flags.

    Parameters
    ----------
    phi0, dphi : ndarray
        Start offset in the mesh period and length of each step [rad].
    brk : ndarray of bool
        Whether each step ends on a jump of the mesh terms.
    omega : float
        Pinion speed [rad/s].
    omega_max : float
        Highest natural angular frequency of the model [rad/s].
    step_factor : float
        omega_max * h aimed at.
    """

    def __init__(
        self,
        phi0: np.ndarray,
        dphi: np.ndarray,
        brk: np.ndarray,
        omega: float,
        omega_max: float,
        step_factor: float,
    ):
        self.phi0 = phi0
        self.dphi = dphi
        self.brk = brk
        self.omega = omega
        self.omega_max = omega_max
        self.step_factor = step_factor

    @property
    def steps_per_mesh(self) -> int:
        """Steps in one mesh period."""
        return int(self.phi0.size)

    @property
    def max_step(self) -> float:
        """Largest time step [s]."""
        return float(self.dphi.max() / self.omega)

    @property
    def min_step(self) -> float:
        """Smallest time step [s]."""
        return float(self.dphi.min() / self.omega)


def highest_frequency(model) -> float:
    """Highest natural angular frequency [rad/s] of the model with the largest mesh stiffness.

    Parameters
    ----------
    model : DynamicModel
        The assembled model.
    """
    kmax = float(np.max(model.sampled_stiffness()))
    m, _, k = model.linear_matrices(stiffness=kmax)
    w2 = eigh(k, m, eigvals_only=True)
    return float(math.sqrt(max(w2.max(), 0.0)))


def check_step_factor(step_factor: float) -> float:
    """Check omega_max * h, the step relative to the highest mode's period.

    Parameters
    ----------
    step_factor : float
        omega_max * h, in (0, :data:`STABILITY_LIMIT`].
    """
    try:
        ok = 0 < float(step_factor) <= STABILITY_LIMIT
    except (TypeError, ValueError):
        ok = False
    if not ok or isinstance(step_factor, bool):
        raise ParameterError("step_factor", step_factor, f"a value in (0, {STABILITY_LIMIT}]")
    return float(step_factor)


def make_schedule(
    model: DynamicModel,
    *,
    step: float | None = None,
    step_factor: float = DEFAULT_STEP_FACTOR,
    omega: float | None = None,
) -> Schedule:
    """The integration grid over one mesh period (see the module docstring).

    Parameters
    ----------
    model : DynamicModel
        The assembled model.
    step : float, optional
        Largest time step [s]; must keep omega_max * step <= :data:`STABILITY_LIMIT`.
    step_factor : float
        omega_max * h when ``step`` is not given, in (0, STABILITY_LIMIT].
    omega : float, optional
        The slowest pinion speed the grid serves [rad/s] (default the model's): the grid is in
        angle, so a speed that varies takes the grid of its slowest speed, whose steps are
        the longest in time.
    """
    mesh = model.mesh
    omega = model.omega if omega is None else float(omega)
    wmax = highest_frequency(model)
    if step is not None:
        limit = STABILITY_LIMIT / wmax
        try:
            bad = not (0 < float(step) <= limit)
        except (TypeError, ValueError):
            bad = True
        if bad:
            raise ParameterError(
                "step",
                step,
                f"a time step in (0, {limit:.4g}] s: RK4 is unstable above "
                f"omega h = {STABILITY_LIMIT} for the highest mode ({wmax / (2 * math.pi):.0f} Hz)",
            )
        h_target = float(step)
    else:
        h_target = check_step_factor(step_factor) / wmax
    nodes = np.arange(mesh.nodes_per_mesh) * mesh.delta
    breaks = mesh.break_angles()
    pts = np.unique(np.concatenate([nodes, breaks, [mesh.mesh_angle]]))
    keep = np.concatenate([[True], np.diff(pts) > 1e-7 * mesh.delta])
    pts = pts[keep]
    pts[-1] = mesh.mesh_angle
    # relative stiffness change across each interval (largest over all pairs and periods)
    w = mesh.contact_stiffness
    kmean = model.mean_mesh_stiffness
    dk = np.abs(np.diff(w, axis=1)).max() / kmean if w.shape[1] > 1 else 0.0
    lengths = np.diff(pts)
    total = int(np.sum(np.ceil(lengths / (omega * h_target) - 1e-9)))
    if total > MAX_STEPS_PER_MESH:
        which = "step" if step is not None else "step_factor"
        given = step if step is not None else step_factor
        raise ParameterError(
            which,
            given,
            f"a step that takes at most {MAX_STEPS_PER_MESH} steps per mesh period: this one "
            f"takes {total:.3g} (the default takes a few hundred)",
        )
    is_break = np.zeros(pts.size, bool)
    for b in breaks:
        is_break[np.argmin(np.abs(pts - b))] = True
    is_break[-1] = True  # the next tooth enters at the end of the mesh period
    # each interval in n_sub equal steps: step j of the interval from a starts at
    # a + j * length / n_sub
    n_sub = np.maximum(1, np.ceil(lengths / (omega * h_target) - 1e-9)).astype(np.int64)
    n_sub = np.maximum(
        n_sub, np.ceil(dk * lengths / mesh.delta / MAX_STIFFNESS_CHANGE - 1e-9).astype(np.int64)
    )
    first = np.cumsum(n_sub) - n_sub
    j = np.arange(int(n_sub.sum())) - np.repeat(first, n_sub)
    length, count = np.repeat(lengths, n_sub), np.repeat(n_sub, n_sub)
    phi0 = np.repeat(pts[:-1], n_sub) + j * length / count
    brk = np.repeat(is_break[1:], n_sub) & (j == count - 1)
    return Schedule(phi0, length / count, brk, omega, wmax, step_factor)


#: Singular values of the transmission error's point matrix kept, relative to the largest.
STE_RANK_TOLERANCE = 1e-14
#: Bases kept (:func:`ste_basis`): they depend on the orders and the step points only, so the
#: cases of a sweep at one speed (errors of other seeds, other faults' amplitudes) share one.
STE_CACHE_SIZE = 8
_STE_BASES: collections.OrderedDict = collections.OrderedDict()


def ste_basis(schedule: Schedule, amplitude, order, teeth: float) -> kn.SteBasis:
    """The transmission error's series over a schedule's points in few terms (:class:`SteBasis`).

    Parameters
    ----------
    schedule : Schedule
        The step grid.
    amplitude, order : ndarray
        The series' amplitudes [m] and orders (mesh harmonics).
    teeth : float
        Pinion teeth z1.

    Returns
    -------
    SteBasis
        B and V of ``W = B V`` (the truncated singular value decomposition of
        ``W[j, p] = exp(i o_j z1 u_p)``, singular values below :data:`STE_RANK_TOLERANCE` of the
        largest dropped), cached by the orders and the points (the last
        :data:`STE_CACHE_SIZE`).
    """
    order = np.ascontiguousarray(order, dtype=float)
    amplitude = np.asarray(amplitude, dtype=float)
    if order.size == 0:
        return kn.NO_STE
    pts = np.append(schedule.phi0, schedule.phi0[-1] + schedule.dphi[-1])
    key = hashlib.sha256(order.tobytes() + pts.tobytes() + np.float64(teeth).tobytes()).digest()
    cache = _STE_BASES
    if key in cache:
        cache.move_to_end(key)
        return cache[key]
    w = np.exp(1j * np.outer(order * float(teeth), pts))
    # W^T = Q R, then the SVD of the small R^T: W = U S (V'^H Q^T)
    qm, rm = np.linalg.qr(w.T)
    u, sv, vh = np.linalg.svd(rm.T)
    rank = max(1, int(np.sum(sv > STE_RANK_TOLERANCE * sv[0])))
    v = vh[:rank] @ qm.T
    basis = kn.SteBasis(
        np.ascontiguousarray(u[:, :rank] * sv[:rank]),
        np.ascontiguousarray(v.real),
        np.ascontiguousarray(v.imag),
    )
    cache[key] = basis
    while len(cache) > STE_CACHE_SIZE:
        cache.popitem(last=False)
    return basis


def _sparse(a: np.ndarray):
    r, c = np.nonzero(a)
    return r.astype(np.int64), c.astype(np.int64), a[r, c].astype(float)


def kernel_args(model: DynamicModel, *, forcing: bool = True, linear: bool = False) -> KernelArgs:
    """The model as the compiled kernels take it.

    Parameters
    ----------
    model : DynamicModel
        The assembled model (a lumped, diagonal mass matrix).
    forcing : bool
        Include the constant forces and the transmission error (False: the homogeneous model,
        for the monodromy matrix).
    linear : bool
        Take the mesh as linear whatever its backlash.
    """
    mesh = model.mesh
    n = model.n
    minv = 1.0 / np.diag(model.mass)
    if np.abs(model.mass - np.diag(np.diag(model.mass))).max() > 0:
        raise ParameterError("mass", "non-diagonal", "a lumped (diagonal) mass matrix")
    kr, kc, kv = _sparse(model.stiffness)
    cr, cc, cv = _sparse(model.damping)
    ste = model.parameters.transmission_error
    if ste is not None and forcing:
        amp, order, phase = ste.arrays()
    else:
        amp, order, phase = np.zeros(0), np.zeros(0), np.zeros(0)
    if model.rigid_mode is not None:
        phir = model.rigid_mode.astype(float)
        ed = np.zeros(n)
        ed[model.drive_dof] = 1.0
        ur = minv * ed / float(phir @ ed)
        rigid = True
    else:
        phir, ur, rigid = np.zeros(n), np.zeros(n), False
    return KernelArgs(
        minv=minv,
        k_rows=kr,
        k_cols=kc,
        k_vals=kv,
        c_rows=cr,
        c_cols=cc,
        c_vals=cv,
        force=np.ascontiguousarray(model.force, dtype=float) if forcing else np.zeros(n),
        mesh_index=np.ascontiguousarray(model.mesh_index, dtype=np.int64),
        rbp=float(mesh.base_radius_pinion),
        rbg=float(mesh.base_radius_gear),
        friction=float(mesh.friction),
        damping=float(mesh.damping),
        backlash=mesh.kernel_backlash(linear),
        mesh=mesh.kernel_args(linear),
        ste_amplitude=amp,
        ste_order=order,
        ste_phase=phase,
        teeth=float(mesh.teeth),
        omega=float(model.omega),
        rigid_mode=phir,
        rigid_drive=ur,
        rigid=rigid,
    )


#: Largest number of distinct mesh periods for which step maps are built.
MAX_MAP_CLASSES = 64
#: Largest memory the step maps of one run may take [bytes] (each worker of a batch holds its
#: own); beyond it (many distinct mesh periods, very low speeds, many DOFs) the direct kernel runs.
MAX_MAP_BYTES = 64 * 2**20
#: Integrate linear models with the precomputed maps of their steps (:class:`StepMaps`) when
#: that is cheaper; False: always the direct kernel (the baseline of
#: ``benchmarks/bench_dynamics.py``).
USE_STEP_MAPS = True
#: Mesh periods of integration that one class of step maps must serve to be worth building
#: (building a class costs about 25 mesh periods of the direct kernel and each mesh period
#: with maps about a fifth of one without).
MAPS_BREAK_EVEN = 40


#: Record a linear model's mesh periods side by side (:func:`~._kernels.kernel_linear_blocked`)
#: rather than one after the other; False: one after the other (:func:`~._kernels.kernel_linear`).
BLOCKED = True
#: Mesh periods a record must take per class of step maps for the side-by-side integration
#: (building a class's period map costs about 20 mesh periods of steps).
BLOCKED_BREAK_EVEN = 40


def step_map_bytes(model: DynamicModel, schedule: Schedule, classes: int) -> int:
    """Memory the step maps of some distinct mesh periods take [bytes].

    Parameters
    ----------
    model : DynamicModel
        The assembled model.
    schedule : Schedule
        Its step grid.
    classes : int
        Number of distinct mesh periods.
    """
    n = model.n
    per_step = 4 * n * n + 2 * n + 2 * (2 * n * n + n)
    ste = model.parameters.transmission_error
    if ste is not None and not np.allclose(ste.orders, np.round(ste.orders), rtol=0, atol=1e-12):
        per_step += 4 * 2 * n + 4 * n  # the error's inputs (rin, ain)
    return 8 * per_step * schedule.steps_per_mesh * classes


#: The step maps (and :func:`period_maps`) of the last classes built, by their digest: a sweep's
#: cases at one operating point share their healthy mesh periods' maps.
CLASS_CACHE_SIZE = 12
_CLASS_MAPS: collections.OrderedDict = collections.OrderedDict()
NO_KEYS = np.zeros((0, 32), np.uint8)
_PERIOD_MAPS: collections.OrderedDict = collections.OrderedDict()
_CACHE_LOCK = threading.Lock()  # simulate_batch's threads share the caches


def _kept(cache: collections.OrderedDict, key: bytes):
    """The value kept under ``key`` (made the most recent), or None."""
    with _CACHE_LOCK:
        value = cache.get(key)
        if value is not None:
            cache.move_to_end(key)
        return value


def _keep(cache: collections.OrderedDict, key: bytes, value) -> None:
    """Keep ``value`` under ``key``, the oldest dropped beyond :data:`CLASS_CACHE_SIZE`."""
    with _CACHE_LOCK:
        cache[key] = value
        while len(cache) > CLASS_CACHE_SIZE:
            cache.popitem(last=False)


#: Fields of :class:`~._kernels.MeshArgs` with a row per occurrence of a pair: a class's maps
#: depend on the rows of the pairs in contact during it only.
_PER_PAIR = ("contact_stiffness", "k_in", "k_out")


def _digest(h, value) -> None:
    """Feed a kernel argument (an array, a number or a tuple of them) into the hash ``h``."""
    if isinstance(value, np.ndarray):
        h.update(f"{value.dtype}{value.shape}".encode())
        h.update(np.ascontiguousarray(value).data)
    elif isinstance(value, tuple):
        for v in value:
            _digest(h, v)
    else:
        h.update(repr(value).encode())


def _class_keys(args: KernelArgs, schedule: Schedule, first, varying: bool) -> np.ndarray:
    """A digest (32 bytes) of what each class's step maps are made from: every kernel argument
    (the mesh's per-pair rows only for the pairs that can be in contact during the class's
    mesh period), the step grid and the class's mesh period when a transmission error is folded
    into the maps (it depends on the absolute angle)."""
    mesh = args.mesh
    common = hashlib.sha256(b"step maps 1")
    _digest(common, tuple(v for k, v in args._asdict().items() if k != "mesh"))
    _digest(common, tuple(v for k, v in mesh._asdict().items() if k not in _PER_PAIR))
    _digest(common, (schedule.phi0, schedule.dphi, schedule.brk, varying))
    nocc = mesh.contact_stiffness.shape[0]
    depth = int(mesh.exit_angle / mesh.mesh_angle) + 2
    folded = np.asarray(args.ste_amplitude).size > 0
    keys = np.empty((len(first), 32), np.uint8)
    for j, mcm in enumerate(first):
        h = common.copy()
        rows = [(int(mcm) - d) % nocc for d in range(depth + 1)]
        for k in _PER_PAIR:
            a = np.asarray(getattr(mesh, k))
            _digest(h, a[rows] if a.ndim and a.shape[0] == nocc else a)
        if folded:
            _digest(h, int(mcm))
        keys[j] = np.frombuffer(h.digest(), np.uint8)
    return keys


def step_maps(
    model: DynamicModel, schedule: Schedule, args: KernelArgs | None = None, classes=None
) -> StepMaps | None:
    """The :class:`StepMaps` of a linear model.

    Parameters
    ----------
    model : DynamicModel
        The assembled model.
    schedule : Schedule
        Its step grid.
    args : KernelArgs, optional
        :func:`kernel_args` of the model, if known.
    classes : (ndarray, ndarray), optional
        :meth:`~gearvib.dynamics.mesh.GearMesh.mesh_period_classes` of the model, if known.

    Returns
    -------
    StepMaps or None
        None for a nonlinear model (with backlash), or when it has more than
        :data:`MAX_MAP_CLASSES` distinct mesh periods or its maps would take more than
        :data:`MAX_MAP_BYTES`.
    """
    if args is None:
        args = kernel_args(model)
    if args.backlash != kn.LINEAR:  # the mesh force is not linear in the state
        return None
    orders = np.asarray(args.ste_order, float)
    varying = bool(orders.size) and not np.allclose(orders, np.round(orders), rtol=0, atol=1e-12)
    series = (args.ste_amplitude, args.ste_order, args.ste_phase)
    if varying:  # an error that varies tooth by tooth: maps without it, and its inputs
        empty = np.zeros(0)
        args = args._replace(ste_amplitude=empty, ste_order=empty, ste_phase=empty)
    cls, first = model.mesh.mesh_period_classes() if classes is None else classes
    if first.size > MAX_MAP_CLASSES or step_map_bytes(model, schedule, first.size) > MAX_MAP_BYTES:
        return None
    n = model.n
    ns = schedule.steps_per_mesh
    g = first.size
    pt = np.empty((g, ns, 2 * n, 2 * n))
    r = np.empty((g, ns, 2 * n))
    at0 = np.empty((g, ns, 2 * n, n))
    c0 = np.empty((g, ns, n))
    ate = np.empty((g, ns, 2 * n, n))
    ce = np.empty((g, ns, n))
    rin = np.zeros((g, ns, 6 if varying else 0, 2 * n))
    ain = np.zeros((g, ns, 4 if varying else 0, n))
    # the middle's and end's derivative matrices of a class's steps, for its inputs
    fmid = np.empty((ns if varying else 0, 2 * n, 2 * n))
    fend = np.empty_like(fmid)
    keys = _class_keys(args, schedule, first, varying) if CLASS_CACHE_SIZE else NO_KEYS
    for j, mcm in enumerate(first):
        kept = _kept(_CLASS_MAPS, keys[j].tobytes()) if CLASS_CACHE_SIZE else None
        if kept is not None:  # the same class of an earlier model (a sweep's repeats)
            for dst, src in zip((pt, r, at0, c0, ate, ce, rin, ain), kept, strict=True):
                dst[j] = src
            continue
        kn.step_maps_kernel(
            args, int(mcm), schedule.phi0, schedule.dphi, schedule.brk,
            pt[j], r[j], at0[j], c0[j], ate[j], ce[j], fmid, fend,
        )  # fmt: skip
        if varying:
            kn.step_inputs_kernel(
                args, int(mcm), schedule.phi0, schedule.dphi, schedule.brk, rin[j], ain[j],
                fmid, fend,
            )  # fmt: skip
            # the middle's (e, e') as the Hermite interpolant of the ends' (ste_middle)
            h = (schedule.dphi / float(args.omega))[:, None]
            r0, d0, rm, dm, rb, db = (rin[j, :, i, :].copy() for i in range(6))
            rin[j, :, 0, :] = r0 + 0.5 * rm - 1.5 * dm / h
            rin[j, :, 1, :] = d0 + 0.125 * h * rm - 0.25 * dm
            rin[j, :, 2, :] = rb + 0.5 * rm + 1.5 * dm / h
            rin[j, :, 3, :] = db - 0.125 * h * rm - 0.25 * dm
        if CLASS_CACHE_SIZE:  # views: the maps are never written once built
            _keep(
                _CLASS_MAPS,
                keys[j].tobytes(),
                tuple(a[j] for a in (pt, r, at0, c0, ate, ce, rin, ain)),
            )
    if varying:
        rin = np.ascontiguousarray(rin[:, :, :4, :])
    if model.rigid_mode is not None:
        phi = model.rigid_mode.astype(float)
        rho = model.mass @ phi
        urho = phi / float(phi @ rho)
    else:
        rho = urho = np.zeros(n)
    if varying:
        amp, order, phase = (np.ascontiguousarray(v, dtype=float) for v in series)
        basis = ste_basis(schedule, amp, order, float(args.teeth))
    else:
        amp = order = phase = np.zeros(0)
        basis = kn.NO_STE
    return StepMaps(
        cls, pt, r, at0, c0, ate, ce, rho, urho, rin, ain, amp, order, phase,
        float(args.teeth), float(args.omega), basis.b, basis.vr, basis.vi, keys,
    )  # fmt: skip


def maps_for(
    model: DynamicModel, schedule: Schedule, args: KernelArgs, n_periods: int
) -> StepMaps | None:
    """The step maps for a run of some mesh periods, when the model is linear and they pay off.

    Parameters
    ----------
    model : DynamicModel
        The assembled model.
    schedule : Schedule
        Its step grid.
    args : KernelArgs
        :func:`kernel_args` of the model.
    n_periods : int
        Mesh periods the run integrates.
    """
    if not USE_STEP_MAPS or args.backlash != kn.LINEAR:
        return None
    classes = model.mesh.mesh_period_classes()
    if n_periods < MAPS_BREAK_EVEN * classes[1].size:
        return None
    return step_maps(model, schedule, args, classes=classes)


def period_maps(maps: StepMaps, schedule: Schedule) -> np.ndarray:
    """Each class's mesh period of the step maps as one affine map, for
    :func:`run_kernel`'s ``blocks`` (:func:`~._kernels.period_maps`).

    Parameters
    ----------
    maps : StepMaps
        :func:`step_maps` of a model.
    schedule : Schedule
        Its step grid.

    Returns
    -------
    ndarray (classes, 2 n, 2 n + 1 + 4 r)
        The map of [x0; 1; c] to the state at the period's end, ``c`` the period's
        transmission-error coefficients (r the rank of its :class:`~._kernels.SteBasis`; none
        when the error is folded into the maps).
    """
    basis = hashlib.sha256(
        maps.ste_vr.tobytes() + maps.ste_vi.tobytes() + np.float64(maps.omega).tobytes()
    ).digest()
    keys = [k.tobytes() + basis for k in maps.keys]
    if len(keys) != maps.classes or not CLASS_CACHE_SIZE:  # maps without digests
        keys = [None] * maps.classes
    kept = [None if k is None else _kept(_PERIOD_MAPS, k) for k in keys]
    need = np.array([v is None for v in kept], dtype=bool)
    z = kn.period_maps(maps, schedule.phi0, schedule.dphi, float(maps.omega), need)
    for g, key in enumerate(keys):
        if kept[g] is not None:
            z[g] = kept[g]
        elif key is not None:
            _keep(_PERIOD_MAPS, key, z[g].copy())
    return z


class PeriodStore(NamedTuple):
    """The steps of a motion that repeats, for :func:`run_kernel` with step maps
    (:func:`period_store`).

    Parameters
    ----------
    x : ndarray (period * steps + 1, 2 n)
        The state at each step's start, and the last step's end.
    a : ndarray (period * steps, 2, n)
        The accelerations at each step's start and end.
    mc0 : int
        The first mesh period stored.
    period : int
        Mesh periods after which the motion repeats (0: none).
    """

    x: np.ndarray
    a: np.ndarray
    mc0: int
    period: int


NO_STORE = PeriodStore(np.zeros((1, 1)), np.zeros((1, 2, 1)), 0, 0)


def period_store(model: DynamicModel, schedule: Schedule, mc0: int, period: int) -> PeriodStore:
    """An empty :class:`PeriodStore` for ``period`` mesh periods from mesh period ``mc0``.

    Parameters
    ----------
    model : DynamicModel
        The assembled model.
    schedule : Schedule
        Its step grid.
    mc0 : int
        The first mesh period stored.
    period : int
        Mesh periods after which the motion repeats.
    """
    rows = period * schedule.steps_per_mesh
    n = model.n
    return PeriodStore(np.empty((rows + 1, 2 * n)), np.empty((rows, 2, n)), int(mc0), int(period))


def period_store_bytes(model: DynamicModel, schedule: Schedule, period: int) -> int:
    """Memory a :class:`PeriodStore` of ``period`` mesh periods takes [bytes].

    Parameters
    ----------
    model : DynamicModel
        The assembled model.
    schedule : Schedule
        Its step grid.
    period : int
        Mesh periods stored.
    """
    return 8 * 4 * model.n * (period * schedule.steps_per_mesh + 1)


def run_kernel(
    model: DynamicModel,
    schedule: Schedule,
    x: np.ndarray,
    mc0: int,
    n_mesh: int,
    *,
    args: KernelArgs | None = None,
    maps: StepMaps | None = None,
    out: np.ndarray | None = None,
    t_out0: float = 0.0,
    dt_out: float = 1.0,
    out_idx: int = 0,
    out_stop: int = 0,
    drive: kn.DriveArgs = kn.STEADY,
    store: PeriodStore | None = None,
    blocks: np.ndarray | None = None,
) -> tuple[int, float]:
    """Integrate some mesh periods; ``x`` is updated in place.

    Parameters
    ----------
    model : DynamicModel
        The assembled model.
    schedule : Schedule
        Its step grid.
    x : ndarray (2 n,)
        State [q, q'] at the start, overwritten with the state at the end.
    mc0 : int
        Mesh period to start from (counted from the start of the stiffness period).
    n_mesh : int
        Mesh periods to integrate.
    args : KernelArgs, optional
        :func:`kernel_args` of the model (default: with forcing, as the model is).
    maps : StepMaps, optional
        :func:`step_maps` of the same model, schedule and ``args``: the linear kernel takes the
        steps.
    out : ndarray (rows, 2 n or 3 n), optional
        Dense output, [q, q'] or [q, q', q''] a row.
    t_out0, dt_out : float
        Time of output row 0 and the output spacing [s].
    out_idx, out_stop : int
        First row to write and the row to stop before.
    drive : DriveArgs, optional
        A speed and load that vary (:meth:`gearvib.dynamics.operating.Clock.kernel_args`; the
        direct kernel then takes the steps, whatever ``maps``); default constant.
    store : PeriodStore, optional
        With ``maps``: the motion repeats after ``store.period`` mesh periods from
        ``store.mc0``; those are integrated and kept, the later ones take their steps from them
        (:func:`period_store`).
    blocks : ndarray, optional
        With ``maps`` and without ``store``: :func:`period_maps` of them; the mesh periods are
        then integrated side by side (:func:`~._kernels.kernel_linear_blocked`), the same steps
        to rounding.

    Returns
    -------
    out_idx : int
        The next output row.
    t_end : float
        Time at the end [s].

    Raises
    ------
    IntegrationError
        On a non-finite or runaway state.
    """
    if args is None:
        args = kernel_args(model)
    n = model.n
    if out is None:
        out = np.zeros((1, 3 * n))
        out_stop = 0
    blocked = maps is not None and drive.omega.size == 0 and blocks is not None and store is None
    if out.ndim != 2 or out.shape[1] not in ((n, 2 * n, 3 * n) if blocked else (2 * n, 3 * n)):
        # the kernels write whole rows unchecked: [q] alone only side by side
        raise GearvibError(f"internal: an output buffer of {out.shape} for {model.n} DOFs")
    status = 1
    if blocked:
        status, idx, t = kn.kernel_linear_blocked(
            maps, blocks, x, int(mc0), int(n_mesh), schedule.phi0, schedule.dphi, schedule.brk,
            model.omega, model.mesh.mesh_angle, float(t_out0), float(dt_out), out,
            int(out_idx), int(out_stop), 1.0,
        )  # fmt: skip
        if status == 0:
            out_idx = idx
        else:  # it checks the mesh periods' ends only and leaves x as it was: the steps one
            # after the other find where the state diverged (writing no output)
            out, out_idx, out_stop = np.zeros((1, 3 * model.n)), 0, 0
    if status == 0:
        pass
    elif maps is not None and drive.omega.size == 0:
        st = NO_STORE if store is None else store
        status, out_idx, t = kn.kernel_linear(
            maps, x, int(mc0), int(n_mesh), schedule.phi0, schedule.dphi, schedule.brk,
            model.omega, model.mesh.mesh_angle, float(t_out0), float(dt_out), out,
            int(out_idx), int(out_stop), 1.0, st.x, st.a, int(st.mc0), int(st.period),
        )  # fmt: skip
    else:
        basis = ste_basis(schedule, args.ste_amplitude, args.ste_order, args.teeth)
        status, out_idx, t = kn.kernel(
            args, x, int(mc0), int(n_mesh), schedule.phi0, schedule.dphi, schedule.brk,
            float(t_out0), float(dt_out), out, int(out_idx), int(out_stop), 1.0, 1.0, drive,
            basis,
        )  # fmt: skip
    if status != 0:
        wh = schedule.omega_max * schedule.max_step
        raise IntegrationError(
            f"the integration diverged (non-finite or runaway state) at t = {t:.6g} s of the "
            f"integration: omega_max h = {wh:.3g} (RK4 is stable below 2.8); likely causes: a "
            "step override too large, a negative or extreme stiffness or damping, or gears "
            "flying apart after contact loss (one-sided contact: give a finite backlash so that "
            "the back flanks catch them, or lower the torque)"
        )
    return out_idx, t
