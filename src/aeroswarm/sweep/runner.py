"""Running a sweep: each run headless in a worker, results streamed into a journal.

Backends: ``local``, worker processes, one per core (forked after the parent has loaded
the compiled kernels, so they start at once; one that dies is an error row and is
replaced; they die with the parent, even a ``kill -9``'d one), and ``ray``, one Ray task
per run on a local or remote cluster (``address="auto"`` or ``"ray://host:10001"``).

The folder of a sweep::

    DIR/sweep.yaml        the spec (a later run into DIR must ask for the same sweep)
    DIR/runs.jsonl        one line per finished run, appended and flushed as it finishes
    DIR/results.csv       one row per run, in run order: parameters, seed, metrics,
    DIR/results.parquet   wall time, status (ok | diverged | error) and error
    DIR/plots/<parameter>.png   each metric against each swept parameter (mean ± sd)
    DIR/runs/<run_id>/    every run's own folder (with ``keep_runs``)

Re-running the same sweep into DIR resumes: finished runs are skipped. Setting ``stop``
(Ctrl-C or SIGTERM in the CLI) ends the runs in flight at once (their workers are killed;
a resume runs them again) and starts no new one; the tables are rewritten from the
journal, so they are consistent whenever the sweep ends.
"""

from __future__ import annotations

import contextlib
import ctypes
import json
import math
import multiprocessing
import os
import signal
import sys
import threading
import time
from collections.abc import Callable
from multiprocessing.connection import Connection, wait
from pathlib import Path
from typing import Any

import yaml

from aeroswarm.errors import ConfigError
from aeroswarm.sweep.spec import RunSpec, SweepSpec
from aeroswarm.sweep.table import read_journal, repair_journal, write_tables

TIMING_COLUMNS = ("wall_time_s", "real_time_factor")  # differ between machines and backends


def _nested(key: str, value: Any) -> dict[str, Any]:
    node: Any = value
    for part in reversed(key.split(".")):
        node = {part: node}
    return node


def _overrides(run: RunSpec) -> dict[str, Any]:
    from aeroswarm.config.base import merge

    overrides: dict[str, Any] = {"seed": run.seed}
    for key, value in run.parameters.items():
        overrides = merge(overrides, _nested(key, value))
    return overrides


def flatten(summary: dict[str, Any], prefix: str = "") -> dict[str, Any]:
    """Scalar leaves of a summary as ``a.b.c`` columns (lists and texts left out)."""
    row: dict[str, Any] = {}
    for key, value in summary.items():
        name = f"{prefix}{key}"
        if isinstance(value, dict):
            row.update(flatten(value, f"{name}."))
        elif isinstance(value, bool | int | float) or value is None:
            row[name] = value
    return row


SKIPPED_SUMMARY_KEYS = ("scenario", "scenario_type", "aeroswarm_version", "seed", "events")


def _first_columns(run: RunSpec) -> dict[str, Any]:
    return {"run_id": run.run_id, "index": run.index, **run.parameters, "seed": run.seed}


def _died_row(run: RunSpec, cause: str, wall_time_s: float) -> dict[str, Any]:
    """The row of a run whose worker died under it (the OOM killer, a ``kill -9``)."""
    return {**_first_columns(run), "status": "error", "error": f"worker died: {cause}",
            "wall_time_s": wall_time_s}  # fmt: skip


def run_one(spec: SweepSpec, run: RunSpec, folder: str | None) -> dict[str, Any]:
    """One run, headless: its row of the results table (never raises)."""
    from aeroswarm.scenarios.loading import load_scenario
    from aeroswarm.scenarios.run_folder import run_to_folder, summary
    from aeroswarm.scenarios.simulation import Simulation

    started = time.perf_counter()
    row = _first_columns(run)
    try:
        config = load_scenario(spec.scenario, sets=spec.sets, overrides=_overrides(run))
        if folder is not None:
            result = run_to_folder(config, name=run.run_id, out=Path(folder) / run.run_id)
            metrics = result.summary
        else:
            sim = Simulation.from_config(config.model_copy(update={"plots": False}))
            sim.run()
            metrics = summary(sim, sim.recording, name=spec.scenario, interrupted=False)
        diverged = [e for e in metrics.get("events", []) if e["status"] == "diverged"]
        for key in SKIPPED_SUMMARY_KEYS:
            metrics.pop(key, None)
        for column, value in flatten(metrics).items():
            row.setdefault(column, value)
        if metrics.get("diverged"):
            row["status"] = "diverged"
            row["error"] = _event_text(diverged[0]) if diverged else "a drone diverged"
        else:
            row["status"], row["error"] = "ok", ""
    except ConfigError as error:
        row["status"], row["error"] = "error", str(error)
    except Exception as error:  # a failing run is data, not a crash
        row["status"], row["error"] = "error", f"{type(error).__name__}: {error}"
    row["wall_time_s"] = time.perf_counter() - started
    return row


def _event_text(event: dict[str, Any]) -> str:
    return f"{event['group']}[{event['drone']}] at t={event['time']:.3f} s: {event['cause']}"


_THREAD_LIMITS: list[Any] = []  # keeps the worker's BLAS limit in force


def _limit_threads(threads: int) -> None:
    """At most ``threads`` threads for Numba and BLAS in this worker: W workers on C cores
    get C // W each. BLAS pools left at one thread per core make the workers' idle BLAS
    threads spin against each other's runs (measured: 4× slower on 2 cores)."""
    import numba
    from threadpoolctl import threadpool_limits

    numba.set_num_threads(max(1, min(threads, numba.config.NUMBA_NUM_THREADS)))
    if not _THREAD_LIMITS:
        _THREAD_LIMITS.append(threadpool_limits(limits=max(1, threads)))


PR_SET_PDEATHSIG = 1  # prctl(2): the signal a process gets when its parent dies


def _exit_with(parent: int) -> None:
    """End this worker when the sweep's process ``parent`` dies, even by ``kill -9``: on
    Linux the kernel sends it SIGKILL; elsewhere a thread polls (a Numba kernel holding
    the interpreter delays it to the end of the current run)."""
    if sys.platform.startswith("linux"):
        ctypes.CDLL(None, use_errno=True).prctl(PR_SET_PDEATHSIG, signal.SIGKILL)
    else:

        def watch() -> None:
            while os.getppid() == parent:
                time.sleep(0.5)
            os._exit(1)

        threading.Thread(target=watch, daemon=True).start()
    if os.getppid() != parent:  # it died before the line above took effect
        os._exit(1)


def _start_worker(parent: int, threads: int) -> None:
    """Ctrl-C is the parent's to handle; SIGTERM ends the worker (the parent's handler,
    inherited by the fork, would only set an event nobody reads here)."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_DFL)
    _exit_with(parent)
    _limit_threads(threads)


def _run_one_on_ray(spec: SweepSpec, run: RunSpec, folder: str | None) -> dict[str, Any]:
    _limit_threads(1)  # a Ray task holds one CPU
    return run_one(spec, run, folder)


def _warm_up(spec: SweepSpec) -> None:
    """Load the compiled kernels in the parent before forking the workers."""
    from aeroswarm.scenarios.loading import load_scenario
    from aeroswarm.scenarios.simulation import Simulation

    try:
        config = load_scenario(spec.scenario, sets=spec.sets)
        Simulation.from_config(config, record=False).run(min(0.1, config.duration))
    except (ConfigError, ValueError):
        pass  # the runs will report it


def _check_spec(spec: SweepSpec, folder: Path) -> None:
    """A folder holds one sweep: ``--out`` must be new, empty or an earlier run of the same
    sweep (which then resumes); anything else is refused before any run starts."""
    from aeroswarm.scenarios.run_folder import create_folder

    path = folder / "sweep.yaml"
    if folder.is_dir() and path.is_file():
        if yaml.safe_load(path.read_text()) != spec.model_dump(mode="json"):
            raise ConfigError(f"--out {folder}: holds a different sweep (see its sweep.yaml)")
        return
    if folder.exists() and not folder.is_dir():
        raise ConfigError(f"--out {folder}: is a file, not a folder; choose a new or empty one")
    if folder.is_dir() and any(folder.iterdir()):
        raise ConfigError(
            f"--out {folder}: is not empty and holds no sweep (no sweep.yaml); "
            "choose a new or empty folder"
        )
    create_folder(folder)
    path.write_text(yaml.safe_dump(spec.model_dump(mode="json"), sort_keys=False))


def _validate(spec: SweepSpec, runs: list[RunSpec]) -> None:
    """Reject a sweep whose every run is invalid for the same reason (a typo in a key)."""
    from aeroswarm.scenarios.loading import load_scenario

    errors = set()
    for run in runs:
        try:
            load_scenario(spec.scenario, sets=spec.sets, overrides=_overrides(run))
            return
        except ConfigError as error:
            errors.add(str(error))
    if len(errors) == 1:
        raise ConfigError(errors.pop())


def prepare_sweep(spec: SweepSpec, out: str | Path, *, backend: str = "local") -> list[RunSpec]:
    """Check the sweep and its folder, and create the folder (``sweep.yaml``); returns the
    runs. Raises ConfigError on bad input, before any run starts."""
    if backend not in ("local", "ray"):
        raise ConfigError(f"--backend: must be local or ray (got {backend!r})")
    runs = spec.runs()
    if not runs:
        raise ConfigError("grid: the sweep has no runs (give --grid values or --samples)")
    _distinct(spec, runs)
    _validate(spec, runs)
    _check_spec(spec, Path(out))
    return runs


def _distinct(spec: SweepSpec, runs: list[RunSpec]) -> None:
    """Refuse a sweep that would run one point twice under one run id: a key both in the
    grid and sampled, or integer draws that repeat (grid values are distinct already)."""
    both = [key for key in spec.sample if key in spec.grid]
    if both:
        raise ConfigError(f"--sample {both[0]}: also a --grid key; sweep a key one way")
    seen: set[str] = set()
    for run in runs:
        if run.run_id in seen:
            point = ", ".join(f"{key}={value}" for key, value in run.parameters.items())
            raise ConfigError(
                f"--samples {spec.samples}: two draws give the same point ({point}); "
                "ask for fewer samples or a wider --sample range"
            )
        seen.add(run.run_id)


def run_sweep(
    spec: SweepSpec,
    out: str | Path,
    *,
    backend: str = "local",
    workers: int | None = None,
    address: str | None = None,
    progress: Callable[[dict[str, Any], int, int], None] | None = None,
    stop: threading.Event | None = None,
) -> list[dict[str, Any]]:
    """Run every missing run of ``spec`` into ``out``; returns the rows in run order."""
    folder = Path(out)
    runs = prepare_sweep(spec, folder, backend=backend)
    journal = folder / "runs.jsonl"
    repair_journal(journal)
    done = {row["run_id"] for row in read_journal(journal)}
    pending = [run for run in runs if run.run_id not in done]
    run_folder = str(folder / "runs") if spec.keep_runs else None
    workers = workers or os.cpu_count() or 1
    finished = len(runs) - len(pending)
    last_tables = time.monotonic()

    def record(row: dict[str, Any]) -> None:
        nonlocal finished, last_tables
        with journal.open("a") as file:
            file.write(json.dumps(row, default=_json_default) + "\n")
            file.flush()
            os.fsync(file.fileno())
        finished += 1
        if progress is not None:
            progress(row, finished, len(runs))
        if time.monotonic() - last_tables > 5.0:
            write_tables(folder, spec, runs)
            last_tables = time.monotonic()

    try:
        if pending:
            executor = _run_ray if backend == "ray" else _run_local
            executor(spec, pending, run_folder, workers, address, record, stop)
    finally:
        rows = write_tables(folder, spec, runs)
    return rows


def _json_default(value: Any) -> Any:
    if isinstance(value, float) and not math.isfinite(value):
        return None
    if hasattr(value, "item"):
        return value.item()
    return str(value)


def _worker(connection: Connection, parent: int, threads: int) -> None:
    """A worker process: runs what the parent sends, one at a time, until it sends None."""
    _start_worker(parent, threads)
    while (task := connection.recv()) is not None:
        connection.send(run_one(*task))


class _Worker:
    """A worker process, its pipe and the run it is busy with (None when idle)."""

    def __init__(self, context: Any, threads: int) -> None:
        self.connection, child = context.Pipe()
        self.process = context.Process(
            target=_worker, args=(child, os.getpid(), threads), daemon=True
        )
        self.process.start()
        child.close()
        self.run: RunSpec | None = None
        self.started = 0.0

    def give(self, task: tuple[SweepSpec, RunSpec, str | None]) -> None:
        self.run, self.started = task[1], time.perf_counter()
        with contextlib.suppress(OSError):  # it just died: finish() will say so
            self.connection.send(task)

    def finish(self) -> dict[str, Any]:
        """The row of the run this worker was busy with: its result, or, if the worker
        died, an error row saying how (``worker died: signal 9``)."""
        try:
            row = self.connection.recv()
        except (EOFError, OSError):  # it died before sending a row
            self.process.join()
            code = self.process.exitcode
            cause = f"signal {-code}" if code is not None and code < 0 else f"exit code {code}"
            row = _died_row(self.run, cause, time.perf_counter() - self.started)
        self.run = None
        return row


def _run_local(spec, pending, run_folder, workers, address, record, stop) -> None:
    """Each worker a process of its own: one that dies (the OOM killer) costs its run, an
    error row, and is replaced; the others go on."""
    _warm_up(spec)
    method = "fork" if "fork" in multiprocessing.get_all_start_methods() else "spawn"
    context = multiprocessing.get_context(method)
    threads = max(1, (os.cpu_count() or 1) // workers)
    queue = list(pending)
    pool = [_Worker(context, threads) for _ in range(min(workers, len(queue)))]
    try:
        while stop is None or not stop.is_set():
            for index, worker in enumerate(pool):
                if worker.run is None and queue:
                    if not worker.process.is_alive():  # it died: a fresh one
                        pool[index] = worker = _Worker(context, threads)
                    worker.give((spec, queue.pop(0), run_folder))
            busy = [worker for worker in pool if worker.run is not None]
            if not busy:
                break
            ready = wait([w.connection for w in busy] + [w.process.sentinel for w in busy], 0.5)
            for worker in busy:
                if worker.connection in ready or worker.process.sentinel in ready:
                    record(worker.finish())
    finally:
        for worker in pool:
            if worker.run is not None:  # interrupted: its run is left for a resume
                worker.process.kill()
            with contextlib.suppress(OSError):
                worker.connection.send(None)
        for worker in pool:
            worker.process.join(timeout=5)
            if worker.process.is_alive():
                worker.process.kill()


def _ray_died_cause(error: Exception) -> str:
    """Why Ray lost a run's worker, in a few words (its messages run to many lines)."""
    import ray.exceptions

    if isinstance(error, ray.exceptions.OutOfMemoryError):
        return "out of memory (killed by Ray's memory monitor)"
    if isinstance(error, ray.exceptions.WorkerCrashedError | ray.exceptions.NodeDiedError):
        return "the Ray worker process crashed or was killed"
    return f"{type(error).__name__} ({str(error).splitlines()[0][:120]})"


def _run_ray(spec, pending, run_folder, workers, address, record, stop) -> None:
    """One Ray task per run, not retried: a run whose worker dies (the OOM killer) is an
    error row, as with the local backend, and the sweep goes on."""
    try:
        import ray
    except ImportError:
        raise ConfigError(
            "--backend ray: Ray is not installed; pip install 'aeroswarm[ray]'"
        ) from None
    started_here = not ray.is_initialized()
    if started_here:
        if address:
            ray.init(address=address, log_to_driver=False)
        else:
            ray.init(num_cpus=workers, log_to_driver=False, include_dashboard=False)
    remote = ray.remote(max_retries=0)(_run_one_on_ray)
    started = time.perf_counter()
    references = {remote.remote(spec, run, run_folder): run for run in pending}
    try:
        while references:
            if stop is not None and stop.is_set():
                for reference in references:
                    ray.cancel(reference, force=True)
                break
            ready, _ = ray.wait(list(references), num_returns=1, timeout=0.5)
            for reference in ready:
                run = references.pop(reference)
                try:
                    record(ray.get(reference))
                except ray.exceptions.RayError as error:  # run_one itself never raises
                    record(_died_row(run, _ray_died_cause(error), time.perf_counter() - started))
    finally:
        if started_here:
            ray.shutdown()
