"""A group's aggregates: what the recording keeps of every drone when it records only some.

The recorder samples these over all the drones of a group (see
:mod:`aeroswarm.io.recording` for the layout); the swarm's own measures (order,
safety, connectivity, distances, mean and spread of the speeds) are in ``metrics.csv``.
"""

from __future__ import annotations

import numpy as np

from aeroswarm.core.status import Status

# name → (shape of one sample, floating point): written as ``<group>/aggregate/<name>``
AGGREGATES: dict[str, tuple[tuple[int, ...], bool]] = {
    "status_counts": ((len(Status),), False),
    "centroid_ned": ((3,), True),
    "position_std_ned": ((3,), True),
    "position_min_ned": ((3,), True),
    "position_max_ned": ((3,), True),
    "velocity_mean_ned": ((3,), True),
    "speed_mean": ((), True),
    "speed_max": ((), True),
}


def aggregate_sample(
    position_ned: np.ndarray,
    velocity_ned: np.ndarray,
    status: np.ndarray,
    out: dict[str, np.ndarray],
) -> None:
    """Write one sample of every aggregate into ``out[name]`` (views of shape (1, …)).

    ``position_ned`` (N, 3) [m], ``velocity_ned`` (N, 3) [m/s], ``status`` (N,) codes;
    the measures are over the flying drones (NaN when none flies).
    """
    out["status_counts"][...] = np.bincount(status, minlength=len(Status))[: len(Status)]
    flying = status == int(Status.FLYING)
    count = int(np.count_nonzero(flying))
    if count < status.size:
        position_ned, velocity_ned = position_ned[flying], velocity_ned[flying]
    if count == 0:
        for name, (_, floating) in AGGREGATES.items():
            if floating:
                out[name][...] = np.nan
        return
    centroid = position_ned.mean(axis=0)
    out["centroid_ned"][...] = centroid
    out["position_std_ned"][...] = position_ned.std(axis=0)
    out["position_min_ned"][...] = position_ned.min(axis=0)
    out["position_max_ned"][...] = position_ned.max(axis=0)
    out["velocity_mean_ned"][...] = velocity_ned.mean(axis=0)
    speed = np.sqrt(np.einsum("ij,ij->i", velocity_ned, velocity_ned))
    out["speed_mean"][...] = speed.mean()
    out["speed_max"][...] = speed.max()
