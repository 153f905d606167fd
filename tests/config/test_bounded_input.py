"""Hostile or careless input is refused quickly, with bounded messages that say what fits."""

import math
import time

import pytest

from aeroswarm import ConfigError, load_scenario
from aeroswarm.config.validation_errors import MAX_EXCERPT, MAX_PROBLEMS


def billion_laughs() -> str:
    """A YAML flow list of nine levels of nine-fold aliases: 9⁹ values when expanded."""
    levels = ["&a0 [1, 1, 1, 1, 1, 1, 1, 1, 1]"]
    levels += [f"&a{i} [{', '.join([f'*a{i - 1}'] * 9)}]" for i in range(1, 9)]
    return f"[{', '.join(levels)}]"


def refused(name: str = "flocking", **kwargs) -> str:
    with pytest.raises(ConfigError) as error:
        load_scenario(name, **kwargs)
    return str(error.value)


def test_an_alias_bomb_in_a_file_is_refused_before_it_expands(tmp_path):
    path = tmp_path / "bomb.yaml"
    path.write_text(f"scenario: flocking\nstart:\n  scatter: {billion_laughs()}\n")
    began = time.perf_counter()
    message = refused(str(path))
    assert time.perf_counter() - began < 5
    assert message.startswith(f"{path}: the YAML expands to more than 100,000 values")


def test_an_alias_bomb_in_a_set_value_is_refused():
    message = refused(sets=[f"start.scatter={billion_laughs()}"])
    assert message.startswith("--set start.scatter: the YAML expands to more than 100,000 values")


def test_an_alias_inside_its_own_anchor_is_refused(tmp_path):
    path = tmp_path / "loop.yaml"
    path.write_text("scenario: flocking\nstart:\n  scatter: &loop [*loop]\n")
    assert refused(str(path)) == f"{path}: a YAML alias refers to its own anchor"


def test_a_few_aliases_still_work(tmp_path):
    path = tmp_path / "fleet.yaml"
    path.write_text(
        "scenario: controller\nstart: &start {altitude: 5.0}\n"
        "groups: [{drones: 2, start: *start}, {drones: 3, start: *start}]\n"
    )
    config = load_scenario(str(path))
    assert [spec.start for spec in config.groups] == [{"altitude": 5.0}] * 2


def test_a_long_value_is_quoted_in_an_excerpt():
    message = refused(sets=["start.scatter=" + "x" * 10_000])
    assert message.startswith("start.scatter: input should be a valid number")
    quoted = message[message.index("(got ") + 5 : -1]
    assert len(quoted) <= MAX_EXCERPT and "..." in quoted


@pytest.mark.parametrize("key", ["duration", "start.altitude", "rates.physics_hz", "seed"])
@pytest.mark.parametrize("value", ["nan", "inf", "-inf", ".nan", ".inf"])
def test_a_non_finite_number_is_refused(key, value):
    got = value.lstrip(".")
    assert refused(sets=[f"{key}={value}"]) == f"{key}: must be a finite number (got {got})"


@pytest.mark.parametrize(
    "key", ["swarm.speed_max", "swarm.acceleration_max", "swarm.communication.radio_range"]
)
def test_a_no_limit_field_takes_inf_but_not_nan(key):
    config = load_scenario("flocking", sets=[f"{key}=inf"])
    section, *rest = key.split(".")
    value = getattr(config, section)
    for part in rest:
        value = getattr(value, part)
    assert value == math.inf
    assert (
        refused(sets=[f"{key}=nan"]) == f"{key}: must be a number, or .inf for no limit (got nan)"
    )


def test_an_empty_group_list_is_refused():
    assert refused(sets=["groups=[]"]) == "groups: must have at least 1 item (got [])"


def test_a_shape_given_as_a_list_names_its_keys():
    assert refused(sets=["obstacles={spheres: [[0, 0]]}"]) == (
        "obstacles.spheres[0]: must be a mapping with the keys north, east, altitude, radius "
        "(got [0, 0])"
    )


def test_a_file_without_a_scenario_type_shows_a_minimal_one(tmp_path):
    path = tmp_path / "mine.yaml"
    path.write_text("drones: 10\n")
    message = refused(str(path))
    assert message.startswith("scenario: required; it names the scenario type (controller, ")
    assert "`scenario: flocking` alone is a valid file, `aeroswarm show flocking`" in message
    minimal = tmp_path / "minimal.yaml"
    minimal.write_text("scenario: flocking\n")
    assert load_scenario(str(minimal)).scenario == "flocking"


def test_every_problem_is_listed_one_per_line():
    message = refused(sets=["drones=0", "duration=-1", "seed=-1"])
    assert sorted(message.splitlines()) == [
        "drones: must be ≥ 1 (got 0)",
        "duration: must be > 0 (got -1)",
        "seed: must be ≥ 0 (got -1)",
    ]


def test_many_problems_are_listed_up_to_a_bound():
    keys = ["altitude", "spacing", "scatter"] + [f"x{i}" for i in range(MAX_PROBLEMS)]
    lines = refused(sets=[f"start.{key}=-1" for key in keys]).splitlines()
    assert len(lines) == MAX_PROBLEMS + 1
    assert lines[-1] == f"and {len(keys) - MAX_PROBLEMS} more problems"


@pytest.mark.parametrize(
    ("key", "message"),
    [("vehicle", "input should be a valid string"), ("preset", "input should be a valid string"),
     ("city.preset", "must be one of 'book', 'swarmlab' or 'empty'")],
)  # fmt: skip
@pytest.mark.parametrize("value", ["[]", "{}", "[quadcopter]"])
def test_a_vehicle_or_preset_that_is_not_a_name_is_refused(key, message, value):
    """A list or a mapping where a preset's name goes (found by the random --set test:
    the presets were looked up before validation and crashed with TypeError)."""
    assert refused("controller", sets=[f"{key}={value}"]).startswith(f"{key}: {message} (got ")


def test_a_file_that_is_not_utf8_text_is_refused(tmp_path):
    path = tmp_path / "binary.yaml"
    path.write_bytes(b"\xff\xfe\x00scenario")
    assert refused(str(path)) == f"scenario file {str(path)!r}: not a text file in UTF-8"
