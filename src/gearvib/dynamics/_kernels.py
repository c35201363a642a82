r"""Every compiled (numba) function of the dynamics, apart from the Python that drives them.

The model's arrays travel to the kernels as one :class:`KernelArgs` named tuple (numba compiles
and caches it), built by :func:`gearvib.dynamics.integrate.kernel_args`.

========================== ===============================================================
function                   what it computes
========================== ===============================================================
:func:`mesh_eval`          k_m and the friction weights at an offset of a mesh period
:func:`ste`                the static transmission error and its rate
:func:`contact_force`      the contact law: the mesh force from the deflection (one place)
:func:`accel`              the equations of motion: accelerations from the state
:func:`derivative`         the same as a right-hand side, for an adaptive solver
:func:`kernel`             RK4 over mesh periods with dense output (every model)
:func:`step_maps_kernel`   the affine maps of the RK4 steps of the linear model
:func:`kernel_linear`      RK4 with those maps: a matrix-vector product a step
:func:`mesh_period_matrix` their product over a mesh period (the periodic start's monodromy)
:func:`triangle_averages`, :func:`halfband`, :func:`symmetric_fir`
                           the anti-aliased recording's filter loops
========================== ===============================================================

Performance notes, measured (``benchmarks/bench_revision.py``): numba's reference counting makes
some seemingly free refactorings cost several times the step. Arrays taken out of a tuple inside
a branch, a nested tuple (``a.mesh``) taken out at every call, and arrays passed on to an
inlined helper (the RK4 stages, the dense output) each doubled to quadrupled the direct
kernel's time, so the kernels take such arrays out once, at their top, and keep the RK4 step
and the dense output written out in their bodies; the direct kernel writes the equations of
motion out once, in a loop over the RK4 stages, instead of calling :func:`accel` for each (848
to 547 ns a step for the reference pair, ``benchmarks/bench_realism.py``'s direct row).

The equations, signs and friction model are documented in :mod:`gearvib.dynamics.model`, the
step grid in :mod:`gearvib.dynamics.integrate` and the recording in
:mod:`gearvib.dynamics.recording`.
"""

from __future__ import annotations

import math
import tempfile
import warnings
from typing import NamedTuple

import numba as nb
import numpy as np

__all__ = [
    "MeshArgs",
    "KernelArgs",
    "StepMaps",
    "DriveArgs",
    "STEADY",
    "SteBasis",
    "NO_STE",
    "ste_coefficients",
    "ste_point",
    "ste_middle",
    "ste_series_many",
    "ste_series_uniform",
    "angle_time",
    "time_angle",
    "mesh_eval",
    "mesh_eval_many",
    "mesh_ext",
    "ext_force",
    "relief_gap",
    "has_relief",
    "NO_EXT",
    "accel_x",
    "ste",
    "contact_force",
    "contact_force_many",
    "contact_force_ext_many",
    "accel",
    "derivative",
    "kernel",
    "step_maps_kernel",
    "step_inputs_kernel",
    "ste_series",
    "kernel_linear",
    "mesh_period_matrix",
    "triangle_averages",
    "symmetric_fir",
    "halfband",
]


def _probe() -> int:  # pragma: no cover - compiled only to find where the cache can go
    return 0


def _ensure_cache_location() -> str | None:
    """Find where numba can cache the kernels; when neither the folder beside this file nor the
    user's cache folder can be written (a read-only install in a container or a service), cache
    them in a temporary folder for this process, with a note, instead of failing to import.
    Returns that folder, or None when numba's own places serve."""
    try:
        nb.njit(cache=True)(_probe)
        return None
    except RuntimeError as exc:
        if "no locator available" not in str(exc):
            raise
    folder = tempfile.mkdtemp(prefix="gearvib-numba-")
    nb.config.CACHE_DIR = folder
    warnings.warn(
        "numba can write its cache neither beside gearvib nor in the user's cache folder: the "
        f"compiled kernels are cached in {folder} for this process only (set NUMBA_CACHE_DIR "
        "to a writable folder to keep them)",
        RuntimeWarning,
        stacklevel=2,
    )
    return folder


#: Where the kernels are cached when numba's own places cannot be written (else None).
CACHE_FALLBACK = _ensure_cache_location()

#: ``KernelArgs.backlash`` of the linear mesh (no contact loss).
LINEAR = -1.0
#: ``KernelArgs.backlash`` standing for an infinite backlash (no back flank within reach).
NO_BACK_FLANK = 1e300


class MeshArgs(NamedTuple):
    """The mesh as the kernels take it: each pair's stiffness over its contact interval and the
    geometry of the path of contact (SI units; :meth:`gearvib.dynamics.mesh.GearMesh.kernel_args`).

    Attributes
    ----------
    contact_stiffness : ndarray
        Stiffness [N/m] of each occurrence of a pair over its contact interval, on the table nodes.
    last_node : int
        Index of the last node of a contact interval.
    delta : float
        Node spacing [rad].
    exit_angle : float
        Pinion angle from a pair's entry to its exit [rad].
    mesh_angle : float
        Pinion angle of one mesh period [rad].
    s_start, s_pitch : float
        Distance along the line of action from T1 to the contact's start and to the pitch
        point [m].
    rbp : float
        Pinion base radius [m].
    line_length : float
        Length of the line of action between the base-circle tangency points [m].
    ext_angle : float
        How far beyond each end of its window a pair may touch, as pinion angle [rad] (0: the
        nominal windows only; :func:`mesh_ext`).
    gap_in, gap_out : ndarray
        The corner contact's gap [m] before the entry and after the exit, at local angles 0,
        delta, ... beyond the window's end (:func:`gearvib.stiffness.lte.corner_gap`).
    k_in, k_out : ndarray
        Each occurrence's stiffness at the start and the end of its window [N/m] (that of its
        corner contacts).
    relief : ndarray (8,)
        The tip reliefs along the line of action (:func:`relief_gap`): the pinion's amount [m],
        start and tip positions [m] and exponent, then the gear's (zeros: no relief).
    """

    contact_stiffness: np.ndarray
    last_node: int
    delta: float
    exit_angle: float
    mesh_angle: float
    s_start: float
    s_pitch: float
    rbp: float
    line_length: float
    ext_angle: float
    gap_in: np.ndarray
    gap_out: np.ndarray
    k_in: np.ndarray
    k_out: np.ndarray
    relief: np.ndarray


class KernelArgs(NamedTuple):
    """The model as the kernels take it (SI units; :func:`~.integrate.kernel_args`).

    Attributes
    ----------
    minv : ndarray
        Inverse of the diagonal mass matrix [1/kg, 1/(kg m^2)].
    k_rows, k_cols, k_vals : ndarray
        The constant stiffness K as (row, column, value) triples [N/m].
    c_rows, c_cols, c_vals : ndarray
        The constant damping C as (row, column, value) triples [N s/m].
    force : ndarray
        Constant generalised forces [N, N m].
    mesh_index : ndarray
        Indices of x_p, y_p, theta_p, x_g, y_g, theta_g among the DOFs.
    rbp, rbg : float
        Base radii of the pinion and the gear [m].
    friction : float
        Friction coefficient.
    damping : float
        Mesh damping c_m [N s/m].
    backlash : float
        Backlash [m], :data:`LINEAR` or :data:`NO_BACK_FLANK`.
    mesh : MeshArgs
        The mesh's contact intervals and geometry.
    ste_amplitude, ste_order, ste_phase : ndarray
        Static transmission error: amplitudes [m], mesh-harmonic orders, phases [rad].
    teeth : float
        Pinion teeth z1.
    omega : float
        Pinion speed [rad/s].
    rigid_mode : ndarray
        Rigid-body mode phi_r.
    rigid_drive : ndarray
        The drive's unit response, ``minv e_d / (phi_r . e_d)``.
    rigid : bool
        Whether the model has a rigid-body mode held by the drive.
    """

    minv: np.ndarray
    k_rows: np.ndarray
    k_cols: np.ndarray
    k_vals: np.ndarray
    c_rows: np.ndarray
    c_cols: np.ndarray
    c_vals: np.ndarray
    force: np.ndarray
    mesh_index: np.ndarray
    rbp: float
    rbg: float
    friction: float
    damping: float
    backlash: float
    mesh: MeshArgs
    ste_amplitude: np.ndarray
    ste_order: np.ndarray
    ste_phase: np.ndarray
    teeth: float
    omega: float
    rigid_mode: np.ndarray
    rigid_drive: np.ndarray
    rigid: bool


class StepMaps(NamedTuple):
    """The affine maps of every RK4 step of each distinct mesh period of a linear model.

    A mesh period's steps depend only on the rows of the stiffness table of the pairs in
    contact during it; mesh periods with the same rows (all of them for a healthy pair; all but
    the few that a fault's tooth takes part in otherwise) share one set of maps. Integrating
    with the maps takes one (2n x 2n) matrix-vector product a step instead of four evaluations
    of the equations of motion, and gives the same steps (:func:`step_maps_kernel`). Built by
    :func:`gearvib.dynamics.integrate.step_maps`.

    Attributes
    ----------
    cls : ndarray
        Class of each mesh period of the stiffness period.
    pt : ndarray
        Per class and step: P^T (x' = P x + r).
    r : ndarray
        Per class and step: r.
    at0 : ndarray
        Per class and step: the map of the state to the acceleration at the step's start.
    c0 : ndarray
        Per class and step: that acceleration's constant part.
    ate : ndarray
        Per class and step: the map of the new state to the acceleration at the step's end.
    ce : ndarray
        Per class and step: that acceleration's constant part.
    rho : ndarray
        The rigid-body coordinate is rho . q (zeros without a rigid mode).
    urho : ndarray
        The rigid mode, scaled so that rho . urho = 1 (zeros without one).
    rin : ndarray
        Per class and step, for a transmission error that varies from one mesh period to the
        next (fractional orders; else empty): what e and e' at the step's start and end add to
        r, ``r += sum_j rin[j] * (e0, e0', eb, eb')[j]`` (the middle's, the cubic Hermite
        interpolant of the ends, folded in: :func:`ste_middle`); the maps themselves are then
        built without it.
    ain : ndarray
        Per class and step: what (e0, e0') add to the start's acceleration and (eb, eb') to
        the end's (empty when ``rin`` is).
    ste_amplitude, ste_order, ste_phase : ndarray
        That transmission error's series (empty when it is folded into the maps).
    teeth, omega : float
        Pinion teeth and speed [rad/s], for the series.
    ste_b, ste_vr, ste_vi : ndarray
        The series over the steps' points in few terms (:class:`SteBasis`), evaluated at each
        mesh period's absolute angle: it need not repeat over the stiffness period.
    keys : ndarray of uint8 (classes, 32)
        A digest of what each class's maps are made from (the model, the step grid and the
        stiffness rows of its pairs): equal digests, equal maps
        (:func:`gearvib.dynamics.integrate.step_maps` keeps recent ones).
    """

    cls: np.ndarray
    pt: np.ndarray
    r: np.ndarray
    at0: np.ndarray
    c0: np.ndarray
    ate: np.ndarray
    ce: np.ndarray
    rho: np.ndarray
    urho: np.ndarray
    rin: np.ndarray
    ain: np.ndarray
    ste_amplitude: np.ndarray
    ste_order: np.ndarray
    ste_phase: np.ndarray
    teeth: float
    omega: float
    ste_b: np.ndarray
    ste_vr: np.ndarray
    ste_vi: np.ndarray
    keys: np.ndarray = np.zeros((0, 32), np.uint8)

    @property
    def classes(self) -> int:
        """Number of distinct mesh periods."""
        return int(self.pt.shape[0])

    @property
    def nbytes(self) -> int:
        """Memory of the maps [bytes]."""
        return sum(a.nbytes for a in (self.pt, self.r, self.at0, self.c0, self.ate, self.ce))


class DriveArgs(NamedTuple):
    """A speed and a load that vary, as the direct kernel takes them (:mod:`.operating`).

    Over each mesh period the pinion speed is taken linear in the pinion angle between its
    values at the period's ends, so the time of any angle is exact in closed form
    (:func:`angle_time`); the nominal angular acceleration adds the inertia forces of the
    nominal rotation, and the torque change adds its load. Empty ``omega``: constant speed and
    load (:data:`STEADY`).

    Attributes
    ----------
    omega : ndarray
        Pinion speed [rad/s] at the start of mesh periods ``mc_ref, mc_ref + 1, ...``.
    time : ndarray
        Time of the integration at those starts [s].
    torque : ndarray
        Change of the pinion torque from the model's [N m] at those starts.
    mc_ref : int
        Mesh period of ``omega[0]``.
    f_alpha : ndarray
        Generalised force per unit nominal angular acceleration of the pinion [N s^2, N m s^2].
    f_torque : ndarray
        Generalised force per N m of pinion torque [1/m, -].
    """

    omega: np.ndarray
    time: np.ndarray
    torque: np.ndarray
    mc_ref: int
    f_alpha: np.ndarray
    f_torque: np.ndarray


#: Constant speed and load: the model's own.
STEADY = DriveArgs(np.zeros(0), np.zeros(0), np.zeros(0), 0, np.zeros(0), np.zeros(0))


class SteBasis(NamedTuple):
    """The transmission error's series over the points of a mesh period's steps, in few terms.

    Over one mesh period the series ``sum_j a_j cos(o_j z1 phi + p_j)`` is the real part of
    ``c . W`` with ``c_j = a_j exp(i (o_j z1 phi_mc + p_j))`` fixed by the period's start angle
    ``phi_mc`` and ``W[j, p] = exp(i o_j z1 u_p)`` over the local angles ``u_p`` of the steps'
    starts and the period's end. W's rows are band-limited functions over one mesh period, so W
    has a low numerical rank: ``W = B V`` with few columns of B (17 for the 60 terms of grade-6
    gears, to 1e-14 of its norm; :func:`gearvib.dynamics.integrate.ste_basis`). A mesh period
    then costs ``2 n_terms r`` complex products for its coefficients ``c . B`` and each point
    ``r``, where the series took ``n_terms`` at every point. A step's middle is the cubic
    Hermite interpolant of e and e' at its ends (:func:`ste_middle`): for grade-6 gears' series
    on the default grid (7 mesh harmonics, 320 steps a mesh period) within 1e-6 of the highest
    harmonic's amplitude, far below the RK4 step's own error.

    Attributes
    ----------
    b : ndarray of complex (n_terms, r)
        B.
    vr, vi : ndarray (r, steps + 1)
        The real and imaginary parts of V; point ``i`` is step i's start, ``steps`` the
        period's end.
    """

    b: np.ndarray
    vr: np.ndarray
    vi: np.ndarray


#: No transmission error.
NO_STE = SteBasis(np.zeros((0, 0), np.complex128), np.zeros((0, 1)), np.zeros((0, 1)))


@nb.njit(cache=True, nogil=True, inline="always")
def ste_coefficients(amp, order, phase, z1, bmat, phi, br, bi, dr, di):
    """The mesh period's coefficients of :class:`SteBasis` at its start angle ``phi`` [rad]:
    ``c . B`` into (br, bi), and those of de/dphi into (dr, di)."""
    r = br.size
    for k in range(r):
        br[k] = 0.0
        bi[k] = 0.0
        dr[k] = 0.0
        di[k] = 0.0
    for j in range(amp.size):
        w = order[j] * z1
        arg = w * phi + phase[j]
        cr = amp[j] * math.cos(arg)
        ci = amp[j] * math.sin(arg)
        for k in range(r):
            bk = bmat[j, k]
            pr = cr * bk.real - ci * bk.imag
            pi = cr * bk.imag + ci * bk.real
            br[k] += pr
            bi[k] += pi
            dr[k] -= w * pi  # i w (pr + i pi)
            di[k] += w * pr


@nb.njit(cache=True, nogil=True, inline="always")
def ste_point(vr, vi, p, br, bi, dr, di):
    """e [m] and de/dphi [m/rad] at point ``p`` of the mesh period from its coefficients."""
    e = 0.0
    ep = 0.0
    for k in range(br.size):
        a = vr[k, p]
        b = vi[k, p]
        e += br[k] * a - bi[k] * b
        ep += dr[k] * a - di[k] * b
    return e, ep


@nb.njit(cache=True, nogil=True, inline="always")
def ste_middle(e0, d0, eb, db, h):
    """e [m] and e' [m/s] at the middle of a step of ``h`` [s] from their values at its ends:
    the cubic Hermite interpolant."""
    em = 0.5 * (e0 + eb) + 0.125 * h * (d0 - db)
    dm = 1.5 * (eb - e0) / h - 0.25 * (d0 + db)
    return em, dm


@nb.njit(cache=True, nogil=True, fastmath=True)
def ste_series_uniform(amp, order, phase, z1, phi0, dphi, n):
    """:func:`ste_series_many` at the uniform angles ``phi0 + i dphi`` (i < n): each term
    carried as a phasor rotated by ``exp(i w dphi)`` from sample to sample (all terms at once,
    a sample at a time; the sums over the terms reordered, ``fastmath``), re-started exactly
    every 512 samples."""
    e = np.zeros(n)
    ep = np.zeros(n)
    block = 512
    nt = amp.size
    w = order * z1
    rr = np.cos(w * dphi)
    ri = np.sin(w * dphi)
    aw = amp * w
    zr = np.zeros(nt)
    zi = np.zeros(nt)
    for i in range(n):
        if i % block == 0:
            for j in range(nt):
                arg = w[j] * (phi0 + i * dphi) + phase[j]
                zr[j] = math.cos(arg)
                zi[j] = math.sin(arg)
        s = 0.0
        d = 0.0
        for j in range(nt):
            a = zr[j]
            b = zi[j]
            s += amp[j] * a
            d -= aw[j] * b
            zr[j] = a * rr[j] - b * ri[j]
            zi[j] = a * ri[j] + b * rr[j]
        e[i] = s
        ep[i] = d
    return e, ep


@nb.njit(cache=True, nogil=True)
def ste_series_many(amp, order, phase, z1, phi):
    """The series ``sum amp cos(order z1 phi + phase)`` [m] and its angle derivative [m/rad]
    at many angles ``phi`` [rad] (the response's samples)."""
    n = phi.size
    e = np.zeros(n)
    ep = np.zeros(n)
    for i in range(n):
        x = phi[i]
        s = 0.0
        d = 0.0
        for j in range(amp.size):
            w = order[j] * z1
            arg = w * x + phase[j]
            s += amp[j] * math.cos(arg)
            d -= amp[j] * w * math.sin(arg)
        e[i] = s
        ep[i] = d
    return e, ep


@nb.njit(cache=True, nogil=True, inline="always")
def angle_time(w0, slope, phi):
    """Time [s] to turn ``phi`` [rad] from speed ``w0`` [rad/s] when the speed grows by
    ``slope`` [1/s] per radian: ``log(1 + slope phi / w0) / slope``."""
    if slope == 0.0:
        return phi / w0
    return math.log1p(slope * phi / w0) / slope


@nb.njit(cache=True, nogil=True, inline="always")
def time_angle(w0, slope, tau):
    """The angle [rad] turned in ``tau`` [s] (the inverse of :func:`angle_time`)."""
    if slope == 0.0:
        return w0 * tau
    return w0 * math.expm1(slope * tau) / slope


#: A relief's gap below which its pair counts as unrelieved [m] (the same test in
#: :func:`mesh_eval` and :func:`mesh_ext`, whose angles differ by rounding).
RELIEF_TOL = 1e-13


@nb.njit(cache=True, nogil=True, inline="always")
def _node_stiffness(w, n, x, m_last):
    """Tooth pair ``n``'s stiffness at ``x`` node spacings into its window (linear)."""
    m = int(x)
    if m >= m_last:
        m = m_last - 1
    return w[n, m] + (x - m) * (w[n, m + 1] - w[n, m])


@nb.njit(cache=True, nogil=True, inline="always")
def relief_gap(r, s):
    """The gap [m] the tip reliefs ``r`` (:class:`MeshArgs`) open at line-of-action position
    ``s`` [m]: ``C (u)^p`` with ``u`` the fraction of the way from the relief's start to the
    tip, for the pinion (tip at the path's end) and the gear (tip at its start)."""
    gap = 0.0
    if r[0] > 0.0 and s > r[1]:
        gap += r[0] * ((s - r[1]) / (r[2] - r[1])) ** r[3]
    if r[4] > 0.0 and s < r[5]:
        gap += r[4] * ((r[5] - s) / (r[5] - r[6])) ** r[7]
    return gap


@nb.njit(cache=True, nogil=True, inline="always")
def has_relief(g):
    """Whether mesh ``g`` carries a tip relief on either gear."""
    return g.relief[0] > 0.0 or g.relief[4] > 0.0


@nb.njit(cache=True, nogil=True, inline="always")
def mesh_eval(g, mcm, phi, side):
    """k_m and the friction weights of mesh ``g`` (:class:`MeshArgs`) at offset ``phi`` [rad] of
    mesh period ``mcm`` (``side``
    -1 the left limit at a jump, +1 the right, 0 neither): ``(k, A, B_p, B_g)``.

    The pairs in contact in a mesh period are those that entered ``d`` mesh periods before it,
    ``d * mesh_angle <= local angle < exit_angle``. Pairs that a tip relief opens (a gap > 0)
    are left out: they carry load only once the deflection closes their gap, and
    :func:`mesh_ext` gives them; the friction weights are those of the other pairs."""
    w = g.contact_stiffness
    nocc = w.shape[0]
    m_last = g.last_node
    delta = g.delta
    mesh = g.mesh_angle
    exit_angle = g.exit_angle
    eps = 1e-9 * delta * side
    relieved = has_relief(g)
    k = 0.0
    fa = 0.0
    bp = 0.0
    bg = 0.0
    dmax = int(exit_angle / mesh) + 1
    for d in range(dmax + 1):
        local = d * mesh + phi + eps
        if local < 0.0 or local >= exit_angle:
            continue
        n = (mcm - d) % nocc
        s = g.s_start + g.rbp * local
        if relieved and relief_gap(g.relief, s) > RELIEF_TOL:
            continue  # a relieved pair carries load once closed (:func:`mesh_ext`)
        kj = _node_stiffness(w, n, local / delta, m_last)
        sg = 1.0 if s > g.s_pitch else -1.0
        k += kj
        fa += kj * sg
        bp += kj * sg * s
        bg += kj * sg * (g.line_length - s)
    if k > 0.0:
        fa /= k
        bp /= k
        bg /= k
    return k, fa, bp, bg


@nb.njit(cache=True, nogil=True)
def mesh_eval_many(g, mcm, phi, side):
    """:func:`mesh_eval` at many points: rows ``(k, A, B_p, B_g)``."""
    n = mcm.size
    out = np.empty((n, 4))
    for i in range(n):
        k, fa, bp, bg = mesh_eval(g, mcm[i], phi[i], side)
        out[i, 0] = k
        out[i, 1] = fa
        out[i, 2] = bp
        out[i, 3] = bg
    return out


@nb.njit(cache=True, nogil=True, inline="always")
def _gap_at(table, delta, x):
    """The corner gap [m] ``x`` [rad] beyond a window's end, from its table."""
    u = x / delta
    m = int(u)
    if m >= table.size - 1:
        m = table.size - 2
    fr = u - m
    return table[m] + fr * (table[m + 1] - table[m])


@nb.njit(cache=True, nogil=True, inline="always")
def mesh_ext(g, mcm, phi):
    """The pairs whose contact is a gap to close, at offset ``phi`` of mesh period ``mcm``, each
    as its stiffness [N/m] and its gap [m]: the next pair to enter (before its entry, at the
    gear's tip corner), the last to have left (after its exit, at the pinion's), and the pairs
    in their windows that a tip relief opens, the one nearer the entry and the one nearer the
    exit: ``(k_in, g_in, k_out, g_out, k_a, g_a, k_b, g_b)``, zeros where there is none
    (beyond ``ext_angle``, or without relief)."""
    ext = g.ext_angle
    k1 = 0.0
    g1 = 0.0
    k2 = 0.0
    g2 = 0.0
    k3 = 0.0
    g3 = 0.0
    k4 = 0.0
    g4 = 0.0
    nocc = g.contact_stiffness.shape[0]
    mesh = g.mesh_angle
    delta = g.delta
    if ext > 0.0:
        before = mesh - phi  # the next pair enters at the mesh period's end
        if before < ext:
            k1 = g.k_in[(mcm + 1) % nocc]
            g1 = _gap_at(g.gap_in, delta, before)
        d = int((g.exit_angle - phi) / mesh)
        if d * mesh + phi < g.exit_angle:
            d += 1
        after = d * mesh + phi - g.exit_angle
        if after < ext:
            k2 = g.k_out[(mcm - d) % nocc]
            g2 = _gap_at(g.gap_out, delta, after)
    if has_relief(g):
        w = g.contact_stiffness
        m_last = g.last_node
        dmax = int(g.exit_angle / mesh) + 1
        for d in range(dmax + 1):
            local = d * mesh + phi
            if local < 0.0 or local >= g.exit_angle:
                continue
            s = g.s_start + g.rbp * local
            gap = relief_gap(g.relief, s)
            if gap <= RELIEF_TOL:
                continue
            kj = _node_stiffness(w, (mcm - d) % nocc, local / delta, m_last)
            if s < g.s_pitch:
                k3 = kj
                g3 = gap
            else:
                k4 = kj
                g4 = gap
    return k1, g1, k2, g2, k3, g3, k4, g4


@nb.njit(cache=True, nogil=True, inline="always")
def ext_force(fp, fr, x, d, dd, cm):
    """The mesh force with the pairs of :func:`mesh_ext` added: each carries ``k (d - gap)``
    once closed; the damping acts when only they are in contact."""
    k1, g1, k2, g2, k3, g3, k4, g4 = x
    extra = 0.0
    if k1 > 0.0 and d > g1:
        extra += k1 * (d - g1)
    if k2 > 0.0 and d > g2:
        extra += k2 * (d - g2)
    if k3 > 0.0 and d > g3:
        extra += k3 * (d - g3)
    if k4 > 0.0 and d > g4:
        extra += k4 * (d - g4)
    if extra <= 0.0:
        return fp, fr
    if fp == 0.0:
        fp = extra + cm * dd
        if fp < 0.0:
            fp = 0.0
    else:
        fp += extra
    return fp, fp


#: No pair outside its window (the nominal windows).
NO_EXT = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0)


@nb.njit(cache=True, nogil=True, inline="always")
def ste(a, phi):
    """Static transmission error e [m] and its rate e' [m/s] at pinion angle ``phi`` [rad] from
    the start of the stiffness period (terms of fractional order vary from one mesh period to
    the next; the step maps, which fold e into each class of mesh periods, are not used then)."""
    return ste_series(a.ste_amplitude, a.ste_order, a.ste_phase, a.teeth, a.omega, phi)


@nb.njit(cache=True, nogil=True, inline="always")
def ste_series(amp, order, phase, z1, omega, phi):
    """The series ``sum amp cos(order z1 phi + phase)`` [m] and its rate [m/s] at ``phi``."""
    e = 0.0
    ed = 0.0
    for j in range(amp.size):
        arg = order[j] * z1 * phi + phase[j]
        e += amp[j] * math.cos(arg)
        ed -= amp[j] * order[j] * z1 * omega * math.sin(arg)
    return e, ed


@nb.njit(cache=True, nogil=True, inline="always")
def contact_force(k, d, dd, cm, backlash):
    """The contact law: mesh force F_p [N] and the normal load that carries friction.

    ``d`` [m] is the mesh deflection less the transmission error, ``dd`` [m/s] its rate.
    Linear (``backlash`` :data:`LINEAR`): ``k d + c_m d'``. Otherwise a contact pushes and never
    pulls (the damping term must not hold separating teeth), no force where no pair is in
    contact (k = 0: a missing or broken tooth), and the back flanks meet at ``d = -backlash``.
    """
    if backlash < 0.0:
        fp = k * d + cm * dd
        return fp, fp
    if k <= 0.0:
        return 0.0, 0.0
    if d > 0.0:
        fp = k * d + cm * dd
        if fp < 0.0:
            fp = 0.0
        return fp, fp
    if d < -backlash:
        fp = k * (d + backlash) + cm * dd
        if fp > 0.0:
            fp = 0.0
        return fp, 0.0
    return 0.0, 0.0


@nb.njit(cache=True, nogil=True)
def contact_force_ext_many(g, mcm, phi, k, d, dd, cm, backlash):
    """:func:`contact_force` with the pairs beyond their windows (:func:`mesh_ext`) at offsets
    ``phi`` of mesh periods ``mcm``: the mesh force F_p [N]."""
    out = np.empty(k.size)
    for i in range(k.size):
        fp, fr = contact_force(k[i], d[i], dd[i], cm, backlash)
        out[i] = ext_force(fp, fr, mesh_ext(g, mcm[i], phi[i]), d[i], dd[i], cm)[0]
    return out


@nb.njit(cache=True, nogil=True)
def contact_force_many(k, d, dd, cm, backlash):
    """:func:`contact_force` over arrays: the mesh force F_p [N]."""
    out = np.empty(k.size)
    for i in range(k.size):
        out[i] = contact_force(k[i], d[i], dd[i], cm, backlash)[0]
    return out


@nb.njit(cache=True, nogil=True, inline="always")
def accel(a, f0, q, qd, t, force, acc):
    """Accelerations ``acc`` from the state (q, q') with mesh terms ``t`` (``k, A, B_p, B_g``
    of :func:`mesh_eval` and ``e, e'`` of :func:`ste`) and
    constant forces ``f0``; returns the mesh force F_p [N]. ``force`` is work space."""
    return accel_x(a, f0, q, qd, t, NO_EXT, force, acc)


@nb.njit(cache=True, nogil=True, inline="always")
def accel_x(a, f0, q, qd, t, x, force, acc):
    """:func:`accel` with the pairs outside their windows ``x`` (:func:`mesh_ext`)."""
    k, fa, fbp, fbg, e, ed = t
    n = q.size
    ix = a.mesh_index
    ixp = ix[0]
    iyp = ix[1]
    itp = ix[2]
    ixg = ix[3]
    iyg = ix[4]
    itg = ix[5]
    rbp = a.rbp
    rbg = a.rbg
    y = q[iyp] - q[iyg] + rbp * q[itp] - rbg * q[itg]
    yd = qd[iyp] - qd[iyg] + rbp * qd[itp] - rbg * qd[itg]
    fp, fr = contact_force(k, y - e, yd - ed, a.damping, a.backlash)
    fp, fr = ext_force(fp, fr, x, y - e, yd - ed, a.damping)
    for i in range(n):
        force[i] = f0[i]
    kr = a.k_rows
    kc = a.k_cols
    kv = a.k_vals
    for j in range(kv.size):
        force[kr[j]] -= kv[j] * q[kc[j]]
    cr = a.c_rows
    cc = a.c_cols
    cv = a.c_vals
    for j in range(cv.size):
        force[cr[j]] -= cv[j] * qd[cc[j]]
    force[iyp] -= fp
    force[itp] -= rbp * fp
    force[iyg] += fp
    force[itg] += rbg * fp
    ff = a.friction * fr
    force[ixp] += ff * fa
    force[ixg] -= ff * fa
    force[itp] -= ff * fbp
    force[itg] += ff * fbg
    minv = a.minv
    for i in range(n):
        acc[i] = minv[i] * force[i]
    # arrays taken out of the tuple outside the branch: inside it numba's reference counting
    # costs three times the whole evaluation
    phir = a.rigid_mode
    ur = a.rigid_drive
    if a.rigid:
        s = 0.0
        for i in range(n):
            s += phir[i] * force[i]
        for i in range(n):
            acc[i] -= s * ur[i]
    return fp


@nb.njit(cache=True, nogil=True)
def derivative(a, mcm, phi, x):
    """d[q, q']/dt of state ``x`` at offset ``phi`` [rad] of mesh period ``mcm`` (the mesh
    count, from 0: the transmission error is taken at its absolute angle), with the mesh
    terms between the limits (``side`` 0): the right-hand side for an adaptive solver."""
    n = a.minv.size
    q = x[:n].copy()
    qd = x[n:].copy()
    force = np.empty(n)
    acc = np.empty(n)
    ste_phi = mcm * a.mesh.mesh_angle + phi  # the absolute angle (mcm: the mesh count)
    accel(a, a.force, q, qd, mesh_eval(a.mesh, mcm, phi, 0.0) + ste(a, ste_phi), force, acc)
    out = np.empty(2 * n)
    out[:n] = qd
    out[n:] = acc
    return out


@nb.njit(cache=True, nogil=True, inline="always")
def hermite(to, ta, h):
    """Cubic Hermite weights at time ``to`` of the step [ta, ta + h]: of the start and end
    values and slopes (h00, h10, h01, h11; the slopes' weights without the factor h) and of
    their time derivatives (d00 .. d11)."""
    s = (to - ta) / h
    if s < 0.0:
        s = 0.0
    s2 = s * s
    s3 = s2 * s
    return (
        2 * s3 - 3 * s2 + 1,
        s3 - 2 * s2 + s,
        -2 * s3 + 3 * s2,
        s3 - s2,
        (6 * s2 - 6 * s) / h,
        (3 * s2 - 4 * s + 1) / h,
        (-6 * s2 + 6 * s) / h,
        (3 * s2 - 2 * s) / h,
    )


@nb.njit(cache=True, nogil=True, inline="always")
def write_step_outputs(
    out, out_idx, out_stop, t_out0, dt_out, ta, tb, h, xv, xn, a0, ae, n, with_acc
):
    """Write the outputs that fall in the step ``[ta, tb]`` (cubic Hermite of [q, q'] from the
    step's ends and their accelerations ``a0``, ``ae``; q'' from its derivative when
    ``with_acc``); return the next output's index."""
    while out_idx < out_stop:
        to = t_out0 + out_idx * dt_out
        if to > tb + 1e-9 * h:
            break
        h00, h10, h01, h11, d00, d10, d01, d11 = hermite(to, ta, h)
        for j in range(n):
            out[out_idx, j] = h00 * xv[j] + h10 * h * xv[n + j] + h01 * xn[j] + h11 * h * xn[n + j]
            out[out_idx, n + j] = (
                h00 * xv[n + j] + h10 * h * a0[j] + h01 * xn[n + j] + h11 * h * ae[j]
            )
        if with_acc:
            for j in range(n):
                out[out_idx, 2 * n + j] = (
                    d00 * xv[n + j] + d10 * h * a0[j] + d01 * xn[n + j] + d11 * h * ae[j]
                )
        out_idx += 1
    return out_idx


@nb.njit(cache=True, nogil=True)
def kernel(a, x, mc0, n_mesh, phi0, dphi, brk, t_out0, dt_out, out, out_idx, out_stop, qmax, first_side, drive, basis):  # fmt: skip
    """Integrate ``n_mesh`` mesh periods from mesh count ``mc0``; x = [q, q'] updated in place.

    The step grid of a mesh period is ``phi0``, ``dphi`` [rad] with ``brk`` marking the steps
    that end on a jump. Dense output goes to rows ``out_idx .. out_stop - 1`` of ``out`` as
    [q, q', q''], or as [q, q'] when ``out`` has only 2 n columns. The first step starts from
    the right limit of the mesh terms (``first_side`` 1) or the left (-1: continuing a step that
    ended there). ``drive`` (:class:`DriveArgs`) gives a speed and load that vary (its table
    must cover the mesh periods run), or :data:`STEADY`; ``basis`` (:class:`SteBasis`) the
    transmission error's series over the grid (at the absolute angle ``mc mesh + u``: it need
    not repeat over the stiffness period), or :data:`NO_STE`. Returns (status, out_idx, time):
    status 0 ok, 1 non-finite or runaway state (sum of |q| not below ``qmax``) at ``time``.
    """
    n = a.minv.size
    with_acc = out.shape[1] >= 3 * n  # [q, q'] only: the anti-aliased recording
    g = a.mesh
    nocc = g.contact_stiffness.shape[0]
    ns = phi0.size
    omega = a.omega
    mesh = g.mesh_angle
    f0 = a.force
    amp = a.ste_amplitude
    order = a.ste_order
    phase = a.ste_phase
    z1 = a.teeth
    bmat = basis.b
    bvr = basis.vr
    bvi = basis.vi
    with_ste = amp.size > 0 and bmat.shape[0] == amp.size
    nr = bmat.shape[1]
    cbr = np.zeros(nr)
    cbi = np.zeros(nr)
    cdr = np.zeros(nr)
    cdi = np.zeros(nr)
    d_om = drive.omega
    d_t = drive.time
    d_tq = drive.torque
    f_al = drive.f_alpha
    f_tq = drive.f_torque
    varying = d_om.size > 0
    q = x[:n].copy()
    qd = x[n:].copy()
    # the work arrays are locals here, not passed on in tuples: a tuple of arrays passed to an
    # inlined function costs numba's reference counting several times the step itself
    qn = np.empty(n)
    vn = np.empty(n)
    a0 = np.empty(n)
    ae = np.empty(n)
    qs = np.empty((4, n))  # the RK4 stages' states, velocities and accelerations
    vs = np.empty((4, n))
    acs = np.empty((4, n))
    force = np.empty(n)
    # the model's arrays and scalars, taken out of the tuple once
    mix = a.mesh_index
    ixp = mix[0]
    iyp = mix[1]
    itp = mix[2]
    ixg = mix[3]
    iyg = mix[4]
    itg = mix[5]
    rbp = a.rbp
    rbg = a.rbg
    c_mesh = a.damping
    lash = a.backlash
    fric = a.friction
    kr = a.k_rows
    kc = a.k_cols
    kv = a.k_vals
    cr = a.c_rows
    cc = a.c_cols
    cv = a.c_vals
    nk = kv.size
    nc = cv.size
    minv = a.minv
    phir = a.rigid_mode
    ur = a.rigid_drive
    rigid = a.rigid
    # pairs beyond their windows (a missing or broken tooth) or opened by a tip relief
    ext_on = g.ext_angle > 0.0 or has_relief(g)
    fa0 = f0.copy()  # the constant forces at the step's start, middle and end
    fm0 = f0.copy()
    fe0 = f0.copy()
    need_start = True
    side0 = first_side
    w0 = omega
    slope = 0.0
    tk = 0.0
    tq0 = 0.0
    tq1 = 0.0
    t_end = (mc0 + n_mesh) * mesh / omega
    wa = omega
    wm = omega
    we = omega
    for im in range(n_mesh):
        mc = mc0 + im
        mcm = mc % nocc
        base = mc * mesh
        if with_ste:
            ste_coefficients(amp, order, phase, z1, bmat, base, cbr, cbi, cdr, cdi)
        if varying:
            kk = mc - drive.mc_ref
            w0 = d_om[kk]
            slope = (d_om[kk + 1] - w0) / mesh
            tk = d_t[kk]
            tq0 = d_tq[kk]
            tq1 = d_tq[kk + 1]
        for i in range(ns):
            pa = phi0[i]
            dp = dphi[i]
            if varying:
                ta = tk + angle_time(w0, slope, pa)
                tb = tk + angle_time(w0, slope, pa + dp)
                h = tb - ta
                pm = time_angle(w0, slope, 0.5 * (ta + tb) - tk)
                wa = w0 + slope * pa
                wm = w0 + slope * pm
                we = w0 + slope * (pa + dp)
                ca = (tq0 + (tq1 - tq0) * pa / mesh, slope * wa)
                cm = (tq0 + (tq1 - tq0) * pm / mesh, slope * wm)
                ce = (tq0 + (tq1 - tq0) * (pa + dp) / mesh, slope * we)
                for j in range(n):
                    fa0[j] = f0[j] + ca[0] * f_tq[j] + ca[1] * f_al[j]
                    fm0[j] = f0[j] + cm[0] * f_tq[j] + cm[1] * f_al[j]
                    fe0[j] = f0[j] + ce[0] * f_tq[j] + ce[1] * f_al[j]
                t_end = tb
            else:
                h = dp / omega
                ta = (base + pa) / omega
                tb = (base + pa + dp) / omega
                pm = pa + 0.5 * dp
            e0 = 0.0
            e0d = 0.0
            em = 0.0
            emd = 0.0
            eb = 0.0
            ebd = 0.0
            if with_ste:  # e and e' at the step's ends, and its middle (in time) from them
                e0, e0d = ste_point(bvr, bvi, i, cbr, cbi, cdr, cdi)
                eb, ebd = ste_point(bvr, bvi, i + 1, cbr, cbi, cdr, cdi)
                e0d *= wa
                ebd *= we
                em, emd = ste_middle(e0, e0d, eb, ebd, h)
            if need_start:
                ta_terms = mesh_eval(g, mcm, pa, side0) + (e0, e0d)
                xs0 = mesh_ext(g, mcm, pa) if ext_on else NO_EXT
                accel_x(a, fa0, q, qd, ta_terms, xs0, force, a0)
                side0 = 1.0
            else:
                for j in range(n):
                    a0[j] = ae[j]
            mid = mesh_eval(g, mcm, pm, 0.0) + (em, emd)
            end = mesh_eval(g, mcm, pa + dp, -1.0) + (eb, ebd)
            xmid = NO_EXT
            xend = NO_EXT
            if ext_on:
                xmid = mesh_ext(g, mcm, pm)
                xend = mesh_ext(g, mcm, pa + dp)
            # the classical RK4 step: its three stages and the new state's acceleration (the
            # next step's first stage), the equations of motion (:func:`accel`) written out once
            # in the stage loop: four calls of the inlined function cost numba's reference
            # counting of the model's arrays more than the arithmetic
            hh = 0.5 * h
            for st in range(4):
                if st == 0:
                    for j in range(n):
                        qs[0, j] = q[j] + hh * qd[j]
                        vs[0, j] = qd[j] + hh * a0[j]
                    km, fam, bpm, bgm, et, etd = mid
                    xs = xmid
                    fc = fm0
                elif st == 1:
                    for j in range(n):
                        qs[1, j] = q[j] + hh * vs[0, j]
                        vs[1, j] = qd[j] + hh * acs[0, j]
                    km, fam, bpm, bgm, et, etd = mid
                    xs = xmid
                    fc = fm0
                elif st == 2:
                    for j in range(n):
                        qs[2, j] = q[j] + h * vs[1, j]
                        vs[2, j] = qd[j] + h * acs[1, j]
                    km, fam, bpm, bgm, et, etd = end
                    xs = xend
                    fc = fe0
                else:
                    h6 = h / 6.0
                    bad = 0.0
                    for j in range(n):
                        qs[3, j] = q[j] + h6 * (qd[j] + 2.0 * vs[0, j] + 2.0 * vs[1, j] + vs[2, j])
                        vs[3, j] = qd[j] + h6 * (
                            a0[j] + 2.0 * acs[0, j] + 2.0 * acs[1, j] + acs[2, j]
                        )
                        bad += abs(qs[3, j])
                    if not (bad < qmax):
                        return 1, out_idx, tb
                    km, fam, bpm, bgm, et, etd = end
                    xs = xend
                    fc = fe0
                y = qs[st, iyp] - qs[st, iyg] + rbp * qs[st, itp] - rbg * qs[st, itg]
                yd = vs[st, iyp] - vs[st, iyg] + rbp * vs[st, itp] - rbg * vs[st, itg]
                fp, fr = contact_force(km, y - et, yd - etd, c_mesh, lash)
                if ext_on:
                    fp, fr = ext_force(fp, fr, xs, y - et, yd - etd, c_mesh)
                for j in range(n):
                    force[j] = fc[j]
                for j in range(nk):
                    force[kr[j]] -= kv[j] * qs[st, kc[j]]
                for j in range(nc):
                    force[cr[j]] -= cv[j] * vs[st, cc[j]]
                force[iyp] -= fp
                force[itp] -= rbp * fp
                force[iyg] += fp
                force[itg] += rbg * fp
                ff = fric * fr
                force[ixp] += ff * fam
                force[ixg] -= ff * fam
                force[itp] -= ff * bpm
                force[itg] += ff * bgm
                for j in range(n):
                    acs[st, j] = minv[j] * force[j]
                if rigid:
                    sr = 0.0
                    for j in range(n):
                        sr += phir[j] * force[j]
                    for j in range(n):
                        acs[st, j] -= sr * ur[j]
            for j in range(n):
                qn[j] = qs[3, j]
                vn[j] = vs[3, j]
                ae[j] = acs[3, j]
            # dense output: cubic Hermite on [ta, tb] (written out, as in kernel_linear: passed
            # to an inlined function, the six arrays would cost numba's reference counting half
            # the step's time; a real call costs as much)
            while out_idx < out_stop:
                to = t_out0 + out_idx * dt_out
                if to > tb + 1e-9 * h:
                    break
                h00, h10, h01, h11, d00, d10, d01, d11 = hermite(to, ta, h)
                for j in range(n):
                    out[out_idx, j] = h00 * q[j] + h10 * h * qd[j] + h01 * qn[j] + h11 * h * vn[j]
                    out[out_idx, n + j] = (
                        h00 * qd[j] + h10 * h * a0[j] + h01 * vn[j] + h11 * h * ae[j]
                    )
                if with_acc:
                    for j in range(n):
                        out[out_idx, 2 * n + j] = (
                            d00 * qd[j] + d10 * h * a0[j] + d01 * vn[j] + d11 * h * ae[j]
                        )
                out_idx += 1
            for j in range(n):
                q[j] = qn[j]
                qd[j] = vn[j]
            need_start = brk[i]
    for j in range(n):
        x[j] = q[j]
        x[n + j] = qd[j]
    return 0, out_idx, t_end


@nb.njit(cache=True, nogil=True)
def step_maps_kernel(a, mcm, phi0, dphi, brk, pt, r, at0, c0, ate, ce, fmid, fend):
    """The affine maps of the RK4 steps of mesh period ``mcm`` of the linear model.

    Step i takes x = [q, q'] to ``x' = P x + r`` with ``pt[i] = P^T``; the accelerations at its
    start and end are ``at0[i]^T x + c0[i]`` and ``ate[i]^T x' + ce[i]``. With the augmented
    derivative matrices F0, Fm, Fb at the start (the right limit after a jump, else the end of
    the step before, as :func:`kernel` continues a step), the middle and the end (left limit),
    the RK4 step is ``I + h/6 (M1 + 2 M2 + 2 M3 + M4)``, M1 = F0, M2 = Fm (I + h/2 M1),
    M3 = Fm (I + h/2 M2), M4 = Fb (I + h M3): the kernel's step, in matrix form.

    The linear equations of motion take each column of F from the generalised force of a unit
    state, ``-K e_j + F_p g`` with ``F_p = k v_j`` (``c_m v_j`` for a velocity; the constant
    forcing's with ``F_p = -(k e + c_m e')``), g the mesh's generalised force per unit force
    (:meth:`~gearvib.dynamics.DynamicModel.mesh_force_vector`), and the accelerations from it
    as :func:`accel` does (the motor's rigid-mode correction included). Only the rows of the
    accelerations are products; the rows of q' are copies. With ``fmid`` and ``fend`` of
    ``steps`` rows (else of none), the state parts of Fm and Fb of each step go there too, for
    :func:`step_inputs_kernel`.
    """
    n = a.minv.size
    n2 = 2 * n
    na = n2 + 1
    ns = phi0.size
    g = a.mesh
    minv = a.minv
    phir = a.rigid_mode
    ur = a.rigid_drive
    rigid = a.rigid
    kr = a.k_rows
    kc = a.k_cols
    kv = a.k_vals
    cr = a.c_rows
    cc = a.c_cols
    cv = a.c_vals
    f0 = a.force
    mix = a.mesh_index
    samp = a.ste_amplitude
    sord = a.ste_order
    sph = a.ste_phase
    z1 = a.teeth
    om = a.omega
    rbp = a.rbp
    rbg = a.rbg
    cm = a.damping
    fric = a.friction
    ixp = mix[0]
    iyp = mix[1]
    itp = mix[2]
    ixg = mix[3]
    iyg = mix[4]
    itg = mix[5]
    kd = np.zeros((n, n))
    for j in range(kv.size):
        kd[kr[j], kc[j]] += kv[j]
    cd = np.zeros((n, n))
    for j in range(cv.size):
        cd[cr[j], cc[j]] += cv[j]
    v = np.zeros(n)
    v[iyp] += 1.0
    v[itp] += rbp
    v[iyg] -= 1.0
    v[itg] -= rbg
    gm = np.empty(n)
    fo = np.empty(n)
    # F at the step's start, middle and end, and M2, M3, M4; their rows of q' (the identity
    # on q') and the augmented row (zero) are set once
    fs = np.zeros((3, na, na))
    for p in range(3):
        for j in range(n):
            fs[p, j, n + j] = 1.0
    ms = np.zeros((3, na, na))
    for i in range(ns):
        pa = phi0[i]
        dp = dphi[i]
        h = dp / om
        after_jump = i == 0 or brk[i - 1]
        for p in range(3):
            if p == 0 and not after_jump:  # the end of the step before
                for c in range(n, n2):
                    for j in range(na):
                        fs[0, c, j] = fs[2, c, j]
                continue
            if p == 0:
                ph = pa
                sd = 1.0
            elif p == 1:
                ph = pa + 0.5 * dp
                sd = 0.0
            else:
                ph = pa + dp
                sd = -1.0
            k, fa, bp, bg = mesh_eval(g, mcm, ph, sd)
            e, ed = ste_series(samp, sord, sph, z1, om, ph)
            for j in range(n):
                gm[j] = -v[j]
            gm[ixp] += fric * fa
            gm[ixg] -= fric * fa
            gm[itp] -= fric * bp
            gm[itg] += fric * bg
            # each column: the generalised force of a unit state (or of the constant forcing),
            # then the accelerations as :func:`accel` takes them from it
            for j in range(na):
                if j < n:
                    fp = k * v[j]
                    for c in range(n):
                        fo[c] = fp * gm[c] - kd[c, j]
                elif j < n2:
                    fp = cm * v[j - n]
                    for c in range(n):
                        fo[c] = fp * gm[c] - cd[c, j - n]
                else:
                    fp = -(k * e + cm * ed)
                    for c in range(n):
                        fo[c] = f0[c] + fp * gm[c]
                sr = 0.0
                if rigid:
                    for c in range(n):
                        sr += phir[c] * fo[c]
                for c in range(n):
                    fs[p, n + c, j] = minv[c] * fo[c] - sr * ur[c]
        # M_next = F (I + cf M_prev), M1 = F0: the rows of q' take the rows of q'' of M_prev
        for st in range(3):
            fi = 2 if st == 2 else 1
            cf = h if st == 2 else 0.5 * h
            for rr in range(n):
                for c in range(na):
                    if st == 0:
                        ms[0, rr, c] = fs[fi, rr, c] + cf * fs[0, n + rr, c]
                    else:
                        ms[st, rr, c] = fs[fi, rr, c] + cf * ms[st - 1, n + rr, c]
            for rr in range(n, n2):
                for c in range(na):
                    ms[st, rr, c] = fs[fi, rr, c]
                for j in range(n2):
                    w = cf * fs[fi, rr, j]
                    if w != 0.0:
                        if st == 0:
                            for c in range(na):
                                ms[0, rr, c] += w * fs[0, j, c]
                        else:
                            for c in range(na):
                                ms[st, rr, c] += w * ms[st - 1, j, c]
        h6 = h / 6.0
        for rr in range(n2):
            for c in range(n2):
                pt[i, c, rr] = (1.0 if rr == c else 0.0) + h6 * (
                    fs[0, rr, c] + 2.0 * ms[0, rr, c] + 2.0 * ms[1, rr, c] + ms[2, rr, c]
                )
            r[i, rr] = h6 * (
                fs[0, rr, n2] + 2.0 * ms[0, rr, n2] + 2.0 * ms[1, rr, n2] + ms[2, rr, n2]
            )
        for c in range(n):
            c0[i, c] = fs[0, n + c, n2]
            ce[i, c] = fs[2, n + c, n2]
            for j in range(n2):
                at0[i, j, c] = fs[0, n + c, j]
                ate[i, j, c] = fs[2, n + c, j]
        if fmid.shape[0] == ns:  # the middle's and the end's state parts, for step_inputs_kernel
            for rr in range(n2):
                for c in range(n2):
                    fmid[i, rr, c] = fs[1, rr, c]
                    fend[i, rr, c] = fs[2, rr, c]


@nb.njit(cache=True, nogil=True)
def step_inputs_kernel(a, mcm, phi0, dphi, brk, rin, ain, fmid, fend):
    """What a transmission error adds to each RK4 step of mesh period ``mcm`` of the linear model
    (``a`` without it): the step's constant ``r`` is linear in the forcing b0, bm, bb at its
    start, middle and end, ``r = h/6 [(I + h Am + h^2/2 Am^2 + h^3/4 Ab Am^2) b0 + (4 I + h Am
    + h^2/2 Ab Am + h Ab) bm + bb]`` (Am, Ab the state parts of the middle's and end's
    derivative matrices), and each b is ``e u + e' v`` with u, v the accelerations of a unit e
    and e' at rest. ``rin[i, j]`` for (e0, e0', em, em', eb, eb'); ``ain[i]`` the start's (u0,
    v0) and the end's (ub, vb). ``fmid``, ``fend``: the state parts of Am and Ab of each step
    (:func:`step_maps_kernel` makes them)."""
    n = a.minv.size
    n2 = 2 * n
    ns = phi0.size
    g = a.mesh
    zero = np.zeros(n)
    q = np.zeros(n)
    qd = np.zeros(n)
    force = np.empty(n)
    acc = np.empty(n)
    b = np.empty(n2)
    t1 = np.empty(n2)
    t2 = np.empty(n2)
    t3 = np.empty(n2)
    for i in range(ns):
        pa = phi0[i]
        dp = dphi[i]
        h = dp / a.omega
        side = 1.0 if (i == 0 or brk[i - 1]) else -1.0
        f_m = fmid[i]
        f_b = fend[i]
        for pt_, ph, sd in ((0, pa, side), (1, pa + 0.5 * dp, 0.0), (2, pa + dp, -1.0)):
            t = mesh_eval(g, mcm, ph, sd)
            for kind in range(2):
                for c in range(n):
                    q[c] = 0.0
                    qd[c] = 0.0
                ev = 1.0 if kind == 0 else 0.0
                edv = 1.0 - ev
                accel(a, zero, q, qd, (t[0], t[1], t[2], t[3], ev, edv), force, acc)
                if pt_ == 0:
                    for c in range(n):
                        ain[i, kind, c] = acc[c]
                elif pt_ == 2:
                    for c in range(n):
                        ain[i, 2 + kind, c] = acc[c]
                for c in range(n):
                    b[c] = 0.0
                    b[n + c] = acc[c]
                # the operator that takes this point's b into r
                for c in range(n2):
                    t1[c] = 0.0
                if pt_ == 0:  # (I + h Am + h^2/2 Am^2 + h^3/4 Ab Am^2) b
                    _matvec(f_m, b, t2, n2)  # Am b
                    _matvec(f_m, t2, t3, n2)  # Am^2 b
                    _matvec(f_b, t3, t1, n2)  # Ab Am^2 b
                    for c in range(n2):
                        rin[i, 2 * pt_ + kind, c] = (h / 6.0) * (
                            b[c] + h * t2[c] + 0.5 * h * h * t3[c] + 0.25 * h**3 * t1[c]
                        )
                elif pt_ == 1:  # (4 I + h Am + h^2/2 Ab Am + h Ab) b
                    _matvec(f_m, b, t2, n2)  # Am b
                    _matvec(f_b, t2, t3, n2)  # Ab Am b
                    _matvec(f_b, b, t1, n2)  # Ab b
                    for c in range(n2):
                        rin[i, 2 * pt_ + kind, c] = (h / 6.0) * (
                            4.0 * b[c] + h * t2[c] + 0.5 * h * h * t3[c] + h * t1[c]
                        )
                else:
                    for c in range(n2):
                        rin[i, 2 * pt_ + kind, c] = (h / 6.0) * b[c]


@nb.njit(cache=True, nogil=True, inline="always")
def _matvec(f, x, out, n2):
    """out = F[:n2, :n2] x (the state part of an augmented derivative matrix)."""
    for r_ in range(n2):
        s_ = 0.0
        for c in range(n2):
            s_ += f[r_, c] * x[c]
        out[r_] = s_


@nb.njit(cache=True, nogil=True)
def kernel_linear(maps, x, mc0, n_mesh, phi0, dphi, brk, omega, mesh, t_out0, dt_out, out, out_idx, out_stop, qmax, store_x, store_a, store_mc0, period):  # fmt: skip
    """:func:`kernel` for the linear model with the steps' :class:`StepMaps` of each class of
    mesh period, ``maps.cls[mesh count % occurrences]``: a matrix-vector product a step, and two
    more (the accelerations) on the steps with output, of which a step that does not start
    after a jump (``brk`` of the step before) takes its start's from the step before, whose
    end's it is (:func:`step_maps_kernel` builds them so; not with a transmission error that
    varies between mesh periods, whose inputs are evaluated at each end). ``mesh`` is the mesh
    period's angle [rad] and ``omega`` the speed [rad/s].

    The rigid-body coordinate ``rho . q`` has no force, so each step moves it by exactly
    ``h rho . q'`` and leaves ``rho . q'`` as it was; the rounding of the maps' entries would
    add to both every step, so what a step adds beyond that is taken out along the rigid mode
    ``urho`` (``rho . urho = 1``; all zero without a rigid mode). What is left is the rounding
    of those dot products, as in the direct kernel (1e-14 rad over seconds).

    A motion that repeats after ``period`` mesh periods (> 0; 0: none) from mesh count
    ``store_mc0`` (a periodic steady state) is integrated over those only: their steps'
    start states go to ``store_x`` (``period * steps + 1`` rows, the last the end state) and
    the accelerations at their ends to ``store_a`` (``[start, end]`` a row), and the later mesh
    periods take their steps from there, for the dense output. The calls must run through the
    stored mesh periods before any later one."""
    cls = maps.cls
    pt = maps.pt
    r = maps.r
    at0 = maps.at0
    c0 = maps.c0
    ate = maps.ate
    ce = maps.ce
    rho = maps.rho
    urho = maps.urho
    rin = maps.rin
    ain = maps.ain
    samp = maps.ste_amplitude
    sord = maps.ste_order
    sph = maps.ste_phase
    z1 = maps.teeth
    om = maps.omega
    varying = samp.size > 0
    ev = np.zeros(6)
    bmat = maps.ste_b
    bvr = maps.ste_vr
    bvi = maps.ste_vi
    nr = bmat.shape[1]
    cbr = np.zeros(nr)
    cbi = np.zeros(nr)
    cdr = np.zeros(nr)
    cdi = np.zeros(nr)
    n2 = x.size
    n = n2 // 2
    nocc = cls.size
    ns = phi0.size
    with_acc = out.shape[1] >= 3 * n
    xv = x.copy()
    xn = np.empty(n2)
    a0 = np.empty(n)
    ae = np.empty(n)
    have_ae = False
    for im in range(n_mesh):
        mc = mc0 + im
        g = cls[mc % nocc]
        base = mc * mesh
        k = mc - store_mc0
        storing = period > 0 and 0 <= k < period
        if period > 0 and k >= period:  # a repetition: the stored steps, for the output
            row0 = (k % period) * ns
            for i in range(ns):
                if out_idx >= out_stop:
                    break
                pa = phi0[i]
                dp = dphi[i]
                h = dp / omega
                tb = (base + pa + dp) / omega
                if t_out0 + out_idx * dt_out > tb + 1e-9 * h:
                    continue
                row = row0 + i
                for j in range(n2):
                    xv[j] = store_x[row, j]
                    xn[j] = store_x[row + 1, j]
                for j in range(n):
                    a0[j] = store_a[row, 0, j]
                    ae[j] = store_a[row, 1, j]
                ta = (base + pa) / omega
                out_idx = write_step_outputs(
                    out, out_idx, out_stop, t_out0, dt_out, ta, tb, h, xv, xn, a0, ae, n, with_acc
                )
            row = row0 + ns  # the state at the repetition's end
            for j in range(n2):
                xv[j] = store_x[row, j]
            have_ae = False
            continue
        for i in range(ns):
            pa = phi0[i]
            dp = dphi[i]
            h = dp / omega
            tb = (base + pa + dp) / omega
            for c in range(n2):
                xn[c] = r[g, i, c]
            if varying:
                if i == 0:
                    ste_coefficients(samp, sord, sph, z1, bmat, base, cbr, cbi, cdr, cdi)
                if i == 0:
                    e0, d0 = ste_point(bvr, bvi, 0, cbr, cbi, cdr, cdi)
                    ev[0] = e0
                    ev[1] = d0 * om
                else:
                    ev[0] = ev[4]
                    ev[1] = ev[5]
                e2, d2 = ste_point(bvr, bvi, i + 1, cbr, cbi, cdr, cdi)
                ev[4] = e2
                ev[5] = d2 * om
                e0 = ev[0]
                d0 = ev[1]
                for c in range(n2):
                    xn[c] += (
                        rin[g, i, 0, c] * e0
                        + rin[g, i, 1, c] * d0
                        + rin[g, i, 2, c] * e2
                        + rin[g, i, 3, c] * ev[5]
                    )
            for c in range(n2):
                xc = xv[c]
                for j in range(n2):
                    xn[j] += pt[g, i, c, j] * xc
            dq = 0.0
            dv = 0.0
            for j in range(n):
                dq += rho[j] * (xn[j] - xv[j] - h * xv[n + j])
                dv += rho[j] * (xn[n + j] - xv[n + j])
            for j in range(n):
                xn[j] -= dq * urho[j]
                xn[n + j] -= dv * urho[j]
            bad = 0.0
            for j in range(n):
                bad += abs(xn[j])
            if not (bad < qmax):
                return 1, out_idx, tb
            with_out = out_idx < out_stop and t_out0 + out_idx * dt_out <= tb + 1e-9 * h
            if with_out or storing:
                if have_ae and i > 0 and not brk[i - 1] and not varying:
                    for j in range(n):
                        a0[j] = ae[j]
                else:
                    for j in range(n):
                        a0[j] = c0[g, i, j]
                    if varying:
                        for j in range(n):
                            a0[j] += ain[g, i, 0, j] * ev[0] + ain[g, i, 1, j] * ev[1]
                    for c in range(n2):
                        xc = xv[c]
                        for j in range(n):
                            a0[j] += at0[g, i, c, j] * xc
                for j in range(n):
                    ae[j] = ce[g, i, j]
                if varying:
                    for j in range(n):
                        ae[j] += ain[g, i, 2, j] * ev[4] + ain[g, i, 3, j] * ev[5]
                for c in range(n2):
                    yc = xn[c]
                    for j in range(n):
                        ae[j] += ate[g, i, c, j] * yc
                have_ae = True
            else:
                have_ae = False
            if storing:
                row = k * ns + i
                for j in range(n2):
                    store_x[row, j] = xv[j]
                    store_x[row + 1, j] = xn[j]
                for j in range(n):
                    store_a[row, 0, j] = a0[j]
                    store_a[row, 1, j] = ae[j]
            if with_out:
                ta = (base + pa) / omega
                out_idx = write_step_outputs(
                    out, out_idx, out_stop, t_out0, dt_out, ta, tb, h, xv, xn, a0, ae, n, with_acc
                )
            for j in range(n2):
                xv[j] = xn[j]
    for j in range(n2):
        x[j] = xv[j]
    return 0, out_idx, (mc0 + n_mesh) * mesh / omega


@nb.njit(cache=True, nogil=True)
def triangle_averages(buf, lo, count, n, dth, tri):
    """Triangle-weighted averages (half-width ``dth``) centred on the points ``buf[lo + i + 1]``
    (i < count) of [q, q'] at spacing ``dth``, into ``tri`` as [q, q', q''], one signal a row
    (``tri[c, i]``: the filter loops then run along contiguous signals).

    The triangle is the interval average taken twice, so each is exact from the points: q''
    from the second difference of q, q' from the difference of the two interval averages of q
    beside the point (each the trapezoid less the Hermite correction ``dth / 12`` times the
    difference of q'), and q as the point plus ``dth^2 / 12`` times that q'' (fourth order).
    """
    w12 = dth / 12.0
    inv = 1.0 / dth
    c2 = dth * dth / 12.0
    for c in range(n):
        for i in range(count):
            a = lo + i
            q0 = buf[a, c]
            q1 = buf[a + 1, c]
            q2 = buf[a + 2, c]
            v0 = buf[a, n + c]
            v1 = buf[a + 1, n + c]
            v2 = buf[a + 2, n + c]
            acc = (q2 - 2.0 * q1 + q0) * inv * inv
            left = 0.5 * (q0 + q1) - w12 * (v1 - v0)
            right = 0.5 * (q1 + q2) - w12 * (v2 - v1)
            tri[c, i] = q1 + c2 * acc
            tri[n + c, i] = (right - left) * inv
            tri[2 * n + c, i] = acc


@nb.njit(cache=True, nogil=True)
def triangle_accelerations(buf, lo, count, n, dth, v, tri):
    """:func:`triangle_averages` of q'' alone, from the points of q (the first n columns of
    ``buf``), into the first n rows of ``tri``, and in its row n the average of ``q . v`` (the
    mesh deflection along the line of action, ``v`` its vector), as q's average is taken."""
    inv2 = 1.0 / (dth * dth)
    c2 = dth * dth / 12.0
    for i in range(count):
        a = lo + i
        y = 0.0
        for c in range(n):
            q1 = buf[a + 1, c]
            acc = (buf[a + 2, c] - 2.0 * q1 + buf[a, c]) * inv2
            tri[c, i] = acc
            y += (q1 + c2 * acc) * v[c]
        tri[n, i] = y


#: Outputs a filter loop takes through all its taps at a time (the inputs they read stay in
#: the cache).
FILTER_CHUNK = 512


@nb.njit(cache=True, nogil=True, inline="always")
def _pair_taps(x, acc, mm, lo, hi, w):
    """``acc[i] += sum_t w[t] (x[lo - t + i] + x[hi + t + i])`` for i < mm: a symmetric filter's
    pairs of taps, four at a time over the chunk (fewer loads and stores a tap)."""
    nt = w.size
    t = 0
    while t + 3 < nt:
        w0 = w[t]
        w1 = w[t + 1]
        w2 = w[t + 2]
        w3 = w[t + 3]
        a0 = x[lo - t :]
        b0 = x[hi + t :]
        a1 = x[lo - t - 1 :]
        b1 = x[hi + t + 1 :]
        a2 = x[lo - t - 2 :]
        b2 = x[hi + t + 2 :]
        a3 = x[lo - t - 3 :]
        b3 = x[hi + t + 3 :]
        for i in range(mm):
            acc[i] += (w0 * (a0[i] + b0[i]) + w1 * (a1[i] + b1[i])) + (
                w2 * (a2[i] + b2[i]) + w3 * (a3[i] + b3[i])
            )
        t += 4
    while t < nt:
        wt = w[t]
        xa = x[lo - t :]
        xb = x[hi + t :]
        for i in range(mm):
            acc[i] += wt * (xa[i] + xb[i])
        t += 1


@nb.njit(cache=True, nogil=True)
def symmetric_fir(x, h, y, r0, m):
    """``y[r0 + i, k] = sum_j h[j] x[k, i + j]`` for i < m, h symmetric of odd length: along
    each signal (row) of ``x``, into the columns of ``y``; a chunk of outputs at a time, the
    taps over the chunk on contiguous slices (which vectorises)."""
    c = (h.size - 1) // 2
    nc = x.shape[0]
    acc = np.empty(FILTER_CHUNK)
    wing = np.ascontiguousarray(h[c + 1 :])
    for k in range(nc):
        xk = x[k]
        for i0 in range(0, m, FILTER_CHUNK):
            mm = min(FILTER_CHUNK, m - i0)
            w = h[c]
            xm = xk[i0 + c : i0 + c + mm]
            for i in range(mm):
                acc[i] = w * xm[i]
            _pair_taps(xk, acc, mm, i0 + c - 1, i0 + c + 1, wing)
            for i in range(mm):
                y[r0 + i0 + i, k] = acc[i]


@nb.njit(cache=True, nogil=True)
def halfband(x, h, y, m):
    """``y[k, i] = sum_j h[j] x[k, 2 i + j]`` for i < m: a half-band FIR (length 4k + 3,
    symmetric, zero at even offsets from the centre) with decimation by 2, along each signal
    (row) of ``x``. Its centre tap meets the odd samples and the others the even ones, so each
    signal is split into its even and odd samples and the taps run over a chunk of outputs at a
    time, on contiguous slices (which vectorises)."""
    c = (h.size - 1) // 2  # odd
    nc = x.shape[0]
    nx = x.shape[1]
    xe = np.empty((nx + 1) // 2)
    xo = np.empty(nx // 2 + 1)
    co = (c - 1) // 2
    wing = np.ascontiguousarray(h[c + 1 :: 2])  # the offsets 1, 3, 5 ... meet the even samples
    for k in range(nc):
        xk = x[k]
        for j in range(nx // 2):
            xe[j] = xk[2 * j]
            xo[j] = xk[2 * j + 1]
        if nx % 2:
            xe[nx // 2] = xk[nx - 1]
        yk = y[k]
        for i0 in range(0, m, FILTER_CHUNK):
            mm = min(FILTER_CHUNK, m - i0)
            w = h[c]
            xm = xo[i0 + co : i0 + co + mm]
            ys = yk[i0 : i0 + mm]
            for i in range(mm):
                ys[i] = w * xm[i]
            _pair_taps(xe, ys, mm, i0 + (c - 1) // 2, i0 + (c + 1) // 2, wing)


@nb.njit(cache=True, nogil=True)
def mesh_period_matrix(maps, g, phi):
    """The state part of a whole mesh period of class ``g`` of the step maps: ``phi`` (2n x 2n)
    the product of the steps' P, last first (the monodromy matrix of the mesh period, without
    the kernel's rigid-mode rounding correction)."""
    pt = maps.pt
    ns = pt.shape[1]
    n2 = pt.shape[2]
    cur = np.zeros((n2, n2))
    nxt = np.empty((n2, n2))
    for j in range(n2):
        cur[j, j] = 1.0
    for i in range(ns):
        p = pt[g, i]  # P^T: P[j, c] = p[c, j]
        for j in range(n2):
            for k in range(n2):
                nxt[j, k] = 0.0
        for c in range(n2):
            for j in range(n2):
                v = p[c, j]
                if v != 0.0:
                    for k in range(n2):
                        nxt[j, k] += v * cur[c, k]
        for j in range(n2):
            for k in range(n2):
                cur[j, k] = nxt[j, k]
    for j in range(n2):
        for k in range(n2):
            phi[j, k] = cur[j, k]


@nb.njit(cache=True, nogil=True, fastmath={"contract"})
def _advance_columns(maps, g, i, xs, xn, e, s, varying):
    """One RK4 step of class ``g``'s step ``i`` for every column of ``xs`` (2n x K) into ``xn``:
    ``P x + s r + rin (e0, e0', eb, eb')``, the loops along the columns (which vectorises).
    Without :func:`kernel_linear`'s rigid-mode correction: within a mesh period the rounding of
    the maps moves the rigid-body coordinate by a few ulp; :func:`kernel_linear_blocked` corrects
    it at each mesh period's end."""
    pt = maps.pt
    r = maps.r
    rin = maps.rin
    n2 = xs.shape[0]
    nk = xs.shape[1]
    for j in range(n2):
        rj = r[g, i, j]
        for k in range(nk):
            xn[j, k] = rj * s[k]
    if varying:
        for j in range(n2):
            w0 = rin[g, i, 0, j]
            w1 = rin[g, i, 1, j]
            w2 = rin[g, i, 2, j]
            w3 = rin[g, i, 3, j]
            for k in range(nk):
                xn[j, k] += w0 * e[0, k] + w1 * e[1, k] + w2 * e[2, k] + w3 * e[3, k]
    for c in range(n2):
        for j in range(n2):
            w = pt[g, i, c, j]
            for k in range(nk):
                xn[j, k] += w * xs[c, k]


@nb.njit(cache=True, nogil=True, fastmath={"contract"})
def _column_accelerations(cst, ain, amat, g, i, slot, e, xs, out, varying):
    """The accelerations at a step's start (``cst, amat`` the maps' c0, at0; ``slot`` 0) or end
    (ce, ate; ``slot`` 2) for every column of the states ``xs`` there, into ``out`` (n x K): the
    constant, what the transmission error (rows ``slot``, ``slot + 1`` of ``e``) adds and the
    map of the state."""
    n = out.shape[0]
    nk = out.shape[1]
    for j in range(n):
        cj = cst[g, i, j]
        for k in range(nk):
            out[j, k] = cj
    if varying:
        for j in range(n):
            w0 = ain[g, i, slot, j]
            w1 = ain[g, i, slot + 1, j]
            for k in range(nk):
                out[j, k] += w0 * e[slot, k] + w1 * e[slot + 1, k]
    for c in range(xs.shape[0]):
        for j in range(n):
            w = amat[g, i, c, j]
            for k in range(nk):
                out[j, k] += w * xs[c, k]


@nb.njit(cache=True, nogil=True, fastmath={"contract"})
def period_maps(maps, phi0, dphi, omega, need):
    """Each class's whole mesh period as one affine map (:func:`kernel_linear_blocked`):
    ``z[g]`` (2n x (2n + 1 + 4 r)) takes [x0; 1; c] to the state at the period's end, with
    ``c`` the period's transmission-error coefficients [br; bi; dr; di] (:func:`ste_coefficients`;
    none when the error is folded into the maps). Built by taking the steps of
    :func:`kernel_linear_blocked` on the columns of the identity, of the constant and of each
    coefficient (whose e and e' are the basis's functions); the classes where ``need`` is
    False are left zero."""
    pt = maps.pt
    ng = pt.shape[0]
    ns = pt.shape[1]
    n2 = pt.shape[2]
    varying = maps.ste_amplitude.size > 0
    vr = maps.ste_vr
    vi = maps.ste_vi
    nr = vr.shape[0] if varying else 0
    nk = n2 + 1 + 4 * nr
    om = maps.omega
    z = np.zeros((ng, n2, nk))
    slab = np.zeros((2, n2, nk))
    e = np.zeros((4, nk))
    s = np.zeros(nk)
    s[n2] = 1.0
    c1 = n2 + 1  # the coefficients' first column
    for g in range(ng):
        if not need[g]:
            continue
        xs = slab[0]
        xn = slab[1]
        for j in range(n2):
            for k in range(nk):
                xs[j, k] = 1.0 if j == k else 0.0
        for i in range(ns):
            if varying:  # e = br vr - bi vi and e' = (dr vr - di vi) omega, column by column
                for p in range(2):
                    for q in range(nr):
                        e[2 * p, c1 + q] = vr[q, i + p]
                        e[2 * p, c1 + nr + q] = -vi[q, i + p]
                        e[2 * p + 1, c1 + 2 * nr + q] = vr[q, i + p] * om
                        e[2 * p + 1, c1 + 3 * nr + q] = -vi[q, i + p] * om
            _advance_columns(maps, g, i, xs, xn, e, s, varying)
            xs, xn = xn, xs
        for j in range(n2):
            for k in range(nk):
                z[g, j, k] = xs[j, k]
    return z


#: Mesh periods :func:`kernel_linear_blocked` takes side by side at most.
COLUMN_CHUNK = 64  # a multiple of 8


@nb.njit(cache=True, nogil=True, fastmath={"contract"})
def kernel_linear_blocked(maps, z, x, mc0, n_mesh, phi0, dphi, brk, omega, mesh, t_out0, dt_out, out, out_idx, out_stop, qmax):  # fmt: skip
    """:func:`kernel_linear` (without a period store) by mesh periods side by side.

    The state at the start of each of the ``n_mesh`` mesh periods comes first, from the mesh
    period's affine map ``z`` (:func:`period_maps`): a (2n x (2n + 1 + 4 r)) product a mesh
    period. The steps inside the mesh periods then run for all the mesh periods of a class at
    once, step by step, the loops along the mesh periods (which vectorises), and write the
    outputs that fall in each step, as :func:`kernel_linear` does ([q, q'] or [q, q', q'']
    a row; or [q] alone, when ``out`` has n columns, which needs no accelerations). The result is
    :func:`kernel_linear`'s to rounding (the period's start states are one product away rather
    than ``steps`` products). Without outputs (``out_stop <= out_idx``: a settling run) the
    start states are all there is to it. Returns (status, out_idx, time) as
    :func:`kernel_linear` does; the runaway check is on the mesh periods' end states.

    The steps within a mesh period leave out :func:`kernel_linear`'s rigid-mode correction
    (their rounding moves the rigid-body coordinate by a few ulp over a mesh period); it is
    made once a mesh period instead, on the period's start states: the rigid-body coordinate
    moves by exactly ``T rho . q'`` over the period T. The transmission error's e and e' at
    every point of a chunk's mesh periods come first, from the periods' coefficients and the
    basis (:class:`SteBasis`). No BLAS call: its threads would only wait on products this
    small."""
    cls = maps.cls
    samp = maps.ste_amplitude
    om = maps.omega
    varying = samp.size > 0
    bvr = maps.ste_vr
    bvi = maps.ste_vi
    nr = bvr.shape[0] if varying else 0
    n2 = x.size
    n = n2 // 2
    nocc = cls.size
    ns = phi0.size
    ng = z.shape[0]
    with_acc = out.shape[1] >= 3 * n
    q_only = out.shape[1] < 2 * n  # [q] a row: no velocities, so no accelerations either
    rho = maps.rho
    urho = maps.urho
    t_period = mesh / omega
    if n_mesh <= 0:
        return 0, out_idx, mc0 * mesh / omega
    # the mesh periods' start states and coefficients
    x0 = np.empty((n_mesh + 1, n2))
    coef = np.zeros((n_mesh, 4 * nr))
    if varying:  # each mesh period's ste_coefficients, [br; bi; dr; di] a row
        for im in range(n_mesh):
            c = coef[im]
            ste_coefficients(
                samp, maps.ste_order, maps.ste_phase, maps.teeth, maps.ste_b, (mc0 + im) * mesh,
                c[:nr], c[nr : 2 * nr], c[2 * nr : 3 * nr], c[3 * nr :],
            )  # fmt: skip
    for j in range(n2):
        x0[0, j] = x[j]
    for im in range(n_mesh):
        mc = mc0 + im
        g = cls[mc % nocc]
        bad = 0.0
        for j in range(n2):
            v = z[g, j, n2]
            for c in range(n2):
                v += z[g, j, c] * x0[im, c]
            for q in range(4 * nr):
                v += z[g, j, n2 + 1 + q] * coef[im, q]
            x0[im + 1, j] = v
        dq = 0.0
        dv = 0.0
        for j in range(n):
            dq += rho[j] * (x0[im + 1, j] - x0[im, j] - t_period * x0[im, n + j])
            dv += rho[j] * (x0[im + 1, n + j] - x0[im, n + j])
        for j in range(n):
            x0[im + 1, j] -= dq * urho[j]
            x0[im + 1, n + j] -= dv * urho[j]
            bad += abs(x0[im + 1, j])
        if not (bad < qmax):
            return 1, out_idx, (mc + 1) * mesh / omega
    # the basis over the points, a point a row (for e and e' of a chunk's mesh periods)
    vrt = np.ascontiguousarray(bvr.T)
    vit = np.ascontiguousarray(bvi.T)
    if out_stop <= out_idx:  # no output: the mesh periods' ends are the whole answer
        for j in range(n2):
            x[j] = x0[n_mesh, j]
        return 0, out_idx, (mc0 + n_mesh) * mesh / omega
    # the first output of each mesh period: after the last of the one before (the outputs up
    # to its last step's end, as kernel_linear assigns them)
    ends = np.empty(n_mesh + 1, np.int64)
    lim_last = (phi0[ns - 1] + dphi[ns - 1]) / omega
    lim_tol = 1e-9 * dphi[ns - 1] / omega
    for im in range(n_mesh + 1):
        lim = (mc0 + im - 1) * mesh / omega + lim_last + lim_tol
        j = int(math.floor((lim - t_out0) / dt_out)) + 1
        while j > 0 and t_out0 + (j - 1) * dt_out > lim:
            j -= 1
        while t_out0 + j * dt_out <= lim:
            j += 1
        ends[im] = max(j, out_idx)
    first = ends[:n_mesh].copy()
    first[0] = out_idx
    last = min(ends[n_mesh], out_stop)
    # the steps, a class's mesh periods side by side
    for g in range(ng):
        count = 0
        for im in range(n_mesh):
            if cls[(mc0 + im) % nocc] == g:
                count += 1
        if count == 0:
            continue
        every = np.empty(count, np.int64)
        k = 0
        for im in range(n_mesh):
            if cls[(mc0 + im) % nocc] == g:
                every[k] = im
                k += 1
        # a chunk of them at a time: their states and coefficients stay in the cache
        for start in range(0, count, COLUMN_CHUNK):
            real = min(COLUMN_CHUNK, count - start)
            col = every[start : start + real]
            # padded to a multiple of 8 columns (which the loops vectorise best); the padding
            # starts at rest and writes nothing
            nk = (real + 7) // 8 * 8
            slab = np.zeros((2, n2, nk))  # the steps' start and end states, swapped each step
            xs = slab[0]
            xn = slab[1]
            a0 = np.zeros((n, nk))
            ae = np.zeros((n, nk))
            e = np.zeros((4, nk))
            s = np.ones(nk)
            jn = np.full(nk, out_stop, np.int64)
            tstart = np.zeros(nk)  # each mesh period's start [s]
            cc = np.zeros((4 * nr, nk))  # the mesh periods' coefficients, a period a column
            for k in range(real):
                im = col[k]
                jn[k] = first[im]
                tstart[k] = (mc0 + im) * mesh / omega
                for j in range(n2):
                    xs[j, k] = x0[im, j]
                for q in range(4 * nr):
                    cc[q, k] = coef[im, q]
            if varying:  # e and e' [m/s] at every point: (steps + 1, nk) each
                ste_e = np.zeros((ns + 1, nk))
                ste_d = np.zeros((ns + 1, nk))
                for p in range(ns + 1):
                    for q in range(nr):
                        a = vrt[p, q]
                        b = vit[p, q]
                        for k in range(nk):
                            ste_e[p, k] += a * cc[q, k] - b * cc[nr + q, k]
                            ste_d[p, k] += a * cc[2 * nr + q, k] - b * cc[3 * nr + q, k]
                    for k in range(nk):
                        ste_d[p, k] *= om
                for k in range(nk):
                    e[2, k] = ste_e[0, k]
                    e[3, k] = ste_d[0, k]
            for i in range(ns):
                pa = phi0[i]
                dp = dphi[i]
                h = dp / omega
                if varying:
                    for k in range(nk):
                        e[0, k] = e[2, k]
                        e[1, k] = e[3, k]
                        e[2, k] = ste_e[i + 1, k]
                        e[3, k] = ste_d[i + 1, k]
                _advance_columns(maps, g, i, xs, xn, e, s, varying)
                if q_only:
                    pass
                elif i == 0 or brk[i - 1]:
                    _column_accelerations(maps.c0, maps.ain, maps.at0, g, i, 0, e, xs, a0, varying)
                else:
                    for j in range(n):
                        for k in range(nk):
                            a0[j, k] = ae[j, k]
                if not q_only:
                    _column_accelerations(maps.ce, maps.ain, maps.ate, g, i, 2, e, xn, ae, varying)
                # the step's ends in each mesh period's time: its start's time plus the local ones
                ta_loc = pa / omega
                lim_loc = (pa + dp) / omega + 1e-9 * h
                inv_h = 1.0 / h
                for k in range(nk):
                    jo = jn[k]
                    if jo >= out_stop:
                        continue
                    lim = tstart[k] + lim_loc
                    to = t_out0 + jo * dt_out
                    if to > lim:
                        continue
                    ta = tstart[k] + ta_loc
                    while jo < out_stop:
                        to = t_out0 + jo * dt_out
                        if to > lim:
                            break
                        if q_only:  # the values' weights alone (hermite's first four)
                            u = (to - ta) * inv_h
                            if u < 0.0:
                                u = 0.0
                            u2 = u * u
                            u3 = u2 * u
                            g00 = 2 * u3 - 3 * u2 + 1
                            g10 = (u3 - 2 * u2 + u) * h
                            g01 = -2 * u3 + 3 * u2
                            g11 = (u3 - u2) * h
                            for j in range(n):
                                out[jo, j] = (
                                    g00 * xs[j, k] + g10 * xs[n + j, k]
                                    + g01 * xn[j, k] + g11 * xn[n + j, k]
                                )  # fmt: skip
                            jo += 1
                            continue
                        h00, h10, h01, h11, d00, d10, d01, d11 = hermite(to, ta, h)
                        for j in range(n):
                            out[jo, j] = (
                                h00 * xs[j, k] + h10 * h * xs[n + j, k]
                                + h01 * xn[j, k] + h11 * h * xn[n + j, k]
                            )  # fmt: skip
                        for j in range(n):
                            out[jo, n + j] = (
                                h00 * xs[n + j, k] + h10 * h * a0[j, k]
                                + h01 * xn[n + j, k] + h11 * h * ae[j, k]
                            )  # fmt: skip
                        if with_acc:
                            for j in range(n):
                                out[jo, 2 * n + j] = (
                                    d00 * xs[n + j, k] + d10 * h * a0[j, k]
                                    + d01 * xn[n + j, k] + d11 * h * ae[j, k]
                                )  # fmt: skip
                        jo += 1
                    jn[k] = jo
                xs, xn = xn, xs
    for j in range(n2):
        x[j] = x0[n_mesh, j]
    return 0, last, (mc0 + n_mesh) * mesh / omega
