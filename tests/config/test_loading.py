"""Scenario loading: built-ins, files, overrides, presets, and one-line errors."""

import pytest

from aeroswarm import ConfigError, load_scenario
from aeroswarm.scenarios.loading import annotated_yaml, builtin_scenarios, dump_yaml, parse_override


def test_builtin_controller_defaults():
    config = load_scenario("controller")
    assert (config.scenario, config.drones, config.autopilot, config.preset) == (
        "controller",
        1,
        "velocity",
        "swarmlab",
    )
    assert config.quadcopter.mass == 0.296
    assert "controller" in builtin_scenarios()


def test_preset_fills_vehicle_and_limits_and_given_keys_win():
    config = load_scenario("controller", sets=["preset=crazyflie", "quadcopter.mass=0.03"])
    assert config.quadcopter.mass == 0.03
    assert config.quadcopter.layout == "x"
    assert config.limits.tilt_max_deg == 30.0


def test_set_values_are_parsed_as_yaml():
    assert parse_override("rates.physics_hz=1e3") == (["rates", "physics_hz"], 1000.0)
    assert parse_override("plots=false") == (["plots"], False)
    config = load_scenario("controller", sets=["command.velocity_n=2.5", "drones=4"])
    assert config.command == {"velocity_n": 2.5} and config.drones == 4


@pytest.mark.parametrize(
    "sets", [["battery=true", "battery.capacity=0.1"], ["battery.capacity=0.1", "battery=true"]]
)
def test_an_optional_section_switched_on_takes_keys_before_and_after(sets):
    config = load_scenario("controller", sets=sets)
    assert config.battery.capacity == 0.1
    assert config.battery.e0 == load_scenario("controller", sets=["battery=true"]).battery.e0


def test_a_key_below_a_switched_off_section_is_refused():
    with pytest.raises(ConfigError, match="battery is not a section"):
        load_scenario("controller", sets=["battery=false", "battery.capacity=0.1"])


def test_resolved_config_round_trips(tmp_path):
    config = load_scenario("controller", sets=["preset=crazyflie", "drones=3"])
    path = tmp_path / "config.yaml"
    path.write_text(dump_yaml(config))
    assert load_scenario(path) == config


def test_show_prints_units():
    text = annotated_yaml(load_scenario("controller"))
    assert "mass: 0.296  # [kg]" in text
    assert "physics_hz: 500.0  # [Hz]" in text


@pytest.mark.parametrize(
    ("sets", "message"),
    [
        (
            ["preset=banana"],
            "preset: must be one of 'swarmlab', 'crazyflie', 'hummingbird' or 'aerosonde'",
        ),
        (["preset=aerosonde"], "preset: 'aerosonde' is not a quadcopter preset; use swarmlab"),
        (["duration=-1"], "duration: must be > 0 (got -1)"),
        (["autopilot=banana"], "autopilot: must be one of 'attitude', 'velocity', 'acceleration',"),
        (["drones=0"], "drones: must be ≥ 1 (got 0)"),
        (["quadcopter.mass=-2"], "quadcopter.mass: must be > 0 (got -2)"),
        (["quadcopter.wings=2"], "quadcopter.wings: unknown key; allowed keys here: mass, inertia"),
        (["colour=red"], "colour: unknown key; allowed keys here: scenario, description"),
        (
            ["fidelity=fast", "autopilot=attitude"],
            "autopilot: 'attitude' is not an autopilot of a fast quadcopter; use velocity",
        ),
        (["vehicle=fixed-wing", "autopilot=velocity"], "autopilot: 'velocity' is not an autopi"),
        (["groups=[{vehicle: fixed-wing, preset: swarmlab}]"], "groups[0].preset: 'swarmlab' is"),
        (["groups=[{drones: 0}]"], "groups[0].drones: must be ≥ 1"),
        (["groups=[{name: a}, {name: a}]"], "groups: names must be unique"),
    ],
)
def test_bad_input_names_the_field_and_what_is_allowed(sets, message):
    with pytest.raises(ConfigError) as error:
        load_scenario("controller", sets=sets)
    assert str(error.value).startswith(message)
    assert "\n" not in str(error.value)


def test_unknown_scenario_lists_the_built_ins():
    with pytest.raises(
        ConfigError, match="scenario 'nosuch' not found; built-in scenarios: controller"
    ):
        load_scenario("nosuch")


def test_command_axes_must_belong_to_the_autopilot():
    from aeroswarm import Simulation

    with pytest.raises(
        ConfigError, match="command.roll_deg: not an axis of the velocity autopilot"
    ):
        Simulation.from_scenario("controller", sets=["command.roll_deg=5"])


def test_rates_must_divide_the_physics_rate():
    from aeroswarm import Simulation

    with pytest.raises(ConfigError, match="rates.command_hz: 300 Hz must divide"):
        Simulation.from_scenario("controller", rates={"command_hz": 300})


@pytest.mark.parametrize("name", sorted(builtin_scenarios()))
def test_show_prints_valid_yaml_for_every_builtin_scenario(name):
    """``aeroswarm show``: every value, lists of shapes and waypoints too, as YAML."""
    import yaml

    shown = yaml.safe_load(annotated_yaml(load_scenario(name)))
    assert shown["scenario"] == load_scenario(name).scenario
