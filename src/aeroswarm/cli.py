"""The ``aeroswarm`` command: run, list, show, sweep, bench, gui and replay.

Bad input (an unknown scenario or key, a value out of range) prints one line
``error: <field>: <what is allowed>`` on stderr and exits with code 2.
"""

from __future__ import annotations

import gc
import json
import signal
import sys
import threading
from pathlib import Path
from typing import Annotated

import typer
from rich.console import Console

from aeroswarm.errors import ConfigError

app = typer.Typer(
    name="aeroswarm",
    help="Simulate one drone or a swarm of a million: quadcopters, point masses, autopilots.",
    no_args_is_help=True,
    add_completion=False,
    pretty_exceptions_enable=False,
)
console = Console(stderr=True)

SetOption = Annotated[
    list[str] | None,
    typer.Option(
        "--set",
        "-s",
        metavar="KEY=VALUE",
        help="Override a configuration key, e.g. --set drones=100 --set rates.physics_hz=1000.",
    ),
]


def _fail(error: Exception) -> None:
    console.print(f"[bold red]error:[/] {error}", highlight=False, soft_wrap=True)
    raise typer.Exit(2)


def _scenario_name(scenario: str) -> str:
    return Path(scenario).stem if scenario.endswith((".yaml", ".yml")) else scenario


@app.command()
def run(
    scenario: Annotated[str, typer.Argument(help="Built-in scenario name or path to a YAML file.")],
    sets: SetOption = None,
    out: Annotated[Path | None, typer.Option("--out", "-o", help="Run folder to write.")] = None,
    quiet: Annotated[bool, typer.Option("--quiet", "-q", help="No progress bar.")] = False,
) -> None:
    """Run a scenario and write its run folder (config, recording, summary, plots).

    Ctrl-C or SIGTERM ends the run within a second or two, with what was simulated
    (``"interrupted": true`` in the summary, no plots) and exit code 130 or 143.
    """
    from aeroswarm.cli_run import (
        RunSignals,
        close_interrupted,
        interrupted_line,
        print_result,
        run_with_progress,
    )

    signals = RunSignals()
    planned = None
    try:
        from aeroswarm.scenarios.compile_ahead import CompileAhead
        from aeroswarm.scenarios.loading import load_scenario
        from aeroswarm.scenarios.run_folder import LARGE_RECORDING_BYTES, claim_folder, plan_run

        config = load_scenario(scenario, sets=sets)
        with CompileAhead(config):  # a first run compiles in two processes
            planned = plan_run(config, name=_scenario_name(scenario), out=out)
            claim_folder(planned)  # before the progress bar: an --out it cannot write, a full disk
            if planned.recording_bytes > LARGE_RECORDING_BYTES:
                console.print(
                    f"warning: the recording will take {planned.recording_bytes / 1e9:.3g} GB "
                    "(rates.record_hz and recording.drones record less)",
                    soft_wrap=True,
                )
            signals.sim = planned.sim
            result = run_with_progress(planned, signals, console, quiet=quiet)
        if not quiet:
            print_result(result)
        else:
            typer.echo(str(result.folder))
    except ConfigError as error:
        _fail(error)
    except KeyboardInterrupt:
        console.print(close_interrupted(planned), soft_wrap=True)
        raise typer.Exit(signals.exit_code) from None
    if result.summary["interrupted"]:
        console.print(interrupted_line(result), soft_wrap=True)
        raise typer.Exit(signals.exit_code)


class _StopRequest(threading.Event):
    """Set by the first Ctrl-C or SIGTERM (a scheduler's stop), which asks the command to
    end cleanly; a second one ends it at once. Installed whatever SIGINT disposition the
    process inherited (background jobs start with SIGINT ignored)."""

    def __init__(self) -> None:
        super().__init__()
        self.signum = 0
        for each in (signal.SIGINT, signal.SIGTERM):
            signal.signal(each, self._handle)

    def _handle(self, signum: int, frame: object) -> None:
        if self.signum:
            raise SystemExit(self.exit_code)
        self.signum = signum
        self.set()

    @property
    def exit_code(self) -> int:
        """128 + the signal's number: 130 for Ctrl-C, 143 for SIGTERM."""
        return 128 + self.signum


@app.command("list")
def list_scenarios() -> None:
    """List the built-in scenarios."""
    from aeroswarm.scenarios.catalog import builtin_scenarios

    for name, description in builtin_scenarios().items():
        typer.echo(f"{name:<16} {description}")


@app.command()
def show(
    scenario: Annotated[str, typer.Argument(help="Built-in scenario name or path to a YAML file.")],
    sets: SetOption = None,
) -> None:
    """Print the resolved configuration of a scenario, with units."""
    from aeroswarm.scenarios.loading import annotated_yaml, load_scenario

    try:
        config = load_scenario(scenario, sets=sets)
    except ConfigError as error:
        _fail(error)
    typer.echo(annotated_yaml(config), nl=False)


def _grid_values(text: str) -> tuple[str, list]:
    """``key=v1,v2,…`` (or ``key=[…]`` in YAML) → (key, values)."""
    import yaml

    from aeroswarm.config.yaml_input import load_yaml

    if "=" not in text:
        raise ConfigError(f"--grid {text!r}: expected key=v1,v2,…")
    key, raw = text.split("=", 1)
    if raw.strip().startswith("["):
        try:
            values = load_yaml(raw, f"--grid {key}")
        except yaml.YAMLError:
            raise ConfigError(f"--grid {key}: {raw!r} is not a valid YAML list") from None
    else:
        from aeroswarm.scenarios.loading import parse_override

        values = [parse_override(f"x={part}")[1] for part in raw.split(",")]
    if not values:
        raise ConfigError(f"--grid {key}: give at least one value")
    return key.strip(), values


def _sample_range(text: str) -> tuple[str, dict]:
    """``key=low:high``, ``key=low:high:log`` or ``key=low:high:int`` → (key, range)."""
    key, _, raw = text.partition("=")
    parts = raw.split(":")
    if not key or len(parts) not in (2, 3) or (len(parts) == 3 and parts[2] not in ("log", "int")):
        raise ConfigError(f"--sample {text!r}: expected key=low:high, key=low:high:log or :int")
    try:
        low, high = float(parts[0]), float(parts[1])
    except ValueError:
        raise ConfigError(f"--sample {key}: low and high must be numbers (got {raw!r})") from None
    return key, {
        "low": low,
        "high": high,
        "log": parts[2:] == ["log"],
        "integer": parts[2:] == ["int"],
    }


def _sweep_spec(scenario: str, grid, sample, samples, seeds, sets, keep_runs):
    """A SweepSpec from the command line, or from a sweep file (a YAML with ``sweep:``)."""
    from pydantic import ValidationError

    from aeroswarm.config.validation_errors import describe_validation_error
    from aeroswarm.scenarios.loading import scenario_source
    from aeroswarm.sweep import SweepSpec

    data: dict = {}
    path = Path(scenario)
    if path.suffix in (".yaml", ".yml") and path.is_file():
        loaded, _ = scenario_source(path)
        if "sweep" in loaded:
            data = dict(loaded["sweep"])
    data.setdefault("scenario", scenario)
    data["sets"] = [*data.get("sets", []), *(sets or [])]
    given = [_grid_values(g) for g in grid or []]
    keys = [key for key, _ in given]
    for key in keys:
        if keys.count(key) > 1:
            raise ConfigError(f"--grid {key}: given twice; list all its values in one --grid")
    data["grid"] = {**data.get("grid", {}), **dict(given)}
    data["sample"] = {**data.get("sample", {}), **dict(_sample_range(s) for s in sample or [])}
    for key, value in (("samples", samples), ("seeds", seeds), ("keep_runs", keep_runs)):
        if value is not None:
            data[key] = value
    try:
        return SweepSpec.model_validate(data)
    except ValidationError as error:
        raise ConfigError(describe_validation_error(error, SweepSpec)) from None


@app.command()
def sweep(
    scenario: Annotated[str, typer.Argument(help="Scenario (name or YAML), or a sweep file.")],
    out: Annotated[Path, typer.Option("--out", "-o", help="Folder of the sweep's results.")],
    grid: Annotated[
        list[str] | None,
        typer.Option(
            "--grid",
            "-g",
            metavar="KEY=V1,V2",
            help="Values of a key; several --grid make a Cartesian product.",
        ),
    ] = None,
    sample: Annotated[
        list[str] | None,
        typer.Option(
            "--sample",
            metavar="KEY=LOW:HIGH[:log|:int]",
            help="A range drawn --samples times: uniformly (LOW:HIGH), log-uniformly "
            "(LOW:HIGH:log, both > 0) or as integers (LOW:HIGH:int).",
        ),
    ] = None,
    samples: Annotated[
        int | None, typer.Option(help="Random draws of the --sample ranges.")
    ] = None,
    seeds: Annotated[int | None, typer.Option(help="Seeds per parameter point (0 … K−1).")] = None,
    workers: Annotated[int | None, typer.Option(help="Parallel runs (default: the cores).")] = None,
    backend: Annotated[str, typer.Option(help="local (process pool) or ray.")] = "local",
    address: Annotated[
        str | None, typer.Option(help="Ray cluster: auto or ray://host:port.")
    ] = None,
    sets: SetOption = None,
    keep_runs: Annotated[
        bool | None, typer.Option("--keep-runs", help="Write every run's folder too.")
    ] = None,
    plots: Annotated[bool, typer.Option(help="Plot each metric against each parameter.")] = True,
) -> None:
    """Run a scenario over a grid of parameters and seeds; one table of results.

    Ctrl-C or SIGTERM ends the runs in flight and exits with 130 or 143; the same command
    again resumes the sweep (finished runs are kept).
    """
    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn

    from aeroswarm.sweep import prepare_sweep, run_sweep
    from aeroswarm.sweep.plots import sweep_plots

    stop = _StopRequest()
    try:
        spec = _sweep_spec(scenario, grid, sample, samples, seeds, sets, keep_runs)
        prepare_sweep(spec, out, backend=backend)
    except ConfigError as error:
        _fail(error)
    columns = (
        TextColumn("[bold]sweep"),
        BarColumn(),
        MofNCompleteColumn(),
        TextColumn("{task.fields[last]}"),
        TimeElapsedColumn(),
    )
    with Progress(*columns, console=console) as bar:
        task = bar.add_task("runs", total=len(spec.runs()), last="")

        def report(row, finished, total) -> None:
            bar.update(task, completed=finished, last=f"last: {row['status']}")

        try:
            rows = run_sweep(
                spec,
                out,
                backend=backend,
                workers=workers,
                address=address,
                progress=report,
                stop=stop,
            )
        except ConfigError as error:
            bar.stop()
            _fail(error)
    if plots and not stop.is_set():
        sweep_plots(out, spec, rows)
    statuses = {
        status: sum(r["status"] == status for r in rows) for status in ("ok", "diverged", "error")
    }
    missing = len(spec.runs()) - len(rows)
    counts = ", ".join(f"{k} {v}" for k, v in statuses.items())
    typer.echo(
        f"{len(rows)} runs in {out / 'results.csv'} ({counts})"
        + (f"; {missing} not run" if missing else "")
    )
    if stop.is_set():
        console.print(
            f"interrupted: plots skipped; run the same command again to finish the {missing} "
            "missing runs",
            soft_wrap=True,
        )
        raise typer.Exit(stop.exit_code)


@app.command()
def bench(
    as_json: Annotated[
        bool, typer.Option("--json", help="Print a JSON array instead of a table.")
    ] = False,
    quick: Annotated[
        bool, typer.Option("--quick", help="Smaller cases, for a smoke test.")
    ] = False,
) -> None:
    """Measure drone-steps per second and the controller scenario's real-time factor."""
    from aeroswarm.benchmarks import run_benchmarks

    results = run_benchmarks(quick=quick, log=None if as_json else console.print)
    if as_json:
        typer.echo(json.dumps([result.to_dict() for result in results], indent=2))
        return
    from rich.table import Table

    table = Table(title="aeroswarm bench (physics RK4 at 500 Hz)", title_justify="left")
    columns = ("case", "N", "drone-steps/s", "real-time factor", "wall [s]", "peak RSS [MB]",
               "disk [MB]")  # fmt: skip
    for column in columns:
        table.add_column(column, justify="right" if column != "case" else "left")

    def shown(value: float, form: str) -> str:
        return "—" if value != value else format(value, form)

    for result in results:
        table.add_row(
            result.case, f"{result.n:,}", shown(result.drone_steps_per_s, ",.0f"),
            shown(result.real_time_factor, ",.1f") + ("×" if result.real_time_factor else ""),
            f"{result.wall_s:.2f}", shown(result.peak_rss_mb, ",.0f"),
            shown(result.disk_mb, ",.1f"),
        )  # fmt: skip
    Console().print(table)


HostOption = Annotated[
    str, typer.Option("--host", help="Address to serve on (0.0.0.0: every interface).")
]
PortOption = Annotated[
    int, typer.Option("--port", help="Port to serve on (0: a free one).", min=0, max=65535)
]


def _serve_until_interrupted(url: str, host: str, what: str) -> None:
    from aeroswarm.gui.access import is_loopback

    if not is_loopback(host):
        console.print(
            f"[bold yellow]warning:[/] --host {host} is not a loopback address: anyone on "
            "the network who has the token can drive this server",
            highlight=False,
            soft_wrap=True,
        )
    console.print(f"{what}: open [bold]{url}[/] in a browser (Ctrl-C to stop)", soft_wrap=True)
    _StopRequest().wait()


@app.command()
def gui(
    host: HostOption = "127.0.0.1",
    port: PortOption = 8080,
    out: Annotated[
        Path, typer.Option("--out", "-o", help="Folder for the GUI's run folders.")
    ] = Path("runs"),
) -> None:
    """Open the browser GUI: set up, run, steer and watch any scenario in 3D."""
    from aeroswarm.gui.app import serve

    try:
        app_ = serve(host=host, port=port, out=out)
    except ConfigError as error:
        _fail(error)
    _serve_until_interrupted(app_.url, host, "aeroswarm gui")
    app_.close()


@app.command()
def replay(
    run_dir: Annotated[Path, typer.Argument(help="A run folder (with recording.h5).")],
    html: Annotated[
        Path | None, typer.Option("--html", help="Write a standalone HTML replay here instead.")
    ] = None,
    host: HostOption = "127.0.0.1",
    port: PortOption = 8080,
) -> None:
    """Replay a recorded run in the viewer, or write it as one standalone HTML file."""
    from aeroswarm.gui.replay import load_run, write_html_replay
    from aeroswarm.gui.replay import replay as open_replay

    try:
        if html is not None:
            path = write_html_replay(load_run(run_dir), html, title=run_dir.name)
            console.print(f"wrote {path}")
            return
        viewer = open_replay(run_dir, host=host, port=port)
    except ConfigError as error:
        _fail(error)
    _serve_until_interrupted(viewer.url, host, f"aeroswarm replay {run_dir}")
    viewer.close()


def main(argv: list[str] | None = None) -> None:
    """Entry point of the console script (``argv``: the arguments, default the command line's)."""
    try:
        app(args=argv, prog_name="aeroswarm")
    except BrokenPipeError:  # e.g. `aeroswarm show controller | head`
        sys.exit(0)
    finally:  # the collections at exit would walk Numba's objects for a second or two
        gc.freeze()


if __name__ == "__main__":
    main()
