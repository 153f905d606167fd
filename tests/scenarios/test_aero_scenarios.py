"""The ``ground-effect`` and ``downwash`` scenarios: flown effects against their models."""

from __future__ import annotations

import pytest

from aeroswarm import Simulation
from aeroswarm.scenarios.types import scenario_builder


def summary(scenario: str, *sets: str) -> dict:
    sim = Simulation.from_scenario(scenario, sets=[*sets, "plots=false"])
    sim.run()
    return scenario_builder(scenario).summarize(sim, sim.config, sim.recording)


def test_ground_effect_rotor_speeds_follow_cheeseman_bennett():
    result = summary("ground-effect", "duration=3")["ground_effect"]
    assert result["heights_r"][:4] == pytest.approx([1.0, 2.0, 4.0, 8.0])
    for flown, model in zip(result["rotor_speed_ratio"], result["model_ratio"], strict=True):
        assert flown == pytest.approx(model, abs=2e-4)
    assert result["rotor_speed_ratio"][0] < 0.98 < 0.9999 < result["rotor_speed_ratio"][-1]


def test_downwash_dips_the_lower_drone_as_the_model_predicts():
    sets = ("duration=6", "downwash.half_length=1.0")
    result = summary("downwash", *sets)["downwash"]
    assert result["peak_downwash_m_s"] == pytest.approx(result["predicted_downwash_m_s"], rel=0.05)
    assert result["altitude_dip_m"] > 0.005
    assert result["altitude_dip_m"] == pytest.approx(result["predicted_dip_m"], rel=0.5)
    calm = summary("downwash", *sets, "aero.downwash=false")["downwash"]
    assert calm["altitude_dip_m"] < 0.1 * result["altitude_dip_m"]
    assert calm["peak_downwash_m_s"] is None
