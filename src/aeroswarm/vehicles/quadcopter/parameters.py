"""Quadcopter physical parameters and the built-in presets.

Sources (docs/references.md):

* ``swarmlab`` — SwarmLab's default quadcopter (Soria et al., IROS 2020), itself the
  Luukkonen (2011) set rescaled: 0.296 kg, "+" layout, quadratic drag with S = 0.08 m².
  SwarmLab has no motor model; the 20 ms rotor time constant is ours (typical of
  motors of that size) and can be set to 0 for instant rotors.
* ``crazyflie`` — the Crazyflie 2.x from Förster's system identification (Förster 2015):
  27 g, motors 46 mm from the centre in the "x" layout (a 32.5 mm roll and pitch lever),
  his inertia, k_Q/k_T = 0.005965 m and rotor-drag coefficients; k_T = 2.1e-8
  N/(rad/s)² from Bitcraze's thrust-vs-speed measurements (RotorPy: 2.3e-8), so that it
  hovers at about 1,780 rad/s; 45 mm propellers; top speed 2,500 rad/s and the 5 ms
  rotor time constant as in RotorPy's Crazyflie (Folk et al. 2023).
* ``hummingbird`` — the AscTec Hummingbird of RotorS (Furrer et al. 2016): 0.716 kg
  (body and rotors), "+" layout, arm 0.17 m, 8" propellers, k_T 8.54858e-6, k_Q/k_T
  0.016 m, top speed 838 rad/s, in-plane rotor drag 8.06428e-5 per rotor, rotor time
  constant 12.5 ms (RotorS's spin-up value).

``swarmlab`` has no rotor-drag or propeller data in SwarmLab: its rotor radius (0.1 m) is
assumed, its in-plane rotor drag is the Hummingbird's per newton of hover thrust.

Rotor numbering runs clockwise seen from above, starting at the front ("+") or
front-right ("x") arm; rotor 1 spins clockwise seen from above (about body +z, down).
"""

from __future__ import annotations

import math
from typing import Literal

import numpy as np
from pydantic import Field, PositiveFloat

from aeroswarm.config.base import StrictModel, quantity
from aeroswarm.vehicles.rigid_body import inertia_gammas

PositiveTriple = tuple[PositiveFloat, PositiveFloat, PositiveFloat]


class QuadcopterParameters(StrictModel):
    """Physical parameters of one quadcopter (SI units)."""

    mass: float = quantity(0.296, "kg", "total mass", gt=0)
    inertia: PositiveTriple = Field(
        (0.004856, 0.004856, 0.008801),
        description="principal moments of inertia (J_x, J_y, J_z) about the body axes",
        json_schema_extra={"unit": "kg m^2"},
    )
    arm_length: float = quantity(0.225, "m", "distance from the centre of mass to a rotor", gt=0)
    layout: Literal["+", "x"] = Field("+", description='rotor layout: "+" or "x"')
    thrust_coefficient: float = quantity(2.98e-6, "N/(rad/s)^2", "rotor thrust T = k ω²", gt=0)
    torque_coefficient: float = quantity(
        1.14e-7, "N m/(rad/s)^2", "rotor drag torque Q = k ω²", gt=0
    )
    rotor_max_speed: float = quantity(800.0, "rad/s", "maximum rotor speed", gt=0)
    rotor_time_constant: float = quantity(
        0.02, "s", "first-order rotor speed lag (0 = instant)", ge=0
    )
    rotor_inertia: float = quantity(
        3.357e-5, "kg m^2", "rotor inertia about its axis (gyroscopic torque)", ge=0
    )
    drag_area: float = quantity(
        0.08, "m^2", "quadratic body drag F = -½ ρ S |v_a| v_a (S includes C_D)", ge=0
    )
    rotor_radius: float = quantity(0.1, "m", "propeller radius (ground effect, downwash)", gt=0)
    rotor_drag: tuple[float, float] = Field(
        (3.06e-5, 0.0),
        description="aero.rotor_drag coefficients (in-plane k_d, axial k_z): body force "
        "-(k_d v_x, k_d v_y, k_z v_z) Σ Ω on the air-relative body velocity",
        json_schema_extra={"unit": "N/((m/s) (rad/s))"},
    )
    crash_speed: float = quantity(
        3.0, "m/s", "ground impact speed above which a touch-down is a crash", gt=0
    )

    @property
    def max_thrust(self) -> float:
        """Total thrust at full rotor speed [N]."""
        return 4.0 * self.thrust_coefficient * self.rotor_max_speed**2

    @property
    def hover_rotor_speed(self) -> float:
        """Rotor speed that holds the weight in hover [rad/s] (for g = 9.81)."""
        return math.sqrt(self.mass * 9.81 / (4.0 * self.thrust_coefficient))


QUADCOPTER_PRESETS: dict[str, QuadcopterParameters] = {
    "swarmlab": QuadcopterParameters(),
    "crazyflie": QuadcopterParameters(
        mass=0.027,
        inertia=(1.657e-5, 1.666e-5, 2.926e-5),
        arm_length=0.046,
        layout="x",
        thrust_coefficient=2.1e-8,
        torque_coefficient=0.005965 * 2.1e-8,
        rotor_max_speed=2500.0,
        rotor_time_constant=0.005,
        rotor_inertia=0.0,
        drag_area=0.0008,
        crash_speed=3.0,
        rotor_radius=0.0225,
        rotor_drag=(10.2506e-7, 7.4898e-7),
    ),
    "hummingbird": QuadcopterParameters(
        mass=0.716,
        inertia=(0.007, 0.007, 0.012),
        arm_length=0.17,
        layout="+",
        thrust_coefficient=8.54858e-6,
        torque_coefficient=0.016 * 8.54858e-6,
        rotor_max_speed=838.0,
        rotor_time_constant=0.0125,
        rotor_inertia=0.0,
        drag_area=0.02,
        crash_speed=3.0,
        rotor_radius=0.1,
        rotor_drag=(8.06428e-5, 0.0),
    ),
}


def rotor_geometry(layout: str, arm_length: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Rotor positions x, y [m] in the body frame and spin signs (+1: about body +z).

    Rotors are numbered clockwise seen from above; opposite rotors spin the same way.
    """
    first = 0.0 if layout == "+" else math.pi / 4.0
    angles = first + np.arange(4) * math.pi / 2.0
    spin = np.array([1.0, -1.0, 1.0, -1.0])
    return arm_length * np.cos(angles), arm_length * np.sin(angles), spin


def mixer_matrix(
    rotor_x: np.ndarray, rotor_y: np.ndarray, spin: np.ndarray, torque_to_thrust: float
) -> np.ndarray:
    """Inverse allocation: rotor thrusts [N] from (thrust, roll, pitch, yaw torque).

    A rotor at (x, y) with thrust T along body −z gives roll torque −y T and pitch
    torque x T; its drag gives yaw torque −spin · (k_Q / k_T) T.
    """
    allocation = np.vstack([np.ones(4), -rotor_y, rotor_x, -spin * torque_to_thrust])
    return np.linalg.inv(allocation)


PHYSICS_DTYPE = np.dtype(
    [
        ("mass", np.float64),  # kg
        ("inertia", np.float64, (3,)),  # kg m², principal (J_x, J_y, J_z)
        ("thrust_coefficient", np.float64),  # N/(rad/s)²
        ("torque_coefficient", np.float64),  # N m/(rad/s)²
        ("rotor_max_speed", np.float64),  # rad/s
        ("rotor_time_constant", np.float64),  # s
        ("rotor_inertia", np.float64),  # kg m²
        ("drag_area", np.float64),  # m²
        ("crash_speed", np.float64),  # m/s
        ("rotor_radius", np.float64),  # m
        ("rotor_drag", np.float64, (2,)),  # N/((m/s)(rad/s)), in-plane k_d and axial k_z
        ("aero", np.int64),  # bit flags of the aero effects on (aero.py), 0: none
        ("downwash_ned", np.float64, (3,)),  # m/s, the other drones' jets here (downwash)
        ("rotor_x", np.float64, (4,)),  # m, rotor positions in the body frame
        ("rotor_y", np.float64, (4,)),  # m
        ("rotor_spin", np.float64, (4,)),  # ±1, spin direction about body +z
        ("mixer", np.float64, (4, 4)),  # rotor thrusts from (thrust, roll, pitch, yaw torque)
        # Derived, for speed (multiplying is much cheaper than dividing in the kernels):
        ("inverse_mass", np.float64),  # 1/kg
        ("inertia_gammas", np.float64, (9,)),  # γ₁…γ₈ and 1/J_y, see rigid_body.py
        ("rotor_rate", np.float64),  # 1/τ_m [1/s], 0 for instant rotors
    ],
    align=True,
)
"""Per-drone physical parameters: one record per drone (``group.physics["mass"]`` is (N,))."""


def physics_records(parameters: QuadcopterParameters, n: int) -> np.ndarray:
    """One physics record per drone, all from the same parameter set."""
    rotor_x, rotor_y, spin = rotor_geometry(parameters.layout, parameters.arm_length)
    records = np.zeros(n, dtype=PHYSICS_DTYPE)
    for name in (
        "mass",
        "inertia",
        "thrust_coefficient",
        "torque_coefficient",
        "rotor_max_speed",
        "rotor_time_constant",
        "rotor_inertia",
        "drag_area",
        "crash_speed",
        "rotor_radius",
        "rotor_drag",
    ):
        records[name] = getattr(parameters, name)
    records["rotor_x"], records["rotor_y"], records["rotor_spin"] = rotor_x, rotor_y, spin
    records["mixer"] = mixer_matrix(
        rotor_x, rotor_y, spin, parameters.torque_coefficient / parameters.thrust_coefficient
    )
    update_derived_physics(records)
    return records


def update_derived_physics(records: np.ndarray) -> None:
    """Recompute the derived physics fields (reciprocals) after editing a record."""
    records["inverse_mass"] = 1.0 / records["mass"]
    records["inertia_gammas"] = [inertia_gammas(*inertia) for inertia in records["inertia"]]
    tau = records["rotor_time_constant"]
    records["rotor_rate"] = np.where(tau > 0, 1.0 / np.where(tau > 0, tau, 1.0), 0.0)
