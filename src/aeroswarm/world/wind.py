"""Wind felt by every drone: steady wind with an altitude profile, Dryden turbulence, gusts.

The wind of drone i, in NED [m/s], is

    w_i = (level_pct/100) w_steady(h_i) + (gust_level_pct/100) (w_turbulence,i + w_gusts,i)

**Steady wind.** A reference velocity at the reference height h_ref, given as a NED
vector or as a speed and a direction, scaled by an altitude profile that is zero at the
ground (h = −p_d):

* ``uniform``: 1;
* ``power``: (h/h_ref)^α for h > 0 (Hellmann's law; α = 1/7 for open terrain);
* ``log``: ln(h/z₀)/ln(h_ref/z₀) for h > z₀, 0 below (neutral surface layer, roughness z₀).

``direction_deg`` is where the wind blows FROM, clockwise from north (the meteorological
convention): 0° is a north wind, blowing south, w = speed · (−1, 0, 0); 270° blows east.

**Turbulence** (``turbulence``, ``turbulence_model``, ``correlation_length``): Dryden
filters per drone (Beard & McLain 2012 §4.4, MIL-F-8785C), discretised exactly and driven
by a random spectral noise field that correlates neighbouring drones as exp(−r/ℓ); σ and
L follow MIL-F-8785C's low-altitude model (or the book's table); the formulas, the
parameters and their sources are in :mod:`aeroswarm.world.turbulence`.

**Discrete gusts** (the 1-cosine gust of MIL-F-8785C): a 1-cosine pulse of amplitude A and length d,
which a drone flies through at its airspeed from ``start_time`` on: after a distance s
through the air, w = (A/2)(1 − cos(2π s/d)) for 0 ≤ s ≤ d, along the gust's direction.
"""

from __future__ import annotations

import math
from typing import Literal

import numpy as np
from pydantic import Field, model_validator

from aeroswarm.config.base import StrictModel, quantity
from aeroswarm.errors import ConfigError
from aeroswarm.world.turbulence import (
    PROFILE_KINDS,
    TURBULENCE_PARAMETERS,
    dryden_psd,
    gust_correlation,
    profile_factor,
    turbulence_table,
    wind_loop,
)

__all__ = [
    "TURBULENCE_PARAMETERS",
    "AltitudeProfile",
    "Gust",
    "Turbulence",
    "Wind",
    "WindConfig",
    "altitude_factor",
    "dryden_psd",
    "gust_correlation",
    "wind_from_direction",
]

Turbulence = Literal["none", "light", "moderate", "severe"]

INITIAL_MODES = 32  # modes of the field that draws the filters' stationary initial state


class AltitudeProfile(StrictModel):
    """How the steady wind grows with altitude; zero at the ground except ``uniform``."""

    kind: Literal["uniform", "power", "log"] = Field(
        "power", description="uniform | power (h/h_ref)^α | log ln(h/z0)/ln(h_ref/z0)"
    )
    reference_height: float = quantity(
        10.0, "m", "height where the wind has its reference speed", gt=0
    )
    exponent: float = quantity(1 / 7, "-", "power law exponent α", ge=0, le=1)
    roughness_length: float = quantity(0.03, "m", "log law roughness length z0", gt=0)

    @model_validator(mode="after")
    def _roughness_below_reference(self) -> AltitudeProfile:
        if self.kind == "log" and self.roughness_length >= self.reference_height:
            raise ValueError("roughness_length: must be < reference_height for the log law")
        return self


class Gust(StrictModel):
    """A discrete 1-cosine gust that every drone flies through from ``start_time`` on."""

    amplitude: float = quantity(3.0, "m/s", "peak gust speed A", ge=0)
    length: float = quantity(30.0, "m", "gust length d (distance through the air)", gt=0)
    direction_deg: float = quantity(
        0.0, "deg", "where the gust blows FROM, clockwise from north", ge=-360, le=360
    )
    elevation_deg: float = quantity(
        0.0, "deg", "upward tilt of the gust velocity (90 = pure updraft)", ge=-90, le=90
    )
    start_time: float = quantity(0.0, "s", "when the drones enter the gust", ge=0)


class WindConfig(StrictModel):
    """Steady wind, turbulence and gusts (see :mod:`aeroswarm.world.wind`)."""

    speed: float = quantity(0.0, "m/s", "steady wind speed at the reference height", ge=0)
    direction_deg: float = quantity(
        0.0,
        "deg",
        "where the steady wind blows FROM, clockwise from north (270 = from the west)",
        ge=-360,
        le=360,
    )
    velocity_ned: tuple[float, float, float] | None = quantity(
        None, "m/s", "steady wind as a NED vector at the reference height (instead of speed)"
    )
    altitude_profile: AltitudeProfile = Field(default_factory=AltitudeProfile)
    turbulence: Turbulence = Field("none", description="Dryden turbulence level")
    turbulence_model: Literal["mil-f-8785c", "book"] = Field(
        "mil-f-8785c",
        description="σ and L below 1000 ft: mil-f-8785c (altitude-dependent low-altitude "
        "model) | book (Beard & McLain's Table 4.1, constant)",
    )
    correlation_length: float = quantity(
        200.0, "m", "gust correlation ℓ between drones, exp(−r/ℓ); 0 = independent", ge=0
    )
    correlation_modes: int = quantity(
        8, "-", "random Fourier modes per step of the correlated noise field", ge=1, le=1024
    )
    airspeed_floor: float = quantity(
        1.0, "m/s", "smallest airspeed of the Dryden filters (hovering drones)", gt=0
    )
    gusts: list[Gust] = Field(default_factory=list, description="discrete 1-cosine gusts")
    level_pct: float = quantity(100.0, "%", "scale of the steady wind", ge=0, le=1000)
    gust_level_pct: float = quantity(
        100.0, "%", "scale of the turbulence and the gusts", ge=0, le=1000
    )

    @model_validator(mode="after")
    def _one_steady_wind(self) -> WindConfig:
        if self.velocity_ned is not None and {"speed", "direction_deg"} & self.model_fields_set:
            raise ValueError("velocity_ned: give either velocity_ned or speed and direction_deg")
        return self

    @property
    def reference_velocity_ned(self) -> np.ndarray:
        """The steady wind at the reference height, NED (3,) [m/s]."""
        if self.velocity_ned is not None:
            return np.array(self.velocity_ned, dtype=np.float64)
        return wind_from_direction(self.speed, self.direction_deg)


def wind_from_direction(speed: float, direction_deg: float) -> np.ndarray:
    """NED wind (3,) [m/s] of a wind of ``speed`` blowing FROM ``direction_deg`` (from north)."""
    direction = math.radians(direction_deg)
    return np.array([-speed * math.cos(direction), -speed * math.sin(direction), 0.0])


def altitude_factor(altitude: np.ndarray, profile: AltitudeProfile) -> np.ndarray:
    """Factor (N,) of the reference steady wind at altitudes h = −p_d [m]."""
    h = np.ascontiguousarray(altitude, dtype=np.float64).ravel()
    kind = PROFILE_KINDS[profile.kind]
    parameters = (profile.reference_height, profile.exponent, profile.roughness_length)
    return np.array([profile_factor(x, kind, *parameters) for x in h])


def _gust_row(gust: Gust) -> list[float]:
    """Amplitude, length, unit direction (NED, the way the gust blows) and start time."""
    direction = math.radians(gust.direction_deg)
    elevation = math.radians(gust.elevation_deg)
    horizontal = math.cos(elevation)
    return [
        gust.amplitude,
        gust.length,
        -horizontal * math.cos(direction),
        -horizontal * math.sin(direction),
        -math.sin(elevation),
        gust.start_time,
    ]


class Wind:
    """The wind of N drones, advanced once per wind tick by :meth:`update`.

    ``level_pct``, ``gust_level_pct``, ``turbulence`` and ``reference_velocity_ned`` may
    be changed between ticks (the GUI's sliders); :meth:`add_gust` adds a gust during a run.
    The random draws come only from ``rng``, so a seed gives bit-identical wind.
    """

    def __init__(self, config: WindConfig, n: int, rng: np.random.Generator) -> None:
        if n < 1:
            raise ConfigError(f"wind: the number of drones must be ≥ 1 (got {n})")
        self.n = n
        self.config = config
        self.rng = rng
        self.reference_velocity_ned = config.reference_velocity_ned
        profile = config.altitude_profile
        self._profile = (
            PROFILE_KINDS[profile.kind],
            profile.reference_height,
            profile.exponent,
            profile.roughness_length,
        )
        self._time: float | None = None
        self._starting = False
        self.level_pct = config.level_pct
        self.gust_level_pct = config.gust_level_pct
        self._turbulence_model = config.turbulence_model
        self.turbulence = config.turbulence
        self._gusts = np.array([_gust_row(g) for g in config.gusts], dtype=np.float64)
        self._gusts = self._gusts.reshape(len(config.gusts), 6)
        self._progress = np.zeros((n, len(config.gusts)))
        self._xi = np.zeros((n, 5))  # scaled Dryden states: u; v₁, v₂; w₁, w₂
        self._normals = np.zeros((n if config.correlation_length == 0.0 else 1, 5))
        self.wind_ned = np.zeros((n, 3))

    @property
    def level_pct(self) -> float:
        """Scale of the steady wind [%]."""
        return self._level_pct

    @level_pct.setter
    def level_pct(self, value: float) -> None:
        self._level_pct = _percentage("level_pct", value)

    @property
    def gust_level_pct(self) -> float:
        """Scale of the turbulence and the gusts [%]."""
        return self._gust_level_pct

    @gust_level_pct.setter
    def gust_level_pct(self, value: float) -> None:
        self._gust_level_pct = _percentage("gust_level_pct", value)

    @property
    def turbulence(self) -> str:
        """Dryden level: none, light, moderate or severe."""
        return self._turbulence

    @turbulence.setter
    def turbulence(self, value: str) -> None:
        if value != "none" and value not in TURBULENCE_PARAMETERS:
            raise ConfigError(
                f"wind.turbulence: must be one of none, light, moderate, severe (got {value!r})"
            )
        if self._time is not None and value != "none" and self._table.size == 0:
            self._starting = True  # the states were not kept while turbulence was off
        self._turbulence = value
        self._table = (
            turbulence_table(value, self._turbulence_model) if value != "none" else np.zeros((0, 6))
        )

    def add_gust(self, gust: Gust) -> None:
        """Add a discrete gust (its ``start_time`` may be now or later)."""
        self._gusts = np.vstack([self._gusts, _gust_row(gust)])
        self._progress = np.hstack([self._progress, np.zeros((self.n, 1))])

    def update(
        self,
        time: float,
        position_ned: np.ndarray,
        velocity_ned: np.ndarray,
        out: np.ndarray | None = None,
    ) -> np.ndarray:
        """Wind of every drone at ``time`` [s], NED (N, 3) [m/s], written to ``out``.

        Advances the turbulence and the gusts from the previous call's time (the first
        call draws the turbulence from its stationary distribution). ``position_ned`` and
        ``velocity_ned`` (N, 3) are the drones' positions [m] and ground velocities [m/s];
        ``out`` (N, 3) float64, e.g. a group's ``wind_ned``, defaults to ``self.wind_ned``.
        """
        position = np.ascontiguousarray(position_ned, dtype=np.float64)
        velocity = np.ascontiguousarray(velocity_ned, dtype=np.float64)
        out = self.wind_ned if out is None else out
        if not position.shape == velocity.shape == out.shape == (self.n, 3):
            raise ValueError(f"wind: positions, velocities and out must be ({self.n}, 3) arrays")
        start = self._time is None or self._starting
        self._starting = False
        time_before = time if self._time is None else self._time
        dt = time - time_before
        if dt < 0.0:
            raise ValueError(f"wind: time went back from {time_before} s to {time} s")
        modes, amplitudes = self._noise_field(start)
        wind_loop(
            self.n,
            position,
            velocity,
            out,
            tuple(float(x) for x in self.reference_velocity_ned),
            self._profile,
            (self._level_pct / 100.0, self._gust_level_pct / 100.0),
            self._table,
            self.config.airspeed_floor,
            self._xi,
            dt,
            start,
            self._normals,
            modes,
            amplitudes,
            self._gusts,
            self._progress,
            time_before,
            float(time),
        )
        self._time = float(time)
        return out

    def _noise_field(self, start: bool) -> tuple[np.ndarray, np.ndarray]:
        """This step's random modes and amplitudes (or independent normals per drone)."""
        no_modes = np.zeros((0, 3)), np.zeros((5, 0, 2))
        if self._table.size == 0:
            return no_modes
        length = self.config.correlation_length
        if length == 0.0:
            self.rng.standard_normal(out=self._normals)
            return no_modes
        m = self.config.correlation_modes
        if start:
            m = max(m, INITIAL_MODES)
        directions = self.rng.standard_normal((m, 3))
        scale = np.abs(self.rng.standard_normal((m, 1)))
        modes = directions / (length * scale)  # 3-D Cauchy: E[cos k·r] = exp(−|r|/ℓ)
        amplitudes = self.rng.standard_normal((5, m, 2)) / math.sqrt(m)
        return modes, amplitudes


def _percentage(name: str, value: float) -> float:
    value = float(value)
    if not 0.0 <= value <= 1000.0:
        raise ConfigError(f"wind.{name}: must be between 0 and 1000 % (got {value:g})")
    return value
