"""Stages run at their own rates; ticks never skip a stage; time is step × dt."""

import pytest

from aeroswarm import ConfigError, Simulation
from aeroswarm.core.clock import Clock
from aeroswarm.core.rng import RandomStreams

from ..conftest import make_group


class Counter:
    def __init__(self, name, rate_hz):
        self.name, self.rate_hz, self.times = name, rate_hz, []

    def __call__(self, sim):
        self.times.append(round(sim.time, 9))


def test_every_stage_runs_exactly_at_its_rate():
    sim = Simulation([make_group()], physics_hz=500.0)
    fast, slow, odd = Counter("fast", 100.0), Counter("slow", 20.0), Counter("odd", 125.0)
    for stage in (fast, slow, odd):
        sim.add_stage(stage)
    sim.run(1.0)
    assert fast.times == [round(k * 0.01, 9) for k in range(100)]
    assert slow.times == [round(k * 0.05, 9) for k in range(20)]
    assert odd.times == [round(k * 0.008, 9) for k in range(125)]
    assert sim.step_index == 500 and sim.time == 1.0


def test_a_rate_that_does_not_divide_the_physics_rate_is_rejected():
    with pytest.raises(ConfigError, match="rates.command_hz: 300 Hz must divide"):
        Clock(500.0).period(300.0, "rates.command_hz")


def test_random_streams_are_keyed_by_name_and_seed():
    a, b = RandomStreams(3), RandomStreams(3)
    assert a.generator("wind").random() == b.generator("wind").random()
    assert a.generator("wind").random() != a.generator("sensors").random()
    assert RandomStreams(4).generator("wind").random() != a.generator("wind").random()


def test_step_advances_one_tick_and_run_stops_on_time():
    sim = Simulation.from_scenario("controller", record=False)
    sim.step()
    assert sim.step_index == 10  # command generator at 50 Hz, nothing faster
    sim.run(0.014)  # 7 physics steps, not a whole tick: the run stops on time anyway
    assert sim.step_index == 17


def test_a_quiet_command_generator_is_called_near_its_switches_only_and_changes_nothing(
    monkeypatch,
):
    """quiet_until lets the ticks span from one switch of the waves to the next: far fewer
    calls than its 50 Hz samples, the same flight bit for bit as sampling every time."""
    import numpy as np

    from aeroswarm.stages.command import CommandGenerator, SquareWave, next_switch

    wave = SquareWave(high=2.0, low=-1.0, half_period=1.5, delay=0.5)
    assert next_switch(wave, 0.0) == 0.5 and next_switch(wave, 0.7) == 2.0
    assert next_switch(wave, 2.0) <= 2.0 + 1e-12  # at a switch: never a later one
    assert next_switch(3.0, 1.0) == float("inf")

    calls = []
    call = CommandGenerator.__call__
    monkeypatch.setattr(
        CommandGenerator, "__call__", lambda self, sim: (calls.append(1), call(self, sim))
    )

    def fly() -> np.ndarray:
        calls.clear()
        sim = Simulation.from_scenario("controller", drones=3, record=False, plots=False)
        sim.run(6.0)
        return sim.group.position_ned.copy()

    quiet = fly()
    quiet_calls = len(calls)
    monkeypatch.setattr(CommandGenerator, "quiet_until", lambda self, sim: 0.0)
    every = fly()
    assert len(calls) == 300  # 6 s at 50 Hz
    assert quiet_calls < 30
    assert np.array_equal(quiet, every)
