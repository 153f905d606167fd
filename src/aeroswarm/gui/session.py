"""One run of the GUI: built from the set-up choices, simulated in a background thread.

:class:`RunSession` owns a :class:`~aeroswarm.scenarios.simulation.Simulation` and its run
folder. Its thread advances the simulation in chunks of ``CHUNK_S`` simulated seconds,
paced to real time times ``speed_factor`` (``None``: as fast as possible); the page's
controls never touch the simulation directly: they queue a change that the thread
applies between two chunks, so the page never blocks and the simulation never sees a
half-made change. :meth:`snapshot` copies what the view draws under the same lock.
Nothing here needs a browser, so the callbacks are tested directly.
"""

from __future__ import annotations

import math
import queue
import threading
import time as wall_clock
from collections.abc import Callable
from dataclasses import dataclass, field, fields
from pathlib import Path
from typing import Any

import numpy as np

from aeroswarm.control.autopilots import autopilot_names
from aeroswarm.errors import ConfigError
from aeroswarm.io.recorder import Recording
from aeroswarm.scenarios.loading import load_scenario
from aeroswarm.scenarios.run_folder import (
    PlannedRun,
    RunResult,
    close_run_folder,
    new_run_folder,
    open_run_folder,
)
from aeroswarm.scenarios.schema import ScenarioConfig
from aeroswarm.vehicles import VEHICLES
from aeroswarm.world.wind import wind_from_direction

CHUNK_S = 1.0 / 60.0  # simulated seconds per step of the run thread
GUI_SCENARIOS = (
    "flocking",
    "flocking-city",
    "controller",
    "path-follower",
    "path-manager",
    "path-planner",
)
# The set-up's numbers in the GUI: (least, most, unit), within the schema's limits.
GUI_LIMITS: dict[str, tuple[float, float, str]] = {
    "drones": (1, 1_000_000, ""),  # the schema allows 10⁷; a browser cannot draw more
    "duration": (0.1, 3600, " s"),  # an hour of simulated time (the schema allows 10⁷ s)
    "wind_speed": (0, 50, " m/s"),  # a storm (the schema has no upper bound)
    "seed": (0, 2**31 - 1, ""),
}
WHOLE_NUMBERS = ("drones", "seed")
# The scenarios a choice applies to (the page shows it only for them); others: all.
APPLIES_TO = {
    "path_type": ("path-manager",),
    "planner": ("path-planner",),
    "algorithm": ("flocking", "flocking-city"),
    "obstacles": ("flocking", "flocking-city"),
}


def applies(name: str, scenario: str) -> bool:
    """Whether the set-up choice ``name`` means anything for ``scenario``."""
    return scenario in APPLIES_TO.get(name, GUI_SCENARIOS)


def autopilot_choices() -> tuple[str, ...]:
    """Every registered autopilot of every vehicle kind, each once."""
    return tuple(dict.fromkeys(
        name for kind in VEHICLES.values() for model in kind.models.values()
        for name in autopilot_names(model)
    ))  # fmt: skip


@dataclass
class SetupChoices:
    """What is chosen before a run (the seed's GUI, figure 13); ``default`` keeps the
    scenario's own value. The defaults are those of ``aeroswarm run flocking``;
    :meth:`defaults` gives any scenario's."""

    scenario: str = "flocking"
    vehicle: str = "default"
    drones: int = 40
    autopilot: str = "default"
    fidelity: str = "default"
    path_type: str = "lines"
    planner: str = "rrt"
    algorithm: str = "olfati-saber"
    city: bool = False
    obstacles: bool = True
    duration: float = 60.0
    wind_speed: float = 0.0
    turbulence: str = "none"
    aero: str = "default"  # quadcopters' aero.* effects: default (the scenario's), none, all
    seed: int = 0

    @classmethod
    def defaults(cls, scenario: str = "flocking", vehicle: str = "default") -> SetupChoices:
        """The choices ``aeroswarm run SCENARIO [--set vehicle=VEHICLE]`` makes."""
        config = cls(scenario=scenario, vehicle=vehicle)._scenario_config({})
        obstacles = config.obstacles
        return cls(
            scenario=scenario,
            vehicle=vehicle,
            drones=config.drones,
            path_type=config.path_type,
            planner=config.planner,
            algorithm=config.algorithm,
            city=config.city is not None,
            obstacles=obstacles is not None
            and bool(obstacles.spheres or obstacles.cylinders or obstacles.walls),
            duration=config.duration,
            wind_speed=config.wind.speed,
            turbulence=config.wind.turbulence,
            seed=config.seed,
        )

    def check_limits(self) -> None:
        """Raise ConfigError naming the first number outside :data:`GUI_LIMITS`."""
        for name, (least, most, unit) in GUI_LIMITS.items():
            value, label = getattr(self, name), name.replace("_", " ")
            if not least <= value <= most:  # NaN too
                raise ConfigError(
                    f"{label}: must be between {least:,} and {most:,}{unit} in the GUI "
                    f"(got {value!r})"
                )
            if name in WHOLE_NUMBERS and not float(value).is_integer():
                raise ConfigError(f"{label}: must be a whole number (got {value!r})")

    def overrides(self) -> dict[str, Any]:
        """The configuration keys these choices set (where they differ from the
        scenario's own), for :func:`load_scenario`."""
        self.check_limits()
        base = SetupChoices.defaults(self.scenario, self.vehicle)
        keys: dict[str, Any] = {"video": False}
        for name in ("drones", "seed"):
            keys[name] = int(getattr(self, name))
        keys["duration"] = float(self.duration)
        if (self.wind_speed, self.turbulence) != (base.wind_speed, base.turbulence):
            keys["wind"] = {"speed": float(self.wind_speed), "turbulence": self.turbulence}
        for name in ("vehicle", "autopilot", "fidelity", "aero"):
            if getattr(self, name) != "default":
                keys[name] = getattr(self, name)
        for name in ("path_type", "planner", "algorithm"):
            if applies(name, self.scenario) and getattr(self, name) != getattr(base, name):
                keys[name] = getattr(self, name)
        if applies("obstacles", self.scenario) and not self.obstacles:
            keys["obstacles"] = "none"
        if self.city != base.city:
            keys["city"] = self.city
        return keys

    def config(self) -> ScenarioConfig:
        """The validated configuration (raises ConfigError naming the bad field)."""
        return self._scenario_config(self.overrides())

    def _scenario_config(self, overrides: dict[str, Any]) -> ScenarioConfig:
        if self.scenario not in GUI_SCENARIOS:
            raise ConfigError(
                f"scenario: must be one of {', '.join(GUI_SCENARIOS)} (got {self.scenario!r})"
            )
        if self.vehicle != "default":
            overrides = {"vehicle": self.vehicle, **overrides}
        return load_scenario(self.scenario, overrides=overrides)

    @classmethod
    def names(cls) -> list[str]:
        return [f.name for f in fields(cls)]


@dataclass
class History:
    """The last ``length`` samples of what the live plots show."""

    length: int = 1800  # 30 s of chunks
    time: list[float] = field(default_factory=list)
    series: dict[str, list[float]] = field(default_factory=dict)

    def add(self, time: float, values: dict[str, float]) -> None:
        self.time.append(time)
        for key, value in values.items():
            self.series.setdefault(key, []).append(value)
        if len(self.time) > self.length:
            del self.time[0]
            for column in self.series.values():
                del column[0]


class RunSession:
    """A validated run with its folder under ``out``, simulated in a thread."""

    def __init__(self, choices: SetupChoices, out: Path) -> None:
        from aeroswarm.scenarios.run_folder import plan_run

        self.choices = choices
        self.config = choices.config()
        folder = new_run_folder(out, f"gui-{choices.scenario}")
        self.planned: PlannedRun = plan_run(self.config, name=choices.scenario, out=folder)
        self.sim = self.planned.sim
        self.speed_factor: float | None = 1.0
        self.paused = False
        self.finished = False
        self.result: RunResult | None = None
        self.error: str | None = None
        self.history = History()
        self._lock = threading.Lock()
        self._changes: queue.SimpleQueue[Callable[[], None]] = queue.SimpleQueue()
        self._stop = threading.Event()
        self._wake = threading.Event()
        self._thread: threading.Thread | None = None
        self._latest: dict[str, Any] | None = None
        self.new_state = threading.Event()  # set after every chunk, for the view
        self.wind = self.sim.stage("wind").wind if self.sim.has_stage("wind") else None
        self.flock = self.sim.stage("flocking") if self.sim.has_stage("flocking") else None
        open_run_folder(self.planned)

    # -- the run thread ---------------------------------------------------------------

    def start(self) -> None:
        self._thread = threading.Thread(target=self._run, name="aeroswarm-gui-run", daemon=True)
        self._thread.start()

    def _run(self) -> None:
        try:
            sim, duration = self.sim, self.config.duration
            started_wall, started_sim = wall_clock.perf_counter(), sim.time
            while not self._stop.is_set() and sim.time < duration - 1e-9:
                if self.paused:
                    self._wake.wait(0.1)
                    self._wake.clear()
                    started_wall, started_sim = wall_clock.perf_counter(), sim.time
                    continue
                with self._lock:
                    self._apply_changes()
                    sim.run(min(CHUNK_S, duration - sim.time))
                    self._sample()
                    self._latest = self._copy_state()
                self.new_state.set()
                if sim.stop_requested:  # the scenario's goal is met
                    break
                factor = self.speed_factor
                if factor is not None:
                    ahead = (sim.time - started_sim) / factor
                    ahead -= wall_clock.perf_counter() - started_wall
                    if ahead > 0:
                        self._stop.wait(ahead)
                    elif ahead < -0.5:  # behind: do not try to catch up later
                        started_wall, started_sim = wall_clock.perf_counter(), sim.time
        except Exception as error:  # shown in the page; the GUI stays usable
            self.error = f"{type(error).__name__}: {error}"
        finally:
            with self._lock:
                self.finished = True
                self._close()

    def _apply_changes(self) -> None:
        while True:
            try:
                change = self._changes.get_nowait()
            except queue.Empty:
                return
            change()

    def _sample(self) -> None:
        """One row of the live plots: drone 0's velocity and command; the flock's measures."""
        group = self.sim.group
        values = {
            "speed": float(np.linalg.norm(group.velocity_ned[0])),
            "altitude": float(-group.position_ned[0, 2]),
        }
        command = getattr(group.command, "velocity_ned", None)
        if command is not None and group.mode.name == "velocity":
            values["speed_cmd"] = float(np.linalg.norm(command[0]))
        probe = self.sim.stage("metrics") if self.sim.has_stage("metrics") else None
        if probe is not None and probe.rows:
            row = probe.rows[-1]
            values.update(order=row["order"], union=row["union"],
                          distance_min=row["distance_min"])  # fmt: skip
        self.history.add(self.sim.time, values)

    def _close(self) -> None:
        if self.result is None:
            interrupted = self.sim.time < self.config.duration - 1e-9
            self.result = close_run_folder(self.planned, interrupted=interrupted)

    # -- controls (any thread) --------------------------------------------------------

    def pause(self) -> None:
        self.paused = True

    def resume(self) -> None:
        self.paused = False
        self._wake.set()

    def stop(self, timeout: float = 30.0) -> RunResult | None:
        """End the run (the folder keeps what was simulated) and wait for the thread."""
        self._stop.set()
        self._wake.set()
        if self._thread is not None:
            self._thread.join(timeout)
        else:
            with self._lock:
                self.sim.run(0.0)  # records the start, so that the folder has one sample
                self._close()
        return self.result

    def wait(self, timeout: float | None = None) -> bool:
        """Wait for the run to end; True when it has."""
        if self._thread is not None:
            self._thread.join(timeout)
        return self.finished

    def set_speed_factor(self, factor: float | None) -> None:
        if factor is not None and not (math.isfinite(factor) and factor > 0):
            raise ConfigError(f"speed factor: must be > 0 or None (got {factor!r})")
        self.speed_factor = factor

    def set_wind_level(self, percent: float) -> None:
        self._need_wind("wind level")
        self._changes.put(lambda: setattr(self.wind, "level_pct", percent))

    def set_gust_level(self, percent: float) -> None:
        self._need_wind("gust level")
        self._changes.put(lambda: setattr(self.wind, "gust_level_pct", percent))

    def set_wind_direction(self, degrees: float) -> None:
        """Where the steady wind blows from [deg, clockwise from north]."""
        self._need_wind("wind direction")
        speed = self.config.wind.speed
        self._changes.put(
            lambda: setattr(
                self.wind, "reference_velocity_ned", wind_from_direction(speed, degrees)
            )
        )

    def steer(self, heading_deg: float | None = None, speed: float | None = None) -> None:
        """The flock's migration heading [deg from north] and speed [m/s]."""
        self._need_flock("heading and speed")
        self._changes.put(lambda: self.flock.steer(heading_deg=heading_deg, speed=speed))

    def set_spacing(self, distance: float) -> None:
        self._need_flock("inter-agent distance")
        if not hasattr(type(self.flock.rule), "spacing"):
            raise ConfigError(f"spacing: the {self.config.algorithm} rule has no spacing")
        self._changes.put(lambda: setattr(self.flock, "spacing", distance))

    def _need_wind(self, what: str) -> None:
        if self.wind is None:
            raise ConfigError(
                f"{what}: this run has no wind; set a wind speed or turbulence before Start"
            )

    def _need_flock(self, what: str) -> None:
        if self.flock is None:
            raise ConfigError(f"{what}: only flocking runs have a migration to steer")

    # -- what the view draws ----------------------------------------------------------

    def snapshot(self) -> dict[str, Any]:
        """Copies of every group's positions, attitudes and status, and the time, as of
        the last chunk (the view never waits for the simulation)."""
        latest = self._latest
        if latest is None:
            with self._lock:
                latest = self._latest = self._copy_state()
        return latest

    def _copy_state(self) -> dict[str, Any]:
        """What the view draws, copied (called with the lock held)."""
        groups = {}
        for name, group in self.sim.groups.items():
            quaternion = getattr(group.state, "quaternion", None)
            groups[name] = {
                "shape": group.shape,
                "position_ned": group.position_ned.copy(),
                "quaternion": None if quaternion is None else quaternion.copy(),
                "velocity_ned": group.velocity_ned.copy(),
                "status": group.status.code.copy(),
            }
        return {
            "time": self.sim.time,
            "groups": groups,
            "counts": self.sim.status_counts(),
            "real_time_factor": self.sim.real_time_factor,
        }

    def recording(self) -> Recording:
        """What has been recorded so far (read back from the run folder once it is closed)."""
        with self._lock:
            if self.result is not None:
                return Recording.load(self.planned.folder / "recording.h5")
            return self.sim.recording

    def scene_geometry(self) -> dict[str, np.ndarray]:
        """Buildings, obstacles, paths and planner trees of the scenario (``sim.static``)."""
        return dict(self.sim.static)
