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

Two kernels take the same steps. :func:`_kernel` evaluates the equations of motion four times a
step and serves every model, the nonlinear one (backlash, contact loss) included. For the linear
model each RK4 step is an affine map of the state, ``x' = P x + r``, fixed by the mesh terms at
the step's start, middle and end; a mesh period's maps depend only on which stiffness-table rows
its pairs use, so a healthy pair has one set of maps for all its mesh periods and a tooth fault
adds the few mesh periods its tooth is in contact in (:func:`mesh_period_classes`).
:func:`step_maps` builds them once per run and :func:`_kernel_linear` then takes a step as one
(2n x 2n) matrix-vector product, several times faster than the direct kernel on the reference
pair, with the same result to rounding (tests/dynamics/test_step_maps.py).

References
----------
Hairer, E., Norsett, S. P., & Wanner, G. (1993). *Solving Ordinary Differential Equations I*,
2nd ed., Springer, section II.1 and II.6 (dense output). https://doi.org/10.1007/978-3-540-78862-1
"""

from __future__ import annotations

import dataclasses
import math
import time

import numba as nb
import numpy as np

from ..errors import GearvibError, ParameterError

__all__ = [
    "IntegrationError",
    "Schedule",
    "make_schedule",
    "mesh_period_classes",
    "mesh_terms",
    "step_maps",
    "step_map_bytes",
    "StepMaps",
    "run_kernel",
    "warmup",
    "STABILITY_LIMIT",
    "DEFAULT_STEP_FACTOR",
]

#: Largest omega_max * h accepted for a user-given step (RK4 is stable below 2 sqrt(2)).
STABILITY_LIMIT = 2.5
#: Default omega_max * h: converged to better than 1e-3 of the peak-to-peak DTE on the reference
#: pair (tests/dynamics/test_integrate.py, benchmarks/bench_dynamics.py).
DEFAULT_STEP_FACTOR = 0.5
#: Largest change of k_m within one step, relative to its mean.
MAX_STIFFNESS_CHANGE = 0.05


class IntegrationError(GearvibError, ArithmeticError):
    """The integration produced a non-finite or runaway state."""


@nb.njit(cache=True, nogil=True, inline="always")
def _mesh_eval(mcm, phi, side, w, m_last, delta, exit_angle, mesh, s_start, rbp, s_pitch, line):
    """k_m and the friction weights at offset phi of mesh period mcm (side -1 left, +1 right)."""
    nocc = w.shape[0]
    eps = 1e-9 * delta * side
    k = 0.0
    a = 0.0
    bp = 0.0
    bg = 0.0
    dmax = int(exit_angle / mesh) + 1
    for d in range(dmax + 1):
        local = d * mesh + phi + eps
        if local < 0.0 or local >= exit_angle:
            continue
        n = (mcm - d) % nocc
        x = local / delta
        m = int(x)
        if m >= m_last:
            m = m_last - 1
        fr = x - m
        kj = w[n, m] + fr * (w[n, m + 1] - w[n, m])
        s = s_start + rbp * local
        sg = 1.0 if s > s_pitch else -1.0
        k += kj
        a += kj * sg
        bp += kj * sg * s
        bg += kj * sg * (line - s)
    if k > 0.0:
        a /= k
        bp /= k
        bg /= k
    return k, a, bp, bg


@nb.njit(cache=True, nogil=True)
def _mesh_eval_many(
    mcm, phi, side, w, m_last, delta, exit_angle, mesh, s_start, rbp, s_pitch, line
):
    n = mcm.size
    out = np.empty((n, 4))
    for i in range(n):
        k, a, bp, bg = _mesh_eval(
            mcm[i], phi[i], side, w, m_last, delta, exit_angle, mesh, s_start, rbp, s_pitch, line
        )
        out[i, 0] = k
        out[i, 1] = a
        out[i, 2] = bp
        out[i, 3] = bg
    return out


@nb.njit(cache=True, nogil=True, inline="always")
def _ste(phi, amp, order, phase, z1, omega):
    e = 0.0
    ed = 0.0
    for j in range(amp.size):
        arg = order[j] * z1 * phi + phase[j]
        e += amp[j] * math.cos(arg)
        ed -= amp[j] * order[j] * z1 * omega * math.sin(arg)
    return e, ed


@nb.njit(cache=True, nogil=True, inline="always")
def _accel(
    q,
    qd,
    k,
    fa,
    fbp,
    fbg,
    e,
    ed,
    minv,
    kr,
    kc,
    kv,
    cr,
    cc,
    cv,
    f0,
    ix,
    rbp,
    rbg,
    fric,
    cm,
    backlash,
    phir,
    ur,
    rigid,
    force,
    acc,
):
    """Accelerations acc from the state; returns the mesh force F_p [N]."""
    n = q.size
    ixp = ix[0]
    iyp = ix[1]
    itp = ix[2]
    ixg = ix[3]
    iyg = ix[4]
    itg = ix[5]
    y = q[iyp] - q[iyg] + rbp * q[itp] - rbg * q[itg]
    yd = qd[iyp] - qd[iyg] + rbp * qd[itp] - rbg * qd[itg]
    d = y - e
    dd = yd - ed
    if backlash < 0.0:
        fp = k * d + cm * dd
        fr = fp
    elif k <= 0.0:
        # no tooth pair in contact (a missing or broken tooth): no force, damping included
        fp = 0.0
        fr = 0.0
    elif d > 0.0:
        # a contact pushes, never pulls: the damping term must not hold separating teeth
        fp = k * d + cm * dd
        if fp < 0.0:
            fp = 0.0
        fr = fp
    elif d < -backlash:
        fp = k * (d + backlash) + cm * dd
        if fp > 0.0:
            fp = 0.0
        fr = 0.0
    else:
        fp = 0.0
        fr = 0.0
    for i in range(n):
        force[i] = f0[i]
    for j in range(kv.size):
        force[kr[j]] -= kv[j] * q[kc[j]]
    for j in range(cv.size):
        force[cr[j]] -= cv[j] * qd[cc[j]]
    force[iyp] -= fp
    force[itp] -= rbp * fp
    force[iyg] += fp
    force[itg] += rbg * fp
    ff = fric * fr
    force[ixp] += ff * fa
    force[ixg] -= ff * fa
    force[itp] -= ff * fbp
    force[itg] += ff * fbg
    for i in range(n):
        acc[i] = minv[i] * force[i]
    if rigid:
        s = 0.0
        for i in range(n):
            s += phir[i] * force[i]
        for i in range(n):
            acc[i] -= s * ur[i]
    return fp


@nb.njit(cache=True, nogil=True, inline="always")
def _hermite(to, ta, h):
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


@nb.njit(cache=True, nogil=True)
def _kernel(
    x,
    mc0,
    n_mesh,
    phi0,
    dphi,
    brk,
    omega,
    mesh,
    minv,
    kr,
    kc,
    kv,
    cr,
    cc,
    cv,
    f0,
    ix,
    rbp,
    rbg,
    fric,
    cm,
    backlash,
    w,
    m_last,
    delta,
    exit_angle,
    s_start,
    s_pitch,
    line,
    amp,
    order,
    phase,
    z1,
    phir,
    ur,
    rigid,
    t_out0,
    dt_out,
    out,
    out_idx,
    out_stop,
    qmax,
    first_side,
):
    """Integrate ``n_mesh`` mesh periods from mesh count ``mc0``; x = [q, q'] updated in place.

    Dense output goes to rows ``out_idx .. out_stop - 1`` of ``out`` as [q, q', q''], or as
    [q, q'] when ``out`` has only 2 n columns. The first step starts from the right limit of
    the mesh terms (``first_side`` 1) or the left (-1: continuing a step that ended there).
    Returns (status, out_idx, time): status 0 ok, 1 non-finite or runaway state at ``time``.
    """
    n = minv.size
    nocc = w.shape[0]
    ns = phi0.size
    with_acc = out.shape[1] >= 3 * n  # [q, q'] only: the anti-aliased recording
    q = x[:n].copy()
    qd = x[n:].copy()
    force = np.empty(n)
    a0 = np.empty(n)
    a2 = np.empty(n)
    a3 = np.empty(n)
    a4 = np.empty(n)
    ae = np.empty(n)
    q2 = np.empty(n)
    v2 = np.empty(n)
    q3 = np.empty(n)
    v3 = np.empty(n)
    q4 = np.empty(n)
    v4 = np.empty(n)
    qn = np.empty(n)
    vn = np.empty(n)
    need_start = True
    side0 = first_side
    for im in range(n_mesh):
        mc = mc0 + im
        mcm = mc % nocc
        base = mc * mesh
        for i in range(ns):
            pa = phi0[i]
            dp = dphi[i]
            h = dp / omega
            ta = (base + pa) / omega
            tb = (base + pa + dp) / omega
            if need_start:
                k, fa, fbp, fbg = _mesh_eval(
                    mcm, pa, side0, w, m_last, delta, exit_angle, mesh, s_start, rbp, s_pitch, line
                )
                side0 = 1.0
                e, ed = _ste(pa, amp, order, phase, z1, omega)
                _accel(
                    q,
                    qd,
                    k,
                    fa,
                    fbp,
                    fbg,
                    e,
                    ed,
                    minv,
                    kr,
                    kc,
                    kv,
                    cr,
                    cc,
                    cv,
                    f0,
                    ix,
                    rbp,
                    rbg,
                    fric,
                    cm,
                    backlash,
                    phir,
                    ur,
                    rigid,
                    force,
                    a0,
                )
            else:
                for j in range(n):
                    a0[j] = ae[j]
            pm = pa + 0.5 * dp
            km, fam, fbpm, fbgm = _mesh_eval(
                mcm, pm, 0.0, w, m_last, delta, exit_angle, mesh, s_start, rbp, s_pitch, line
            )
            em, edm = _ste(pm, amp, order, phase, z1, omega)
            pb = pa + dp
            kb, fab, fbpb, fbgb = _mesh_eval(
                mcm, pb, -1.0, w, m_last, delta, exit_angle, mesh, s_start, rbp, s_pitch, line
            )
            eb, edb = _ste(pb, amp, order, phase, z1, omega)
            hh = 0.5 * h
            for j in range(n):
                q2[j] = q[j] + hh * qd[j]
                v2[j] = qd[j] + hh * a0[j]
            _accel(
                q2,
                v2,
                km,
                fam,
                fbpm,
                fbgm,
                em,
                edm,
                minv,
                kr,
                kc,
                kv,
                cr,
                cc,
                cv,
                f0,
                ix,
                rbp,
                rbg,
                fric,
                cm,
                backlash,
                phir,
                ur,
                rigid,
                force,
                a2,
            )
            for j in range(n):
                q3[j] = q[j] + hh * v2[j]
                v3[j] = qd[j] + hh * a2[j]
            _accel(
                q3,
                v3,
                km,
                fam,
                fbpm,
                fbgm,
                em,
                edm,
                minv,
                kr,
                kc,
                kv,
                cr,
                cc,
                cv,
                f0,
                ix,
                rbp,
                rbg,
                fric,
                cm,
                backlash,
                phir,
                ur,
                rigid,
                force,
                a3,
            )
            for j in range(n):
                q4[j] = q[j] + h * v3[j]
                v4[j] = qd[j] + h * a3[j]
            _accel(
                q4,
                v4,
                kb,
                fab,
                fbpb,
                fbgb,
                eb,
                edb,
                minv,
                kr,
                kc,
                kv,
                cr,
                cc,
                cv,
                f0,
                ix,
                rbp,
                rbg,
                fric,
                cm,
                backlash,
                phir,
                ur,
                rigid,
                force,
                a4,
            )
            h6 = h / 6.0
            bad = 0.0
            for j in range(n):
                qn[j] = q[j] + h6 * (qd[j] + 2.0 * v2[j] + 2.0 * v3[j] + v4[j])
                vn[j] = qd[j] + h6 * (a0[j] + 2.0 * a2[j] + 2.0 * a3[j] + a4[j])
                bad += abs(qn[j])
            if not (bad < qmax):
                return 1, out_idx, tb
            _accel(
                qn,
                vn,
                kb,
                fab,
                fbpb,
                fbgb,
                eb,
                edb,
                minv,
                kr,
                kc,
                kv,
                cr,
                cc,
                cv,
                f0,
                ix,
                rbp,
                rbg,
                fric,
                cm,
                backlash,
                phir,
                ur,
                rigid,
                force,
                ae,
            )
            # dense output: cubic Hermite on [ta, tb]
            while out_idx < out_stop:
                to = t_out0 + out_idx * dt_out
                if to > tb + 1e-9 * h:
                    break
                h00, h10, h01, h11, d00, d10, d01, d11 = _hermite(to, ta, h)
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
    return 0, out_idx, (mc0 + n_mesh) * mesh / omega


@nb.njit(cache=True, nogil=True)
def _accel_map(
    k, fa, fbp, fbg, e, ed, minv, kr, kc, kv, cr, cc, cv, f0, ix, rbp, rbg, fric, cm, backlash,
    phir, ur, rigid, zero, q, qd, force, acc, fmat,
):  # fmt: skip
    """The augmented derivative matrix ``fmat`` ((2n+1) x (2n+1)) of the linear model at one
    set of mesh terms: d[q, q', 1]/dt = fmat [q, q', 1], from :func:`_accel` on the unit states
    without forcing and on the zero state with it."""
    n = minv.size
    n2 = 2 * n
    for r in range(n2 + 1):
        for c in range(n2 + 1):
            fmat[r, c] = 0.0
    for j in range(n):
        fmat[j, n + j] = 1.0
    for j in range(n2 + 1):
        forced = j == n2
        for c in range(n):
            q[c] = 0.0
            qd[c] = 0.0
        if j < n:
            q[j] = 1.0
        elif j < n2:
            qd[j - n] = 1.0
        s0 = 1.0 if forced else 0.0
        f = f0 if forced else zero
        _accel(
            q, qd, k, fa, fbp, fbg, s0 * e, s0 * ed, minv, kr, kc, kv, cr, cc, cv, f, ix, rbp,
            rbg, fric, cm, backlash, phir, ur, rigid, force, acc,
        )  # fmt: skip
        for c in range(n):
            fmat[n + c, j] = acc[c]


@nb.njit(cache=True, nogil=True)
def _step_maps(
    mcm, phi0, dphi, brk, omega, mesh, minv, kr, kc, kv, cr, cc, cv, f0, ix, rbp, rbg, fric, cm,
    backlash, w, m_last, delta, exit_angle, s_start, s_pitch, line, amp, order, phase, z1, phir,
    ur, rigid, pt, r, at0, c0, ate, ce,
):  # fmt: skip
    """The affine maps of the RK4 steps of mesh period ``mcm`` of the linear model.

    Step i takes x = [q, q'] to ``x' = P x + r`` with ``pt[i] = P^T``; the accelerations at its
    start and end are ``at0[i]^T x + c0[i]`` and ``ate[i]^T x' + ce[i]``. With the augmented
    derivative matrices F0, Fm, Fb at the start (the right limit after a jump, else the left
    limit, as :func:`_kernel` continues a step), the middle and the end (left limit), the RK4
    step is ``I + h/6 (M1 + 2 M2 + 2 M3 + M4)``, M1 = F0, M2 = Fm (I + h/2 M1),
    M3 = Fm (I + h/2 M2), M4 = Fb (I + h M3): the kernel's step, in matrix form.
    """
    n = minv.size
    n2 = 2 * n
    na = n2 + 1
    ns = phi0.size
    zero = np.zeros(n)
    q = np.empty(n)
    qd = np.empty(n)
    force = np.empty(n)
    acc = np.empty(n)
    f_0 = np.empty((na, na))
    f_m = np.empty((na, na))
    f_b = np.empty((na, na))
    m2 = np.empty((na, na))
    m3 = np.empty((na, na))
    m4 = np.empty((na, na))
    for i in range(ns):
        pa = phi0[i]
        dp = dphi[i]
        h = dp / omega
        side = 1.0 if (i == 0 or brk[i - 1]) else -1.0
        for f_s, ph, sd in ((f_0, pa, side), (f_m, pa + 0.5 * dp, 0.0), (f_b, pa + dp, -1.0)):
            k, fa, fbp, fbg = _mesh_eval(
                mcm, ph, sd, w, m_last, delta, exit_angle, mesh, s_start, rbp, s_pitch, line
            )
            e, ed = _ste(ph, amp, order, phase, z1, omega)
            _accel_map(
                k, fa, fbp, fbg, e, ed, minv, kr, kc, kv, cr, cc, cv, f0, ix, rbp, rbg, fric,
                cm, backlash, phir, ur, rigid, zero, q, qd, force, acc, f_s,
            )  # fmt: skip
        # M_next = F (I + c M_prev), with M1 = F0
        for dst, fm, src, cf in ((m2, f_m, f_0, 0.5 * h), (m3, f_m, m2, 0.5 * h), (m4, f_b, m3, h)):
            for rr in range(na):
                for c in range(na):
                    dst[rr, c] = fm[rr, c]
                for j in range(na):
                    v = cf * fm[rr, j]
                    if v != 0.0:
                        for c in range(na):
                            dst[rr, c] += v * src[j, c]
        h6 = h / 6.0
        for rr in range(n2):
            for c in range(n2):
                pt[i, c, rr] = (1.0 if rr == c else 0.0) + h6 * (
                    f_0[rr, c] + 2.0 * m2[rr, c] + 2.0 * m3[rr, c] + m4[rr, c]
                )
            r[i, rr] = h6 * (f_0[rr, n2] + 2.0 * m2[rr, n2] + 2.0 * m3[rr, n2] + m4[rr, n2])
        for c in range(n):
            c0[i, c] = f_0[n + c, n2]
            ce[i, c] = f_b[n + c, n2]
            for j in range(n2):
                at0[i, j, c] = f_0[n + c, j]
                ate[i, j, c] = f_b[n + c, j]


@nb.njit(cache=True, nogil=True)
def _kernel_linear(
    x, mc0, n_mesh, phi0, dphi, omega, mesh, cls, pt, r, at0, c0, ate, ce, rho, urho, t_out0,
    dt_out, out, out_idx, out_stop, qmax,
):  # fmt: skip
    """:func:`_kernel` for the linear model with the steps' maps (:func:`_step_maps`) of each
    class of mesh period, ``cls[mesh count % occurrences]``: a matrix-vector product a step,
    and two more (the accelerations) on the steps with output. The dense output is the
    kernel's, written out here because a call per step would cost more than the step.

    The rigid-body coordinate ``rho . q`` has no force, so each step moves it by exactly
    ``h rho . q'`` and leaves ``rho . q'`` as it was; the rounding of the maps' entries would
    add to both every step, so what a step adds beyond that is taken out along the rigid mode
    ``urho`` (``rho . urho = 1``; all zero without a rigid mode). What is left is the rounding
    of those dot products, as in the direct kernel (1e-14 rad over seconds)."""
    n2 = x.size
    n = n2 // 2
    nocc = cls.size
    ns = phi0.size
    with_acc = out.shape[1] >= 3 * n
    xv = x.copy()
    xn = np.empty(n2)
    a0 = np.empty(n)
    ae = np.empty(n)
    for im in range(n_mesh):
        mc = mc0 + im
        g = cls[mc % nocc]
        base = mc * mesh
        for i in range(ns):
            pa = phi0[i]
            dp = dphi[i]
            h = dp / omega
            tb = (base + pa + dp) / omega
            p = pt[g, i]
            for c in range(n2):
                xn[c] = r[g, i, c]
            for c in range(n2):
                xc = xv[c]
                for j in range(n2):
                    xn[j] += p[c, j] * xc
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
            if out_idx < out_stop and t_out0 + out_idx * dt_out <= tb + 1e-9 * h:
                u0 = at0[g, i]
                u1 = ate[g, i]
                for j in range(n):
                    a0[j] = c0[g, i, j]
                    ae[j] = ce[g, i, j]
                for c in range(n2):
                    xc = xv[c]
                    yc = xn[c]
                    for j in range(n):
                        a0[j] += u0[c, j] * xc
                        ae[j] += u1[c, j] * yc
                ta = (base + pa) / omega
                while out_idx < out_stop:
                    to = t_out0 + out_idx * dt_out
                    if to > tb + 1e-9 * h:
                        break
                    h00, h10, h01, h11, d00, d10, d01, d11 = _hermite(to, ta, h)
                    for j in range(n):
                        out[out_idx, j] = (
                            h00 * xv[j] + h10 * h * xv[n + j] + h01 * xn[j] + h11 * h * xn[n + j]
                        )
                        out[out_idx, n + j] = (
                            h00 * xv[n + j] + h10 * h * a0[j] + h01 * xn[n + j] + h11 * h * ae[j]
                        )
                    if with_acc:
                        for j in range(n):
                            out[out_idx, 2 * n + j] = (
                                d00 * xv[n + j]
                                + d10 * h * a0[j]
                                + d01 * xn[n + j]
                                + d11 * h * ae[j]
                            )
                    out_idx += 1
            for j in range(n2):
                xv[j] = xn[j]
    for j in range(n2):
        x[j] = xv[j]
    return 0, out_idx, (mc0 + n_mesh) * mesh / omega


@nb.njit(cache=True, nogil=True)
def _triangle_averages(buf, lo, count, n, dth, tri):
    """Triangle-weighted averages (half-width ``dth``) centred on the points ``buf[lo + i + 1]``
    (i < count) of [q, q'] at spacing ``dth``, into ``tri`` as [q, q', q''].

    The triangle is the interval average taken twice, so each is exact from the points: q''
    from the second difference of q, q' from the difference of the two interval averages of q
    beside the point (each the trapezoid less the Hermite correction ``dth / 12`` times the
    difference of q'), and q as the point plus ``dth^2 / 12`` times that q'' (fourth order).
    """
    w12 = dth / 12.0
    inv = 1.0 / dth
    c2 = dth * dth / 12.0
    for i in range(count):
        a = lo + i
        for c in range(n):
            q0 = buf[a, c]
            q1 = buf[a + 1, c]
            q2 = buf[a + 2, c]
            v0 = buf[a, n + c]
            v1 = buf[a + 1, n + c]
            v2 = buf[a + 2, n + c]
            acc = (q2 - 2.0 * q1 + q0) * inv * inv
            left = 0.5 * (q0 + q1) - w12 * (v1 - v0)
            right = 0.5 * (q1 + q2) - w12 * (v2 - v1)
            tri[i, c] = q1 + c2 * acc
            tri[i, n + c] = (right - left) * inv
            tri[i, 2 * n + c] = acc


@nb.njit(cache=True, nogil=True)
def _symmetric_fir(x, h, y, r0, m):
    """``y[r0 + i] = sum_j h[j] x[i + j]`` for i < m, h symmetric of odd length, over rows."""
    c = (h.size - 1) // 2
    nc = x.shape[1]
    for i in range(m):
        j0 = i + c
        r = r0 + i
        w = h[c]
        for k in range(nc):
            y[r, k] = w * x[j0, k]
        for d in range(1, c + 1):
            w = h[c + d]
            for k in range(nc):
                y[r, k] += w * (x[j0 - d, k] + x[j0 + d, k])


def _decimate(buf, lo, m, n, dth, stages, eq, out, k0):
    """Anti-aliased, decimated [q, q', q''] from point samples [q, q'] at ``2^len(stages) fs``.

    Output ``k0 + k`` (k < m) comes from the points ``buf[lo + 2^len(stages) k + l]``: their
    triangle averages (:func:`_triangle_averages`), then each half-band FIR of ``stages`` in
    turn, each halving the rate (:func:`_halfband`), then the equaliser ``eq`` at fs that
    flattens the pass band (:func:`_symmetric_fir`).
    """
    counts = [m + eq.size - 1]
    for h in stages[::-1]:
        counts.append(2 * (counts[-1] - 1) + h.size)
    counts = counts[::-1]  # rows in front of each stage, the triangle averages first
    x = np.empty((counts[0], 3 * n))
    _triangle_averages(buf, lo, counts[0], n, dth, x)
    for i, h in enumerate(stages):
        y = np.empty((counts[i + 1], 3 * n))
        _halfband(x, h, y, 0, counts[i + 1])
        x = y
    _symmetric_fir(x, eq, out, k0, m)


@nb.njit(cache=True, nogil=True)
def _halfband(x, h, y, r0, m):
    """``y[r0 + i] = sum_j h[j] x[2 i + j]`` for i < m: a half-band FIR (odd length, symmetric,
    zero at even offsets from the centre) with decimation by 2, over the rows of ``x``."""
    c = (h.size - 1) // 2
    nc = x.shape[1]
    for i in range(m):
        j0 = 2 * i + c
        r = r0 + i
        w = h[c]
        for k in range(nc):
            y[r, k] = w * x[j0, k]
        for d in range(1, c + 1, 2):
            w = h[c + d]
            for k in range(nc):
                y[r, k] += w * (x[j0 - d, k] + x[j0 + d, k])


# -- Python side -----------------------------------------------------------------------------


class Schedule:
    """The step grid over one mesh period: start offsets, lengths [rad] and jump flags."""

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
        return int(self.phi0.size)

    @property
    def max_step(self) -> float:
        """Largest time step [s]."""
        return float(self.dphi.max() / self.omega)

    @property
    def min_step(self) -> float:
        return float(self.dphi.min() / self.omega)


def _sparse(a: np.ndarray):
    r, c = np.nonzero(a)
    return r.astype(np.int64), c.astype(np.int64), a[r, c].astype(float)


def highest_frequency(model) -> float:
    """Highest natural angular frequency [rad/s] of the model with the largest mesh stiffness."""
    from scipy.linalg import eigh

    kmax = float(np.max(model.sampled_stiffness()))
    m, _, k = model.linear_matrices(stiffness=kmax)
    w2 = eigh(k, m, eigvals_only=True)
    return float(math.sqrt(max(w2.max(), 0.0)))


def make_schedule(
    model, *, step: float | None = None, step_factor: float = DEFAULT_STEP_FACTOR
) -> Schedule:
    """The integration grid over one mesh period (see the module docstring).

    Parameters
    ----------
    model : DynamicModel
    step : float, optional
        Largest time step [s]; must keep omega_max * step <= :data:`STABILITY_LIMIT`.
    step_factor : float
        omega_max * h when ``step`` is not given, in (0, STABILITY_LIMIT].
    """
    mesh = model.mesh
    omega = model.omega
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
        if not (0 < step_factor <= STABILITY_LIMIT):
            raise ParameterError("step_factor", step_factor, f"a value in (0, {STABILITY_LIMIT}]")
        h_target = step_factor / wmax
    ppm = int(round(mesh.mesh_angle / mesh.delta))
    nodes = np.arange(ppm) * mesh.delta
    breaks = mesh.break_angles()
    pts = np.unique(np.concatenate([nodes, breaks, [mesh.mesh_angle]]))
    keep = np.concatenate([[True], np.diff(pts) > 1e-7 * mesh.delta])
    pts = pts[keep]
    pts[-1] = mesh.mesh_angle
    # relative stiffness change across each interval (largest over all pairs and periods)
    w = mesh.windows
    kmean = model.mean_mesh_stiffness
    dk = np.abs(np.diff(w, axis=1)).max() / kmean if w.shape[1] > 1 else 0.0
    phi0, dphi, brk = [], [], []
    is_break = np.zeros(pts.size, bool)
    for b in breaks:
        is_break[np.argmin(np.abs(pts - b))] = True
    is_break[-1] = True  # the next tooth enters at the end of the mesh period
    for a, b, jb in zip(pts[:-1], pts[1:], is_break[1:], strict=True):
        length = b - a
        n_sub = max(1, math.ceil(length / (omega * h_target) - 1e-9))
        n_sub = max(n_sub, math.ceil(dk * length / mesh.delta / MAX_STIFFNESS_CHANGE - 1e-9))
        for j in range(n_sub):
            phi0.append(a + j * length / n_sub)
            dphi.append(length / n_sub)
            brk.append(bool(jb) and j == n_sub - 1)
    return Schedule(
        np.array(phi0), np.array(dphi), np.array(brk, dtype=np.bool_), omega, wmax, step_factor
    )


def kernel_args(model, *, forcing: bool = True, linear: bool = False):
    """The model's arrays in the order the kernel takes them."""
    mesh = model.mesh
    n = model.n
    minv = 1.0 / np.diag(model.mass)
    if np.abs(model.mass - np.diag(np.diag(model.mass))).max() > 0:
        raise ParameterError("mass", "non-diagonal", "a lumped (diagonal) mass matrix")
    kr, kc, kv = _sparse(model.stiffness)
    cr, cc, cv = _sparse(model.damping)
    f0 = model.force.copy() if forcing else np.zeros(n)
    ste = model.parameters.transmission_error
    if ste is not None and forcing:
        amp, order, phase = ste.arrays()
    else:
        amp, order, phase = np.zeros(0), np.zeros(0), np.zeros(0)
    bl = mesh.backlash
    backlash = -1.0 if (bl is None or linear) else (1e300 if math.isinf(bl) else float(bl))
    if model.rigid_mode is not None:
        phir = model.rigid_mode.astype(float)
        ed = np.zeros(n)
        ed[model.drive_dof] = 1.0
        ur = minv * ed / float(phir @ ed)
        rigid = True
    else:
        phir, ur, rigid = np.zeros(n), np.zeros(n), False
    return (
        minv,
        kr,
        kc,
        kv,
        cr,
        cc,
        cv,
        f0,
        model.mesh_index,
        mesh.base_radius_pinion,
        mesh.base_radius_gear,
        mesh.friction,
        mesh.damping,
        backlash,
        mesh.windows,
        mesh.windows.shape[1] - 1,
        mesh.delta,
        mesh.exit_angle,
        mesh.s_start,
        mesh.s_pitch,
        mesh.line_length,
        amp,
        order,
        phase,
        float(mesh.teeth),
        phir,
        ur,
        rigid,
    )


@dataclasses.dataclass(frozen=True, eq=False)
class StepMaps:
    """The affine maps of every RK4 step of each distinct mesh period of a linear model.

    A mesh period's steps depend only on the rows of the stiffness table of the pairs in
    contact during it; mesh periods with the same rows (all of them for a healthy pair; all but
    the few that a fault's tooth takes part in otherwise) share one set of maps. Integrating
    with the maps takes one (2n x 2n) matrix-vector product a step instead of four evaluations
    of the equations of motion, and gives the same steps (:func:`_step_maps`).
    """

    #: class of each mesh period of the stiffness period
    cls: np.ndarray
    #: per class and step: P^T, r, the start and end acceleration maps and their constants
    pt: np.ndarray
    r: np.ndarray
    at0: np.ndarray
    c0: np.ndarray
    ate: np.ndarray
    ce: np.ndarray
    #: rigid-body coordinate rho . q and its mode (rho . urho = 1); zeros without one
    rho: np.ndarray
    urho: np.ndarray

    @property
    def classes(self) -> int:
        return int(self.pt.shape[0])

    @property
    def nbytes(self) -> int:
        return sum(a.nbytes for a in (self.pt, self.r, self.at0, self.c0, self.ate, self.ce))


#: Largest number of distinct mesh periods for which step maps are built.
MAX_MAP_CLASSES = 64
#: Largest memory the step maps of one run may take [bytes] (each worker of a batch holds its
#: own); beyond it (many distinct mesh periods, very low speeds, many DOFs) the direct kernel runs.
MAX_MAP_BYTES = 64 * 2**20


def mesh_period_classes(model) -> tuple[np.ndarray, np.ndarray]:
    """Class of each mesh period of the stiffness period (by the table rows of the pairs in
    contact during it), and one mesh period of each class."""
    mesh = model.mesh
    w = np.ascontiguousarray(mesh.windows)
    nocc = w.shape[0]
    rows: dict[bytes, int] = {}
    row = np.array([rows.setdefault(w[i].tobytes(), len(rows)) for i in range(nocc)])
    depth = [d for d in range(int(mesh.exit_angle / mesh.mesh_angle) + 2)]
    depth = [d for d in depth if d * mesh.mesh_angle < mesh.exit_angle]
    mc = np.arange(nocc)
    keys = np.stack([row[(mc - d) % nocc] for d in depth], axis=1)
    seen: dict[tuple, int] = {}
    cls = np.empty(nocc, dtype=np.int64)
    first = []
    for i, key in enumerate(map(tuple, keys.tolist())):
        j = seen.get(key)
        if j is None:
            j = seen[key] = len(first)
            first.append(i)
        cls[i] = j
    return cls, np.array(first, dtype=np.int64)


def step_map_bytes(model, schedule: Schedule, classes: int) -> int:
    """Memory the step maps of ``classes`` distinct mesh periods take [bytes]."""
    n = model.n
    per_step = 4 * n * n + 2 * n + 2 * (2 * n * n + n)
    return 8 * per_step * schedule.steps_per_mesh * classes


def step_maps(model, schedule: Schedule, args=None, classes=None) -> StepMaps | None:
    """The :class:`StepMaps` of the model (``None`` for a nonlinear one, with backlash, or when
    it has more than :data:`MAX_MAP_CLASSES` distinct mesh periods or its maps would take more
    than :data:`MAX_MAP_BYTES`). ``classes``: :func:`mesh_period_classes` of the model, if known."""
    if args is None:
        args = kernel_args(model)
    if args[13] >= 0.0:  # backlash: the mesh force is not linear in the state
        return None
    cls, first = mesh_period_classes(model) if classes is None else classes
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
    for j, mcm in enumerate(first):
        _step_maps(
            int(mcm),
            schedule.phi0,
            schedule.dphi,
            schedule.brk,
            model.omega,
            model.mesh.mesh_angle,
            *args,
            pt[j],
            r[j],
            at0[j],
            c0[j],
            ate[j],
            ce[j],
        )
    if model.rigid_mode is not None:
        phi = model.rigid_mode.astype(float)
        rho = model.mass @ phi
        urho = phi / float(phi @ rho)
    else:
        rho = urho = np.zeros(n)
    return StepMaps(cls, pt, r, at0, c0, ate, ce, rho, urho)


def run_kernel(
    model,
    schedule: Schedule,
    x: np.ndarray,
    mc0: int,
    n_mesh: int,
    *,
    args=None,
    maps: StepMaps | None = None,
    out: np.ndarray | None = None,
    t_out0: float = 0.0,
    dt_out: float = 1.0,
    out_idx: int = 0,
    out_stop: int = 0,
):
    """Integrate ``n_mesh`` mesh periods from mesh count ``mc0``; ``x`` is updated in place.

    With ``maps`` (:func:`step_maps` of the same model, schedule and ``args``) the linear
    kernel takes the steps. Returns ``(out_idx, t_end)``; raises :class:`IntegrationError` on a
    non-finite state.
    """
    if args is None:
        args = kernel_args(model)
    if out is None:
        out = np.zeros((1, 3 * model.n))
        out_stop = 0
    if maps is not None:
        status, out_idx, t = _kernel_linear(
            x,
            int(mc0),
            int(n_mesh),
            schedule.phi0,
            schedule.dphi,
            model.omega,
            model.mesh.mesh_angle,
            maps.cls,
            maps.pt,
            maps.r,
            maps.at0,
            maps.c0,
            maps.ate,
            maps.ce,
            maps.rho,
            maps.urho,
            float(t_out0),
            float(dt_out),
            out,
            int(out_idx),
            int(out_stop),
            1.0,
        )
    else:
        status, out_idx, t = _kernel(
            x,
            int(mc0),
            int(n_mesh),
            schedule.phi0,
            schedule.dphi,
            schedule.brk,
            model.omega,
            model.mesh.mesh_angle,
            *args,
            float(t_out0),
            float(dt_out),
            out,
            int(out_idx),
            int(out_stop),
            1.0,
            1.0,
        )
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


def mesh_terms(model, angle: np.ndarray, side: int = 1):
    """k_m [N/m], friction weights (A, B_p [m], B_g [m]), e [m] and e' [m/s] at pinion angles.

    ``angle`` [rad] is measured from the start of the stiffness period; ``side`` picks the right
    (+1) or left (-1) limit at jumps.
    """
    mesh = model.mesh
    th = np.asarray(angle, float)
    mc = np.floor(th / mesh.mesh_angle + 1e-12).astype(np.int64)
    phi = th - mc * mesh.mesh_angle
    phi = np.clip(phi, 0.0, mesh.mesh_angle)
    mcm = np.mod(mc, mesh.occurrences).astype(np.int64)
    vals = _mesh_eval_many(
        mcm,
        phi,
        float(side),
        mesh.windows,
        mesh.windows.shape[1] - 1,
        mesh.delta,
        mesh.exit_angle,
        mesh.mesh_angle,
        mesh.s_start,
        mesh.base_radius_pinion,
        mesh.s_pitch,
        mesh.line_length,
    )
    ste = model.parameters.transmission_error
    if ste is not None and ste.amplitudes:
        amp, order, phase = ste.arrays()
        z1 = mesh.teeth
        arg = order * z1 * th[..., None] + phase
        e = np.sum(amp * np.cos(arg), axis=-1)
        ed = -np.sum(amp * order * z1 * model.omega * np.sin(arg), axis=-1)
    else:
        e = np.zeros_like(th)
        ed = np.zeros_like(th)
    return vals[:, 0], vals[:, 1], vals[:, 2], vals[:, 3], e, ed


def warmup() -> float:
    """Compile (or load from the cache) the kernels on a small case; returns the seconds taken."""
    from ..examples import reference_pair
    from ..stiffness import mesh_stiffness
    from .model import build_model

    t0 = time.perf_counter()
    pair = reference_pair()
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        ms = mesh_stiffness(pair, points_per_mesh=8)
    model = build_model(pair, ms)
    sched = make_schedule(model)
    args = kernel_args(model)
    maps = step_maps(model, sched, args)
    for m in (None, maps):
        for cols in (2, 3):  # anti-aliased [q, q'] and point samples [q, q', q'']
            x = np.zeros(2 * model.n)
            out = np.zeros((4, cols * model.n))
            run_kernel(model, sched, x, 0, 1, args=args, maps=m, out=out, dt_out=1e-5, out_stop=4)
    from .simulation import OVERSAMPLE, _equaliser, _filter_half, _halfbands

    buf = np.zeros((2 * _filter_half(OVERSAMPLE) + 3, 2 * model.n))
    out = np.zeros((1, 3 * model.n))
    eq = _equaliser(OVERSAMPLE)
    _decimate(buf, 0, 1, model.n, 1e-6, _halfbands(OVERSAMPLE), eq, out, 0)
    mesh_terms(model, np.array([0.0, 0.1]))
    return time.perf_counter() - t0


def solve_ivp_reference(
    model,
    x0: np.ndarray,
    duration: float,
    fs: float,
    *,
    method: str = "DOP853",
    rtol: float = 1e-10,
    scale: np.ndarray | None = None,
    segments: str = "nodes",
):
    """The same model integrated by :func:`scipy.integrate.solve_ivp`, as an independent check.

    The integration restarts at every jump of the mesh terms (and, with ``segments="nodes"``, at
    every node of the stiffness table, where the interpolated k_m has a kink), so the adaptive
    solver sees a smooth right-hand side on each segment. Absolute tolerances are scaled per
    state component: ``atol = rtol * scale``.

    Parameters
    ----------
    model : DynamicModel
    x0 : ndarray (2 n,)
        State [q, q'] at pinion angle 0 (t = 0).
    duration, fs : float
        Recorded span [s] and output rate [Hz] (outputs at ``k / fs``).
    method : str
        A :func:`~scipy.integrate.solve_ivp` method.
    rtol : float
        Relative tolerance.
    scale : ndarray (2 n,), optional
        Typical size of each state component (default: from the static deflection).
    segments : {"nodes", "jumps"}
        Restart at every table node and jump, or at the jumps only.

    Returns
    -------
    q, qd : ndarray (n_t, n)
        Displacements and velocities at the output times.
    nfev : int
        Right-hand-side evaluations.
    """
    from scipy.integrate import solve_ivp

    n = model.n
    mesh = model.mesh
    args = kernel_args(model)
    (
        minv,
        kr,
        kc,
        kv,
        cr,
        cc,
        cv,
        f0,
        ix,
        rbp,
        rbg,
        fric,
        cm,
        backlash,
        w,
        m_last,
        delta,
        exit_angle,
        s_start,
        s_pitch,
        line,
        amp,
        order,
        phase,
        z1,
        phir,
        ur,
        rigid,
    ) = args
    omega = model.omega
    if scale is None:
        qs = np.abs(model.static_deflection(0.0))
        qs = np.maximum(qs, 1e-3 * qs.max())
        wm = 2 * math.pi * omega / (2 * math.pi) * mesh.teeth
        scale = np.concatenate([qs, qs * wm])
    atol = rtol * np.asarray(scale, float)
    if segments == "nodes":
        ppm = int(round(mesh.mesh_angle / mesh.delta))
        pts = np.unique(
            np.concatenate([np.arange(ppm) * mesh.delta, mesh.break_angles(), [mesh.mesh_angle]])
        )
    else:
        pts = np.unique(np.concatenate([mesh.break_angles(), [mesh.mesh_angle]]))
    pts = pts[np.concatenate([[True], np.diff(pts) > 1e-7 * mesh.delta])]
    pts[-1] = mesh.mesh_angle
    n_out = int(round(duration * fs))
    t_out = np.arange(n_out) / fs
    qo = np.empty((n_out, n))
    vo = np.empty((n_out, n))
    force = np.empty(n)
    acc = np.empty(n)
    x = np.asarray(x0, float).copy()
    nfev = 0
    n_mesh = math.ceil(t_out[-1] * omega / mesh.mesh_angle + 1e-12)
    nocc = mesh.occurrences
    j = 0
    for mc in range(n_mesh):
        mcm = mc % nocc
        for a, b in zip(pts[:-1], pts[1:], strict=True):
            ta = (mc * mesh.mesh_angle + a) / omega
            tb = (mc * mesh.mesh_angle + b) / omega
            lo, hi = a + 1e-9 * delta, b - 1e-9 * delta

            def rhs(t, xx, mc=mc, mcm=mcm, lo=lo, hi=hi):
                phi = min(max(omega * t - mc * mesh.mesh_angle, lo), hi)
                k, fa, fbp, fbg = _mesh_eval(
                    mcm,
                    phi,
                    0.0,
                    w,
                    m_last,
                    delta,
                    exit_angle,
                    mesh.mesh_angle,
                    s_start,
                    rbp,
                    s_pitch,
                    line,
                )
                e, ed = _ste(phi, amp, order, phase, z1, omega)
                q = xx[:n]
                qd = xx[n:]
                _accel(
                    q,
                    qd,
                    k,
                    fa,
                    fbp,
                    fbg,
                    e,
                    ed,
                    minv,
                    kr,
                    kc,
                    kv,
                    cr,
                    cc,
                    cv,
                    f0,
                    ix,
                    rbp,
                    rbg,
                    fric,
                    cm,
                    backlash,
                    phir,
                    ur,
                    rigid,
                    force,
                    acc,
                )
                return np.concatenate([qd, acc])

            sel_hi = np.searchsorted(t_out, tb, side="right")
            need = j < n_out and t_out[j] <= tb
            sol = solve_ivp(
                rhs, (ta, tb), x, method=method, rtol=rtol, atol=atol, dense_output=need
            )
            if not sol.success:
                raise IntegrationError(f"solve_ivp failed at t = {ta:.6g} s: {sol.message}")
            nfev += sol.nfev
            if need:
                yy = sol.sol(t_out[j:sel_hi])
                qo[j:sel_hi] = yy[:n].T
                vo[j:sel_hi] = yy[n:].T
                j = sel_hi
            x = sol.y[:, -1].copy()
            if j >= n_out:
                return qo, vo, nfev
    return qo[:j], vo[:j], nfev
