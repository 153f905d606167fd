"""The GUI's run sessions, without a browser: set-up validation, pacing, live controls."""

from __future__ import annotations

import json
import math
import time

import numpy as np
import pytest

from aeroswarm.errors import ConfigError
from aeroswarm.gui.session import GUI_LIMITS, GUI_SCENARIOS, RunSession, SetupChoices
from aeroswarm.scenarios.loading import load_scenario


def fast_flock(**changes) -> SetupChoices:
    values = {"scenario": "flocking", "drones": 12, "fidelity": "fast", "duration": 6.0}
    return SetupChoices(**{**values, **changes})


@pytest.mark.parametrize(
    ("changes", "field"),
    [
        ({"drones": 0}, "drones"),
        ({"drones": 5_000_000}, "drones"),
        ({"drones": float("nan")}, "drones"),
        ({"drones": 2.5}, "drones: must be a whole number"),
        ({"duration": 1e6}, "duration: must be between 0.1 and 3,600 s"),
        ({"wind_speed": 80.0}, "wind speed: must be between 0 and 50 m/s"),
        ({"seed": -1}, "seed"),
        ({"scenario": "wind-tunnel"}, "scenario"),
        ({"duration": -1.0}, "duration"),
        ({"turbulence": "storm"}, "wind.turbulence"),
        ({"aero": "some"}, "aero"),
        ({"vehicle": "fixed-wing", "autopilot": "position"}, "autopilot"),
    ],
)
def test_bad_set_up_names_the_field(changes, field, tmp_path):
    with pytest.raises(ConfigError, match=field.replace(".", r"\.")):
        RunSession(fast_flock(**changes), tmp_path)
    assert not any(tmp_path.iterdir())  # nothing written


def test_gui_limits_lie_within_the_schemas():
    from aeroswarm.scenarios.schema import ScenarioConfig
    from aeroswarm.world.wind import WindConfig

    fields = {**ScenarioConfig.model_fields, "wind_speed": WindConfig.model_fields["speed"]}
    for name, (least, most, _) in GUI_LIMITS.items():
        bounds = {k: getattr(m, k) for m in fields[name].metadata for k in ("ge", "gt", "le")
                  if getattr(m, k, None) is not None}  # fmt: skip
        assert least >= bounds.get("ge", -math.inf) and least > bounds.get("gt", -math.inf)
        assert most <= bounds.get("le", math.inf) and math.isfinite(most)


@pytest.mark.parametrize("scenario", GUI_SCENARIOS)
def test_defaults_are_those_of_aeroswarm_run(scenario):
    gui = SetupChoices.defaults(scenario).config().model_dump(exclude={"video"})
    assert gui == load_scenario(scenario).model_dump(exclude={"video"})
    fixed_wing = SetupChoices.defaults(scenario, vehicle="fixed-wing").config()
    assert fixed_wing == load_scenario(
        scenario, overrides={"vehicle": "fixed-wing", "video": False}
    )


def test_the_dataclass_defaults_are_flockings():
    assert SetupChoices() == SetupChoices.defaults("flocking")


def test_choices_reach_the_configuration():
    config = SetupChoices(scenario="path-manager", path_type="dubins", city=True).config()
    assert config.path_type == "dubins" and config.city is not None
    config = fast_flock(algorithm="vicsek", obstacles=False).config()
    assert config.algorithm == "vicsek" and not config.obstacles.spheres
    assert config.vehicle_model.group_name == "point_masses" and config.drones == 12


def test_a_run_goes_to_the_end_and_writes_its_folder(tmp_path):
    session = RunSession(fast_flock(), tmp_path)
    session.set_speed_factor(None)
    session.start()
    assert session.wait(120)
    assert session.sim.time == pytest.approx(6.0)
    folder = session.result.folder
    summary = json.loads((folder / "summary.json").read_text())
    assert summary["interrupted"] is False and summary["drones"] == 12
    assert (folder / "recording.h5").is_file() and (folder / "metrics.csv").is_file()
    assert len(session.history.time) > 100 and "order" in session.history.series


def test_real_time_pacing_pause_and_resume(tmp_path):
    session = RunSession(fast_flock(duration=30.0), tmp_path)
    session.start()
    time.sleep(1.5)
    paced = session.sim.time
    assert 0.7 < paced < 2.3  # real time (the first chunk may wait for compiled kernels)
    session.pause()
    time.sleep(0.3)
    frozen = session.sim.time
    time.sleep(0.6)
    assert session.sim.time == frozen
    session.resume()
    session.set_speed_factor(5.0)
    time.sleep(1.0)
    assert session.sim.time > frozen + 2.0
    result = session.stop()
    assert json.loads((result.folder / "summary.json").read_text())["interrupted"] is True


def test_live_wind_and_flock_controls_take_effect(tmp_path):
    session = RunSession(fast_flock(duration=20.0, wind_speed=4.0), tmp_path)
    session.set_speed_factor(2.0)
    session.start()
    time.sleep(0.5)
    session.set_wind_level(50.0)
    session.set_gust_level(0.0)
    session.set_wind_direction(270.0)  # from the west: blows east
    session.steer(heading_deg=90.0, speed=4.0)
    session.set_spacing(12.0)
    time.sleep(0.5)
    assert session.wind.level_pct == 50.0 and session.wind.gust_level_pct == 0.0
    np.testing.assert_allclose(session.wind.reference_velocity_ned, [0.0, 4.0, 0.0], atol=1e-12)
    wind = session.sim.group.wind_ned
    assert np.all(wind[:, 1] > 0) and np.allclose(wind[:, 0], 0.0, atol=1e-9)  # no gusts now
    assert session.flock.heading_deg == pytest.approx(90.0)
    assert session.flock.spacing == 12.0
    session.stop()


def test_controls_that_do_not_apply_say_why(tmp_path):
    session = RunSession(SetupChoices(scenario="controller", drones=1, duration=2.0,
                                      wind_speed=0.0, turbulence="none"), tmp_path)  # fmt: skip
    with pytest.raises(ConfigError, match="only flocking runs"):
        session.steer(heading_deg=10.0)
    with pytest.raises(ConfigError, match="no wind"):
        session.set_wind_level(20.0)
    with pytest.raises(ConfigError, match="speed factor"):
        session.set_speed_factor(0.0)
    session.stop()
    assert session.result is not None


def test_the_aero_choice_switches_every_effect_of_the_quadcopters():
    choices = SetupChoices(scenario="controller", drones=2, aero="all")
    aero = choices.config().aero
    assert aero.rotor_drag and aero.ground_effect and aero.downwash and aero.battery_sag
    assert SetupChoices(scenario="controller", drones=2).config().aero.flags == 0
