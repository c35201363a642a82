"""``simulate``: a gear pair at a given speed and load -> :class:`~gearvib.dynamics.Response`.

The orchestrator: mesh stiffness (faults included) -> assembled model (:mod:`.model`) -> step
grid (:mod:`.integrate`) -> start and settling (:mod:`.steady`) -> compiled integration recorded
at ``fs`` (:mod:`.recording`; a steady linear case integrates one period of its samples and
repeats it, :data:`REPLAY`) -> derived signals and metadata. Both entry points,
:func:`simulate` (a gear pair) and :func:`simulate_model` (an assembled model), check the run's
options once, in :func:`check_run_options`, before any work.
"""

from __future__ import annotations

import dataclasses
import json
import math
import time
import warnings
from collections.abc import Sequence
from fractions import Fraction

import numpy as np

from ..errors import GearvibError, ParameterError, check_integer, check_range
from ..examples import reference_pair
from ..geometry import GearPair
from ..stiffness import MeshStiffness, mesh_stiffness
from ..stiffness.faults import as_faults
from . import _kernels as kn
from . import integrate, recording
from .integrate import (
    DEFAULT_STEP_FACTOR,
    IntegrationError,
    check_step_factor,
    kernel_args,
    make_schedule,
    maps_for,
    period_maps,
    period_store,
    period_store_bytes,
    run_kernel,
    step_maps,
)
from .mesh import extended_contact_force
from .model import DynamicModel, build_model
from .operating import Clock, Profile, as_profile
from .parameters import DynamicParameters, StaticTransmissionError, read_supports
from .response import MESH_SIGNALS, Response
from .steady import START_CHOICES, _without_rigid, plan_start

__all__ = [
    "simulate",
    "simulate_model",
    "check_run_options",
    "RunOptions",
    "warmup",
    "DEFAULT_FS",
    "faults_json",
]

#: Default output sampling rate [Hz] (the study's acquisition rate).
DEFAULT_FS = 51_200.0

_PARAM_FIELDS = {f.name for f in dataclasses.fields(DynamicParameters)}


#: Largest memory a simulated response may take [bytes]; a longer record is refused up front
#: with the memory it would need.
MAX_OUTPUT_BYTES = 8 * 2**30
#: Arrays of n_samples per DOF a response holds at its peak (displacement, velocity,
#: acceleration, the recording's buffers, the xarray copy and the encoded file).
OUTPUT_ARRAYS_PER_DOF = 10  # measured: 6.2 GB at 10.2 M samples of 6 DOFs

#: What :func:`simulate` records (its ``outputs``): every DOF's motion and the mesh signals, or
#: the accelerations alone.
OUTPUT_CHOICES = ("all", "acceleration")

#: Replay the steady response of a linear model at constant speed and load from the periodic
#: start: integrate one period of the recorded samples and repeat it (see :func:`simulate`);
#: False: always integrate the whole record.
REPLAY = True
#: Decay of the slowest mode that the record integrates before the period it repeats starts,
#: when the start is not the steady state to rounding (:attr:`.steady.StartPlan.exact`; the
#: periodic start of a linear model is, to 1e-13 of a state's range).
REPLAY_DECAY = 1e-6
#: Largest change of a state over the repeated period, relative to its range (as the
#: periodicity error, the rigid-body rotation's rounding left out), for the repetition to stand
#: in for the integration; beyond it the whole record is integrated.
REPLAY_TOLERANCE = 1e-9
#: Largest memory the steps of the stiffness period a replay integrates may take [bytes]
#: (:func:`~.integrate.period_store`); beyond it the replayed period is integrated whole.
REPLAY_STORE_BYTES = 32 * 2**20
#: Largest denominator of the speed [rpm], the sampling rate [Hz] and the stiffness period
#: [revolutions] taken as exact fractions (1733.3 rpm is 17333/10).
REPLAY_DENOMINATOR = 10**6


@dataclasses.dataclass(frozen=True, eq=False)
class RunOptions:
    """The checked options of a run (:func:`check_run_options`).

    Parameters
    ----------
    duration : float
        Recorded duration [s].
    fs : float
        Output sampling rate [Hz].
    n_out : int
        Samples recorded.
    step : float or None
        Largest integration step [s] (None: from ``step_factor``).
    step_factor : float
        omega_max * h when ``step`` is not given.
    start : str or ndarray
        ``"periodic"``, ``"static"`` or a state [q, q'].
    settle : float or None
        Time to integrate before recording [s].
    settle_tolerance : float
        Decay of the slowest mode required before recording.
    antialias : bool
        Anti-aliased recording (else point samples).
    oversample : int
        Oversampling of the anti-aliased recording.
    outputs : str
        ``"all"`` or ``"acceleration"`` (:data:`OUTPUT_CHOICES`).
    """

    duration: float
    fs: float
    n_out: int
    step: float | None
    step_factor: float
    start: str | np.ndarray
    settle: float | None
    settle_tolerance: float
    antialias: bool
    oversample: int
    outputs: str = "all"

    @property
    def factor(self) -> int:
        """Rate of the integrator's points in multiples of fs (1: point samples)."""
        return self.oversample if self.antialias else 1


def check_run_options(
    *,
    shaft_hz: float,
    teeth: int,
    duration: float,
    fs: float,
    step: float | None = None,
    step_factor: float = DEFAULT_STEP_FACTOR,
    start: str | np.ndarray = "periodic",
    settle: float | None = None,
    settle_tolerance: float = 1e-6,
    antialias: bool | None = None,
    oversample: int = recording.OVERSAMPLE,
    n_dofs: int | None = None,
    outputs: str = "all",
) -> RunOptions:
    """Check the options of a run against the pinion's speed, before any work.

    The recording must resolve the mesh frequency: above twice it (Nyquist) with point samples,
    and within the anti-aliased recording's flat band (0.45 fs) otherwise.

    Parameters
    ----------
    shaft_hz : float
        Pinion speed [Hz].
    teeth : int
        Pinion teeth z1 (the mesh frequency is ``teeth * shaft_hz``).
    duration, fs, step, step_factor, start, settle, settle_tolerance, antialias, oversample, outputs
        As in :func:`simulate`.
    n_dofs : int, optional
        DOFs of the model, to check an explicit ``start`` state's size.

    Returns
    -------
    RunOptions
    """
    mesh_hz = shaft_hz * teeth
    if not isinstance(outputs, str) or outputs not in OUTPUT_CHOICES:
        raise ParameterError("outputs", outputs, " or ".join(repr(c) for c in OUTPUT_CHOICES))
    explicit = not isinstance(start, str)
    if not explicit and start not in START_CHOICES:
        raise ParameterError("start", start, "'periodic', 'static' or a state array")
    if explicit:
        try:
            x = np.asarray(start, dtype=float).ravel()
        except (TypeError, ValueError):
            raise ParameterError("start", start, "'periodic', 'static' or a state array") from None
        size = "2 n" if n_dofs is None else str(2 * n_dofs)
        if (n_dofs is not None and x.size != 2 * n_dofs) or not np.all(np.isfinite(x)):
            bad = f"{x.size} values" + ("" if np.all(np.isfinite(x)) else ", not all finite")
            raise ParameterError("start", bad, f"{size} finite values [q, q']")
    if settle is not None:
        settle = check_range("settle", settle, 0.0, 1e5, low_inclusive=True, unit="s")
    if antialias is None:
        antialias = not (explicit and settle is None)
    elif not isinstance(antialias, (bool, np.bool_)):
        raise ParameterError("antialias", antialias, "True, False or None")
    if isinstance(oversample, bool) or oversample not in recording.OVERSAMPLE_CHOICES:
        raise ParameterError(
            "oversample",
            oversample,
            f"one of {', '.join(map(str, recording.OVERSAMPLE_CHOICES))}",
        )
    if antialias:
        low = mesh_hz / recording.FINAL_PASS
        fs = check_range("fs", fs, low, 1e7, low_inclusive=True, high_inclusive=True, unit="Hz")
        if explicit and not settle:
            # the filter's lead-in needs time integrated before the first sample
            lead = (recording.filter_half_length(oversample) + 2.0) / (oversample * fs)
            raise ParameterError(
                "antialias",
                True,
                "False with an explicit start state, or a settle time of at least "
                f"{math.ceil(lead * mesh_hz) / mesh_hz:.3g} s",
            )
    else:
        fs = check_range("fs", fs, 2.0 * mesh_hz, 1e7, high_inclusive=True, unit="Hz")
    duration = check_range("duration", duration, 0.0, 1e5, unit="s")
    t_rev = 1.0 / shaft_hz
    if duration < t_rev * (1 - 1e-9):
        raise ParameterError(
            "duration",
            duration,
            f"at least one pinion revolution, {t_rev:.6g} s at {60.0 * shaft_hz:g} rpm",
        )
    n_out = int(round(duration * fs))
    if n_out < 2:
        raise ParameterError("fs", fs, f"at least 2 samples over the duration {duration:g} s")
    dofs = 8 if n_dofs is None else n_dofs
    need = OUTPUT_ARRAYS_PER_DOF * dofs * 8 * n_out + 8 * 8 * n_out  # the motion, the mesh signals
    if need > MAX_OUTPUT_BYTES:
        longest = MAX_OUTPUT_BYTES / need * duration
        raise ParameterError(
            "duration",
            duration,
            f"at most {longest:.4g} s at fs = {fs:g} Hz: {duration:g} s would need "
            f"{need / 2**30:.3g} GiB for the response (the limit is "
            f"{MAX_OUTPUT_BYTES / 2**30:g} GiB)",
        )
    settle_tolerance = check_range("settle_tolerance", settle_tolerance, 0.0, 1.0)
    if step is None:
        step_factor = check_step_factor(step_factor)
    else:
        step = check_range("step", step, 0.0, 1.0, unit="s")  # against the highest mode later
    return RunOptions(
        duration=duration,
        fs=fs,
        n_out=n_out,
        step=step,
        step_factor=step_factor,
        start=start,
        settle=settle,
        settle_tolerance=settle_tolerance,
        antialias=bool(antialias),
        oversample=int(oversample),
        outputs=outputs,
    )


def _ste_period(ste, teeth: int) -> int:
    """Pinion revolutions after which a transmission error repeats (1 without one), checked
    against its orders."""
    if ste is None:
        return 1
    r = ste.period_revolutions
    cycles = np.asarray(ste.orders, float) * teeth * r  # cycles of each term over the period
    if not np.allclose(cycles, np.round(cycles), rtol=0, atol=1e-6):
        raise ParameterError(
            "transmission_error.orders",
            ste.orders,
            f"orders that repeat over period_revolutions = {r} (multiples of 1/{teeth * r})",
        )
    return r


def _mesh_for(
    pair: GearPair, faults, points_per_mesh, revolutions, foundation: str = "sainsot"
) -> MeshStiffness:
    if revolutions is None:
        on_gear = any(getattr(f, "gear", "pinion") == "gear" for f in faults)
        revolutions = pair.hunting_revolutions if on_gear else 1
    revolutions = check_integer("revolutions", revolutions, 1, 100000)
    return mesh_stiffness(
        pair,
        points_per_mesh=points_per_mesh,
        revolutions=revolutions,
        faults=list(faults),
        foundation=foundation,
    )


def simulate(
    pair: GearPair | None = None,
    *,
    speed_rpm: float | Profile = 1800.0,
    torque: float | Profile = 20.0,
    faults: Sequence = (),
    duration: float = 1.0,
    fs: float = DEFAULT_FS,
    parameters: DynamicParameters | None = None,
    supports=None,
    mesh: MeshStiffness | None = None,
    points_per_mesh: int = 64,
    revolutions: int | None = None,
    foundation: str = "sainsot",
    step: float | None = None,
    step_factor: float = DEFAULT_STEP_FACTOR,
    start: str | np.ndarray = "periodic",
    settle: float | None = None,
    settle_tolerance: float = 1e-6,
    antialias: bool | None = None,
    oversample: int = recording.OVERSAMPLE,
    outputs: str = "all",
    **overrides,
) -> Response:
    """Simulate the vibration of a gear pair at a speed and load, constant or varying.

    The cost of a steady case follows its stiffness period, not its duration. A linear model
    (no backlash, no tip relief or extended contact) at a constant speed and load, from the
    periodic start and without a transmission error longer than the stiffness period, responds
    with the stiffness period T (``occurrences`` mesh periods); its samples repeat after the
    smallest whole number of periods T that is a whole number L of samples, found exactly from
    the speed [rpm], ``fs`` [Hz] and T [revolutions] as fractions (for the study's pair at
    1800 rpm and 51.2 kHz, 3 revolutions are 5120 samples). The periodic start is that steady
    state to rounding, so when L is at most half the record one period of L samples is
    recorded and repeated to the record's end, and the mesh signals, which repeat with it,
    are derived from that period and repeated too (a start that is not the steady state has
    its first samples integrated until the slowest mode of its error has decayed by 1e-6, and
    the period after them is repeated). Within those L samples only the first stiffness period
    is integrated (the first mesh period when all are alike: a healthy pair), the later
    samples interpolated from its steps. The integrated period is checked: a state that
    changes over it by more than 1e-9 of its range (the rigid-body rotation's rounding left
    out) has the whole record integrated; the change over it is the replayed record's
    ``periodicity_error``. The record is the integrated one to rounding (5e-11 of a channel's
    range on the study's pair; the angles, whose integrated rigid-body rotation drifts by its
    rounding, to 3e-10 over a second);
    ``metadata["replayed_period_samples"]`` is L (0 when integrated) and
    ``metadata["replayed_from_sample"]`` the first sample repeated.
    ``gearvib.dynamics.simulation.REPLAY = False`` integrates every record.

    Parameters
    ----------
    pair : GearPair, optional
        The gear pair (default :func:`gearvib.examples.reference_pair`); the pinion drives.
    speed_rpm : float or Profile
        Pinion speed [rpm], in (0, 1e5] (default 1800, the study's 30 Hz), or a
        :class:`~gearvib.dynamics.Profile` over the recording's time (a run-up, a table, a
        random fluctuation): the mesh stiffness and the transmission error follow the pinion's
        angle, so the mesh frequency moves with the speed, and the nominal rotation's angular
        acceleration loads the mesh through the gears' inertia (:mod:`.operating`). A varying
        speed or load is integrated by the direct kernel on the step grid of the slowest
        speed; the periodic start is that of the speed and load at t = 0.
    torque : float or Profile
        Pinion torque T_p [N m], in [0, 1e5] (default 20), or a profile over the recording's
        time; the load torque is T_p R_bg / R_bp.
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
    supports : str, Path or dict, optional
        A ``supports.toml`` file (as ``gearvib calibrate`` writes it, :func:`read_supports`):
        its supports (and housing) replace those of ``parameters``.
    mesh : MeshStiffness, optional
        A precomputed mesh stiffness (faults included), used instead of computing one.
    points_per_mesh, revolutions : int
        Resolution and span of the mesh stiffness computed here (``revolutions`` defaults to 1,
        or to the hunting period when a fault is on the gear).
    foundation : {"sainsot", "fe"}
        The fillet-foundation term of the mesh stiffness computed here
        (:func:`~gearvib.mesh_stiffness`): Sainsot's formula, or from the finite-element tooth
        (``gearvib[fe]``; its model is cached per gear, so a batch pays it once per process).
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
        Decay of the slowest mode required before recording, in (0, 1). A model that would
        need more settling for it than :data:`~gearvib.dynamics.steady.MAX_AUTO_SETTLE`
        (1e5 s; 1000 s with backlash), or whose slowest mode does not decay, is refused with
        an error naming its decay rate; give ``settle`` then.
    antialias : bool, optional
        Record what an anti-aliased acquisition at ``fs`` would: each signal averaged with a
        triangle weight of half-width ``1 / (oversample fs)`` (the interval average taken
        twice; exact for the accelerations and velocities), then low-pass filtered and
        decimated to ``fs`` by zero-phase half-band stages and flattened by an equaliser: flat
        within 1e-4 to 0.45 fs and 100 dB down from 0.55 fs, like a measurement system's
        decimation filter. The band 0.45 .. 0.5 fs is its transition band, as on such a
        system.
        Without it the signals are sampled at points, and the broadband content of the
        stiffness jumps (above fs / 2) folds into the band: for the study's pair at 51.2 kHz a
        line at 51,200 - 74 x 690 = 140 Hz, in the pinion acceleration 40 times the mesh line.
        Default: on, except with an explicit ``start`` state (recorded from exactly that state).
    oversample : {4, 8, 16, 32}
        Rate of the points the triangle averages are taken from, in multiples of ``fs``
        (default 4). The triangle rejects the broadband content of the stiffness jumps well
        but not perfectly near multiples of ``oversample fs``, from where it folds into the
        band: for the study's pair's accelerations, lines below 0.45 fs that are not mesh
        harmonics reach 3.5e-4 of the largest harmonic at 4, 3.6e-5 at 8 and 4.9e-6 at 16
        (at a quarter and three quarters more time). Interval averages (a box) left 2.9e-3 at 4.
    outputs : {"all", "acceleration"}
        What the response holds: every DOF's displacement, velocity and acceleration and the
        mesh signals (default), or the accelerations alone (what accelerometers measure,
        :func:`gearvib.measure`), the other fields None. The accelerations are the same either
        way (to rounding); the lean record skips filtering the rest, and a linear model at
        constant speed then integrates its positions alone: a time-stepped case takes about
        half the time (``benchmarks/bench_database.py``). The mesh deflection is still checked;
        a time-stepped lean record has no ``periodicity_error`` (NaN: the states' ranges are
        not recorded).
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
    *Modeling and Fault Analysis of Spur Gear Dynamics*, section 1 (the study gearvib
    implements); Kahraman & Singh (1991), https://doi.org/10.1016/0022-460X(91)90527-Q.
    """
    t_wall = time.perf_counter()
    if pair is None:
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
    if not isinstance(params, DynamicParameters):
        raise ParameterError("parameters", type(params).__name__, "a DynamicParameters or None")
    if supports is not None:
        params = dataclasses.replace(params, **read_supports(supports))
    if overrides:
        params = dataclasses.replace(params, **overrides)
    speed = as_profile(speed_rpm, "speed_rpm")
    load = as_profile(torque, "torque")
    varying = not (speed.is_constant and load.is_constant)
    span = check_range("duration", duration, 0.0, 1e6, unit="s") if varying else 0.0
    speed.check("speed_rpm", 0.0, 1e5, "rpm", span)
    load.check("torque", 0.0, 1e5, "N m", span)
    speed_rpm = float(speed(0.0))
    torque = float(load(0.0))
    top_rpm = float(np.max(speed(np.linspace(0.0, span, 2001)))) if varying else speed_rpm
    options = check_run_options(
        n_dofs=6 if params.housing is None else 8,
        shaft_hz=top_rpm / 60.0,
        teeth=pair.pinion.teeth,
        duration=duration,
        fs=fs,
        step=step,
        step_factor=step_factor,
        start=start,
        settle=settle,
        settle_tolerance=settle_tolerance,
        antialias=antialias,
        oversample=oversample,
        outputs=outputs,
    )
    _ste_period(params.transmission_error, pair.pinion.teeth)  # its orders checked
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        if mesh is None:
            mesh = _mesh_for(pair, as_faults(faults), points_per_mesh, revolutions, foundation)
        elif not isinstance(mesh, MeshStiffness):
            raise ParameterError("mesh", type(mesh).__name__, "a gearvib.MeshStiffness")
        elif foundation != "sainsot":
            raise ParameterError(
                "foundation", foundation, "'sainsot' with mesh= (the mesh given has its own)"
            )
    # the mesh stiffness's notes once each (a gear outside Sainsot's fitted range warns for
    # every tooth it computes), on the caller's line
    for message, category in dict.fromkeys((str(w.message), w.category) for w in caught):
        warnings.warn(message, category, stacklevel=2)
    model = build_model(pair, mesh, speed_rpm=speed_rpm, torque=torque, parameters=params)
    return _simulate(model, options, t_wall, (speed, load) if varying else None)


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
    oversample: int = recording.OVERSAMPLE,
    outputs: str = "all",
) -> Response:
    """Integrate an already assembled :class:`DynamicModel` (a custom one, with added DOFs).

    The faults recorded are those of the model's mesh stiffness.

    Parameters
    ----------
    model : DynamicModel
        The assembled model (:func:`~gearvib.dynamics.build_model`, or a custom one).
    duration, fs, step, step_factor, start, settle, settle_tolerance, antialias, oversample, outputs
        As in :func:`simulate`.

    Returns
    -------
    Response
    """
    t_wall = time.perf_counter()
    if not isinstance(model, DynamicModel):
        raise ParameterError("model", type(model).__name__, "a gearvib.dynamics.DynamicModel")
    options = check_run_options(
        n_dofs=model.n,
        shaft_hz=model.omega / (2 * math.pi),
        teeth=model.pair.pinion.teeth,
        duration=duration,
        fs=fs,
        step=step,
        step_factor=step_factor,
        start=start,
        settle=settle,
        settle_tolerance=settle_tolerance,
        antialias=antialias,
        oversample=oversample,
        outputs=outputs,
    )
    return _simulate(model, options, t_wall)


def _simulate(model: DynamicModel, opt: RunOptions, t_wall: float, profiles=None) -> Response:
    """Run a checked simulation: plan, integrate, record, derive the signals; ``profiles``
    (speed, torque) when they vary."""
    slowest = None
    if profiles is not None:
        span = opt.n_out / opt.fs
        slowest = float(np.min(profiles[0](np.linspace(0.0, span, 4001)))) * 2 * math.pi / 60
        slowest = min(slowest, model.omega)
    sched = make_schedule(model, step=opt.step, step_factor=opt.step_factor, omega=slowest)
    n = model.n
    mesh = model.mesh
    nocc = mesh.occurrences
    t_mesh = mesh.mesh_angle / model.omega
    fs, n_out, factor = opt.fs, opt.n_out, opt.factor
    # mesh periods integrated before the recording starts, for the filter's left half
    margin = 0
    if opt.antialias:
        half = recording.filter_half_length(factor)
        margin = math.ceil((half + 2.0) / (factor * fs) / t_mesh + 1e-9)
    ste = model.parameters.transmission_error
    revs = int(getattr(model.mesh_stiffness, "revolutions", 1) or 1)
    # a transmission error longer than the stiffness period (the hunting period of two gears'
    # errors): the start is settled, not periodic
    aperiodic = ste is not None and revs % _ste_period(ste, model.pair.pinion.teeth) != 0
    args = kernel_args(model)
    n_rec = math.ceil((n_out / fs + 2 * margin * t_mesh) / t_mesh) + 2
    # the step maps before the start when the record alone pays for them (the start then
    # integrates with them), else once the settling is known
    maps = maps_for(model, sched, args, n_rec)
    plan = plan_start(
        model,
        sched,
        start=opt.start,
        settle=opt.settle,
        settle_tolerance=opt.settle_tolerance,
        margin=margin,
        aperiodic=aperiodic,
        maps=maps,
    )
    if maps is None:
        maps = maps_for(model, sched, args, plan.mc_start - plan.mc0 + n_rec)
    replay = None
    if (
        REPLAY
        and profiles is None
        and isinstance(opt.start, str)
        and opt.start == "periodic"
        and not aperiodic
        and args.backlash == kn.LINEAR
        and not mesh.gapped
    ):
        replay = _replay_plan(model, fs, n_out, plan.exact, point=factor == 1)
    x = plan.x
    if plan.mc_start > plan.mc0:
        # settling, with no output: a mesh period's map at a time (integrate.BLOCKED)
        blocks = period_maps(maps, sched) if maps is not None and integrate.BLOCKED else None
        run_kernel(
            model, sched, x, plan.mc0, plan.mc_start - plan.mc0, args=args, maps=maps,
            blocks=blocks,
        )  # fmt: skip
    t_out0 = plan.mc_rec * t_mesh
    clock = None
    if profiles is not None:
        maps = None
        t_lead = mesh.mesh_angle / slowest
        clock = Clock.build(
            *profiles,
            mesh_angle=mesh.mesh_angle,
            mc_ref=plan.mc_start,
            t_zero=t_out0,
            t_end=t_out0 + n_out / fs + (margin + 6) * t_lead,
        )
    marks = (plan.mc_rec, plan.mc_rec + nocc)
    time_ = np.arange(n_out) * (1.0 / fs)
    lean = opt.outputs == "acceleration"
    angle = speed = None  # the nominal angle and speed, when they vary
    if clock is not None:
        angle, speed = clock.angle(time_ + t_out0)
        angle = angle - plan.mc_rec * mesh.mesh_angle
    if replay is not None:
        rec, periodicity = _record_replayed(
            model, sched, x, args, plan, t_out0, opt, marks, maps, replay
        )
        if rec is None:  # the period did not repeat to REPLAY_TOLERANCE: integrate it all
            replay = None
    if replay is not None:
        # the integrated samples only: the mesh signals repeat with the motion (the mesh and
        # the transmission error repeat over the period), so they are derived from those and
        # the record and the signals laid out by repeating their last period
        m = replay.samples
        if lean:  # the accelerations alone; the mesh deflection checked over the samples
            y = rec[:, :n] @ model.loa_vector
            _check_deflection(model, time_[:m], _deflection_bound(model, y), t_out0)
            signals = dict.fromkeys(MESH_SIGNALS)
            q = qd = None
            qdd = _repeat(rec[:, 2 * n :], replay, n_out)
        else:
            signals = _mesh_signals(
                model, time_[:m], rec[:, :n], rec[:, n : 2 * n], rec[:, 2 * n :], t_out0,
                opt.antialias, None, None, plan.mc_rec * mesh.mesh_angle,
            )  # fmt: skip
            signals = {k: _repeat(v, replay, n_out) for k, v in signals.items()}
            out = _repeat(rec, replay, n_out)
            q, qd, qdd = out[:, :n], out[:, n : 2 * n], out[:, 2 * n :]
    elif lean and factor > 1:
        # the accelerations and the mesh deflection alone (the deflection for its check)
        out, states = recording.record(
            model, sched, x, args, plan.mc_start, t_out0, n_out, fs, factor, marks, maps=maps,
            clock=clock, lean=model.loa_vector,
        )  # fmt: skip
        if not np.all(np.isfinite(out)):
            raise GearvibError("the integration produced non-finite output")
        q = qd = None
        qdd = out[:, :n]
        _check_deflection(model, time_, _deflection_bound(model, out[:, n]), t_out0)
        periodicity = math.nan  # the states' ranges are not recorded
        signals = dict.fromkeys(MESH_SIGNALS)
    else:
        out, states = recording.record(
            model, sched, x, args, plan.mc_start, t_out0, n_out, fs, factor, marks, maps=maps,
            clock=clock,
        )  # fmt: skip
        if not np.all(np.isfinite(out)):
            raise GearvibError("the integration produced non-finite output")
        q, qd, qdd = out[:, :n], out[:, n : 2 * n], out[:, 2 * n :]
        if clock is None:
            periodicity = _periodicity_error(
                _state_scale(q, qd), states.get(plan.mc_rec), states.get(plan.mc_rec + nocc)
            )
        else:
            periodicity = math.nan  # no period to compare with
        signals = _mesh_signals(
            model, time_, q, qd, qdd, t_out0, opt.antialias, angle, speed,
            plan.mc_rec * mesh.mesh_angle,
        )  # fmt: skip
        if lean:  # point samples: all recorded, the accelerations kept
            q = qd = None
            signals = dict.fromkeys(signals)
    meta = _metadata(model, sched, opt, plan, maps, periodicity)
    meta["outputs"] = opt.outputs
    meta["replayed_period_samples"] = 0 if replay is None else replay.period
    meta["replayed_from_sample"] = 0 if replay is None else replay.start
    if clock is not None:
        meta.update(_varying_metadata(profiles, angle, speed, time_, model.pair.pinion.teeth))
    meta["wall_time"] = time.perf_counter() - t_wall
    return Response(
        angle=angle,
        time=time_,
        dofs=model.dofs,
        displacement=q,
        velocity=qd,
        acceleration=qdd,
        fs=fs,
        metadata=meta,
        model=model,
        **signals,
    )


@dataclasses.dataclass(frozen=True)
class _Replay:
    """How a steady record is replayed: ``samples`` integrated, the last ``period`` of them
    (from sample ``start``, mesh period ``mc_offset`` of the recording) repeated; they span
    ``mesh_periods`` mesh periods."""

    samples: int
    period: int
    start: int
    mc_offset: int
    mesh_periods: int


def _exact(x: float) -> Fraction | None:
    """``x`` as a fraction of denominator at most :data:`REPLAY_DENOMINATOR` when it is one to
    rounding (a few ulp), else None."""
    r = Fraction(x).limit_denominator(REPLAY_DENOMINATOR)
    return r if abs(float(r) - x) <= 8 * math.ulp(x) else None


def _replay_plan(
    model: DynamicModel, fs: float, n_out: int, exact: bool, point: bool = False
) -> _Replay | None:
    """The replay of the steady response of a linear model at constant speed and load from the
    periodic start, or None when it does not pay or the record does not repeat in whole
    samples.

    The response repeats with the stiffness period, ``occurrences`` mesh periods; its samples
    at k / fs after the smallest whole number p of stiffness periods that is a whole number L of
    samples, found exactly from the speed [rpm], fs [Hz] and the stiffness period [revolutions]
    as fractions. The record integrates one period of L samples from the start, which it then
    repeats, or, when the start is not ``exact`` (the steady state to rounding), the first
    samples until the slowest mode of the start's error has decayed by :data:`REPLAY_DECAY`
    (whole mesh periods) and one period after them; only when L is at most half the record and
    the samples integrated fewer than the record's. With ``point`` samples (no anti-aliasing)
    the first sample, at the start of a mesh period, takes the accelerations after the tooth's
    entry and the later ones at that phase those before it (they end a step): the repetition
    starts at the second sample then.
    """
    mesh = model.mesh
    nocc = mesh.occurrences
    rpm = _exact(model.omega * 60.0 / (2 * math.pi))
    rate = _exact(float(fs))
    revs = _exact(nocc * mesh.mesh_angle / (2 * math.pi))  # revolutions of a stiffness period
    if rpm is None or rate is None or revs is None or rpm <= 0:
        return None
    per_period = revs * 60 * rate / rpm  # samples in a stiffness period
    periods, period = per_period.denominator, per_period.numerator
    if 2 * period > n_out:
        return None
    ste = model.parameters.transmission_error
    if ste is not None and (periods * revs / ste.period_revolutions).denominator != 1:
        return None  # pragma: no cover - an aperiodic error is not replayed (plan_start)
    t_decay = 0.0
    if not exact:  # the start's error decays first
        sigma = model.decay_rate()
        if not sigma > 0:
            return None
        t_decay = 0.0 if math.isinf(sigma) else math.log(1.0 / REPLAY_DECAY) / sigma
    t_mesh = mesh.mesh_angle / model.omega
    mc_offset = math.ceil(t_decay / t_mesh - 1e-9)
    start = math.ceil(mc_offset * per_period / nocc)  # the first sample from that mesh period
    if point:
        start = max(start, 1)
    if start + period >= n_out:
        return None
    return _Replay(
        samples=start + period,
        period=period,
        start=start,
        mc_offset=mc_offset,
        mesh_periods=periods * nocc,
    )


def _record_replayed(model, sched, x, args, plan, t_out0, opt: RunOptions, marks, maps, replay):
    """Record the samples of a replay (:func:`_replay_plan`) from state ``x`` (left as it was):
    those integrated (``replay.samples`` rows, laid out to the record by :func:`_repeat`) and
    the record's periodicity error; (None, None) when the state changed by more than
    :data:`REPLAY_TOLERANCE` over the repeated period (the record is then integrated).

    From a start that is the steady state (``plan.exact``) with step maps, the motion repeats
    after each stiffness period, or each mesh period when they are all alike (one class of
    step maps and no transmission error varying between them): the first such period is
    integrated and the rest of the samples interpolated from its steps
    (:func:`~.integrate.period_store`, when it takes at most :data:`REPLAY_STORE_BYTES`), and
    the change over it is the one checked and the periodicity error.
    """
    n = model.n
    nocc = model.mesh.occurrences
    a = plan.mc_rec + replay.mc_offset
    b = a + replay.mesh_periods
    store = None
    period = nocc  # of the periodicity error
    if plan.exact and maps is not None:
        alike = int(np.max(maps.cls)) == 0 and maps.ste_amplitude.size == 0
        stored = 1 if alike else nocc
        if (
            stored < replay.mesh_periods
            and period_store_bytes(model, sched, stored) <= REPLAY_STORE_BYTES
        ):
            store = period_store(model, sched, plan.mc_rec, stored)
            period = stored
            b = a + stored  # the period integrated
    rec, states = recording.record(
        model, sched, x.copy(), args, plan.mc_start, t_out0, replay.samples, opt.fs, opt.factor,
        (*marks, a, b, plan.mc_rec + period), maps=maps, store=store,
    )  # fmt: skip
    if not np.all(np.isfinite(rec)):
        raise GearvibError("the integration produced non-finite output")
    # the rows of the whole record that the scale takes (every 8th), among those integrated
    rows = np.arange(0, opt.n_out, 8)
    later = rows >= replay.samples
    rows[later] = replay.start + (rows[later] - replay.start) % replay.period
    states_ = rec.take(rows, axis=0)
    scale = _state_scale(states_[:, :n], states_[:, n : 2 * n], step=1)
    # the change of the motion: the rigid-body rotation's rounding (its rate's random walk,
    # 1e-15 rad over a hunting period) is not one, and the repetition does not carry it
    xa, xb = states.get(a), states.get(b)
    if xa is not None and xb is not None:
        xa, xb = _without_rigid(model, xa), _without_rigid(model, xb)
    change = _periodicity_error(scale, xa, xb)
    if not change <= REPLAY_TOLERANCE:
        return None, None
    periodicity = _periodicity_error(
        scale, states.get(plan.mc_rec), states.get(plan.mc_rec + period)
    )
    return rec, periodicity


def _repeat(a: np.ndarray, replay, n_out: int) -> np.ndarray:
    """The record of ``n_out`` rows from the integrated rows ``a`` of a replay: those rows,
    then their last ``replay.period`` repeated."""
    out = np.empty((n_out, *a.shape[1:]), dtype=a.dtype)
    m = replay.samples
    out[:m] = a[:m]
    start, done = replay.start, m
    while done < n_out:  # double the repeated span: rows start .. done are whole periods
        k = min(done - start, n_out - done)
        out[done : done + k] = out[start : start + k]
        done += k
    return out


def _state_scale(q, qd, step: int = 8) -> np.ndarray | None:
    """Each state's range over a record (every ``step``-th sample: every 8th is enough and
    costs an eighth), floored at 1e-6 of the largest of its kind (so that a DOF that hardly
    moves, x without friction, does not blow a ratio up); None without samples."""
    if q.shape[0] == 0:
        return None
    # along the rows of the transposed copies: NumPy reduces the columns of a tall array slowly
    q, qd = np.ascontiguousarray(q[::step].T), np.ascontiguousarray(qd[::step].T)
    sq, sv = np.ptp(q, axis=1), np.ptp(qd, axis=1)
    sq = np.maximum(sq, 1e-6 * sq.max() if sq.max() > 0 else 1.0)
    sv = np.maximum(sv, 1e-6 * sv.max() if sv.max() > 0 else 1.0)
    return np.concatenate([sq, sv])


def _periodicity_error(scale, x_start, x_period) -> float:
    """Largest change of a state over the first recorded stiffness period, each against its
    scale (:func:`_state_scale`); NaN when the recording is shorter."""
    if x_period is None or x_start is None or scale is None:
        return math.nan
    return float(np.max(np.abs(x_period - x_start) / scale))


def _mesh_signals(model: DynamicModel, time_, q, qd, qdd, t_out0, antialias, angle, speed, angle0) -> dict:  # fmt: skip
    """The mesh signals of the recorded motion: force, DTE, deflection, stiffness, contact;
    ``angle`` and ``speed`` the nominal pinion angle [rad] and speed [rad/s] when they vary
    (else None); ``angle0`` the integration's angle at the recording's start [rad]."""
    mesh = model.mesh
    if angle is None:
        k, _, _, _, e, ed = model.mesh_terms(model.omega * time_, side=1, ste_offset=angle0)
    else:
        k, _, _, _, e, ed = model.mesh_terms(angle, side=1, ste_offset=angle0)
        ed = ed * (speed / model.omega)  # e' = de/dphi * omega(t)
    v = model.loa_vector
    y = q @ v
    yd = qd @ v
    d = y - e
    _check_deflection(model, time_, d, t_out0)
    engaged = k > 0
    extended = mesh.gapped  # pairs beyond their windows or relieved: k_m misses their force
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
    elif extended:
        th = model.omega * time_ if angle is None else angle
        fp = extended_contact_force(mesh, th, k, d, yd - ed)
    else:
        fp = model.mesh_force(k, d, yd - ed)
    if mesh.backlash is None:
        loss = fp < 0
    elif extended:
        loss = ~(fp > 0)
    else:
        loss = ~(engaged & (d > 0) & (fp > 0))
    ip = model.dofs.index("theta_p")
    ig = model.dofs.index("theta_g")
    return {
        "mesh_force": fp,
        "dte": mesh.base_radius_pinion * q[:, ip] - mesh.base_radius_gear * q[:, ig],
        "mesh_deflection": y,
        "mesh_stiffness": k,
        "contact_loss": loss,
    }


def _metadata(model: DynamicModel, sched, opt: RunOptions, plan, maps, periodicity) -> dict:
    """What the run was: speed, load, faults, step, recording, kernel, settling."""
    omega = model.omega
    mesh = model.mesh
    faults = tuple(getattr(model.mesh_stiffness, "faults", ()) or ())
    factor = opt.factor
    if opt.antialias:
        stages = len(recording.halfband_stages(factor))
        antialias = f"{factor}x triangle averages + {stages} half-band FIR stages + equaliser"
    else:
        antialias = "none (point samples)"
    if maps is None:
        kernel = "direct"
    else:
        kernel = f"step maps ({maps.classes} distinct mesh period{'s' if maps.classes > 1 else ''})"
    return {
        "speed_rpm": omega * 60 / (2 * math.pi),
        "torque": model.torque,
        "load_torque": model.load_torque,
        "pinion_teeth": model.pair.pinion.teeth,
        "gear_teeth": model.pair.gear.teeth,
        "shaft_frequency": omega / (2 * math.pi),
        "mesh_frequency": omega / (2 * math.pi) * model.pair.pinion.teeth,
        "faults": "; ".join(f.label() if hasattr(f, "label") else repr(f) for f in faults),
        "faults_json": faults_json(faults),
        "mesh_damping": mesh.damping,
        "friction": mesh.friction,
        "backlash": "none" if mesh.backlash is None else float(mesh.backlash),
        "supports_json": json.dumps(
            {
                name: dataclasses.asdict(model.parameters.support_of(name))
                for name in ("pinion_support", "gear_support")
            }
            | (
                {}
                if model.parameters.housing is None
                else {"housing": dataclasses.asdict(model.parameters.housing)}
            )
        ),
        "mean_mesh_stiffness": model.mean_mesh_stiffness,
        "highest_frequency": sched.omega_max / (2 * math.pi),
        "step_max": sched.max_step,
        "step_min": sched.min_step,
        "steps_per_mesh": sched.steps_per_mesh,
        "omega_h": sched.omega_max * sched.max_step,
        "start": opt.start if isinstance(opt.start, str) else "given",
        "antialias": antialias,
        "kernel": kernel,
        "settling_time": plan.settling_time,
        "periodicity_error": periodicity,
        "stiffness_period": mesh.occurrences * (mesh.mesh_angle / omega),
    }


def _varying_metadata(profiles, angle, speed, time_, teeth: int) -> dict:
    """What a run with a varying speed or load adds: its profiles and the speeds it ran at;
    the speed and the shaft and mesh frequencies become the record's means."""
    rpm = 60.0 / (2 * math.pi)
    span = time_[-1] - time_[0] if time_.size > 1 else 0.0
    mean = (angle[-1] - angle[0]) / span if span > 0 else float(speed[0])
    return {
        "speed_rpm": mean * rpm,
        "shaft_frequency": mean / (2 * math.pi),
        "mesh_frequency": mean / (2 * math.pi) * teeth,
        "speed_rpm_start": float(speed[0]) * rpm,
        "speed_rpm_min": float(speed.min()) * rpm,
        "speed_rpm_max": float(speed.max()) * rpm,
        "speed_profile_json": json.dumps(profiles[0].to_dict()),
        "torque_profile_json": json.dumps(profiles[1].to_dict()),
    }


def faults_json(faults) -> str:
    """The faults as JSON: a list of ``{"type": ..., field: value}`` (SI units), for databases.

    Parameters
    ----------
    faults : sequence of ToothFault
        The faults (dataclasses; anything else is recorded by its ``repr``).
    """
    out = []
    for f in faults:
        if dataclasses.is_dataclass(f):
            d = {"type": getattr(f, "kind", type(f).__name__)}
            for fld in dataclasses.fields(f):
                v = getattr(f, fld.name)
                if isinstance(v, np.ndarray):
                    v = v.tolist()
                elif isinstance(v, float) and not math.isfinite(v):
                    v = None  # strict JSON: a spall's width inf is "across the face", None

                elif not isinstance(v, (int, float, str, bool, type(None), list, tuple)):
                    v = repr(v)
                d[fld.name] = v
            out.append(d)
        else:
            out.append({"type": type(f).__name__, "repr": repr(f)})
    return json.dumps(out, allow_nan=False)


#: Largest mesh deflection, beyond the backlash, the model accepts, as a fraction of the base
#: pitch. Elastic deflections are micrometres; a mesh with a missing or broken tooth lets pairs
#: touch beyond their windows at the tip corners (:data:`.mesh.EXTENSION` of a base pitch), and
#: past this deflection the pairs would touch further out than that.
DEFLECTION_LIMIT = 0.05


def _deflection_bound(model: DynamicModel, y: np.ndarray) -> np.ndarray:
    """What the mesh deflection d = y - e is at least (y > 0) or at most (y < 0) from the
    deflection y along the line of action alone: y moved towards zero by the largest
    transmission error |e| can reach (the sum of its amplitudes); a bound beyond the
    deflection's limits puts d beyond them too (:func:`_check_deflection`)."""
    ste = model.parameters.transmission_error
    emax = 0.0 if ste is None else float(np.sum(np.abs(np.asarray(ste.amplitudes, float))))
    return np.sign(y) * np.maximum(np.abs(y) - emax, 0.0)


def _check_deflection(model: DynamicModel, time_, d, t_out0) -> None:
    """Fail when the mesh deflection leaves what fixed contact intervals represent."""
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
            f"{where}: the pinion ran ahead of the gear so far that the pairs would touch "
            "further beyond their contact windows than the model extends them (a third of a base "
            "pitch at the tip corners); lower the torque"
        )
    raise IntegrationError(
        f"{where} plus the backlash: after losing contact the teeth moved apart freely, with no "
        "back flank within reach; give a finite backlash so that the back flanks catch them "
        "(backlash=50e-6, say), or lower the torque"
    )


def warmup() -> float:
    """Compile (or load from the cache) the kernels on a small case.

    Returns
    -------
    float
        The seconds taken.
    """
    t0 = time.perf_counter()
    pair = reference_pair()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        ms = mesh_stiffness(pair, points_per_mesh=8)
    # with a transmission error that varies from one mesh period to the next (its inputs)
    ste = StaticTransmissionError((1e-7,), orders=(1.0 / pair.pinion.teeth,))
    model = build_model(pair, ms, parameters=DynamicParameters(transmission_error=ste))
    sched = make_schedule(model)
    args = kernel_args(model)
    maps = step_maps(model, sched, args)
    blocks = period_maps(maps, sched)
    kn.mesh_period_matrix(maps, 0, np.empty((2 * model.n, 2 * model.n)))
    for m in (None, maps):
        for cols in (2, 3):  # anti-aliased [q, q'] and point samples [q, q', q'']
            for b in (None, blocks) if m is not None else (None,):
                x = np.zeros(2 * model.n)
                out = np.zeros((4, cols * model.n))
                run_kernel(
                    model, sched, x, 0, 1, args=args, maps=m, out=out, dt_out=1e-5, out_stop=4,
                    blocks=b,
                )  # fmt: skip
    over = recording.OVERSAMPLE
    buf = np.zeros((2 * recording.filter_half_length(over) + 3, 2 * model.n))
    eq = recording.equaliser(over)
    for lean in (None, model.loa_vector):  # all the motion, or the accelerations alone
        out = np.zeros((1, 3 * model.n if lean is None else model.n + 1))
        stages = recording.halfband_stages(over)
        recording.decimate(buf, 0, 1, model.n, 1e-6, stages, eq, out, 0, lean)
    model.mesh_terms(np.array([0.0, 0.1]))
    model.mesh_force(np.ones(2), np.ones(2), np.zeros(2))
    return time.perf_counter() - t0
