"""Quadcopter aerodynamics beyond body drag, each a switch of the ``aero`` section.

``aero: {rotor_drag: true}`` turns on one effect, ``aero: all`` every one; all are off
by default, so the papers' scenarios fly as they always have. The first three act in the
quadcopter's derivative (:mod:`~aeroswarm.vehicles.quadcopter.dynamics`) behind the bit
flags of the physics record's ``aero`` field (one integer test per derivative when off):

* ``rotor_drag`` (bit 1): rotor and induced drag, linear in the rotor-speed sum and the
  air-relative velocity in the body frame (Kai et al. 2017; Faessler et al. 2018 write it
  with the thrust; Förster 2015 identified the Crazyflie's coefficients in this form):

      f_body = −(Σ Ωᵢ) (k_d v_x, k_d v_y, k_z v_z),   v = Rᵀ (v_NED − wind)

* ``ground_effect`` (bit 2): each rotor's thrust times Cheeseman and Bennett's (1955)
  ratio at its hub height z above the ground p_d = 0,

      T/T∞ = 1 / (1 − (R/4z)²),

  held at its value at z = R/2 (4/3) below R/2, where the formula (singular at R/4)
  leaves the range of the data it was fitted to;
* ``downwash`` (bit 4): the velocity deficit below the other drones, as a downward wind
  ``physics["downwash_ned"]`` that the downwash stage (:mod:`aeroswarm.stages.downwash`)
  writes from the neighbour search, which the drone feels through its body and rotor
  drag but its autopilot is not told of. The jet below a drone of thrust T is a round
  turbulent jet, the form Bauersfeld et al. (2024) measured below a quadrotor, with
  the classic round-jet constants (Pope 2000, §5.1: decay B = 5.8, spreading S = 0.094)
  and its source from momentum theory over the four disks (area A = 4πR²): the
  far-wake speed U_J = 2 √(T/(2ρA)) through the contracted diameter d_J = 2√2 R,

      U(z, r) = U_J min(1, B d_J/z) exp(−ln 2 (r/r½)²),   r½ = max(d_J/2, S z),

  z the vertical and r the horizontal distance below the source, along the vertical;
* ``battery_sag``: the pack's loaded voltage V limits the rotor speed, ω_max(V) =
  ω_max V/e₀ (e₀ the full pack's open-circuit voltage), written into the physics record
  by the battery stage, so a drone on a low battery loses its top thrust. The autopilot
  reads the lowered limit, as a flight controller that measures its battery does.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from pydantic import Field, model_validator

from aeroswarm.config.base import StrictModel, quantity
from aeroswarm.core.kernel import kernel

ROTOR_DRAG = 1
GROUND_EFFECT = 2
DOWNWASH = 4

GROUND_EFFECT_FLOOR = 0.5  # z/R below which the ground-effect ratio is held
JET_DECAY = 5.8  # B, round turbulent jet (Pope 2000)
JET_SPREAD = 0.094  # S = dr½/dz
_LN2 = math.log(2.0)
EFFECTS = ("rotor_drag", "ground_effect", "downwash", "battery_sag")


class AeroConfig(StrictModel):
    """Aerodynamic effects of quadcopters (all off by default; ``aero: all`` turns on all)."""

    rotor_drag: bool = Field(False, description="rotor and induced drag (quadcopter.rotor_drag)")
    ground_effect: bool = Field(False, description="Cheeseman-Bennett ground effect per rotor")
    downwash: bool = Field(False, description="the jet below each drone slows its neighbours")
    battery_sag: bool = Field(False, description="the pack's voltage limits the rotor speed")
    downwash_range: float = quantity(
        2.0, "m", "how far below a drone its downwash is applied (neighbour radius)", gt=0
    )
    downwash_hz: float = quantity(
        20.0, "Hz", "update rate of the downwash (20: a flock's rate, no extra kernel calls)", gt=0
    )

    @model_validator(mode="before")
    @classmethod
    def _all_or_none(cls, data: Any) -> Any:
        """``all`` / ``true`` turns on every effect, ``none`` / ``false`` none."""
        if data in ("all", True):
            return dict.fromkeys(EFFECTS, True)
        if data in ("none", False, None):
            return {}
        return data

    @property
    def flags(self) -> int:
        """The bit flags of the physics record's ``aero`` field."""
        return (
            ROTOR_DRAG * self.rotor_drag + GROUND_EFFECT * self.ground_effect
        ) + DOWNWASH * self.downwash


@kernel(inline="always")
def ground_effect_ratio(height: float, radius: float) -> float:
    """Cheeseman-Bennett thrust ratio T/T∞ of a rotor of radius R [m] at hub height z [m]."""
    z = max(height, GROUND_EFFECT_FLOOR * radius)
    q = radius / (4.0 * z)
    return 1.0 / (1.0 - q * q)


@kernel(inline="always")
def jet_velocity(
    thrust: float, radius: float, air_density: float, below: float, across: float
) -> float:
    """Downward speed [m/s] of the jet of a drone of thrust T [N] and rotor radius R [m],
    ``below`` [m] under it and ``across`` [m] off its axis (0 above the drone)."""
    if below <= 0.0 or thrust <= 0.0:
        return 0.0
    area = 4.0 * math.pi * radius * radius
    source_speed = 2.0 * math.sqrt(thrust / (2.0 * air_density * area))
    diameter = 2.0 * math.sqrt(2.0) * radius
    centre = source_speed * min(1.0, JET_DECAY * diameter / below)
    half_width = max(0.5 * diameter, JET_SPREAD * below)
    x = across / half_width
    return centre * math.exp(-_LN2 * x * x)


@kernel
def downwash_loop(
    position: np.ndarray,
    thrust: np.ndarray,
    radius: np.ndarray,
    air_density: float,
    offsets: np.ndarray,
    indices: np.ndarray,
    out: np.ndarray,
) -> None:
    """Sum into ``out`` (N,) [m/s, down] the jets of every drone's neighbours above it.

    ``position`` (N, 3) NED [m]; ``thrust`` (N,) [N] and ``radius`` (N,) [m] of each
    drone's rotors; the neighbour lists in CSR form (``offsets``, ``indices``): N · k
    work for k neighbours each.
    """
    for i in range(position.shape[0]):
        total = 0.0
        for m in range(offsets[i], offsets[i + 1]):
            j = indices[m]
            below = position[i, 2] - position[j, 2]
            if below > 0.0:
                dn = position[i, 0] - position[j, 0]
                de = position[i, 1] - position[j, 1]
                across = math.sqrt(dn * dn + de * de)
                total += jet_velocity(thrust[j], radius[j], air_density, below, across)
        out[i] = total
