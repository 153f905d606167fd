"""A run folder: what ``aeroswarm run`` writes.

::

    runs/<scenario>-<YYYYmmdd-HHMMSS>/
        config.yaml      the resolved configuration (re-run it to reproduce the run)
        recording.h5     the recording, flushed block by block while the run goes
        summary.json     counts, timing and the scenario's measures (e.g. tracking)
        metrics.csv      flocking: the swarm's measures over time
        plots/*.png      the scenario's plots

The simulation is built (and so the input validated) before the folder is created:
bad input leaves nothing behind, nor does a recording that would not fit on the disk.
An interrupted run keeps its folder, with what it simulated and ``"interrupted": true``
in the summary, and no plots.
"""

from __future__ import annotations

import json
import math
import shutil
import threading
from collections.abc import Callable
from dataclasses import dataclass
from datetime import datetime
from pathlib import Path
from typing import Any

from aeroswarm.errors import ConfigError
from aeroswarm.io.recorder import Recording, recording_bytes, recording_notice
from aeroswarm.scenarios.environment import environment_summary
from aeroswarm.scenarios.loading import dump_yaml
from aeroswarm.scenarios.schema import ScenarioConfig
from aeroswarm.scenarios.simulation import Simulation, recorder
from aeroswarm.scenarios.types import scenario_builder
from aeroswarm.version import __version__

MAX_EVENTS_IN_SUMMARY = 100
LARGE_RECORDING_BYTES = 1 << 30  # the CLI warns above this


@dataclass
class RunResult:
    folder: Path
    summary: dict[str, Any]
    plots: list[Path]


def new_run_folder(base: Path, name: str) -> Path:
    """A fresh ``base/<name>-<timestamp>`` folder (suffixed if that exists)."""
    stamp = datetime.now().strftime("%Y%m%d-%H%M%S")
    folder = base / f"{name}-{stamp}"
    suffix = 2
    while folder.exists():
        folder = base / f"{name}-{stamp}-{suffix}"
        suffix += 1
    return folder


def prepare_folder(out: Path | None, name: str) -> Path:
    if out is None:
        return new_run_folder(Path("runs"), name)
    if out.exists() and (not out.is_dir() or any(out.iterdir())):
        raise ConfigError(f"--out {out}: already exists and is not an empty folder; choose another")
    return out


def create_folder(folder: Path) -> None:
    """Create ``folder`` and its parents, or raise a ConfigError naming ``--out`` (a path
    under ``/proc``, ``/sys`` or a regular file, a read-only disk)."""
    try:
        folder.mkdir(parents=True, exist_ok=True)
    except OSError as error:
        raise ConfigError(f"--out {folder}: cannot create this folder ({error.strerror})") from None


def _clean(value: Any) -> Any:
    """JSON-safe copy: NaN and infinity become null."""
    if isinstance(value, float) and not math.isfinite(value):
        return None
    if isinstance(value, dict):
        return {key: _clean(item) for key, item in value.items()}
    if isinstance(value, list | tuple):
        return [_clean(item) for item in value]
    return value


def summary(
    sim: Simulation, recording: Recording, *, name: str, interrupted: bool
) -> dict[str, Any]:
    """The common part of ``summary.json`` plus the scenario's own measures."""
    config = sim.config
    counts = sim.status_counts()
    result: dict[str, Any] = {
        "scenario": name,
        "scenario_type": config.scenario,
        "aeroswarm_version": __version__,
        "seed": config.seed,
        "drones": sim.drones,
        "groups": {
            group_name: {
                "kind": group.kind,
                "drones": group.n,
                "autopilot": group.autopilot,
                "integrator": group.integrator,
            }
            for group_name, group in sim.groups.items()
        },
        "sim_time_s": sim.time,
        "wall_time_s": sim.wall_time_s,
        "real_time_factor": sim.real_time_factor,
        "compile_s": sim.compile_s,
        "interrupted": interrupted,
        **counts,
        "events_total": len(sim.events),
        "events": [event.to_dict() for event in sim.events[:MAX_EVENTS_IN_SUMMARY]],
        "recording": {"samples": int(recording.time.size), "rate_hz": config.rates.record_hz},
    }
    result.update(environment_summary(sim))
    if recording.time.size:
        result.update(scenario_builder(config.scenario).summarize(sim, config, recording))
    return _clean(result)


@dataclass
class PlannedRun:
    """A validated, built simulation and the folder it will write (not created yet)."""

    config: ScenarioConfig
    name: str
    sim: Simulation
    folder: Path
    recording_bytes: int = 0  # the recording's estimated size
    recording_notice: str | None = None  # the line to print when not every drone is recorded


def plan_run(config: ScenarioConfig, *, name: str, out: Path | None = None) -> PlannedRun:
    """Build the simulation, choose the folder and estimate the recording's size; raises
    ConfigError, creates nothing."""
    sim = Simulation.from_config(config, record=False)
    folder = prepare_folder(out, name)
    recording = config.recording
    size = recording_bytes(
        sim, config.rates.record_hz, config.duration, recording.drones, recording.dtype
    )
    notice = recording_notice(sim.groups, recording.drones)
    return PlannedRun(config, name, sim, folder, size, notice)


def claim_folder(planned: PlannedRun) -> None:
    """Create the run's folder, or refuse (ConfigError, nothing left behind) one that
    cannot be created or a recording larger than the free space of its disk."""
    folder, created = planned.folder, not planned.folder.exists()
    create_folder(folder)
    free = shutil.disk_usage(folder).free
    if planned.recording_bytes > free:
        if created:
            folder.rmdir()
        raise ConfigError(
            f"duration: the recording would take {planned.recording_bytes / 1e9:.3g} GB, more "
            f"than the {free / 1e9:.3g} GB free in {folder}; shorten duration or "
            "lower rates.record_hz or recording.drones"
        )


def run_to_folder(
    config: ScenarioConfig | PlannedRun,
    *,
    name: str = "",
    out: Path | None = None,
    progress: Callable[[Simulation], None] | None = None,
    stop: threading.Event | None = None,
) -> RunResult:
    """Run a scenario (or a planned run) and write its run folder.

    Setting ``stop`` (the CLI does on Ctrl-C or SIGTERM) ends the run after the current
    tick; the folder then holds what was simulated, with ``"interrupted": true``.
    """
    planned = config if isinstance(config, PlannedRun) else plan_run(config, name=name, out=out)
    open_run_folder(planned)
    interrupted = False
    try:
        planned.sim.run(progress=progress, stop=stop)
    except KeyboardInterrupt:  # Ctrl-C in a Python session
        interrupted = True
    finally:
        planned.sim.close()
    return close_run_folder(planned, interrupted=interrupted)


def open_run_folder(planned: PlannedRun) -> None:
    """Create the folder (:func:`claim_folder`), write ``config.yaml`` and record into
    ``recording.h5`` from now on."""
    config, sim, folder = planned.config, planned.sim, planned.folder
    claim_folder(planned)
    (folder / "config.yaml").write_text(dump_yaml(config))
    sim.attach_recorder(recorder(sim, config, folder / "recording.h5"))


def close_run_folder(planned: PlannedRun, *, interrupted: bool = False) -> RunResult:
    """Close the recording and write ``summary.json``, the scenario's files and plots."""
    config, name, sim, folder = planned.config, planned.name, planned.sim, planned.folder
    sim.close()
    interrupted = interrupted or sim.interrupted
    recording = Recording.load(folder / "recording.h5")
    result = summary(sim, recording, name=name, interrupted=interrupted)
    (folder / "summary.json").write_text(json.dumps(result, indent=2) + "\n")
    builder = scenario_builder(config.scenario)
    if hasattr(builder, "files"):
        builder.files(sim, config, recording, folder)
    plots: list[Path] = []
    if config.plots and recording.time.size > 1 and not interrupted:
        plots = builder.plot(recording, config, folder / "plots")
    return RunResult(folder, result, plots)
