"""Parameter sweeps over grids, random samples and seeds, on local processes or Ray.

From Python::

    from aeroswarm.sweep import SweepSpec, run_sweep
    spec = SweepSpec(scenario="controller", grid={"preset": ["swarmlab", "crazyflie"]}, seeds=4)
    rows = run_sweep(spec, "runs/my-sweep", backend="local")   # or backend="ray"
"""

from aeroswarm.sweep.runner import prepare_sweep, run_sweep
from aeroswarm.sweep.spec import SampleRange, SweepSpec

__all__ = ["SampleRange", "SweepSpec", "prepare_sweep", "run_sweep"]
