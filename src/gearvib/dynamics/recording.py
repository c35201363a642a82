"""The measurement system's recording of the simulated motion: anti-aliasing filter and decimation.

A measurement system samples an accelerometer through an anti-aliasing (decimation) filter; the
simulation does the same. The integrator writes point samples of q and q' at ``oversample fs``
(:data:`OVERSAMPLE` by default); their triangle-weighted averages (the interval average taken
twice) are exact from those points; zero-phase half-band FIR stages (:func:`halfband_stages`)
then halve the rate down to fs, and an equaliser (:func:`equaliser`) flattens the pass band:
flat within :data:`FLATNESS` to 0.45 fs and :data:`STOPBAND_DB` down from 0.55 fs
(:func:`recording_response`). The filter is designed here and runs in compiled loops
(:mod:`gearvib.dynamics._kernels`) while the integration goes on (:func:`record`).

References
----------
Vaidyanathan, P. P. (1993). *Multirate Systems and Filter Banks*. Prentice Hall, chapter 4
(half-band filters and multistage decimation).
"""

from __future__ import annotations

import functools
import math

import numpy as np
from scipy.signal import firwin, freqz, kaiser_beta, kaiserord

from ..errors import GearvibError
from . import _kernels as kn
from . import integrate
from .integrate import run_kernel

__all__ = [
    "OVERSAMPLE",
    "OVERSAMPLE_CHOICES",
    "halfband_stages",
    "equaliser",
    "filter_half_length",
    "recording_response",
    "decimate",
    "record",
]


#: Default oversampling of the anti-aliased recording: triangle averages of point samples at
#: 4 fs; half-band stages then filter and halve the rate down to fs, and an equaliser at fs
#: takes out the triangle's droop.
OVERSAMPLE = 4
#: Oversampling factors accepted (``simulate(oversample=...)``): powers of two.
OVERSAMPLE_CHOICES = (4, 8, 16, 32)
#: Outputs decimated at a time at most (about 80 ms of signal at 51.2 kHz): the filters'
#: signals stay in the cache.
DECIMATE_OUTPUTS = 4096
#: Stop-band attenuation of every stage [dB].
STOPBAND_DB = 100.0
#: The band every stage keeps clean, and the final stage's pass band and stop band [x fs].
PASS_EDGE, FINAL_PASS, FINAL_STOP = 0.55, 0.45, 0.55


@functools.cache
def halfband_stages(oversample: int = OVERSAMPLE) -> tuple[np.ndarray, ...]:
    """The half-band FIR stages taking ``oversample fs`` down to fs, highest rate first.

    Parameters
    ----------
    oversample : int
        Rate of the points, in multiples of fs (a power of two, >= 2).

    Each is a Kaiser-window half-band (odd length 4k + 3, unit gain at 0 Hz, exactly zero at
    even offsets from the centre) with :data:`STOPBAND_DB` of attenuation. The last stage, at
    2 fs, passes 0 .. 0.45 fs and stops 0.55 fs .. fs, as a measurement system's decimation
    filter; a stage at R fs (R >= 4) stops (R / 2 - 0.55) fs .. R / 2 fs, all that would fold
    onto 0 .. 0.55 fs when it halves the rate.
    """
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
    """Gain of the anti-aliased recording: the triangle average (sinc^2), the half-band stages
    and the equaliser at fs.

    Parameters
    ----------
    oversample : int
        Rate of the points, in multiples of fs (one of :data:`OVERSAMPLE_CHOICES`).
    f : array_like
        Frequencies, in multiples of fs.
    equalised : bool
        Include the equaliser.

    Returns
    -------
    ndarray
        The gain at ``f`` (real: every stage is zero-phase).
    """
    f = np.asarray(f, float)
    gain = np.sinc(f / oversample) ** 2
    for i, h in enumerate(halfband_stages(oversample)):
        rate = oversample / 2**i
        k = np.arange(h.size) - (h.size - 1) // 2
        gain = gain * np.real(np.exp(-2j * np.pi * np.outer(f / rate, k)) @ h)
    if equalised:
        eq = equaliser(oversample)
        k = np.arange(eq.size) - (eq.size - 1) // 2
        gain = gain * np.real(np.exp(-2j * np.pi * np.outer(f, k)) @ eq)
    return gain


@functools.cache
def equaliser(oversample: int = OVERSAMPLE) -> np.ndarray:
    """A symmetric FIR at fs that inverts the triangle's droop and the stages' ripple over
    0 .. 0.45 fs (to :data:`FLATNESS`), by least squares on the cosine series; the shortest that
    does, of 3 .. 41 taps.

    Parameters
    ----------
    oversample : int
        Rate of the points, in multiples of fs (one of :data:`OVERSAMPLE_CHOICES`).
    """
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


def filter_half_length(oversample: int = OVERSAMPLE) -> int:
    """Half-length of the whole anti-aliasing filter, in intervals at ``oversample fs``
    (beside the triangle's own half-width of one interval).

    Parameters
    ----------
    oversample : int
        Rate of the points, in multiples of fs (one of :data:`OVERSAMPLE_CHOICES`).
    """
    stages = sum((h.size - 1) // 2 * 2**i for i, h in enumerate(halfband_stages(oversample)))
    return stages + (equaliser(oversample).size - 1) // 2 * oversample


def record(model, sched, x, args, mc_start, t_out0, n_out, fs, factor, marks, maps=None, clock=None, store=None, lean=None):  # fmt: skip
    """Integrate from a mesh period and record the anti-aliased motion.

    Point samples of q and q' at ``factor fs`` give triangle-weighted averages (the interval
    average taken twice: exact for q'' and q', fourth-order for q), which half-band stages
    filter and decimate to fs and an equaliser flattens (:func:`decimate`).

    Parameters
    ----------
    model : DynamicModel
        The assembled model.
    sched : Schedule
        Its step grid.
    x : ndarray (2 n,)
        State [q, q'] at the start of mesh period ``mc_start``; overwritten with the last state.
    args : KernelArgs
        :func:`~.integrate.kernel_args` of the model.
    mc_start : int
        Mesh period to start from; the filter's lead-in must lie after its start.
    t_out0 : float
        Time of output 0 [s] (of the integration).
    n_out : int
        Outputs at ``t_out0 + k / fs``.
    fs : float
        Output rate [Hz].
    factor : int
        Oversampling of the points (1: plain point samples [q, q', q''], no filter).
    marks : sequence of int
        Mesh periods at whose start the state is kept.
    maps : StepMaps, optional
        Step maps of the linear model.
    clock : Clock, optional
        A speed and load that vary (:class:`~.operating.Clock`; the direct kernel then takes
        the steps); default the model's constant speed.
    store : PeriodStore, optional
        With ``maps``, a motion that repeats (:func:`~.integrate.period_store`): its period is
        integrated, the rest of the record interpolated from its steps.
    lean : ndarray (n,), optional
        With the anti-aliased recording (``factor`` > 1): record the accelerations alone, and
        the mesh deflection along this line-of-action vector; the integration then writes q
        alone when it can (the mesh periods side by side), and q' is neither filtered nor kept.

    Returns
    -------
    out : ndarray (n_out, 3 n), or (n_out, n + 1) with ``lean``
        [q, q', q''] at the outputs, or [q'', q . lean].
    states : dict
        The state [q, q'] at each mark reached.
    """
    n = model.n
    t_mesh = model.mesh.mesh_angle / model.omega
    varying = clock is not None and clock.varying
    drive = clock.kernel_args(model) if varying else kn.STEADY
    start_time = clock.time_of(mc_start) if varying else mc_start * t_mesh
    point = factor == 1  # plain point samples, no filter
    if lean is not None and point:  # pragma: no cover - guarded by the caller
        raise GearvibError("internal: a lean record needs the anti-aliased recording")
    dth = 1.0 / (factor * fs)
    if not point:
        stages = halfband_stages(factor)
        eq = equaliser(factor)
    half = 0 if point else filter_half_length(factor)
    tp0 = t_out0 if point else t_out0 - (half + 1) * dth  # point j at tp0 + j dth
    n_pts = n_out if point else (n_out - 1) * factor + 2 * half + 3
    if tp0 < start_time - 1e-12 * t_mesh:  # pragma: no cover - guarded by the caller
        raise GearvibError("internal: anti-aliasing margin before the integration start")
    t_last = tp0 + (n_pts - 1) * dth
    if varying:
        mc_end = clock.mesh_at(t_last) + 2
    else:
        mc_end = mc_start + math.ceil((t_last - mc_start * t_mesh) / t_mesh + 1e-9) + 1
    # a linear model's mesh periods side by side when there are enough of them to pay for
    # the periods' maps (integrate.BLOCKED)
    blocks = None
    if (
        maps is not None
        and not varying
        and store is None
        and integrate.BLOCKED
        and mc_end - mc_start >= integrate.BLOCKED_BREAK_EVEN * maps.pt.shape[0]
    ):
        blocks = integrate.period_maps(maps, sched)
    # about 20 ms of signal per block (500 ms side by side: a class's mesh periods more at once)
    block = max(1, math.ceil((0.02 if blocks is None else 0.5) / t_mesh))
    bounds = sorted(
        {
            mc_start,
            mc_end,
            *[m for m in marks if mc_start < m < mc_end],
            *range(mc_start, mc_end, block),
        }
    )
    cols = 3 * n if point else 2 * n
    if lean is not None and blocks is not None:
        cols = n  # q alone
    cap = math.ceil(block * t_mesh / dth) + 2 * half + 8
    buf = np.empty((cap + 2 * factor, cols))
    out = np.empty((n_out, 3 * n if lean is None else n + 1))
    states = {}
    g0 = 0  # global index of buf[0]
    filled = 0
    k_done = 0
    for a, b in zip(bounds[:-1], bounds[1:], strict=True):
        if a in marks:
            states[a] = x.copy()
        if varying:
            need = math.ceil((clock.time_of(b) - clock.time_of(a)) / dth) + 2
        else:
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
            drive=drive,
            store=store,
            blocks=blocks,
        )
        avail = g0 + filled
        if point:
            out[g0:avail] = buf[:filled]
            g0, filled, k_done = avail, 0, avail
            continue
        k_max = min(n_out - 1, (avail - 2 * half - 3) // factor)
        if k_max >= k_done:
            # output k needs the points k f .. k f + 2 half + 2; at most DECIMATE_OUTPUTS at a
            # time, so that the filters' signals stay in the cache
            for k0 in range(k_done, k_max + 1, DECIMATE_OUTPUTS):
                m = min(DECIMATE_OUTPUTS, k_max + 1 - k0)
                decimate(buf, k0 * factor - g0, m, n, dth, stages, eq, out, k0, lean)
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


def decimate(buf, lo, m, n, dth, stages, eq, out, k0, lean=None) -> None:
    """Anti-aliased, decimated [q, q', q''] from point samples [q, q'] at ``2^len(stages) fs``.

    Output ``k0 + k`` (k < m) comes from the points ``buf[lo + 2^len(stages) k + l]``: their
    triangle averages, then each half-band FIR of ``stages`` in turn, each halving the rate,
    then the equaliser ``eq`` at fs that flattens the pass band (the loops of
    :mod:`gearvib.dynamics._kernels`).

    Parameters
    ----------
    buf : ndarray (rows, 2 n)
        Point samples [q, q'] at ``2^len(stages) fs``.
    lo : int
        Row of ``buf`` where output 0's points start.
    m : int
        Outputs to write.
    n : int
        DOFs.
    dth : float
        Spacing of the points [s].
    stages : sequence of ndarray
        The half-band stages, highest rate first (:func:`halfband_stages`).
    eq : ndarray
        The equaliser (:func:`equaliser`).
    out : ndarray (rows, 3 n)
        Output [q, q', q''] at fs.
    k0 : int
        Row of ``out`` of output 0.
    lean : ndarray (n,), optional
        [q'', q . lean] alone, from the points of q (the first n columns of ``buf``), into
        ``out`` (rows, n + 1).
    """
    counts = [m + eq.size - 1]
    for h in stages[::-1]:
        counts.append(2 * (counts[-1] - 1) + h.size)
    counts = counts[::-1]  # samples in front of each stage, the triangle averages first
    # one signal a row in between: the loops run along contiguous signals
    rows = 3 * n if lean is None else n + 1
    x = np.empty((rows, counts[0]))
    if lean is None:
        kn.triangle_averages(buf, lo, counts[0], n, dth, x)
    else:
        kn.triangle_accelerations(buf, lo, counts[0], n, dth, np.asarray(lean, float), x)
    for i, h in enumerate(stages):
        y = np.empty((rows, counts[i + 1]))
        kn.halfband(x, h, y, counts[i + 1])
        x = y
    kn.symmetric_fir(x, eq, out, k0, m)
