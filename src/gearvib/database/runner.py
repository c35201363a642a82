"""Running a database: each case simulated, measured, analysed and committed by its worker.

:func:`run_database` runs the cases of a spec that the folder does not hold yet: on local
processes by default (one per core, the compiled kernels single-threaded), or as tasks of a Dask
distributed cluster (``scheduler=`` an address, or ``workers=`` with ``dask=True`` for a
LocalCluster). Workers write their cases directly into the folder (which a cluster's workers
must share); the driver receives only each case's small record, so its memory does not grow
with the signals. :func:`run_case` is one case, the task both use.

A case that fails is committed with its error and does not stop the others; a case is the same
whatever process runs it and whenever (its seeds come from the spec and its index).
"""

from __future__ import annotations

import functools
import json
import math
import os
import statistics
import sys
import time
import traceback
import warnings
from collections.abc import Callable
from pathlib import Path

import numpy as np

from ..errors import ParameterError, check_integer
from .spec import DatabaseSpec, _simulation_overrides, parse_spec
from .store import committed, create_store, record_path, write_case

__all__ = ["run_database", "run_case", "run_cases", "RunSummary", "case_indicators"]


@functools.lru_cache(maxsize=4)
def _spec(spec_json: str) -> DatabaseSpec:
    return parse_spec(json.loads(spec_json), source="spec")


@functools.lru_cache(maxsize=4)
def _pair(spec_json: str):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return _spec(spec_json).pair()


@functools.lru_cache(maxsize=64)
def _mesh(spec_json: str, fault_json: str):
    """A case's mesh stiffness, shared by the cases of the same fault in a worker."""
    from ..config import fault_from_spec
    from ..dynamics.simulation import _mesh_for

    spec = _spec(spec_json)
    fault = json.loads(fault_json)
    faults = []
    if fault is not None:
        fault = dict(fault)
        faults = [fault_from_spec(fault.pop("type"), fault, source="fault")]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        ms = _mesh_for(_pair(spec_json), faults, spec.data.record.points_per_mesh, None)
    return faults, ms


@functools.lru_cache(maxsize=8)
def _gearbox_errors(spec_json: str, grade: int, repeat: int):
    """The transmission error of both gears' errors of one gearbox: the same for every fault of
    a repeat (a fault's effect is read against the same gears), drawn anew for each repeat."""
    from .. import gear_errors as ge
    from ..dynamics import StaticTransmissionError

    pair = _pair(spec_json)
    seed = _spec(spec_json).data.seed
    rng = np.random.SeedSequence([seed, grade, repeat]).generate_state(2)
    errs = [
        ge.GearErrors.from_grade(g, grade, seed=int(rng[k]))
        for k, g in enumerate((pair.pinion, pair.gear))
    ]
    return StaticTransmissionError.from_gear_errors(pair, *errs)


#: Gearboxes (grade and repeat) whose transmission error the driver computes before forking its
#: workers, which then share it, at most (about 0.1 s each; more are left to the workers).
SHARED_GEARBOXES = 8


def _prepare(spec_json: str, todo) -> None:
    """What the cases ``todo`` need before their first one runs, made in the driver that forks
    the workers (which then share it instead of each making it): the signal modules (pandas
    takes 0.4 s to import) and the transmission errors of the gearboxes (grade and repeat) the
    cases use, when there are at most :data:`SHARED_GEARBOXES` of them."""
    from .. import measurement, signal  # noqa: F401

    cases = _spec(spec_json).cases()
    boxes = {(cases[i].labels["grade"], cases[i].labels["repeat"]) for i in todo}
    boxes = {b for b in boxes if b[0] > 0}
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        if len(boxes) <= SHARED_GEARBOXES:
            for grade, repeat in sorted(boxes):
                _gearbox_errors(spec_json, grade, repeat)


def case_indicators(spec: DatabaseSpec, signal, pair, shaft_hz: float) -> dict:
    """The indicators of one case's channels: those of :func:`gearvib.signal.analyze_signal` on
    each shaft of ``spec.analysis.shafts`` (TSA at the nominal speed), the raw record's RMS and
    kurtosis, and the dominant sideband level (:func:`~gearvib.signal.dominant_sideband_level`).

    Parameters
    ----------
    spec : DatabaseSpec
        The sweep (its analysis settings).
    signal : Signal
        The case's channels (:func:`gearvib.measure`).
    pair : GearPair
        The pair.
    shaft_hz : float
        The pinion's nominal shaft frequency [Hz].

    Returns
    -------
    dict
        ``"<channel>.<indicator>"`` (pinion shaft) and ``"<channel>.gear.<indicator>"`` ->
        value.
    """
    from ..signal import analyze_signal, dominant_sideband_level, kurtosis, rms

    out = {}
    fs = signal.fs
    f_p = float(shaft_hz)
    a = spec.data.analysis
    for name in signal.channels:
        if name == "tacho":
            continue
        x = signal.data[:, signal.index(name)]
        out[f"{name}.raw_rms"] = rms(x)
        out[f"{name}.raw_kurtosis"] = kurtosis(x)
        for shaft in a.shafts:
            z = pair.pinion.teeth if shaft == "pinion" else pair.gear.teeth
            f = f_p if shaft == "pinion" else f_p * pair.pinion.teeth / pair.gear.teeth
            prefix = f"{name}." if shaft == "pinion" else f"{name}.gear."
            out[prefix + "sideband_db"] = dominant_sideband_level(
                x, fs, shaft_hz=f, teeth=z, harmonics=a.harmonics, sidebands=a.sidebands
            )
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                ga = analyze_signal(x, fs, teeth=z, shaft_hz=f, track_speed=False)
            for k, v in ga.indicators.items():
                out[prefix + k] = float(v)
    return out


def _simulate_case(spec: DatabaseSpec, spec_json: str, case):
    """The case's measured channels (a :class:`~gearvib.io.Signal`) and its simulation's facts."""
    from ..dynamics import simulate
    from ..measurement import measure, parse_sensor

    pair = _pair(spec_json)
    faults, ms = _mesh(spec_json, json.dumps(case.fault, sort_keys=True, default=str))
    lab = case.labels
    kw = _simulation_overrides(spec)
    if lab["grade"] > 0:
        kw["transmission_error"] = _gearbox_errors(spec_json, lab["grade"], lab["repeat"])
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        resp = simulate(
            pair,
            speed_rpm=lab["speed_rpm"],
            torque=lab["torque"],
            faults=faults,
            mesh=ms,
            duration=spec.duration,
            fs=spec.fs,
            oversample=spec.data.record.oversample,
            outputs="acceleration",  # what the accelerometers measure; nothing else is kept
            **kw,
        )
    sensors = [parse_sensor(s) for s in spec.data.measurement.sensors]
    snr = None if math.isinf(lab["snr_db"]) else lab["snr_db"]
    noise_seed = int(np.random.SeedSequence(case.seed).generate_state(1)[0])
    sig = measure(resp, sensors, snr_db=snr, tacho=spec.data.measurement.tacho, seed=noise_seed)
    facts = {
        "replayed": int(resp.metadata.get("replayed_period_samples", 0) or 0),
        "simulated_s": spec.duration,
    }
    return sig, facts


def run_case(spec_json: str, index: int, out: str) -> dict:
    """Run case ``index`` of a spec and commit it to the folder ``out``.

    Parameters
    ----------
    spec_json : str
        The spec (:meth:`DatabaseSpec.to_json`).
    index : int
        The case.
    out : str
        The database folder.

    Returns
    -------
    dict
        The case's record (labels, indicators, status, error, ``wall_time`` and ``cpu_time``
        [s], the worker's ``pid``); no signals.
    """
    t0, c0 = time.perf_counter(), time.thread_time()
    spec = _spec(spec_json)
    case = spec.cases()[index]
    record = {"labels": case.labels, "status": "ok", "error": "", "indicators": {}}
    signals = None
    try:
        if os.getpid() != _DRIVER_PID or _in_dask_worker():  # a pool's or a cluster's worker
            _limit_this_process()
        with _one_thread():
            sig, facts = _simulate_case(spec, spec_json, case)
        pair = _pair(spec_json)
        record["indicators"] = case_indicators(spec, sig, pair, case.labels["speed_rpm"] / 60.0)
        record.update(facts)
        signals = np.stack([sig.data[:, sig.index(c)] for c in spec.channels])
    except Exception as exc:  # a failed case is recorded, the others go on
        record["status"] = "failed"
        line = str(exc).splitlines()[0] if str(exc) else ""
        record["error"] = f"{type(exc).__name__}: {line}"
        record["traceback"] = traceback.format_exc(limit=6)
    record["wall_time"] = time.perf_counter() - t0
    record["cpu_time"] = time.thread_time() - c0  # below wall_time when the core was taken
    record["pid"] = os.getpid()
    write_case(out, index, signals, record)
    record.pop("traceback", None)
    return record


class RunSummary(dict):
    """What a run did: ``cases``, ``done`` (before this run), ``ran``, ``failed``, ``wall_time``
    [s], ``simulated_s`` and ``rate`` (simulated seconds per wall-clock second)."""


_LIMITED = {"on": False}
#: The process that imported this module first: cases it runs itself limit BLAS only around
#: the run; any other process running :func:`run_case` is a worker.
_DRIVER_PID = os.getpid()


def _one_thread():
    """BLAS on one thread while cases run: the cases are the parallelism (and a small LAPACK call
    on a busy machine's many threads can cost hundreds of milliseconds). Set once per worker
    process (:func:`_init_worker`, or the first case a Dask worker runs); around the loop for a
    run in the caller's process."""
    import contextlib

    if _LIMITED["on"]:
        return contextlib.nullcontext()
    from threadpoolctl import threadpool_limits

    return threadpool_limits(1)


def _in_dask_worker() -> bool:
    if "distributed" not in sys.modules:
        return False
    try:
        sys.modules["distributed"].get_worker()
    except ValueError:
        return False
    return True


def _limit_this_process() -> None:
    if not _LIMITED["on"]:
        from threadpoolctl import threadpool_limits

        threadpool_limits(1)
        _keep_freed_memory()
        _LIMITED["on"] = True


#: What a worker's C allocator keeps of the memory it frees, and the size from which it maps a
#: block of its own [bytes], where a fixed trim threshold was set (:func:`_keep_freed_memory`).
MALLOC_KEEP = (64 * 2**20, 32 * 2**20)


def _keep_freed_memory() -> None:
    """Undo a fixed ``MALLOC_TRIM_THRESHOLD_`` in a worker (Dask's nanny starts its workers with
    65536). glibc then turns off its dynamic mmap threshold, so every array above 128 KiB (a
    signal of a second at 51.2 kHz is 400 KiB) is mapped anew and its pages faulted in again,
    which measured 33-35 ms a case on a LocalCluster's worker against 17-18 ms without it. The
    worker's glibc malloc is told to keep up to :data:`MALLOC_KEEP` instead (for the rest of
    the worker's life: its other tasks too). Only in a Dask worker whose process started with
    the variable (``/proc/self/environ``: what glibc read; a local pool's workers keep the
    driver's settings, a value set on purpose for them included); nothing changes off glibc."""
    if not sys.platform.startswith("linux") or not _in_dask_worker():
        return
    try:
        with open("/proc/self/environ", "rb") as f:
            started_with = b"\0MALLOC_TRIM_THRESHOLD_=" in b"\0" + f.read()
    except OSError:  # pragma: no cover - no /proc
        return
    if not started_with:
        return
    import ctypes

    try:
        mallopt = ctypes.CDLL(None).mallopt
    except (OSError, AttributeError):  # pragma: no cover - not glibc
        return
    m_trim_threshold, m_mmap_threshold = -1, -3
    mallopt(m_trim_threshold, MALLOC_KEEP[0])
    mallopt(m_mmap_threshold, MALLOC_KEEP[1])


def _init_worker() -> None:
    import signal

    # Ctrl-C is the driver's: it stops submitting, and the running cases finish and commit
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    os.environ["OMP_NUM_THREADS"] = "1"
    os.environ["NUMBA_NUM_THREADS"] = "1"
    warnings.simplefilter("ignore")
    _limit_this_process()


def _pool(workers: int):
    import multiprocessing as mp
    from concurrent.futures import ProcessPoolExecutor

    method = "fork" if sys.platform.startswith("linux") else "spawn"
    return ProcessPoolExecutor(
        max_workers=workers, mp_context=mp.get_context(method), initializer=_init_worker
    )


def _dask_client(scheduler: str | None, workers: int):
    from distributed import Client, LocalCluster

    if scheduler:
        return Client(scheduler), None
    cluster = LocalCluster(
        n_workers=workers, threads_per_worker=1, processes=True, dashboard_address=None
    )
    return Client(cluster), cluster


def run_database(
    spec: DatabaseSpec,
    out: str | os.PathLike,
    *,
    workers: int | None = None,
    scheduler: str | None = None,
    dask: bool = False,
    retry_failed: bool = False,
    progress: Callable[[dict], None] | None = None,
    max_cases: int | None = None,
) -> RunSummary:
    """Run the cases of ``spec`` that ``out`` does not hold yet, and write its tables.

    Parameters
    ----------
    spec : DatabaseSpec
        The sweep (:func:`~gearvib.database.load_spec`).
    out : path
        The database folder (created; an existing one must hold the same spec).
    workers : int, optional
        Processes (default all cores); with ``dask``, the LocalCluster's workers.
    scheduler : str, optional
        A Dask scheduler's address (``tcp://host:8786``): the cases run as its tasks.
    dask : bool
        Run on a Dask LocalCluster of ``workers`` processes (implied by ``scheduler``).
    retry_failed : bool
        Run the failed cases again (by default a failed case stays committed with its error).
    progress : callable, optional
        Called with each finished case's record.
    max_cases : int, optional
        Stop after this many cases have run (for trials).

    Returns
    -------
    RunSummary
    """
    import gc

    if workers is None:
        workers = os.cpu_count() or 1
    workers = check_integer("workers", workers, 1, 4096)
    manifest = create_store(out, spec)
    out = str(Path(out))
    done = committed(out)
    skip = {i for i, s in done.items() if s == "ok" or not retry_failed}
    todo = [c.index for c in spec.cases() if c.index not in skip]
    if max_cases is not None:
        todo = todo[: check_integer("max_cases", max_cases, 0, 10**9)]
    spec_json = spec.to_json()
    summary = RunSummary(cases=manifest["cases"], done=len(skip), ran=0, failed=0, simulated_s=0.0)
    t0 = time.perf_counter()

    def finished(record: dict) -> None:
        i = record["labels"]["case"]
        if not record_path(out, i).exists():
            raise ParameterError(
                "--out",
                out,
                f"a folder the workers write to: case {i} ran, but its record is not there "
                "(a cluster's workers must share the folder)",
            )
        summary["ran"] += 1
        if record["status"] != "ok":
            summary["failed"] += 1
        else:
            summary["simulated_s"] += spec.duration
        if progress is not None:
            progress(record)

    # the records of the failed cases being retried, as found: a task that dies must not take
    # one of them for the case's new commit
    stale = {}
    for i in (i for i in todo if i in done):
        st = record_path(out, i).stat()
        stale[i] = (st.st_ino, st.st_mtime_ns)
    if todo and (scheduler or dask):
        client, cluster = _dask_client(scheduler, workers)
        try:
            _run_dask(client, spec_json, todo, out, finished, workers, stale)
        finally:
            client.close()
            if cluster is not None:
                cluster.close()
    elif todo and workers == 1:
        from ..dynamics.simulation import warmup

        warmup()
        with _one_thread():
            _LIMITED["on"], was = True, _LIMITED["on"]
            try:
                for i in todo:
                    finished(run_case(spec_json, i, out))
            finally:
                _LIMITED["on"] = was
    elif todo:
        from ..dynamics.simulation import warmup

        warmup()  # compiled once here; forked workers inherit the loaded kernels
        _spec(spec_json), _pair(spec_json)  # and the parsed spec and pair
        _prepare(spec_json, todo)  # and what every case needs first
        # the driver's objects out of the collector's sight: forked workers neither scan nor
        # copy them (gc.freeze, CPython's advice for fork), at no cost here (a collection
        # took 70 ms)
        gc.freeze()
        try:
            _run_local(spec_json, todo, out, finished, min(workers, len(todo)), stale)
        finally:
            gc.unfreeze()
    from .store import collect

    collect(out)
    if summary["ran"] != len(todo):  # every case is reported once: a bug if not
        raise RuntimeError(
            f"{len(todo) - summary['ran']} of the {len(todo)} cases to run were neither run nor "
            "recorded; run the same command again to run them"
        )
    summary["wall_time"] = time.perf_counter() - t0
    summary["rate"] = summary["simulated_s"] / summary["wall_time"] if summary["ran"] else 0.0
    return summary


def _lost(spec_json: str, index: int, out: str, why: str) -> dict:
    """Commit case ``index`` as failed from the driver (its process died, or its task)."""
    case = _spec(spec_json).cases()[index]
    record = {"labels": case.labels, "status": "failed", "error": why, "indicators": {},
              "wall_time": math.nan, "cpu_time": math.nan, "pid": 0}  # fmt: skip
    write_case(out, index, None, record)
    return record


#: How long a pool task should last [s]: a task runs consecutive cases, as many as take about
#: this long by the cases finished so far (the driver then handles a task, not a case, per
#: ~0.1 s, and its own work competes less with the workers on the cores), at most
#: :data:`MAX_CASES_PER_TASK`; the first tasks run one case each.
TASK_SECONDS = 0.1
MAX_CASES_PER_TASK = 16


def run_cases(spec_json: str, indices: list[int], out: str) -> list[dict]:
    """Run and commit the cases ``indices`` one after the other (a pool's task); each is
    committed as it finishes, so a task that is stopped loses only the case it was running.

    Parameters
    ----------
    spec_json : str
        The spec (:meth:`DatabaseSpec.to_json`).
    indices : list of int
        The cases, in the order they run.
    out : str
        The database folder.

    Returns
    -------
    list of dict
        Their records (:func:`run_case`).
    """
    return [run_case(spec_json, i, out) for i in indices]


class _Pace:
    """The wall times of the last 32 cases that ran (not those that failed before running),
    and from them the size of the next task."""

    def __init__(self) -> None:
        from collections import deque

        self.took: deque[float] = deque(maxlen=32)

    def note(self, record: dict) -> None:
        if record["status"] == "ok":
            self.took.append(record["wall_time"])

    def task_size(self, queued: int, workers: int) -> int:
        """Cases in the next task: as many as take :data:`TASK_SECONDS` at the cases' mean
        wall time (one while none has run), at most :data:`MAX_CASES_PER_TASK`, and fewer as
        the ``queued`` cases drain, so that the ``workers`` end together."""
        if not self.took:
            return 1
        per = TASK_SECONDS / max(statistics.fmean(self.took), 1e-6)
        return max(1, int(min(MAX_CASES_PER_TASK, per, queued / (2 * workers))))


def _read_record(out: str, index: int, stale: dict) -> dict | None:
    """Case ``index``'s record committed during this run, or None when it has none (a record
    that was there before the run, a failed case's being retried, is ``stale``: its file's
    inode and time as the run found them; a commit renames a new file into place)."""
    path = record_path(out, index)
    try:
        st = path.stat()
        if stale.get(index) == (st.st_ino, st.st_mtime_ns):
            return None
        return json.loads(path.read_text())
    except (OSError, ValueError):
        return None


def _take_back(task: list[int], out: str, stale: dict, finished) -> list[int]:
    """The cases of a task that died: those it committed are reported (``finished``); returns
    the others, in order. A task runs its cases in order, so the first returned is the one it
    died in (or, for a task whose process another case killed, where it stood) and the rest
    had not started."""
    rest = []
    for i in task:
        record = _read_record(out, i, stale)
        if record is not None:
            record.pop("traceback", None)
            finished(record)
        else:
            rest.append(i)
    return rest


def _run_local(spec_json, todo, out, finished, workers, stale=None) -> None:
    """The cases on a pool of processes, a bounded window of tasks (each a few consecutive
    cases, :data:`TASK_SECONDS`) submitted at a time (the driver's memory stays flat). A case
    whose process dies (out of memory, a crash) breaks the pool: the cases its tasks held that
    were committed are taken from the folder; the first of each task's others (where its process
    may have died) becomes a suspect, run again alone on a new pool, and the rest run again as
    before; a suspect that breaks the pool alone is committed as failed. ``stale``: the records
    of ``todo`` cases that were there before the run (index -> inode and time)."""
    from collections import deque
    from concurrent.futures import FIRST_COMPLETED, wait
    from concurrent.futures.process import BrokenProcessPool

    stale = stale or {}
    queue = deque(todo)
    suspects: set[int] = set()
    pace = _Pace()
    while queue:
        pool = _pool(workers)
        running: dict = {}  # future -> its cases, in the order submitted
        try:
            while queue or running:
                alone = any(i in suspects for task in running.values() for i in task)
                per = pace.task_size(len(queue), workers)
                while queue and not alone and len(running) < 2 * workers:
                    if queue[0] in suspects:
                        if running:
                            break  # a suspect runs alone, once the others are done
                        alone = True
                        task = [queue.popleft()]
                    else:
                        task = []
                        while queue and len(task) < per and queue[0] not in suspects:
                            task.append(queue.popleft())
                    try:
                        future = pool.submit(run_cases, spec_json, task, out)
                    except BrokenProcessPool:
                        queue.extendleft(reversed(task))  # not submitted: run it on the next pool
                        raise
                    running[future] = task
                done, _ = wait(running, return_when=FIRST_COMPLETED)
                for f in done:
                    records = f.result()  # a dead worker raises here, the cases still held
                    running.pop(f)
                    for record in records:
                        pace.note(record)
                        finished(record)
        except BrokenProcessPool:
            pool.shutdown(wait=False, cancel_futures=True)
            first, rest = [], []
            for task in running.values():
                left = _take_back(task, out, stale, finished)
                first += left[:1]
                rest += left[1:]
            if len(running) == 1 and first and first[0] in suspects and not rest:
                finished(_lost(spec_json, first[0], out, "WorkerDied: its process ended (out "
                                                         "of memory, or a crash)"))  # fmt: skip
            else:
                suspects.update(first)
                queue.extendleft(reversed(sorted(first + rest)))
            continue
        except BaseException:
            # stopped (Ctrl-C) or failed: the queued cases are dropped, the window's tasks
            # (all of them already handed to the workers) finish, or stop with the same Ctrl-C;
            # the cases committed stay
            pool.shutdown(wait=True, cancel_futures=True)
            raise
        pool.shutdown(wait=True)


def _cluster_workers(client, fallback: int) -> int:
    """The worker threads the cluster has now (``fallback`` while it has none)."""
    try:
        return max(sum(client.nthreads().values()), 1)
    except Exception:  # pragma: no cover - a scheduler that does not answer
        return fallback


def _run_dask(client, spec_json, todo, out, finished, workers, stale=None) -> None:
    """The cases as tasks of a Dask cluster, each a few consecutive cases
    (:func:`run_cases`), two tasks per worker thread in flight (the cluster's threads, counted
    again each second as it grows or shrinks). A task whose worker died (after Dask's own
    retries: KilledWorker) keeps the cases it committed; the first of the others becomes a
    suspect, run again alone (no other task in flight: a worker that dies takes the tasks
    queued on it along), and the rest run again as before; a suspect that fails alone is
    committed as failed with the error."""
    from collections import deque

    from distributed import KilledWorker, as_completed

    stale = stale or {}
    queue = deque(todo)
    suspects: set[int] = set()
    pace = _Pace()
    held: dict = {}  # future key -> its cases
    threads = _cluster_workers(client, workers)
    counted = time.monotonic()
    seq = as_completed(loop=client.loop)

    def refill() -> None:
        while queue and len(held) < 2 * threads:
            if len(held) == 1 and next(iter(held.values()))[0] in suspects:
                return  # a suspect runs alone
            if queue[0] in suspects:
                if held:
                    return
                task = [queue.popleft()]
            else:
                task, per = [], pace.task_size(len(queue), threads)
                while queue and len(task) < per and queue[0] not in suspects:
                    task.append(queue.popleft())
            future = client.submit(run_cases, spec_json, task, out, pure=False)
            held[future.key] = task
            seq.add(future)

    refill()
    for f in seq:
        task = held.pop(f.key)
        try:
            records = f.result()
        except KilledWorker as exc:  # its worker died, after Dask's own retries; any other
            records = []  # error stops the run, as on the local pool
            rest = _take_back(task, out, stale, finished)
            if rest and len(task) == 1 and rest[0] in suspects:
                line = str(exc).splitlines()[0] if str(exc) else ""
                records.append(_lost(spec_json, rest[0], out, f"{type(exc).__name__}: {line}"))
            elif rest:
                suspects.add(rest[0])
                queue.extendleft(reversed(rest))
        for record in records:
            pace.note(record)
            finished(record)
        f.release()
        if time.monotonic() - counted > 1.0:  # a cluster that grows, or shrinks
            threads, counted = _cluster_workers(client, threads), time.monotonic()
        refill()
