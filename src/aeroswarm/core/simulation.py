"""The simulation loop: vehicle groups, Python stages at their rates, events, recording.

One *tick* advances every group by a whole number of physics steps inside one Numba
call (physics and autopilot fused). Ticks end exactly where some Python stage is due,
so every stage runs at its own rate without ever being skipped; a stage that knows its
calls would change nothing for a while (a command generator between two switches of
its square waves) says so with ``quiet_until``, and the ticks grow to match::

    sim = Simulation([group], physics_hz=500, seed=0, duration=10)
    sim.add_stage(CommandGenerator(group, waves, 50.0))
    sim.run()                       # or sim.step() tick by tick
    sim.group.position_ned          # (N, 3) array, NED [m]
    sim.stage("command")            # a stage, by name

The engine knows groups and stages only; building one from a scenario is the
scenario layer's (:meth:`aeroswarm.Simulation.from_scenario`).
"""

from __future__ import annotations

import math
import threading
import time as wall_clock
from collections.abc import Callable
from typing import Any, Protocol

import numpy as np

from aeroswarm.core.clock import Clock
from aeroswarm.core.kernel import CompileWatch
from aeroswarm.core.rng import RandomStreams
from aeroswarm.core.status import Status, StatusEvent, status_events
from aeroswarm.core.views import Swarm


class Stage(Protocol):
    """A stage: anything with a name, a rate and a call that reads and writes the groups'
    arrays. The simulation calls ``stage(sim)`` at every multiple of its period, before
    the vehicles advance, in the order the stages were added.

    A stage may also have ``quiet_until(sim) -> float``, asked after each call: a time
    [s] before which its calls would change nothing; the simulation then skips its
    samples before that time (it still calls it at the first sample at or after it)."""

    name: str
    rate_hz: float

    def __call__(self, sim: Simulation) -> None: ...


def _next_multiple(step: int, period: int) -> int:
    """The first multiple of ``period`` at or after ``step``."""
    return -(-step // period) * period


class Simulation:
    """Vehicle groups advanced together, with stages (commands, recorder…) at their rates."""

    def __init__(
        self,
        groups: list[Any],
        *,
        physics_hz: float = 500.0,
        seed: int = 0,
        duration: float = math.inf,
    ) -> None:
        if not groups:
            raise ValueError("a simulation needs at least one vehicle group")
        names = [group.name for group in groups]
        if len(set(names)) != len(names):
            raise ValueError(f"group names must be unique (got {names})")
        self.clock = Clock(physics_hz)
        self.groups: dict[str, Any] = {group.name: group for group in groups}
        self.rng = RandomStreams(seed)
        self.duration = float(duration)
        self.step_index = 0
        self.events: list[StatusEvent] = []
        self.recorder: Any = None
        self.wall_time_s = 0.0  # simulating, compilation excluded
        self.compile_s = 0.0  # compiling kernels during run() (the first run only)
        self.interrupted = False
        self.running = False  # inside run()
        self.static: dict[str, np.ndarray] = {}  # scenario geometry for the recording
        self._status_touched = False
        self._stop_requested = False
        self._stages: list[tuple[Stage, int]] = []
        self._due: list[int] = []  # the step at which each stage runs next
        self._previous_status = {name: g.status.code.copy() for name, g in self.groups.items()}

    # -- stages -----------------------------------------------------------------------

    def add_stage(self, stage: Stage, *, rate_field: str | None = None) -> None:
        """Run ``stage`` at ``stage.rate_hz`` from now on (before the vehicles advance)."""
        period = self.clock.period(stage.rate_hz, rate_field or f"rate of stage {stage.name}")
        self._stages.append((stage, period))
        self._due.append(_next_multiple(self.step_index, period))

    def remove_stage(self, name: str) -> None:
        """Stop running the stages called ``name`` (e.g. "command", to command drones yourself)."""
        kept = [index for index, (stage, _) in enumerate(self._stages) if stage.name != name]
        if len(kept) == len(self._stages):
            raise KeyError(f"no stage named {name!r}; stages: {', '.join(self.stages) or 'none'}")
        self._stages = [self._stages[index] for index in kept]
        self._due = [self._due[index] for index in kept]

    @property
    def stages(self) -> list[str]:
        """Names of the stages, in the order they run."""
        return [stage.name for stage, _ in self._stages]

    def stage(self, name: str) -> Any:
        """The (first) stage called ``name``: ``sim.stage("flocking").steer(heading_deg=90)``."""
        for stage, _ in self._stages:
            if stage.name == name:
                return stage
        raise KeyError(f"no stage named {name!r}; stages: {', '.join(self.stages) or 'none'}")

    def has_stage(self, name: str) -> bool:
        return any(stage.name == name for stage, _ in self._stages)

    def attach_recorder(self, recorder: Any) -> None:
        """Sample ``recorder`` (a stage with ``recording()`` and ``close()``) at its rate."""
        self.recorder = recorder
        self.add_stage(recorder, rate_field="rates.record_hz")

    # -- state ------------------------------------------------------------------------

    @property
    def time(self) -> float:
        """Simulated time [s]."""
        return self.clock.time(self.step_index)

    @property
    def dt(self) -> float:
        return self.clock.dt

    @property
    def group(self) -> Any:
        """The first (often the only) vehicle group."""
        return next(iter(self.groups.values()))

    @property
    def drones(self) -> int:
        return sum(group.n for group in self.groups.values())

    @property
    def recording(self) -> Any:
        """What the recorder has written so far (in memory or read back from the file)."""
        if self.recorder is None:
            raise RuntimeError("this simulation has no recorder (built with record=False)")
        return self.recorder.recording()

    def status_counts(self) -> dict[str, int]:
        return {
            status.name.lower(): sum(g.status.count(status) for g in self.groups.values())
            for status in Status
        }

    # -- running ----------------------------------------------------------------------

    def _first_sample_from(self, time: float, period: int) -> int:
        """The first multiple of ``period`` at (or, by rounding, one step before) ``time``."""
        if not math.isfinite(time):
            return 1 << 62
        return _next_multiple(math.floor(time * self.clock.physics_hz), period)

    def step(self, max_steps: int | None = None) -> None:
        """Run the stages that are due, then advance every group to the next tick."""
        for index, (stage, period) in enumerate(self._stages):
            if self.step_index >= self._due[index]:
                stage(self)
                due = self.step_index + period
                quiet_until = getattr(stage, "quiet_until", None)
                if quiet_until is not None:
                    due = max(due, self._first_sample_from(quiet_until(self), period))
                self._due[index] = due
        steps = min(self._due) - self.step_index if self._stages else max_steps or 1
        if max_steps is not None:
            steps = max(1, min(steps, max_steps))
        changed = 0
        for group in self.groups.values():
            changed += group.advance(self.step_index, steps, self.clock.dt)
        self.step_index += steps
        if changed or self._status_touched:
            self._status_touched = False
            self._collect_events()

    def run(
        self,
        seconds: float | None = None,
        *,
        progress: Callable[[Simulation], None] | None = None,
        progress_interval_s: float = 0.1,
        stop: threading.Event | None = None,
    ) -> Simulation:
        """Simulate ``seconds`` more (default: the rest of the configured duration).

        ``progress(sim)`` is called about every ``progress_interval_s`` of wall time; when
        ``stop`` is set the run ends after the current tick and ``interrupted`` is True.
        """
        if seconds is None:
            if not math.isfinite(self.duration):
                raise ValueError("run(seconds) needs a duration when the simulation has none")
            seconds = self.duration - self.time
        target = self.step_index + self.clock.steps(seconds)
        started = last_report = wall_clock.perf_counter()
        wall_before, compile_before = self.wall_time_s, self.compile_s
        compiling = CompileWatch()

        def account(now: float) -> None:
            self.compile_s = compile_before + compiling.seconds
            self.wall_time_s = wall_before + now - started - compiling.seconds

        self.running = True
        try:
            with compiling:
                while self.step_index < target and not self._stop_requested:
                    if stop is not None and stop.is_set():
                        self.interrupted = True
                        break
                    self.step(target - self.step_index)
                    if progress is not None:
                        now = wall_clock.perf_counter()
                        if now - last_report >= progress_interval_s:
                            account(now)
                            last_report = now
                            progress(self)
        finally:
            self.running = False
            account(wall_clock.perf_counter())
            if self.recorder is not None:
                self.recorder.sample_if_due(self)
        if progress is not None:
            progress(self)
        return self

    def close(self) -> None:
        """Write what the recorder still holds and close its file."""
        if self.recorder is not None:
            self.recorder.close()

    def __enter__(self) -> Simulation:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def request_stop(self) -> None:
        """End the run after this tick (a scenario's goal is met); ``run`` returns early."""
        self._stop_requested = True

    @property
    def stop_requested(self) -> bool:
        """Whether a stage asked to end the run (see :meth:`request_stop`)."""
        return self._stop_requested

    def mark_status_changed(self) -> None:
        """A stage changed some drone's status arrays (collected into events after the tick)."""
        self._status_touched = True

    def _collect_events(self) -> None:
        """Turn status changes since the last call into events."""
        for name, group in self.groups.items():
            previous = self._previous_status[name]
            self.events.extend(status_events(name, previous, group.status))
            previous[:] = group.status.code

    @property
    def real_time_factor(self) -> float:
        return self.time / self.wall_time_s if self.wall_time_s > 0 else math.inf

    # -- views for users of the seed's classes ----------------------------------------

    @property
    def swarm(self) -> Swarm:
        """The seed's ``Swarm`` and ``Drone`` objects, as live views of the arrays."""
        return Swarm(self)
