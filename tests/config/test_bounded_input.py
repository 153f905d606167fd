"""Hostile or careless input is refused quickly, with bounded messages that say what fits."""

import time

import pytest

from aeroswarm import ConfigError, load_scenario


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
