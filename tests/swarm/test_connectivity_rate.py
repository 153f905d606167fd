"""rates.connectivity_hz: λ₂ at its own rate in metrics.csv, fresh in the final sample."""

import pytest

import aeroswarm.stages.flocking as flocking_stages
from aeroswarm.scenarios.simulation import Simulation
from aeroswarm.swarm.graph import connectivity
from aeroswarm.swarm.neighbors import find_neighbors


def _flock(**rates):
    rates = {"physics_hz": 20.0, "swarm_hz": 20.0, "metrics_hz": 5.0, **rates}
    return Simulation.from_scenario(
        "flocking", drones=30, record=False, plots=False, obstacles="none", fidelity="fast",
        rates=rates, seed=2,
    )  # fmt: skip


def test_connectivity_is_held_between_its_samples_and_fresh_at_the_end():
    sim = _flock(connectivity_hz=1.0).run(2.1)
    rows = sim.stage("metrics").rows
    times = [row["time_s"] for row in rows]
    assert times == pytest.approx([0.2 * k for k in range(11)])
    value = {round(row["time_s"], 3): row["connectivity"] for row in rows}
    assert all(value[round(0.2 * k, 3)] == value[0.0] for k in range(1, 5))
    assert all(value[round(0.2 * k, 3)] == value[1.0] for k in range(6, 10))
    assert value[1.0] != value[0.0]
    probe, stage = sim.stage("metrics"), sim.stage("flocking")
    probe.sample(sim.time, fresh=True)  # what the run's summary does at the end
    neighbors = find_neighbors(stage.groups[0].position_ned, stage.rule.neighbor_radius)
    assert probe.rows[-1]["connectivity"] == pytest.approx(connectivity(neighbors), rel=1e-9)


@pytest.mark.parametrize(
    ("connectivity_hz", "solved"),
    [
        (5.0, [True] * 6),
        (1.0, [True, False, False, False, False, True]),
        (2.0, [True, False, False, True, False, True]),
    ],
)
def test_the_eigen_solve_runs_at_its_own_rate(monkeypatch, connectivity_hz, solved):
    calls = []

    def swarm_metrics(*args, with_connectivity=True, **kwargs):
        calls.append(with_connectivity)
        return flocking_stages.swarm_metrics.__wrapped__(
            *args, with_connectivity=with_connectivity, **kwargs
        )

    swarm_metrics.__wrapped__ = flocking_stages.swarm_metrics
    monkeypatch.setattr(flocking_stages, "swarm_metrics", swarm_metrics)
    _flock(connectivity_hz=connectivity_hz).run(1.1)
    assert calls == solved
