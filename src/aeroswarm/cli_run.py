"""The life of ``aeroswarm run`` after its input: Ctrl-C and SIGTERM at every phase, the
compilation status, the progress bar and the result table.

A signal while simulating ends the run after its tick: the recording is flushed,
``summary.json`` says ``"interrupted": true``, the plots and the GIF are skipped and
the command exits with 128 + the signal's number (130 for Ctrl-C, 143 for SIGTERM).
A signal at any other time (start-up, a kernel compiling, the plots) ends the command
at once: before the run folder exists nothing is written; while plotting, the plots
are deleted and the summary marked interrupted. Later signals are ignored while the
command ends (a second or so).
"""

from __future__ import annotations

import shutil
import signal
import threading
from collections.abc import Callable
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:  # imported when used: the handlers are installed before Numba loads
    from rich.console import Console

    from aeroswarm.scenarios.run_folder import PlannedRun, RunResult

COMPILING = "compiling kernels (first run only)…"


class Interrupted(KeyboardInterrupt):
    """Ctrl-C or SIGTERM outside the simulation loop."""


class RunSignals:
    """Handles SIGINT and SIGTERM for one run, from when it is created."""

    def __init__(self) -> None:
        self.stop = threading.Event()
        self.signum = 0
        self.sim: Any = None  # the simulation, once built
        self.compiling: Any = None  # its CompileWatch, once running
        for each in (signal.SIGINT, signal.SIGTERM):
            signal.signal(each, self._handle)

    @property
    def exit_code(self) -> int:
        """128 + the signal's number (130 when the run ended for another reason)."""
        return 128 + (self.signum or signal.SIGINT)

    def _handle(self, signum: int, frame: object) -> None:
        if self.signum:
            return  # the command is ending already
        self.signum = signum
        compiling = self.compiling is not None and self.compiling.compiling
        sim = self.sim
        if sim is not None and not compiling and (sim.running or sim.step_index == 0):
            # Between two ticks, with the recording consistent; or while the run folder
            # and the recorder are being set up (an exception raised inside h5py there
            # would come out as h5py's own error): the run then ends before its first tick.
            self.stop.set()
            return
        raise Interrupted


def run_with_progress(
    planned: PlannedRun, signals: RunSignals, console: Console, *, quiet: bool
) -> RunResult:
    """Run ``planned`` with a progress bar (none when ``quiet``) and the compile status,
    after the line that says which drones are recorded when not all of them are."""
    from rich.progress import BarColumn, Progress, TextColumn, TimeElapsedColumn

    from aeroswarm.core.kernel import CompileWatch
    from aeroswarm.scenarios.run_folder import run_to_folder

    if planned.recording_notice:
        console.print(planned.recording_notice, soft_wrap=True)
    count = planned.sim.drones  # every group, mixed fleets included
    title = f"{planned.name} ({count} drone{'s' * (count > 1)})"
    if quiet:
        show: Callable[[bool], None] = lambda compiling: compiling and console.print(COMPILING)  # noqa: E731
        signals.compiling = CompileWatch(show)
        with signals.compiling:
            return run_to_folder(planned, stop=signals.stop)
    columns = (
        TextColumn("[bold]{task.description}"),
        BarColumn(),
        TextColumn("t = {task.completed:7.2f} / {task.total:.2f} s"),
        TextColumn("{task.fields[rtf]}"),
        TimeElapsedColumn(),
    )
    with Progress(*columns, console=console, transient=False) as progress:
        task = progress.add_task(title, total=planned.config.duration, rtf="")

        def compiling(now: bool) -> None:
            progress.update(task, description=f"{title}: {COMPILING}" if now else title)

        def report(sim: Any) -> None:
            progress.update(task, completed=sim.time, rtf=f"{sim.real_time_factor:8.1f}× real time")

        signals.compiling = CompileWatch(compiling)
        with signals.compiling:
            return run_to_folder(planned, progress=report, stop=signals.stop)


def close_interrupted(planned: PlannedRun | None) -> str:
    """After a signal outside the simulation loop: close the run folder, if it was opened,
    as an interrupted run (summary, no plots); the line to print."""
    if planned is None or not (planned.folder / "config.yaml").exists():
        return "interrupted before the run started; nothing written"
    from aeroswarm.scenarios.run_folder import close_run_folder  # imported whole by now

    shutil.rmtree(planned.folder / "plots", ignore_errors=True)
    return interrupted_line(close_run_folder(planned, interrupted=True))


def interrupted_line(result: RunResult) -> str:
    """What an interrupted run prints."""
    return (
        f"interrupted at t = {result.summary['sim_time_s']:.2f} s: plots and the GIF skipped; "
        f"what was simulated is in {result.folder}"
    )


def print_result(result: RunResult) -> None:
    """The result table of a run, on stdout."""
    from rich.console import Console
    from rich.table import Table

    summary = result.summary
    table = Table(title=f"run folder: {result.folder}", title_justify="left", show_header=False)
    table.add_row("simulated", f"{summary['sim_time_s']:.2f} s of {summary['drones']} drone(s)")
    table.add_row(
        "wall time",
        f"{summary['wall_time_s']:.3f} s  ({summary['real_time_factor']:.1f}× real time)",
    )
    table.add_row(
        "status",
        ", ".join(f"{k} {summary[k]}" for k in ("flying", "landed", "crashed", "diverged")),
    )
    for axis, entry in summary.get("tracking", {}).items():
        parts = []
        if entry.get("rise_time_s") is not None:
            parts.append(f"rise {entry['rise_time_s']:.2f} s")
        if entry.get("overshoot_pct") is not None:
            parts.append(f"overshoot {entry['overshoot_pct']:.1f} %")
        if entry.get("rms_error") is not None:
            parts.append(f"RMS error {entry['rms_error']:.3g} {entry['unit']}")
        table.add_row(axis, ", ".join(parts))
    for row in goal_rows(summary) if "reached_goal" in summary else []:
        table.add_row(*row)
    if "final_metrics" in summary:
        hits, final = summary["collisions"], summary["final_metrics"]
        kinds = ("drone_drone", "obstacle", "building", "ground")
        table.add_row("collisions", ", ".join(f"{k.replace('_', '–')} {hits[k]}" for k in kinds))
        measures = [f"{key} {final[key]:.3g}" for key in ("order", "union", "safety")
                    if final.get(key) is not None]  # fmt: skip
        if final.get("min_distance_m") is not None:
            measures.append(f"min distance {final['min_distance_m']:.3g} m")
        table.add_row("flock at the end", ", ".join(measures) or "one drone: no flock measures")
    for winner in summary.get("robustness", {}).get("winners", []):
        if winner["best"] is None:
            continue
        margin = winner["lower_than_next_pct"]
        table.add_row(
            f"{winner['task']}, {winner['turbulence']}",
            f"best {winner['best']} (RMS {winner['rms_error']:.3g}), "
            f"{margin:.1f} % below {winner['next']}; all rows in robustness.csv",
        )
    if "wind" in summary:
        wind = summary["wind"]
        table.add_row(
            "wind",
            f"turbulence {wind['turbulence']}, mean {wind['mean_speed_m_s']:.2f} m/s, "
            f"max {wind['max_speed_m_s']:.2f} m/s",
        )
    for group, entry in summary.get("estimation", {}).items():
        table.add_row(
            f"estimates ({group})",
            f"attitude RMS {entry['attitude_rms_deg']:.2f} deg, position RMS "
            f"{entry['position_rms_m']:.2f} m, altitude RMS {entry['altitude_rms_m']:.2f} m"
            + ("; autopilot flies on them" if entry["flies_on_estimates"] else ""),
        )
    for group, entry in summary.get("battery", {}).items():
        endurance = entry["endurance_s"]
        table.add_row(
            f"battery ({group})",
            f"endurance {'∞' if endurance is None else f'{endurance / 60:.1f} min'}, charge min "
            f"{100 * entry['state_of_charge_min']:.1f} %, {entry['landing']} landing, "
            f"{entry['empty']} empty",
        )
    for event in summary.get("events", [])[:5]:
        table.add_row(
            "event",
            f"t={event['time']:.2f} s {event['group']}[{event['drone']}] "
            f"{event['status']}: {event['cause']}",
        )
    Console().print(table)


def goal_rows(summary: dict) -> list[tuple[str, str]]:
    """The guidance result rows: goal reached or not, cross-track error, path length."""
    if summary["time_to_goal_s"] is not None:
        goal = f"reached at t = {summary['time_to_goal_s']:.1f} s"
    else:
        goal = "reached (on the path at the end)" if summary["reached_goal"] else "NOT reached"
    error, length = summary["cross_track_error_m"], summary["path_length_m"]
    flown = f"flown {length['flown']:.0f} m"
    if length["planned"] is not None:
        flown += f", planned {length['planned']:.0f} m"
    return [("goal", goal),
            ("cross-track error", f"mean {error['mean']:.2f} m, max {error['max']:.2f} m"),
            ("path length", flown)]  # fmt: skip
