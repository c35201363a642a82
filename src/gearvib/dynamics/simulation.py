"""``simulate``: a gear pair at a given speed and load -> :class:`~gearvib.response.Response`.

The orchestrator: mesh stiffness (faults included) -> assembled model -> step grid -> steady
state -> compiled integration resampled to ``fs`` -> derived signals.

Steady state. The transient is not simulated needlessly. For the linear model the periodic
steady state over one mesh period is solved directly (shooting with the monodromy matrix,
``x0 = Phi x0 + x_p``, the rigid-body coordinate pinned), on the last mesh period of the stiffness
period whose tooth pairs are all identical to the median pair (a healthy stretch); the model is
then integrated to the start of the next stiffness period, where the recording starts at pinion
angle 0. For a healthy pair this is the exact steady state and nothing is pre-integrated. When a
fault's response might not have died out over one stiffness period, or with backlash (nonlinear),
whole stiffness periods are added until the slowest mode of the mean system has decayed by
``settle_tolerance``. The time pre-integrated is reported as ``Response.settling_time``, and the
change of the state over the first recorded stiffness period as ``Response.periodicity_error``.
"""

from __future__ import annotations

import dataclasses
import functools
import inspect
import math
import os
import threading
import time
import warnings
from collections.abc import Mapping, Sequence
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import numpy as np

from ..errors import FittedRangeWarning, GearvibError, ParameterError, check_integer, check_range
from ..geometry import GearPair
from .integrate import (
    DEFAULT_STEP_FACTOR,
    IntegrationError,
    _decimate,
    kernel_args,
    make_schedule,
    mesh_period_classes,
    mesh_terms,
    run_kernel,
    step_maps,
)
from .model import DynamicModel, DynamicParameters, build_model

__all__ = ["simulate", "simulate_batch", "simulate_model", "steady_state", "DEFAULT_FS"]

#: Default output sampling rate [Hz] (the reference study's acquisition rate).
DEFAULT_FS = 51_200.0

_PARAM_FIELDS = {f.name for f in dataclasses.fields(DynamicParameters)}


def _clean_period(model: DynamicModel, last: int | None = None) -> tuple[int, float]:
    """The last mesh period (at most ``last``) whose pairs all match the median pair; and the
    largest deviation."""
    mesh = model.mesh
    w = mesh.windows
    med = np.median(w, axis=0)
    dev = np.abs(w - med).max(axis=1) / max(float(np.abs(med).max()), 1.0)
    nocc = w.shape[0]
    dmax = int(mesh.exit_angle / mesh.mesh_angle) + 1
    involved = np.array(
        [
            max(
                dev[(mc - d) % nocc]
                for d in range(dmax + 1)
                if d * mesh.mesh_angle < mesh.exit_angle
            )
            for mc in range(nocc)
        ]
    )
    clean = np.nonzero(involved <= 1e-12)[0]
    if clean.size == nocc:
        return 0, float(dev.max())
    if last is not None and np.any(clean <= last):
        clean = clean[clean <= last]
    if clean.size:
        return int(clean[-1]), float(dev.max())
    return int(np.argmin(involved)), float(dev.max())


def steady_state(model: DynamicModel, schedule, mc: int) -> np.ndarray:
    """Periodic state [q, q'] at the start of mesh period ``mc`` of the linear model.

    Solves ``(I - Phi) x0 = x_p`` over that one mesh period (as if every mesh period were like
    it), with the rigid-body coordinate and its rate pinned at zero.
    """
    n = model.n
    hom = kernel_args(model, forcing=False, linear=True)
    frc = kernel_args(model, forcing=True, linear=True)
    phi = np.empty((2 * n, 2 * n))
    for j in range(2 * n):
        x = np.zeros(2 * n)
        x[j] = 1e-6  # linear: any size below the runaway guard (|q| < 1)
        run_kernel(model, schedule, x, mc, 1, args=hom)
        phi[:, j] = x / 1e-6
    xp = np.zeros(2 * n)
    run_kernel(model, schedule, xp, mc, 1, args=frc)
    a = np.eye(2 * n) - phi
    b = xp
    if model.rigid_mode is not None:
        r = model.rigid_mode @ model.mass
        cons = np.zeros((2, 2 * n))
        cons[0, :n] = r
        cons[1, n:] = r
        scale = np.abs(a).max()
        a = np.vstack([a, cons * scale / np.abs(r).max()])
        b = np.concatenate([b, [0.0, 0.0]])
    x0, *_ = np.linalg.lstsq(a, b, rcond=None)
    return x0


def _mesh_for(pair, faults, points_per_mesh, revolutions):
    from ..stiffness import mesh_stiffness

    kwargs = {"points_per_mesh": points_per_mesh}
    if revolutions is None:
        on_gear = any(getattr(f, "gear", "pinion") == "gear" for f in faults)
        revolutions = pair.hunting_revolutions if on_gear else 1
    kwargs["revolutions"] = check_integer("revolutions", revolutions, 1, 100000)
    if faults:
        if "faults" not in inspect.signature(mesh_stiffness).parameters:
            raise GearvibError(
                "faults need gearvib.mesh_stiffness(..., faults=[...]), which this version does "
                "not provide yet; pass mesh= a MeshStiffness with the fault instead"
            )
        kwargs["faults"] = list(faults)
    return mesh_stiffness(pair, **kwargs)


def simulate(
    pair: GearPair | None = None,
    *,
    speed_rpm: float = 1800.0,
    torque: float = 20.0,
    faults: Sequence = (),
    duration: float = 1.0,
    fs: float = DEFAULT_FS,
    parameters: DynamicParameters | None = None,
    mesh=None,
    points_per_mesh: int = 64,
    revolutions: int | None = None,
    step: float | None = None,
    step_factor: float = DEFAULT_STEP_FACTOR,
    start: str | np.ndarray = "periodic",
    settle: float | None = None,
    settle_tolerance: float = 1e-6,
    antialias: bool | None = None,
    oversample: int = 4,
    **overrides,
):
    """Simulate the vibration of a gear pair at constant speed and load.

    Parameters
    ----------
    pair : GearPair, optional
        The gear pair (default :func:`gearvib.examples.reference_pair`); the pinion drives.
    speed_rpm : float
        Pinion speed [rpm], in (0, 1e5] (default 1800, the reference study's 30 Hz).
    torque : float
        Pinion torque T_p [N m], in [0, 1e5] (default 20); the load torque is T_p R_bg / R_bp.
    faults : sequence of ToothFault
        Forwarded to :func:`gearvib.mesh_stiffness` (ignored when ``mesh`` is given).
    duration : float
        Recorded duration [s], at least one pinion revolution.
    fs : float
        Output sampling rate [Hz], up to 1e7 (default 51,200): at least the mesh frequency over
        0.45 (the anti-aliased recording's flat band), or above twice it with ``antialias``
        False.
    parameters : DynamicParameters, optional
        Supports, friction, damping, backlash, transmission error, housing.
    mesh : MeshStiffness, optional
        A precomputed mesh stiffness (faults included), used instead of computing one.
    points_per_mesh, revolutions : int
        Resolution and span of the mesh stiffness computed here (``revolutions`` defaults to 1,
        or to the hunting period when a fault is on the gear).
    step : float, optional
        Largest integration step [s] (default ``step_factor / omega_max``).
    step_factor : float
        omega_max * h when ``step`` is not given (default 0.5).
    start : {"periodic", "static"} or ndarray
        Initial state: the periodic steady state (default), the static deflection at angle 0
        followed by a settling run, or an explicit state ``[q, q']`` (2 n values) at angle 0,
        recorded from t = 0.
    settle : float, optional
        Time [s] to integrate before recording, rounded up to whole stiffness periods (default:
        what ``settle_tolerance`` needs; 0 with an explicit start).
    settle_tolerance : float
        Decay of the slowest mode required before recording, in (0, 1).
    antialias : bool, optional
        Record what an anti-aliased acquisition at ``fs`` would: each signal averaged with a
        triangle weight of half-width ``1 / (oversample fs)`` (the interval average taken
        twice; exact for the accelerations and velocities), then low-pass filtered and
        decimated to ``fs`` by zero-phase half-band stages and flattened by an equaliser: flat
        within 1e-4 to 0.45 fs and 100 dB down from 0.55 fs, like a measurement system's
        decimation filter. The band 0.45 .. 0.5 fs is its transition band, as on such a
        system.
        Without it the signals are sampled at points, and the broadband content of the
        stiffness jumps (above fs / 2) folds into the band: for the reference pair at 51.2 kHz a
        line at 51,200 - 74 x 690 = 140 Hz, in the pinion acceleration 40 times the mesh line.
        Default: on, except with an explicit ``start`` state (recorded from exactly that state).
    oversample : {4, 8, 16, 32}
        Rate of the points the triangle averages are taken from, in multiples of ``fs``
        (default 4). The triangle rejects the broadband content of the stiffness jumps well
        but not perfectly near multiples of ``oversample fs``, from where it folds into the
        band: for the reference pair's accelerations, lines below 0.45 fs that are not mesh
        harmonics reach 3.5e-4 of the largest harmonic at 4, 3.6e-5 at 8 and 4.9e-6 at 16
        (at a quarter and three quarters more time). Interval averages (a box) left 2.9e-3 at 4.
    **overrides
        Fields of :class:`DynamicParameters` (``friction=0``, ``backlash=1e-5`` ...).

    Returns
    -------
    Response

    Examples
    --------
    >>> import gearvib as gv
    >>> r = gv.simulate(speed_rpm=1800, torque=20, duration=0.05)    # doctest: +SKIP
    >>> r.dte.mean() > 0                                              # doctest: +SKIP
    True

    References
    ----------
    The reference study, section 1; Kahraman & Singh (1991),
    https://doi.org/10.1016/0022-460X(91)90527-Q.
    """
    t_wall = time.perf_counter()
    if pair is None:
        from ..examples import reference_pair

        pair = reference_pair() if mesh is None else mesh.pair
    if not isinstance(pair, GearPair):
        raise ParameterError("pair", type(pair).__name__, "a gearvib.GearPair")
    unknown = set(overrides) - _PARAM_FIELDS
    if unknown:
        raise ParameterError(
            sorted(unknown)[0],
            overrides[sorted(unknown)[0]],
            f"a keyword of simulate() or a DynamicParameters field "
            f"({', '.join(sorted(_PARAM_FIELDS))})",
        )
    params = DynamicParameters() if parameters is None else parameters
    if overrides:
        params = dataclasses.replace(params, **overrides)
    speed_rpm = check_range("speed_rpm", speed_rpm, 0.0, 1e5, high_inclusive=True, unit="rpm")
    mesh_hz = speed_rpm / 60.0 * pair.pinion.teeth if isinstance(pair, GearPair) else 0.0
    fs = _check_fs(fs, mesh_hz, antialias, start)
    t_rev = 60.0 / speed_rpm
    duration = check_range("duration", duration, 0.0, 1e5, unit="s")
    if duration < t_rev * (1 - 1e-9):
        raise ParameterError(
            "duration",
            duration,
            f"at least one pinion revolution, {t_rev:.6g} s at {speed_rpm:g} rpm",
        )
    settle_tolerance = check_range("settle_tolerance", settle_tolerance, 0.0, 1.0)
    if settle is not None:
        settle = check_range("settle", settle, 0.0, 1e5, low_inclusive=True, unit="s")
    faults = tuple(faults or ())
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", FittedRangeWarning)
        if mesh is None:
            mesh = _mesh_for(pair, faults, points_per_mesh, revolutions)
        elif not hasattr(mesh, "pair_stiffness"):
            raise ParameterError("mesh", type(mesh).__name__, "a gearvib.MeshStiffness")
    model = build_model(pair, mesh, speed_rpm=speed_rpm, torque=torque, parameters=params)
    return simulate_model(
        model,
        duration=duration,
        fs=fs,
        step=step,
        step_factor=step_factor,
        start=start,
        settle=settle,
        settle_tolerance=settle_tolerance,
        antialias=antialias,
        oversample=oversample,
        _t_wall=t_wall,
    )


def _check_fs(fs, mesh_hz: float, antialias, start) -> float:
    """The recording must resolve the mesh frequency: above twice it (Nyquist) with point
    samples, and within the anti-aliased recording's flat band (0.45 fs) otherwise (the
    default with a named start; an explicit start state records point samples)."""
    if antialias is None:
        antialias = isinstance(start, str)
    if not antialias:
        return check_range("fs", fs, 2.0 * mesh_hz, 1e7, high_inclusive=True, unit="Hz")
    low = mesh_hz / FINAL_PASS
    return check_range("fs", fs, low, 1e7, low_inclusive=True, high_inclusive=True, unit="Hz")


def simulate_model(
    model: DynamicModel,
    *,
    duration: float = 1.0,
    fs: float = DEFAULT_FS,
    step: float | None = None,
    step_factor: float = DEFAULT_STEP_FACTOR,
    start: str | np.ndarray = "periodic",
    settle: float | None = None,
    settle_tolerance: float = 1e-6,
    antialias: bool | None = None,
    oversample: int = 4,
    _t_wall: float | None = None,
):
    """Integrate an already assembled :class:`DynamicModel` (a custom one, with added DOFs).

    The keywords are those of :func:`simulate`; the faults recorded are those of the model's
    mesh stiffness.
    """
    t_wall = time.perf_counter() if _t_wall is None else _t_wall
    if not isinstance(model, DynamicModel):
        raise ParameterError("model", type(model).__name__, "a gearvib.dynamics.DynamicModel")
    fs = _check_fs(fs, model.omega / (2 * math.pi) * model.pair.pinion.teeth, antialias, start)
    duration = check_range("duration", duration, 0.0, 1e5, unit="s")
    t_rev = 2 * math.pi / model.omega
    if duration < t_rev * (1 - 1e-9):
        raise ParameterError("duration", duration, f"at least one pinion revolution, {t_rev:.6g} s")
    if settle is not None:
        settle = check_range("settle", settle, 0.0, 1e5, low_inclusive=True, unit="s")
    sched = make_schedule(model, step=step, step_factor=step_factor)
    return _run(
        model,
        sched,
        duration=duration,
        fs=fs,
        start=start,
        settle=settle,
        settle_tolerance=check_range("settle_tolerance", settle_tolerance, 0.0, 1.0),
        t_wall=t_wall,
        antialias=antialias,
        oversample=oversample,
        faults=tuple(getattr(model.mesh_stiffness, "faults", ()) or ()),
    )


def _faults_json(faults) -> str:
    """The faults as JSON: a list of ``{"type": ..., field: value}`` (SI units), for databases."""
    import json

    out = []
    for f in faults:
        if dataclasses.is_dataclass(f):
            d = {"type": getattr(f, "kind", type(f).__name__)}
            for fld in dataclasses.fields(f):
                v = getattr(f, fld.name)
                if isinstance(v, np.ndarray):
                    v = v.tolist()
                elif not isinstance(v, (int, float, str, bool, type(None), list, tuple)):
                    v = repr(v)
                d[fld.name] = v
            out.append(d)
        else:
            out.append({"type": type(f).__name__, "repr": repr(f)})
    return json.dumps(out)


#: Largest mesh deflection, beyond the backlash, the model accepts, as a fraction of the base
#: pitch. Elastic deflections are micrometres; past this the next pair would touch outside its
#: nominal contact window (premature contact), which a fixed-window model cannot represent.
DEFLECTION_LIMIT = 0.05


def _check_deflection(model: DynamicModel, time_, d, t_out0) -> None:
    mesh = model.mesh
    b = mesh.backlash
    b = 0.0 if b is None or not math.isfinite(b) else float(b)
    limit = DEFLECTION_LIMIT * model.pair.base_pitch
    bad = np.nonzero((d > limit) | (d < -b - limit))[0]
    if bad.size == 0:
        return
    i = int(bad[0])
    where = (
        f"the mesh deflection reaches {d[i] * 1e3:.3g} mm at t = {time_[i]:.6g} s of the "
        f"recording (t = {time_[i] + t_out0:.6g} s of the integration), beyond "
        f"{DEFLECTION_LIMIT:g} of the base pitch ({limit * 1e3:.3g} mm)"
    )
    if d[i] > 0:
        raise IntegrationError(
            f"{where}: the pinion ran ahead of the gear, through a gap in the contact (a missing "
            "or broken tooth under load), so far that the next tooth pair would touch before its "
            "contact window opens, which this model does not represent; lower the torque (the "
            "reference pair with a missing tooth runs to about 5 N m with backlash=50e-6)"
        )
    raise IntegrationError(
        f"{where} plus the backlash: after losing contact the teeth moved apart freely, with no "
        "back flank within reach; give a finite backlash so that the back flanks catch them "
        "(backlash=50e-6, say), or lower the torque"
    )


#: Default oversampling of the anti-aliased recording: triangle averages of point samples at
#: 4 fs; half-band stages then filter and halve the rate down to fs, and an equaliser at fs
#: takes out the triangle's droop.
OVERSAMPLE = 4
#: Oversampling factors accepted (``simulate(oversample=...)``): powers of two.
OVERSAMPLE_CHOICES = (4, 8, 16, 32)
#: Stop-band attenuation of every stage [dB].
STOPBAND_DB = 100.0
#: The band every stage keeps clean, and the final stage's pass band and stop band [x fs].
PASS_EDGE, FINAL_PASS, FINAL_STOP = 0.55, 0.45, 0.55


@functools.cache
def _halfbands(oversample: int = OVERSAMPLE) -> tuple[np.ndarray, ...]:
    """The half-band FIR stages taking ``oversample fs`` down to fs, highest rate first.

    Each is a Kaiser-window half-band (odd length 4k + 3, unit gain at 0 Hz, exactly zero at
    even offsets from the centre) with :data:`STOPBAND_DB` of attenuation. The last stage, at
    2 fs, passes 0 .. 0.45 fs and stops 0.55 fs .. fs, as a measurement system's decimation
    filter; a stage at R fs (R >= 4) stops (R / 2 - 0.55) fs .. R / 2 fs, all that would fold
    onto 0 .. 0.55 fs when it halves the rate.
    """
    from scipy.signal import firwin, freqz, kaiser_beta, kaiserord

    beta = kaiser_beta(STOPBAND_DB)
    taps = []
    rate = oversample
    while rate >= 2:
        if rate == 2:
            width = FINAL_STOP - FINAL_PASS
        else:
            width = (rate / 2 - 2 * PASS_EDGE) / (rate / 2)
        length, _ = kaiserord(STOPBAND_DB, width)
        length += (3 - length % 4) % 4  # 4k + 3: the centre tap at an odd index
        while True:  # Kaiser's length formula runs short for the wide transitions
            h = firwin(length, 0.5, window=("kaiser", beta))
            c = (length - 1) // 2
            centre = h[c]
            h[c % 2 :: 2] = 0.0  # the sinc's zeros, where firwin leaves rounding
            h[c] = centre
            h /= h.sum()
            f, resp = freqz(h, worN=4096, fs=rate)
            stop = (FINAL_STOP if rate == 2 else rate / 2 - PASS_EDGE) - 1e-9
            if 20 * np.log10(np.abs(resp[f >= stop]).max()) <= -STOPBAND_DB + 0.5:
                break
            length += 4
        taps.append(h)
        rate //= 2
    return tuple(taps)


#: Largest deviation from a flat gain over 0 .. 0.45 fs that the equaliser leaves.
FLATNESS = 1e-4


def recording_response(oversample: int, f, *, equalised: bool = True) -> np.ndarray:
    """Gain of the anti-aliased recording at frequencies ``f`` [x fs]: the triangle average
    (sinc^2), the half-band stages and (``equalised``) the equaliser at fs."""
    f = np.asarray(f, float)
    gain = np.sinc(f / oversample) ** 2
    for i, h in enumerate(_halfbands(oversample)):
        rate = oversample / 2**i
        k = np.arange(h.size) - (h.size - 1) // 2
        gain = gain * np.real(np.exp(-2j * np.pi * np.outer(f / rate, k)) @ h)
    if equalised:
        eq = _equaliser(oversample)
        k = np.arange(eq.size) - (eq.size - 1) // 2
        gain = gain * np.real(np.exp(-2j * np.pi * np.outer(f, k)) @ eq)
    return gain


@functools.cache
def _equaliser(oversample: int = OVERSAMPLE) -> np.ndarray:
    """A symmetric FIR at fs that inverts the triangle's droop and the stages' ripple over
    0 .. 0.45 fs (to :data:`FLATNESS`), by least squares on the cosine series; the shortest that
    does, of 3 .. 41 taps."""
    f = np.linspace(0.0, FINAL_PASS, 400)
    target = 1.0 / recording_response(oversample, f, equalised=False)
    # the transition band only bounded: towards the pass band's edge value, lightly weighted
    ft = np.linspace(FINAL_PASS, 0.5, 40)
    w = np.concatenate([np.ones(f.size), np.full(ft.size, 1e-2)])
    grid = np.concatenate([f, ft])
    goal = np.concatenate([target, np.full(ft.size, target[-1])])
    for half in range(1, 21):
        basis = np.cos(2 * np.pi * np.outer(grid, np.arange(half + 1)))
        basis[:, 1:] *= 2.0
        coef, *_ = np.linalg.lstsq(basis * w[:, None], goal * w, rcond=None)
        got = basis[: f.size] @ coef
        if np.max(np.abs(got / target - 1.0)) < 0.5 * FLATNESS:
            break
    return np.concatenate([coef[:0:-1], coef])


def _filter_half(oversample: int = OVERSAMPLE) -> int:
    """Half-length of the whole anti-aliasing filter, in intervals at ``oversample fs``
    (beside the triangle's own half-width of one interval)."""
    stages = sum((h.size - 1) // 2 * 2**i for i, h in enumerate(_halfbands(oversample)))
    return stages + (_equaliser(oversample).size - 1) // 2 * oversample


def _record(model, sched, x, args, mc_start, t_out0, n_out, fs, factor, marks, maps=None):
    """Integrate from mesh count ``mc_start`` and return the anti-aliased q, q', q'' at
    ``t_out0 + k / fs`` (k < n_out). ``marks`` are mesh counts where the state is kept.

    Point samples of q and q' at ``factor fs`` give triangle-weighted averages (the interval
    average taken twice: exact for q'' and q', fourth-order for q), which half-band stages
    filter and decimate to fs and an equaliser flattens (:func:`~.integrate._decimate`).
    """
    n = model.n
    t_mesh = model.mesh.mesh_angle / model.omega
    point = factor == 1  # plain point samples, no filter
    dth = 1.0 / (factor * fs)
    if not point:
        stages = _halfbands(factor)
        eq = _equaliser(factor)
    half = 0 if point else _filter_half(factor)
    tp0 = t_out0 if point else t_out0 - (half + 1) * dth  # point j at tp0 + j dth
    n_pts = n_out if point else (n_out - 1) * factor + 2 * half + 3
    if tp0 < mc_start * t_mesh - 1e-12 * t_mesh:  # pragma: no cover - guarded by the caller
        raise GearvibError("internal: anti-aliasing margin before the integration start")
    t_last = tp0 + (n_pts - 1) * dth
    mc_end = mc_start + math.ceil((t_last - mc_start * t_mesh) / t_mesh + 1e-9) + 1
    block = max(1, math.ceil(0.02 / t_mesh))  # about 20 ms of signal per block
    bounds = sorted(
        {
            mc_start,
            mc_end,
            *[m for m in marks if mc_start < m < mc_end],
            *range(mc_start, mc_end, block),
        }
    )
    cols = 3 * n if point else 2 * n
    cap = math.ceil(block * t_mesh / dth) + 2 * half + 8
    buf = np.empty((cap + 2 * factor, cols))
    out = np.empty((n_out, 3 * n))
    states = {}
    g0 = 0  # global index of buf[0]
    filled = 0
    k_done = 0
    for a, b in zip(bounds[:-1], bounds[1:], strict=True):
        if a in marks:
            states[a] = x.copy()
        need = math.ceil((b - a) * t_mesh / dth) + 2
        if filled + need > buf.shape[0]:
            buf = np.concatenate([buf[:filled], np.empty((need + cap, cols))])
        filled, _ = run_kernel(
            model,
            sched,
            x,
            a,
            b - a,
            args=args,
            maps=maps,
            out=buf,
            t_out0=tp0 + g0 * dth,
            dt_out=dth,
            out_idx=filled,
            out_stop=min(buf.shape[0], n_pts - g0),
        )
        avail = g0 + filled
        if point:
            out[g0:avail] = buf[:filled]
            g0, filled, k_done = avail, 0, avail
            continue
        k_max = min(n_out - 1, (avail - 2 * half - 3) // factor)
        if k_max >= k_done:
            # output k needs the points k f .. k f + 2 half + 2
            m = k_max - k_done + 1
            _decimate(buf, k_done * factor - g0, m, n, dth, stages, eq, out, k_done)
            k_done = k_max + 1
            keep = k_done * factor - g0
            rest = filled - keep
            buf[:rest] = buf[keep:filled]
            g0 += keep
            filled = rest
    if mc_end in marks:
        states[mc_end] = x.copy()
    if k_done != n_out:  # pragma: no cover - guarded by mc_end
        raise GearvibError(f"internal: {k_done} of {n_out} samples written")
    return out, states


#: Integrate linear models with the precomputed maps of their steps
#: (:class:`~gearvib.dynamics.integrate.StepMaps`) when that is cheaper; False: always the
#: direct kernel (the baseline of ``benchmarks/bench_dynamics.py``).
USE_STEP_MAPS = True
#: Mesh periods of integration that one class of step maps must serve to be worth building
#: (building a class costs about 25 mesh periods of the direct kernel and each mesh period
#: with maps about a fifth of one without).
MAPS_BREAK_EVEN = 40


def _maps_for(model, sched, args, n_periods: int):
    """The step maps for a run of ``n_periods`` mesh periods, when linear and worth it."""
    if not USE_STEP_MAPS or args[13] >= 0.0:
        return None
    classes = mesh_period_classes(model)
    if n_periods < MAPS_BREAK_EVEN * classes[1].size:
        return None
    return step_maps(model, sched, args, classes=classes)


def _run(
    model: DynamicModel,
    sched,
    *,
    duration,
    fs,
    start,
    settle,
    settle_tolerance,
    t_wall,
    faults=(),
    antialias=None,
    oversample=OVERSAMPLE,
):
    from ..response import Response

    n = model.n
    mesh = model.mesh
    nocc = mesh.occurrences
    omega = model.omega
    t_mesh = mesh.mesh_angle / omega
    t_period = nocc * t_mesh
    args = kernel_args(model)
    nonlinear = mesh.backlash is not None
    sigma = model.decay_rate()
    healthy_dev = 0.0
    n_out = int(round(duration * fs))
    if n_out < 2:
        raise ParameterError("fs", fs, f"at least 2 samples over the duration {duration:g} s")
    explicit = not isinstance(start, str)
    if isinstance(oversample, bool) or oversample not in OVERSAMPLE_CHOICES:
        raise ParameterError(
            "oversample", oversample, f"one of {', '.join(map(str, OVERSAMPLE_CHOICES))}"
        )
    if antialias is None:
        antialias = not (explicit and settle is None)
    factor = oversample if antialias else 1
    # mesh periods integrated before the recording starts, for the filter's left half
    margin = 0
    if antialias:
        margin = math.ceil((_filter_half(factor) + 2.0) / (factor * fs) / t_mesh + 1e-9)
    if isinstance(start, str):
        if start not in ("periodic", "static"):
            raise ParameterError("start", start, "'periodic', 'static' or a state array")
        if start == "periodic":
            mc0, healthy_dev = _clean_period(model, last=nocc - margin)
            x = steady_state(model, sched, mc0)
            needs = nonlinear or healthy_dev > 1e-12
        else:
            mc0 = 0
            x = np.concatenate([model.static_deflection(0.0), np.zeros(n)])
            needs = True
        if settle is not None:
            extra = math.ceil(settle / t_period - 1e-9)
        elif needs:
            decay = math.log(1.0 / settle_tolerance) / max(sigma, 1e-12)
            extra = max(math.ceil(decay / t_period - 1e-9), 1 if start == "static" else 0)
            if start == "periodic" and not nonlinear:
                # the fault's response has one stiffness period to die out before recording
                extra = max(extra - 1, 0)
        else:
            extra = 0
        mc_rec = (nocc if mc0 > 0 else 0) + extra * nocc
    else:
        x = np.asarray(start, dtype=float).ravel().copy()
        if x.size != 2 * n or not np.all(np.isfinite(x)):
            raise ParameterError("start", f"{x.size} values", f"{2 * n} finite values [q, q']")
        mc0 = 0
        mc_rec = 0 if settle is None else math.ceil(settle / t_period - 1e-9) * nocc
        if antialias and mc_rec < margin:
            raise ParameterError(
                "antialias",
                True,
                "False with an explicit start state, or a "
                f"settle time of at least {margin * t_mesh:.3g} s",
            )
    settled_from = mc0
    if margin and mc_rec - margin < mc0:
        if mc0 == 0 and healthy_dev <= 1e-12 and not explicit and start == "periodic":
            mc0 = mc_rec - margin  # every mesh period alike: the periodic state holds anywhere
            settled_from = mc_rec  # the filter's lead-in is not settling
        else:
            mc_rec += nocc * math.ceil((mc0 + margin - mc_rec) / nocc)
    mc_start = mc_rec - margin
    n_rec = math.ceil((n_out / fs + 2 * margin * t_mesh) / t_mesh) + 2
    maps = _maps_for(model, sched, args, mc_start - mc0 + n_rec)
    if mc_start - mc0 > 0:
        run_kernel(model, sched, x, mc0, mc_start - mc0, args=args, maps=maps)
    settling_time = max(mc_rec - settled_from, 0) * t_mesh
    out = np.empty((n_out, 3 * n))
    t_out0 = mc_rec * t_mesh
    dt = 1.0 / fs
    marks = (mc_rec, mc_rec + nocc)
    out, states = _record(
        model, sched, x, args, mc_start, t_out0, n_out, fs, factor, marks, maps=maps
    )
    x_start = states.get(mc_rec)
    x_period = states.get(mc_rec + nocc)
    q, qd, qdd = out[:, :n], out[:, n : 2 * n], out[:, 2 * n :]
    if not np.all(np.isfinite(out)):
        raise GearvibError("the integration produced non-finite output")
    periodicity = math.nan
    if x_period is not None and x_start is not None:
        # each state against its own range, floored at 1e-6 of the largest of its kind, so that
        # a DOF that hardly moves (x without friction) does not blow the ratio up
        # (a range estimate: every 8th sample is enough and costs an eighth)
        sq, sv = np.ptp(q[::8], axis=0), np.ptp(qd[::8], axis=0)
        sq = np.maximum(sq, 1e-6 * sq.max() if sq.max() > 0 else 1.0)
        sv = np.maximum(sv, 1e-6 * sv.max() if sv.max() > 0 else 1.0)
        scale = np.concatenate([sq, sv])
        periodicity = float(np.max(np.abs(x_period - x_start) / scale))
    time_ = np.arange(n_out) * dt
    angle = omega * time_
    k, fa, fbp, fbg, e, ed = mesh_terms(model, angle, side=1)
    v = model.loa_vector
    y = q @ v
    yd = qd @ v
    d = y - e
    _check_deflection(model, time_, d, t_out0)
    c_m = mesh.damping
    if antialias:
        # F_p from the gear's y equation (linear, constant coefficients, free of friction), so
        # that it is filtered like the motion; k_m (d) at points would alias its jumps
        iyg = model.dofs.index("y_g")
        fp = (
            qdd @ model.mass[iyg]
            + qd @ model.damping[iyg]
            + q @ model.stiffness[iyg]
            - model.force[iyg]
        )
        if mesh.backlash is None:
            loss = fp < 0
        else:
            loss = ~((k > 0) & (d > 0) & (fp > 0))
    elif mesh.backlash is None:
        fp = k * d + c_m * (yd - ed)
        loss = fp < 0
    else:
        # as in the kernel: no force without a pair in contact, a contact never pulls
        b = mesh.backlash
        engaged = k > 0
        contact = engaged & (d > 0)
        back = engaged & (d < -b)
        fp = np.where(
            contact,
            np.maximum(k * d + c_m * (yd - ed), 0.0),
            np.where(back, np.minimum(k * (d + b) + c_m * (yd - ed), 0.0), 0.0),
        )
        loss = ~(contact & (fp > 0))
    ip = model.dofs.index("theta_p")
    ig = model.dofs.index("theta_g")
    dte = mesh.base_radius_pinion * q[:, ip] - mesh.base_radius_gear * q[:, ig]
    meta = {
        "speed_rpm": omega * 60 / (2 * math.pi),
        "torque": model.torque,
        "load_torque": model.load_torque,
        "pinion_teeth": model.pair.pinion.teeth,
        "gear_teeth": model.pair.gear.teeth,
        "shaft_frequency": omega / (2 * math.pi),
        "mesh_frequency": omega / (2 * math.pi) * model.pair.pinion.teeth,
        "faults": "; ".join(f.label() if hasattr(f, "label") else repr(f) for f in faults),
        "faults_json": _faults_json(faults),
        "mesh_damping": c_m,
        "friction": mesh.friction,
        "backlash": "none" if mesh.backlash is None else float(mesh.backlash),
        "mean_mesh_stiffness": model.mean_mesh_stiffness,
        "highest_frequency": sched.omega_max / (2 * math.pi),
        "step_max": sched.max_step,
        "step_min": sched.min_step,
        "steps_per_mesh": sched.steps_per_mesh,
        "omega_h": sched.omega_max * sched.max_step,
        "start": start if isinstance(start, str) else "given",
        "antialias": f"{factor}x triangle averages + {len(_halfbands(factor))} half-band FIR "
        "stages + equaliser"
        if antialias
        else "none (point samples)",
        "kernel": "direct"
        if maps is None
        else f"step maps ({maps.classes} distinct mesh period{'s' if maps.classes > 1 else ''})",
        "settling_time": settling_time,
        "periodicity_error": periodicity,
        "stiffness_period": t_period,
        "wall_time": time.perf_counter() - t_wall,
    }
    return Response(
        time=time_,
        dofs=model.dofs,
        displacement=q,
        velocity=qd,
        acceleration=qdd,
        mesh_force=fp,
        dte=dte,
        mesh_deflection=y,
        mesh_stiffness=k,
        contact_loss=loss,
        fs=fs,
        metadata=meta,
        model=model,
    )


_NETCDF_LOCK = threading.Lock()


def _fingerprint(value, h, depth: int = 0) -> None:
    """Feed a stable description of ``value`` (numbers, strings, arrays, dataclasses such as
    GearPair, MeshStiffness, faults and parameters, and containers of them) into hash ``h``."""
    if depth > 8:
        h.update(repr(type(value)).encode())
        return
    if isinstance(value, np.ndarray):
        h.update(str(value.dtype).encode() + str(value.shape).encode())
        h.update(np.ascontiguousarray(value).tobytes())
    elif dataclasses.is_dataclass(value) and not isinstance(value, type):
        h.update(type(value).__qualname__.encode())
        for f in dataclasses.fields(value):
            h.update(f.name.encode())
            _fingerprint(getattr(value, f.name), h, depth + 1)
    elif isinstance(value, Mapping):
        for k in sorted(value, key=str):
            h.update(str(k).encode())
            _fingerprint(value[k], h, depth + 1)
    elif isinstance(value, (list, tuple)):
        h.update(b"[")
        for v in value:
            _fingerprint(v, h, depth + 1)
        h.update(b"]")
    else:
        h.update(repr(value).encode())


def case_key(case: Mapping) -> str:
    """A fingerprint of a case's :func:`simulate` keywords (the file attribute ``case_key``)."""
    import hashlib

    h = hashlib.sha256()
    _fingerprint(dict(case), h)
    return h.hexdigest()[:20]


def simulate_batch(
    cases: Sequence[Mapping],
    *,
    workers: int | None = None,
    out: str | os.PathLike | None = None,
    **common,
) -> list:
    """Simulate many parameter sets on all cores (for databases).

    Each case is a mapping of :func:`simulate` keywords, merged over ``common``. The compiled
    kernels release the GIL, so a thread pool runs the integrations in parallel; the cheap
    Python preparation of each case overlaps with the others' integration.

    Parameters
    ----------
    cases : sequence of mapping
        Keywords of :func:`simulate` for each case.
    workers : int, optional
        Threads (default: all cores, ``os.cpu_count()``).
    out : path, optional
        A folder to write each case to as soon as it is finished, as ``case-00000.nc`` (NetCDF,
        written to a temporary name and renamed, so a file is either whole or absent). Cases
        whose file exists are not simulated again: a batch that was stopped (Ctrl-C, a killed
        job) resumes where it was and loses nothing it had finished. Each file carries a
        fingerprint of its case's keywords (attribute ``case_key``); a file of the same name
        from other parameters stops the batch with an error instead of being returned.
    **common
        Keywords shared by all cases.

    Returns
    -------
    list of Response, or of paths with ``out``
        In the order of ``cases``.
    """
    cases = list(cases)
    for i, c in enumerate(cases):
        if not isinstance(c, Mapping):
            raise ParameterError(
                f"cases[{i}]", type(c).__name__, "a mapping of simulate() keywords"
            )
    if workers is None:
        workers = os.cpu_count() or 1
    workers = check_integer("workers", workers, 1, 4096)
    if not cases:
        return []
    folder = None
    if out is not None:
        folder = Path(out)
        if folder.exists() and not folder.is_dir():
            raise ParameterError("out", str(folder), "a folder (a file of that name exists)")
        folder.mkdir(parents=True, exist_ok=True)

    def one(item):
        i, c = item
        kw = {**common, **c}
        if folder is None:
            return simulate(**kw)
        path = folder / f"case-{i:05d}.nc"
        key = case_key(kw)
        if path.exists():
            import xarray as xr

            with _NETCDF_LOCK, xr.open_dataset(path) as old:
                found = old.attrs.get("case_key")
            if found != key:
                raise ParameterError(
                    "out",
                    str(folder),
                    f"a folder of this batch's results: {path.name} there holds case {i} with "
                    "other parameters (another batch); use a new folder or remove that one",
                )
            return path
        ds = simulate(**kw).to_xarray()
        ds.attrs["case"] = i
        ds.attrs["case_key"] = key
        tmp = folder / f".case-{i:05d}.nc.part"
        with _NETCDF_LOCK:  # the netCDF/HDF5 libraries are not thread-safe
            ds.to_netcdf(tmp)
        os.replace(tmp, path)
        return path

    items = list(enumerate(cases))
    if workers == 1 or len(cases) == 1:
        return [one(item) for item in items]
    pool = ThreadPoolExecutor(max_workers=workers)
    try:
        results = list(pool.map(one, items))
    except BaseException:
        # stopped (Ctrl-C) or failed: drop the cases not started; those running finish and
        # are written, so a rerun with the same ``out`` resumes after them
        pool.shutdown(wait=True, cancel_futures=True)
        raise
    pool.shutdown(wait=True)
    return results
