"""Loading scenarios: built-in names or YAML paths, ``--set`` overrides, clear errors.

Every failure raises :class:`aeroswarm.errors.ConfigError` with one line that names
the field and what it accepts, e.g. ``preset: must be one of 'swarmlab', 'crazyflie'
(got 'banana')``.
"""

from __future__ import annotations

import contextlib
import math
from importlib import resources
from pathlib import Path
from typing import Any

import yaml
from pydantic import BaseModel, ValidationError

from aeroswarm.config.base import merge
from aeroswarm.config.validation_errors import describe_validation_error
from aeroswarm.config.yaml_input import load_yaml
from aeroswarm.errors import ConfigError
from aeroswarm.scenarios.catalog import SCENARIO_PACKAGE, builtin_scenarios
from aeroswarm.scenarios.schema import ScenarioConfig
from aeroswarm.scenarios.types import SCENARIO_TYPES


def _read_yaml(text: str, source: str) -> dict[str, Any]:
    try:
        data = load_yaml(text, source)
    except yaml.YAMLError as error:
        mark = getattr(error, "problem_mark", None)
        where = f" at line {mark.line + 1}, column {mark.column + 1}" if mark else ""
        problem = getattr(error, "problem", None) or "cannot be parsed"
        raise ConfigError(f"{source}: not valid YAML{where}: {problem}") from None
    if data is None:
        return {}
    if not isinstance(data, dict):
        raise ConfigError(f"{source}: a scenario file must be a mapping of keys to values")
    return data


def scenario_source(name_or_path: str | Path) -> tuple[dict[str, Any], str]:
    """The raw mapping of a built-in scenario or a YAML file, and where it came from."""
    text = str(name_or_path)
    if text in builtin_scenarios():
        entry = resources.files(SCENARIO_PACKAGE).joinpath(f"{text}.yaml")
        return _read_yaml(entry.read_text(), f"scenario {text}"), text
    path = Path(text)
    if path.suffix in {".yaml", ".yml"} or path.exists():
        if not path.is_file():
            raise ConfigError(f"scenario file {text!r} not found")
        try:
            content = path.read_text(encoding="utf-8")
        except UnicodeDecodeError:
            raise ConfigError(f"scenario file {text!r}: not a text file in UTF-8") from None
        except OSError as error:
            raise ConfigError(
                f"scenario file {text!r}: cannot be read ({error.strerror})"
            ) from None
        return _read_yaml(content, str(path)), str(path)
    names = ", ".join(builtin_scenarios())
    raise ConfigError(
        f"scenario {text!r} not found; built-in scenarios: {names} (or a path to a YAML file)"
    )


def parse_override(text: str) -> tuple[list[str], Any]:
    """Split ``a.b=value`` into its key path and YAML-parsed value."""
    if "=" not in text:
        raise ConfigError(f"--set {text!r}: expected key=value, e.g. --set drones=10")
    key, raw = text.split("=", 1)
    path = key.strip().split(".")
    if not all(path):
        raise ConfigError(f"--set {text!r}: empty key")
    try:
        value = load_yaml(raw, f"--set {key.strip()}") if raw.strip() else ""
    except yaml.YAMLError:
        value = raw
    if isinstance(value, str):  # PyYAML reads "1e3" as text; a number is meant
        with contextlib.suppress(ValueError):
            value = float(value)
    return path, value


def apply_override(data: dict[str, Any], path: list[str], value: Any) -> None:
    """Set ``data[path[0]][path[1]]… = value``, creating mappings on the way.

    An optional section switched on with ``true`` (``--set battery=true``) takes keys
    of its own after it (``--set battery.capacity=0.1``), and keys set before it stay.
    """
    node = data
    for depth, part in enumerate(path[:-1]):
        child = node.get(part)
        if not isinstance(child, dict):
            if child is not None and child is not True:
                where = ".".join(path[: depth + 1])
                raise ConfigError(f"--set {'.'.join(path)}: {where} is not a section")
            child = {}
            node[part] = child
        node = child
    if value is True and isinstance(node.get(path[-1]), dict):
        return  # the section is on already, with keys of its own
    node[path[-1]] = value


def load_scenario(
    name_or_path: str | Path,
    sets: list[str] | None = None,
    overrides: dict[str, Any] | None = None,
) -> ScenarioConfig:
    """Resolve a scenario: file or built-in, its ``by_vehicle`` part for the chosen vehicle,
    then nested ``overrides``, then ``--set`` strings (the user's keys always win)."""
    data, source = scenario_source(name_or_path)
    user = merge({}, overrides or {})
    for text in sets or []:
        path, value = parse_override(text)
        apply_override(user, path, value)
    by_vehicle = data.pop("by_vehicle", None) or {}
    if not isinstance(by_vehicle, dict):
        raise ConfigError(f"{source}: by_vehicle must map a vehicle to its keys")
    vehicle = str(user.get("vehicle", data.get("vehicle", "quadcopter")))  # validated below
    return validate(merge(merge(data, by_vehicle.get(vehicle) or {}), user))


def validate(data: dict[str, Any]) -> ScenarioConfig:
    """The validated configuration, its vehicle groups resolved (so their errors show now)."""
    if "scenario" not in data:
        raise ConfigError(
            f"scenario: required; it names the scenario type ({', '.join(SCENARIO_TYPES.names())})"
            ": `scenario: flocking` alone is a valid file, `aeroswarm show flocking` prints "
            "all its keys"
        )
    try:
        config = ScenarioConfig.model_validate(data)
    except ValidationError as error:
        raise ConfigError(describe_validation_error(error, ScenarioConfig.complete())) from None
    config.group_configs()
    return config


# -- showing a configuration ------------------------------------------------------------


def dump_yaml(config: ScenarioConfig) -> str:
    """The resolved configuration as YAML (what a run folder's config.yaml holds)."""
    return yaml.safe_dump(config.model_dump(mode="json"), sort_keys=False, allow_unicode=True)


def annotated_yaml(config: ScenarioConfig) -> str:
    """The resolved configuration as YAML with each field's unit and description."""
    lines: list[str] = []
    _annotate(config, 0, lines)
    return "\n".join(lines) + "\n"


def _unit(field: Any) -> str | None:
    extra = field.json_schema_extra if isinstance(field.json_schema_extra, dict) else {}
    return extra.get("unit")


def key_unit(config: BaseModel, key: str) -> str | None:
    """The unit of a configuration key (``swarm.olfati_saber.distance`` → ``m``); None for
    a key without one (``preset``, a count) or not in ``config``."""
    *sections, name = key.split(".")
    model: Any = config
    for part in sections:
        model = getattr(model, part, None)
    field = type(model).model_fields.get(name) if isinstance(model, BaseModel) else None
    unit = _unit(field) if field is not None else None
    return unit if unit and unit != "-" else None


def _annotate(model: BaseModel, indent: int, lines: list[str]) -> None:
    pad = "  " * indent
    for name, field in type(model).model_fields.items():
        value = getattr(model, name)
        unit = _unit(field)
        note = " ".join(
            part
            for part in (f"[{unit}]" if unit and unit != "-" else "", field.description or "")
            if part
        )
        comment = f"  # {note}" if note else ""
        if isinstance(value, BaseModel):
            lines.append(f"{pad}{name}:{comment}")
            _annotate(value, indent + 1, lines)
            continue
        dumped = _plain(value)
        if isinstance(dumped, dict) and dumped:
            lines.append(f"{pad}{name}:{comment}")
            for key, item in dumped.items():
                lines.append(f"{pad}  {key}: {_flow(item)}")
            continue
        lines.append(f"{pad}{name}: {_flow(dumped)}{comment}")


def _plain(value: Any) -> Any:
    """``value`` with every model in it (in lists and mappings too) as plain data."""
    if isinstance(value, BaseModel):
        return value.model_dump(mode="json")
    if isinstance(value, list | tuple):
        return [_plain(item) for item in value]
    if isinstance(value, dict):
        return {key: _plain(item) for key, item in value.items()}
    return value


def _flow(value: Any) -> str:
    if isinstance(value, tuple):
        value = list(value)
    return (
        yaml.safe_dump(
            value, default_flow_style=True, allow_unicode=True, sort_keys=False, width=math.inf
        )
        .strip()
        .removesuffix("\n...")
        .removesuffix("...")
        .strip()
    )
