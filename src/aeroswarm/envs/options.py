"""The keyword arguments of the quadcopter environments: action levels, domain
randomisation, observation options, and how a group of N drones is built for them."""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, replace
from typing import Any

import numpy as np

from aeroswarm.control.autopilots import build_group, default_sections
from aeroswarm.control.quadcopter.body_rate import (
    THRUST_ATTITUDE,
    THRUST_BODY_RATES,
    BodyRateController,
)
from aeroswarm.errors import ConfigError
from aeroswarm.vehicles import VEHICLES
from aeroswarm.vehicles.kinds import GroupSetup
from aeroswarm.vehicles.quadcopter.aero import AeroConfig
from aeroswarm.vehicles.quadcopter.group import QuadcopterGroup
from aeroswarm.vehicles.quadcopter.parameters import update_derived_physics
from aeroswarm.world.wind import WindConfig

ACTIONS = ("rotor_speeds", "thrust_body_rates", "attitude", "velocity")
"""The action levels, lowest first (the autopilot below each runs inside the kernel)."""

_CASCADE_MODE = {"rotor_speeds": "rotors", "velocity": "velocity"}
_BODY_MODE = {"thrust_body_rates": THRUST_BODY_RATES, "attitude": THRUST_ATTITUDE}
RANDOMIZED = ("mass", "inertia", "thrust_coefficient", "drag_area", "rotor_time_constant", "wind")
"""The ``domain_randomization`` keys: fractions f (each drawn in [1 − f, 1 + f] × nominal at
every reset), except ``wind``, a steady horizontal wind of up to this speed [m/s]."""


@dataclass(frozen=True)
class ObservationOptions:
    """``frame``: ``world`` (NED) or ``body`` (the position error and velocity rotated into
    the body frame); ``rotor_speeds``: append Ω/Ω_max (4)."""

    frame: str = "world"
    rotor_speeds: bool = False


def observation_options(value: Mapping[str, Any] | None) -> ObservationOptions:
    """The ``observation`` keyword checked (``{"frame": "body", "rotor_speeds": True}``)."""
    options = ObservationOptions(**(value or {}))
    if options.frame not in ("world", "body"):
        raise ConfigError(f"observation.frame: world or body (got {options.frame!r})")
    return options


def randomization(value: Mapping[str, float] | None) -> dict[str, float]:
    """The ``domain_randomization`` keyword checked: key → fraction (``wind``: m/s)."""
    ranges = dict(value or {})
    for key, fraction in ranges.items():
        if key not in RANDOMIZED:
            raise ConfigError(f"domain_randomization.{key}: unknown; keys: {', '.join(RANDOMIZED)}")
        if not (math.isfinite(fraction) and fraction >= 0 and (key == "wind" or fraction < 1)):
            raise ConfigError(f"domain_randomization.{key}: needs 0 ≤ f < 1 (got {fraction!r})")
    return ranges


def wind_config(value: Mapping[str, Any] | WindConfig | None) -> WindConfig | None:
    """The ``wind`` keyword (the scenarios' wind keys) validated, None for no wind."""
    if value is None or isinstance(value, WindConfig):
        return value
    return WindConfig.model_validate(dict(value))


def aero_config(value: Mapping[str, Any] | str | bool | AeroConfig | None) -> AeroConfig:
    """The ``aero`` keyword (the scenarios' ``aero`` keys, ``"all"`` or None) validated.

    Each env is a world of one drone, so there is no downwash between envs, and the
    envs fly no battery, so no battery sag: those two are refused."""
    aero = value if isinstance(value, AeroConfig) else AeroConfig.model_validate(value)
    if aero.downwash or aero.battery_sag:
        on = [name for name in ("downwash", "battery_sag") if getattr(aero, name)]
        raise ConfigError(
            f"aero: {' and '.join(on)} cannot act in an env (each env is one drone without "
            "a battery); the envs take rotor_drag and ground_effect"
        )
    return aero


def quadcopter_group(
    n: int, action: str, preset: str, physics_hz: float, name: str = "envs"
) -> QuadcopterGroup:
    """N quadcopters of ``preset`` flown at the action level ``action`` (see :data:`ACTIONS`):
    the cascade in rotors or velocity mode, or :class:`BodyRateController`."""
    if action not in ACTIONS:
        raise ConfigError(f"action: one of {', '.join(ACTIONS)} (got {action!r})")
    kind = VEHICLES["quadcopter"]
    if preset not in kind.presets:
        raise ConfigError(f"preset: one of {', '.join(kind.presets)} (got {preset!r})")
    sections = default_sections(kind, preset)
    autopilot = _CASCADE_MODE.get(action, action)
    setup = GroupSetup(name, n, autopilot, sections, physics_hz=physics_hz,
                       autopilot_hz=physics_hz)  # fmt: skip
    if action in _CASCADE_MODE:
        return build_group(kind, "realistic", setup)
    controller = BodyRateController(setup, _BODY_MODE[action])
    return kind.model("realistic").build(replace(setup, controller=controller))


def randomize_physics(
    nominal: np.ndarray, records: np.ndarray, rows: np.ndarray, ranges: Mapping[str, float],
    rng: np.random.Generator,
) -> None:  # fmt: skip
    """Draw the physics ``records[rows]`` around the ``nominal`` record: each key of
    ``ranges`` scaled by U(1 − f, 1 + f) per drone (k_T with k_Q, keeping the mixer)."""
    drawn = np.repeat(nominal[None], rows.size)
    for key in RANDOMIZED[:-1]:
        fraction = ranges.get(key, 0.0)
        if fraction == 0.0:
            continue
        shape = (rows.size, 3) if key == "inertia" else (rows.size,)
        scale = rng.uniform(1.0 - fraction, 1.0 + fraction, shape)
        drawn[key] = drawn[key] * scale
        if key == "thrust_coefficient":
            drawn["torque_coefficient"] = drawn["torque_coefficient"] * scale
    update_derived_physics(drawn)
    records[rows] = drawn


def random_wind(rows: int, speed: float, rng: np.random.Generator) -> np.ndarray:
    """Steady horizontal winds (rows, 3) NED [m/s]: speed U(0, ``speed``), direction uniform."""
    magnitude = rng.uniform(0.0, speed, rows)
    angle = rng.uniform(-math.pi, math.pi, rows)
    return np.column_stack([magnitude * np.cos(angle), magnitude * np.sin(angle), np.zeros(rows)])
