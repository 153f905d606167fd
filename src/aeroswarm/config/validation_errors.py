"""One-line messages for pydantic validation errors: the field, and what it accepts."""

from __future__ import annotations

import reprlib
import types
import typing
from typing import Any

from pydantic import BaseModel, ValidationError


def _model_at(root: type[BaseModel], path: tuple) -> type[BaseModel] | None:
    """The model class that holds the field at ``path`` (None if not a model)."""
    model: Any = root
    for part in path:
        if not (isinstance(model, type) and issubclass(model, BaseModel)):
            return None
        if isinstance(part, int):  # an item of a list of models: the same model
            continue
        field = model.model_fields.get(str(part))
        if field is None:
            return None
        model = _model_type(field.annotation)
    return model if isinstance(model, type) and issubclass(model, BaseModel) else None


def _model_type(annotation: Any) -> Any:
    """The model in ``annotation`` (``Model``, ``Model | None``, ``list[Model]``), or None."""
    if isinstance(annotation, type) and issubclass(annotation, BaseModel):
        return annotation
    origin = typing.get_origin(annotation)
    if origin in (typing.Union, types.UnionType, list):
        for argument in typing.get_args(annotation):
            found = _model_type(argument)
            if found is not None:
                return found
    return None


def _field_path(location: tuple) -> str:
    """``("groups", 0, "drones")`` → ``groups[0].drones`` (pydantic's union tags dropped)."""
    path = ""
    for part in location:
        if isinstance(part, int):
            path += f"[{part}]"
            continue
        text = str(part)
        if text.startswith(("function-", "union[")) or text in _UNION_TAGS:
            continue
        path += f".{text}" if path else text
    return path or "(top level)"


_UNION_TAGS = {"SquareWave", "float", "int", "str", "literal['all']"}


MAX_PROBLEMS = 10  # lines of one message; the others are counted
MAX_EXCERPT = 80  # characters of a value quoted in a message

_REPR = reprlib.Repr()  # keyword arguments only from Python 3.12
_REPR.maxlevel, _REPR.maxlist, _REPR.maxtuple, _REPR.maxdict = 3, 8, 8, 6
_REPR.maxstring = _REPR.maxother = MAX_EXCERPT


def excerpt(value: Any) -> str:
    """``repr(value)``, at most MAX_EXCERPT characters (…) and never built in full."""
    text = _REPR.repr(value)
    return text if len(text) <= MAX_EXCERPT else text[: MAX_EXCERPT - 1] + "…"


def describe_validation_error(
    error: ValidationError, root: type[BaseModel], prefix: str = ""
) -> str:
    """One line per field with a problem (at most MAX_PROBLEMS, then how many more), the
    fields under ``prefix``; a union's alternatives are one problem, its first."""
    by_field: dict[str, dict[str, Any]] = {}
    for problem in error.errors(include_url=False):
        by_field.setdefault(_field_path(problem["loc"]), problem)
    lines = [prefix + _describe(problem, root) for problem in by_field.values()]
    more = len(lines) - MAX_PROBLEMS
    if more > 0:
        lines = [*lines[:MAX_PROBLEMS], f"and {more} more problem{'s' * (more > 1)}"]
    return "\n".join(lines)


def _describe(problem: dict[str, Any], root: type[BaseModel]) -> str:
    location = tuple(problem["loc"])
    field = _field_path(location)
    kind = problem["type"]
    given = excerpt(problem.get("input"))
    context = problem.get("ctx") or {}
    if kind == "extra_forbidden":
        parent = _model_at(root, location[:-1])
        allowed = ", ".join(parent.model_fields) if parent else "see `aeroswarm show`"
        return f"{field}: unknown key; allowed keys here: {allowed}"
    if kind == "literal_error":
        return f"{field}: must be one of {context.get('expected', '')} (got {given})"
    bounds = {
        "greater_than": ">",
        "greater_than_equal": "≥",
        "less_than": "<",
        "less_than_equal": "≤",
    }
    if kind in bounds:
        limit = next(iter(context.values()), "")
        limit = f"{limit:g}" if isinstance(limit, int | float) else limit
        return f"{field}: must be {bounds[kind]} {limit} (got {given})"
    if kind == "missing":
        return f"{field}: required but not given"
    if kind == "finite_number":
        return f"{field}: must be a finite number (got {given})"
    if kind in ("model_type", "model_attributes_type", "dict_type"):
        model = _model_at(root, location)
        if model is not None:
            keys = ", ".join(model.model_fields)
            return f"{field}: must be a mapping with the keys {keys} (got {given})"
    if kind == "too_short":
        least = context.get("min_length", 1)
        return f"{field}: must have at least {least} item{'s' * (least > 1)} (got {given})"
    message = problem["msg"]
    message = message[len("Value error, ") :] if message.startswith("Value error, ") else message
    return f"{field}: {message[0].lower() + message[1:]} (got {given})"
