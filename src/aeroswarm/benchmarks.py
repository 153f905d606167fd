"""The speed harness behind ``aeroswarm bench``.

A *drone-step* is one drone advanced by one physics step with its autopilot in the
loop, the unit in which the peer simulators' speeds are usually quoted. Each engine
case is compiled and warmed up first, then timed three times; the median is reported.
The command cases run ``aeroswarm`` in new processes (the kernel cache warm) and report
their wall time, peak memory (RSS) and what they wrote to disk.
"""

from __future__ import annotations

import math
import statistics
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable
from dataclasses import asdict, dataclass
from importlib.util import find_spec
from pathlib import Path

ENV_COUNTS = (1, 64, 1024, 16384)  # the RL rows' vector env sizes
FAST_FLOCK_RATES = {"physics_hz": 20.0, "swarm_hz": 20.0, "metrics_hz": 1.0}


@dataclass
class BenchResult:
    case: str
    n: int
    drone_steps_per_s: float
    real_time_factor: float
    wall_s: float
    peak_rss_mb: float = math.nan  # command cases: the process's peak resident memory
    disk_mb: float = math.nan  # command cases: the run folder's size

    def to_dict(self) -> dict:
        """JSON-ready: a rate that does not apply (start-up) is null."""
        row = asdict(self)
        return {key: None if value != value else value for key, value in row.items()}


def _time_engine(
    case: str, n: int, seconds: float, scenario: str = "controller", **overrides
) -> BenchResult:
    """The simulation loop alone (no recorder), ``seconds`` of a scenario."""
    from aeroswarm.scenarios.simulation import Simulation

    def build() -> Simulation:
        return Simulation.from_scenario(scenario, drones=n, record=False, plots=False, **overrides)

    build().run(min(seconds, 0.1))  # compile / warm up
    walls = []
    for _ in range(3):
        sim = build()
        started = time.perf_counter()
        sim.run(seconds)
        walls.append(time.perf_counter() - started)
    wall = statistics.median(walls)
    return BenchResult(case, n, n * sim.step_index / wall, seconds / wall, wall)


def _time_controller_run(seconds: float) -> BenchResult:
    """The whole ``controller`` scenario, one drone, recording to HDF5 (no plots)."""
    from aeroswarm.scenarios.loading import load_scenario
    from aeroswarm.scenarios.run_folder import run_to_folder

    config = load_scenario("controller", overrides={"duration": seconds, "plots": False})
    summaries = []
    with tempfile.TemporaryDirectory() as folder:
        for attempt in range(4):
            result = run_to_folder(config, name="bench", out=Path(folder) / f"run{attempt}")
            if attempt:  # the first run compiles or loads the kernels
                summaries.append(result.summary)
    wall = statistics.median(summary["wall_time_s"] for summary in summaries)
    steps = seconds * config.rates.physics_hz
    return BenchResult("controller scenario, recorded", 1, steps / wall, seconds / wall, wall)


# A child that runs the command line and reports its own peak memory (kB) on stderr: the
# VmHWM of /proc/self/status (ru_maxrss would also count the parent's size at the fork,
# which Linux carries across exec: every child of a 1.3 GB bench reported 1.3 GB).
_CHILD = """import resource, sys
from aeroswarm.cli import main
try:
    main(sys.argv[1:])
finally:
    try:
        with open("/proc/self/status") as status:
            peak = next(line.split()[1] for line in status if line.startswith("VmHWM:"))
    except (OSError, StopIteration):
        peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    print(peak, file=sys.stderr)
"""


def _folder_mb(folder: Path) -> float:
    return sum(path.stat().st_size for path in folder.rglob("*") if path.is_file()) / 1e6


def _time_command(
    case: str, n: int, arguments: list[str], *, sim_seconds: float = math.nan, runs: int = 3
) -> BenchResult:
    """``aeroswarm ARGUMENTS`` (with ``--out`` a fresh folder when it is a run) in new
    processes: the median wall time, the largest peak RSS, the folder's size."""
    walls, memory, disk = [], [], math.nan
    with tempfile.TemporaryDirectory() as folder:
        for attempt in range(runs + 1):  # the first loads (or compiles) the kernels
            out = Path(folder) / str(attempt)
            command = [sys.executable, "-c", _CHILD, *arguments]
            if arguments[0] == "run":
                command += ["--quiet", "--out", str(out)]
            started = time.perf_counter()
            done = subprocess.run(command, check=True, capture_output=True, text=True)
            if attempt:
                walls.append(time.perf_counter() - started)
                memory.append(int(done.stderr.split()[-1]) / 1024)
                disk = _folder_mb(out) if out.exists() else math.nan
    wall = statistics.median(walls)
    return BenchResult(case, n, math.nan, sim_seconds / wall, wall, max(memory), disk)


def _time_env(n: int, env_steps: int) -> BenchResult:
    """Env-steps/s of ``aeroswarm/ReachPosition-v0`` as a native vector env of ``n`` envs at
    control_hz = 500 (one env step = one physics step, as crazyflow's DroneReachPos-v0),
    attitude actions, the autoresets included."""
    import gymnasium as gym
    import numpy as np

    import aeroswarm.envs  # noqa: F401 (registers the ids)

    env = gym.make_vec("aeroswarm/ReachPosition-v0", num_envs=n, control_hz=500.0,
                       vectorization_mode="vector_entry_point")  # fmt: skip
    env.reset(seed=0)
    actions = np.zeros((n, 4), dtype=np.float32)
    walls = []
    for _ in range(4):  # the first run compiles / warms up
        started = time.perf_counter()
        for _ in range(env_steps):
            env.step(actions)
        walls.append(time.perf_counter() - started)
    wall = statistics.median(walls[1:])
    seconds = env_steps / 500.0
    return BenchResult("RL: ReachPosition vector env, env-steps/s", n, n * env_steps / wall,
                       seconds / wall, wall)  # fmt: skip


def run_benchmarks(
    quick: bool = False, log: Callable[[str], None] | None = None
) -> list[BenchResult]:
    """Run every case (``quick``: smaller sizes and shorter runs, for tests)."""
    scale = 0.1 if quick else 1.0
    big = 1_000 if quick else 10_000
    huge = 10 * big if quick else 100 * big  # the million-agent cases
    quadcopter = "quadcopter + velocity autopilot"
    runs, main_job_s = (1, 2.0) if quick else (3, 60.0)  # the command cases
    fast_flock = dict(fidelity="fast", obstacles="none", rates=FAST_FLOCK_RATES)
    fast_sets = ["--set", "fidelity=fast", "--set", "obstacles=none", "--set", "video=false"]
    fast_sets += [f"--set=rates.{key}={value:g}" for key, value in FAST_FLOCK_RATES.items()]
    cases: list[Callable[[], BenchResult]] = [
        lambda: _time_engine(quadcopter, 1, 20.0 * scale),
        lambda: _time_engine(quadcopter, 100, 5.0 * scale),
        lambda: _time_engine(quadcopter, big, 1.0 * scale),
        lambda: _time_engine(
            "fixed-wing + course autopilot", big, 1.0 * scale, vehicle="fixed-wing"
        ),
        lambda: _time_engine(
            "point mass, velocity command", 10 * big, 2.0 * scale, fidelity="fast"
        ),
        lambda: _time_engine(
            "flocking, fast: Olfati-Saber, physics and swarm 20 Hz",
            10 * big,
            5.0 * scale,
            "flocking",
            **fast_flock,
        ),
        lambda: _time_engine(
            "flocking, fast: Olfati-Saber, physics and swarm 20 Hz",
            huge,
            1.0 * scale,
            "flocking",
            **fast_flock,
        ),
        lambda: _time_engine(
            "flocking, realistic quadcopters: physics 500 Hz, swarm 20 Hz",
            big // 10,
            5.0 * scale,
            "flocking",
            obstacles="none",
        ),
        lambda: _time_engine(
            "flocking, realistic quadcopters: physics 500 Hz, swarm 20 Hz",
            big,
            0.5 * scale,
            "flocking",
            obstacles="none",
        ),
        lambda: _time_engine(
            "flocking, realistic quadcopters, aero: all (downwash at 20 Hz included)",
            big,
            0.5 * scale,
            "flocking",
            obstacles="none",
            aero="all",
        ),
        lambda: _time_controller_run(20.0 * scale),
        lambda: _time_command("command: aeroswarm --help", 0, ["--help"], runs=runs),
        lambda: _time_command("command: aeroswarm list", 0, ["list"], runs=runs),
        lambda: _time_command(
            "command: start-up, new process, 0.1 s run",
            1,
            ["run", "controller", "--set", "duration=0.1", "--set", "plots=false"],
            sim_seconds=0.1,
            runs=runs,
        ),
        lambda: _time_command(
            "command: aeroswarm run flocking (the main job, everything it writes)",
            40,
            ["run", "flocking", "--set", f"duration={main_job_s:g}"],
            sim_seconds=main_job_s,
            runs=runs,
        ),
        lambda: _time_command(
            "command: memory, quadcopters, default recording",
            big,
            [
                "run",
                "controller",
                "--set",
                f"drones={big}",
                "--set",
                f"duration={0.5 * scale:g}",
                "--set",
                "plots=false",
            ],
            sim_seconds=0.5 * scale,
            runs=1,
        ),
        lambda: _time_command(
            "command: memory, fast flocking, default recording",
            huge,
            [
                "run",
                "flocking",
                "--set",
                f"drones={huge}",
                "--set",
                f"duration={2.0 * scale:g}",
                "--set",
                "plots=false",
                *fast_sets,
            ],
            sim_seconds=2.0 * scale,
            runs=1,
        ),
    ]
    if find_spec("gymnasium") is not None:  # the rl extra
        cases += [lambda n=n: _time_env(n, max(5, int(scale * 1e5 / n))) for n in ENV_COUNTS]
    results = []
    for case in cases:
        results.append(case())
        if log is not None:
            last = results[-1]
            log(f"{last.case}, N = {last.n:,}: {last.wall_s:.2f} s")
    return results
