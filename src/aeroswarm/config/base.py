"""Base class and field helper for every configuration model.

Every model forbids unknown keys and validates on assignment, so a typo in a YAML file
or a ``--set`` override is an error that names the field, never a silent default. Its
numbers must be finite, except a :data:`Limit`, where ``.inf`` means no limit.
Physical fields carry their unit in ``json_schema_extra['unit']``; ``aeroswarm show``
prints it next to the value.
"""

from __future__ import annotations

import math
from typing import Annotated, Any

from pydantic import BaseModel, BeforeValidator, ConfigDict, Field, create_model


class StrictModel(BaseModel):
    """A pydantic model that rejects unknown keys, NaN and ±inf, and re-validates on
    assignment."""

    model_config = ConfigDict(extra="forbid", validate_assignment=True, allow_inf_nan=False)


def _not_nan(value: Any) -> Any:
    if isinstance(value, float) and math.isnan(value):
        raise ValueError("must be a number, or .inf for no limit")
    return value


Limit = Annotated[float, Field(allow_inf_nan=True), BeforeValidator(_not_nan)]
"""A float field where ``.inf`` (YAML; ``inf`` in ``--set``) means no limit; NaN is refused."""


def quantity(default: Any, unit: str, description: str, **constraints: Any) -> Any:
    """A model field with a unit and a one-line description (constraints as in ``Field``)."""
    return Field(default, description=description, json_schema_extra={"unit": unit}, **constraints)


def merge(data: dict[str, Any], overrides: dict[str, Any]) -> dict[str, Any]:
    """Deep-merge nested ``overrides`` into a copy of ``data``."""
    merged = dict(data)
    for key, value in overrides.items():
        if isinstance(value, dict) and isinstance(merged.get(key), dict):
            merged[key] = merge(merged[key], value)
        else:
            merged[key] = value
    return merged


class AssembledModel(StrictModel):
    """A model whose complete class also has the fields that packages register.

    A subclass defines the fields every configuration has, and :meth:`complete`, which
    returns the class with the registered sections added (built by
    :func:`assemble`, rebuilt whenever a registration adds one). ``Model(...)`` and
    ``Model.model_validate(...)`` on the subclass build its complete class, so code and
    users never meet the incomplete one; instances pickle by their values.
    """

    @classmethod
    def complete(cls) -> type[AssembledModel]:
        raise NotImplementedError

    def __new__(cls, *args: Any, **kwargs: Any) -> AssembledModel:
        if "__assembled__" not in cls.__dict__:
            cls = cls.complete()
        return super().__new__(cls)

    @classmethod
    def model_validate(cls, obj: Any, **kwargs: Any) -> AssembledModel:
        if "__assembled__" not in cls.__dict__:
            return cls.complete().model_validate(obj, **kwargs)
        return super().model_validate(obj, **kwargs)

    def __reduce__(self) -> tuple:
        base = type(self).__bases__[0]
        return _revalidate, (base, self.model_dump())


def _revalidate(model: type[AssembledModel], data: dict[str, Any]) -> AssembledModel:
    return model.model_validate(data)


def assemble(base: type[AssembledModel], fields: dict[str, Any]) -> type[AssembledModel]:
    """The complete class of ``base``: its fields and ``fields`` (name → (type, Field))."""
    model = create_model(base.__name__, __base__=base, __module__=base.__module__, **fields)
    model.__assembled__ = True
    model.__doc__ = base.__doc__
    return model
