"""Recording an environment's episodes for ``aeroswarm replay`` and the GUI (``record_path=``)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from aeroswarm.core.simulation import Simulation
from aeroswarm.io.recorder import Recorder

RECORD_HZ = 50.0  # samples per second of simulated time (at most the control rate)


class EpisodeRecorder:
    """The first ``drones`` envs of a vector env's ``group``, recorded to
    ``folder/recording.h5`` (a folder ``aeroswarm replay`` opens) at ``rate_hz``, every
    episode one after the other on one time axis (a reset shows as a jump)."""

    def __init__(
        self, folder: str | Path, group: Any, physics_hz: float, rate_hz: float,
        drones: int | str = 16,
    ) -> None:  # fmt: skip
        folder = Path(folder)
        folder.mkdir(parents=True, exist_ok=True)
        self.sim = Simulation([group], physics_hz=physics_hz)
        self.period = self.sim.clock.period(rate_hz, "record rate")
        self.recorder = Recorder(self.sim, rate_hz, path=folder / "recording.h5", drones=drones,
                                 attributes={"scenario": "rl-env"})  # fmt: skip
        self.recorder(self.sim)

    def advanced(self, steps: int) -> None:
        """The group advanced ``steps`` physics steps: sample when a record tick is passed."""
        before = self.sim.step_index
        self.sim.step_index += steps
        if self.sim.step_index // self.period > before // self.period:
            self.recorder(self.sim)

    def close(self) -> None:
        self.recorder.close()
