"""Random ``--set`` assignments through the real entry point: a run, or exit 2 and an error.

The error is one line per wrong field, with no traceback and no run folder. The keys are
every field of the complete schema and its sections; the values are numbers of every
size, NaN and ±inf, text, empty lists and mappings, and values like each key's own. The
keys that fix the size and the kernels of the run (how long, how many drones, which
vehicle) stay at a 0.1 s run of one point mass, so an example costs a fraction of a second.
"""

from __future__ import annotations

import contextlib
import io
import signal
import typing

import yaml
from hypothesis import HealthCheck, event, given, settings
from hypothesis import strategies as st
from pydantic import BaseModel

from aeroswarm.cli import main
from aeroswarm.scenarios.loading import load_scenario
from aeroswarm.scenarios.schema import ScenarioConfig

BASE = [
    f"--set={key}"
    for key in ("duration=0.1", "drones=1", "fidelity=fast", "plots=false", "video=false")
]
FIXED = ("scenario", "duration", "drones", "groups", "vehicle", "fidelity", "integrator")


def _models(annotation: typing.Any) -> list[type[BaseModel]]:
    if isinstance(annotation, type) and issubclass(annotation, BaseModel):
        return [annotation]
    return [model for part in typing.get_args(annotation) for model in _models(part)]


def schema_fields(model: type[BaseModel], prefix: str = "") -> dict[str, typing.Any]:
    """Every ``--set`` key of ``model`` and its annotation: its fields and its sections'."""
    fields = {}
    for name, field in model.model_fields.items():
        fields[prefix + name] = field.annotation
        if typing.get_origin(field.annotation) is list:
            continue  # a list's items have no key of their own
        for section in _models(field.annotation)[:1]:
            fields |= schema_fields(section, f"{prefix}{name}.")
    return fields


def _flat(data: dict, prefix: str = "") -> dict[str, typing.Any]:
    flat = {}
    for key, value in data.items():
        flat[prefix + key] = value
        if isinstance(value, dict):
            flat |= _flat(value, f"{prefix}{key}.")
    return flat


FIELDS = {
    key: annotation
    for key, annotation in schema_fields(ScenarioConfig.complete()).items()
    if key.split(".")[0] not in FIXED
}
KEYS = sorted(FIELDS)
DEFAULTS = _flat(load_scenario("controller", sets=["fidelity=fast"]).model_dump(mode="json"))


def _options(annotation: typing.Any) -> list:
    """The values a Literal (or bool) in ``annotation`` allows."""
    if annotation is bool:
        return [True, False]
    if typing.get_origin(annotation) is typing.Literal:
        return list(typing.get_args(annotation))
    return [option for part in typing.get_args(annotation) for option in _options(part)]


def plausible(key: str) -> st.SearchStrategy:
    """Values like the key's own: its default, scaled if a number, and its allowed options."""
    default = DEFAULTS.get(key)
    choices = [st.just(default)]
    if isinstance(default, int | float) and not isinstance(default, bool):
        choices.append(st.floats(0, 10).map(lambda factor: default * factor))
    if options := _options(FIELDS[key]):
        choices.append(st.sampled_from(options))
    return st.one_of(choices)


numbers = st.one_of(
    st.integers(min_value=-(10**20), max_value=10**20),
    st.floats(allow_nan=True, allow_infinity=True),
    st.sampled_from([0, -1, 1e-300, 1e300, 10**7]),
)
values = st.recursive(
    st.one_of(numbers, st.booleans(), st.none(), st.text(max_size=300)),
    lambda inner: st.lists(inner, max_size=4) | st.dictionaries(st.text(max_size=8), inner),
    max_leaves=6,
)


def as_text(value: typing.Any) -> str:
    """The ``--set`` text of ``value``: YAML in flow style (a float as Python writes it)."""
    if isinstance(value, float):
        return repr(value)
    return yaml.safe_dump(value, default_flow_style=True, width=10**6).removesuffix("\n...\n")


@settings(
    max_examples=80, deadline=None, database=None, suppress_health_check=[HealthCheck.too_slow]
)
@given(
    assignments=st.lists(
        st.sampled_from(KEYS).flatmap(lambda key: st.tuples(st.just(key), values | plausible(key))),
        min_size=1,
        max_size=3,
    )
)
def test_random_sets_run_or_exit_2_with_one_error(tmp_path_factory, assignments):
    out = tmp_path_factory.mktemp("run") / "run"
    sets = [part for key, value in assignments for part in ("--set", f"{key}={as_text(value)}")]
    stderr = io.StringIO()
    handlers = signal.getsignal(signal.SIGINT), signal.getsignal(signal.SIGTERM)
    try:
        with contextlib.redirect_stderr(stderr), contextlib.redirect_stdout(io.StringIO()):
            main(["run", "controller", "-q", "--out", str(out), *BASE, *sets])
        code = 0
    except SystemExit as exit_:
        code = exit_.code
    finally:
        signal.signal(signal.SIGINT, handlers[0])
        signal.signal(signal.SIGTERM, handlers[1])
    message = stderr.getvalue()
    event(f"exit {code}")
    if code == 0:
        assert (out / "summary.json").is_file(), message
    else:
        assert code == 2, message
        assert message.startswith("error: ") and "Traceback" not in message, message
        assert len(message.splitlines()) <= 11, message
        assert not out.exists(), message
