"""The life of ``aeroswarm run`` between its input and its result table: Ctrl-C and
SIGTERM at every phase, the compilation status and the progress bar.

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
        if self.sim is not None and self.sim.running and not self.compiling.compiling:
            self.stop.set()  # between two ticks, with the recording consistent
            return
        raise Interrupted


def run_with_progress(
    planned: PlannedRun, signals: RunSignals, console: Console, *, quiet: bool
) -> RunResult:
    """Run ``planned`` with a progress bar (none when ``quiet``) and the compile status."""
    from rich.progress import BarColumn, Progress, TextColumn, TimeElapsedColumn

    from aeroswarm.core.kernel import CompileWatch
    from aeroswarm.scenarios.run_folder import run_to_folder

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
