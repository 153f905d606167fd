"""Trim, linearisation and transfer-function constants of a fixed-wing aircraft (book ch. 5).

Trim: for an airspeed V_a, a flight-path angle γ and a turn radius R (∞ for straight
flight), find the angles (α, β, φ, θ) and controls (δe, δa, δr, δt) for which the body
velocity and rates are constant, h climbs at V_a sin γ and ψ turns at V_a cos γ / R
(Beard & McLain 2012, §5.3). The body rates follow from ψ̇: p = −ψ̇ sin θ,
q = ψ̇ sin φ cos θ, r = ψ̇ cos φ cos θ, so φ̇ = θ̇ = 0 by construction. We ask for zero
sideslip (a coordinated trim) and solve the eight equations with SciPy's
``least_squares`` to machine precision.

Transfer-function constants (book §5.4) for the successive-loop-closure design, and the
Jacobians A, B of the 12-state Euler model [p_n p_e p_d u v w φ θ ψ p q r] at trim.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from aeroswarm.vehicles.fixed_wing.dynamics import (
    STATE_SIZE,
    aircraft_records,
    derivative,
    propeller,
)
from aeroswarm.vehicles.fixed_wing.parameters import FixedWingParameters
from aeroswarm.vehicles.rotation import euler_from_quaternions, quaternions_from_euler


@dataclass(frozen=True)
class Trim:
    """A trimmed flight condition (angles in rad, controls δe, δa, δr [rad], δt [0, 1])."""

    airspeed: float
    flight_path_angle: float
    turn_radius: float
    alpha: float
    beta: float
    roll: float
    pitch: float
    elevator: float
    aileron: float
    rudder: float
    throttle: float
    body_rates: tuple[float, float, float]
    residual: float  # largest |trim equation| at the solution

    @property
    def controls(self) -> np.ndarray:
        return np.array([self.elevator, self.aileron, self.rudder, self.throttle])

    def state(self, position_ned=(0.0, 0.0, -100.0), course: float = 0.0) -> np.ndarray:
        """The packed 13-state (p, v NED, q, ω) of this trim, its ground track along ``course``.

        The heading is the course minus the small crab angle the trim needs (its bank or
        sideslip balances the propeller torque), so that, straight and level, only ṗ_n ≠ 0.
        """
        body_velocity = self.airspeed * np.array(
            [
                math.cos(self.alpha) * math.cos(self.beta),
                math.sin(self.beta),
                math.sin(self.alpha) * math.cos(self.beta),
            ]
        )
        level = quaternions_from_euler(np.array([[self.roll, self.pitch, 0.0]]))[0]
        velocity = _rotation(level) @ body_velocity
        heading = course - math.atan2(velocity[1], velocity[0])
        quaternion = quaternions_from_euler(np.array([[self.roll, self.pitch, heading]]))[0]
        x = np.zeros(STATE_SIZE)
        x[0:3] = position_ned
        x[3:6] = _rotation(quaternion) @ body_velocity
        x[6:10] = quaternion
        x[10:13] = self.body_rates
        return x


def _rotation(quaternion: np.ndarray) -> np.ndarray:
    from aeroswarm.vehicles.rotation import rotation_matrix

    return np.array(rotation_matrix(*quaternion)).reshape(3, 3)


def _derivative(record, x: np.ndarray, controls: np.ndarray, gravity: float, rho: float):
    dx = np.zeros(STATE_SIZE)
    derivative(x, controls, record, gravity, rho, 0.0, 0.0, 0.0, dx)
    return dx


def _trim_residual(unknowns, record, airspeed, gamma, turn_rate, gravity, rho):
    alpha, beta, roll, pitch = unknowns[:4]
    controls = unknowns[4:]
    rates = (
        -turn_rate * math.sin(pitch),
        turn_rate * math.sin(roll) * math.cos(pitch),
        turn_rate * math.cos(roll) * math.cos(pitch),
    )
    trim = Trim(airspeed, gamma, math.inf, alpha, beta, roll, pitch, *controls, rates, 0.0)
    x = trim.state()
    dx = _derivative(record, x, controls, gravity, rho)
    rotation = _rotation(x[6:10])
    body_velocity = rotation.T @ x[3:6]
    # d/dt of the body velocity: Rᵀ v̇ − ω × v_body must vanish, like ω̇.
    body_acceleration = rotation.T @ dx[3:6] - np.cross(x[10:13], body_velocity)
    climb_rate_error = -x[5] - airspeed * math.sin(gamma)
    return np.concatenate([body_acceleration, dx[10:13], [climb_rate_error, beta]])


def trim(
    parameters: FixedWingParameters,
    airspeed: float,
    flight_path_angle: float = 0.0,
    turn_radius: float = math.inf,
    gravity: float = 9.81,
    air_density: float = 1.2682,
) -> Trim:
    """Trim for straight (R = ∞) or turning flight at ``airspeed`` [m/s], climbing at γ [rad].

    ``turn_radius`` > 0 turns right (clockwise seen from above), < 0 turns left.
    """
    record = aircraft_records(parameters, 1)[0]
    turn_rate = airspeed * math.cos(flight_path_angle) / turn_radius
    guess = np.array([0.05, 0.0, 0.0, 0.05 + flight_path_angle, -0.1, 0.0, 0.0, 0.5])
    limit = parameters.surface_max
    lower = [-0.5, -0.5, -1.4, -1.5, -limit, -limit, -limit, 0.0]
    upper = [0.5, 0.5, 1.4, 1.5, limit, limit, limit, 1.0]
    from scipy.optimize import least_squares  # lazily: 0.6 s of start-up

    solution = least_squares(
        _trim_residual,
        guess,
        bounds=(lower, upper),
        args=(record, airspeed, flight_path_angle, turn_rate, gravity, air_density),
        xtol=1e-15,
        ftol=1e-15,
        gtol=1e-15,
        max_nfev=2000,
    )
    alpha, beta, roll, pitch = solution.x[:4]
    rates = (
        -turn_rate * math.sin(pitch),
        turn_rate * math.sin(roll) * math.cos(pitch),
        turn_rate * math.cos(roll) * math.cos(pitch),
    )
    residual = float(np.max(np.abs(solution.fun)))
    return Trim(
        airspeed, flight_path_angle, turn_radius, alpha, beta, roll, pitch, *solution.x[4:],
        rates, residual,
    )  # fmt: skip


@dataclass(frozen=True)
class TransferFunctionConstants:
    """Book §5.4: roll, sideslip, pitch and airspeed transfer-function constants at trim."""

    a_phi1: float
    a_phi2: float
    a_beta1: float
    a_beta2: float
    a_theta1: float
    a_theta2: float
    a_theta3: float
    a_v1: float
    a_v2: float
    a_v3: float


def transfer_function_constants(
    parameters: FixedWingParameters,
    trim_point: Trim,
    gravity: float = 9.81,
    air_density: float = 1.2682,
) -> TransferFunctionConstants:
    """a_φ1, a_φ2, a_β1, a_β2, a_θ1–3, a_V1–3 at ``trim_point`` (book eqs. 5.23–5.28)."""
    p = parameters
    record = aircraft_records(p, 1)[0]
    va = trim_point.airspeed
    jx, jy, jz = p.inertia
    gamma = jx * jz - p.inertia_xz**2
    gamma3, gamma4 = jz / gamma, p.inertia_xz / gamma
    roll_pp = gamma3 * p.roll_moment.p + gamma4 * p.yaw_moment.p
    roll_pda = gamma3 * p.roll_moment.delta_a + gamma4 * p.yaw_moment.delta_a
    lateral = 0.5 * air_density * va**2 * p.wing_area * p.wingspan
    pitch = air_density * va**2 * p.chord * p.wing_area / (2.0 * jy)
    step = 1e-6
    throttle = trim_point.throttle

    def thrust(airspeed: float, delta_t: float) -> float:
        return propeller(record, airspeed, delta_t, air_density)[0]

    thrust_by_airspeed = (thrust(va + step, throttle) - thrust(va - step, throttle)) / (2 * step)
    thrust_by_throttle = (thrust(va, throttle + step) - thrust(va, throttle - step)) / (2 * step)
    drag = p.drag.c0 + p.drag.alpha * trim_point.alpha + p.drag.delta_e * trim_point.elevator
    return TransferFunctionConstants(
        a_phi1=-lateral * roll_pp * p.wingspan / (2.0 * va),
        a_phi2=lateral * roll_pda,
        a_beta1=-air_density * va * p.wing_area / (2.0 * p.mass) * p.side_force.beta,
        a_beta2=air_density * va * p.wing_area / (2.0 * p.mass) * p.side_force.delta_r,
        a_theta1=-pitch * p.pitch_moment.q * p.chord / (2.0 * va),
        a_theta2=-pitch * p.pitch_moment.alpha,
        a_theta3=pitch * p.pitch_moment.delta_e,
        a_v1=air_density * va * p.wing_area / p.mass * drag - thrust_by_airspeed / p.mass,
        a_v2=thrust_by_throttle / p.mass,
        a_v3=gravity * math.cos(trim_point.pitch - trim_point.alpha),
    )


def _euler_state(x: np.ndarray) -> np.ndarray:
    """Packed 13-state → [p_n p_e p_d u v w φ θ ψ p q r]."""
    rotation = _rotation(x[6:10])
    euler = euler_from_quaternions(x[6:10])[0]
    return np.concatenate([x[0:3], rotation.T @ x[3:6], euler, x[10:13]])


def _packed_state(e: np.ndarray) -> np.ndarray:
    quaternion = quaternions_from_euler(e[6:9].reshape(1, 3))[0]
    x = np.zeros(STATE_SIZE)
    x[0:3] = e[0:3]
    x[3:6] = _rotation(quaternion) @ e[3:6]
    x[6:10] = quaternion
    x[10:13] = e[9:12]
    return x


def linearize(
    parameters: FixedWingParameters,
    trim_point: Trim,
    gravity: float = 9.81,
    air_density: float = 1.2682,
    step: float = 1e-6,
) -> tuple[np.ndarray, np.ndarray]:
    """A (12×12) and B (12×4) of ẋ = f(x, u) in the Euler state at trim (central differences).

    Inputs u = (δe, δa, δr, δt). The longitudinal model is the sub-block over
    (u, w, q, θ, h) and the lateral one over (v, p, r, φ, ψ), see :data:`LONGITUDINAL`
    and :data:`LATERAL`.
    """
    record = aircraft_records(parameters, 1)[0]
    e0 = _euler_state(trim_point.state())
    u0 = trim_point.controls

    def f(e: np.ndarray, u: np.ndarray) -> np.ndarray:
        x = _packed_state(e)
        dx = _derivative(record, x, u, gravity, air_density)
        dt = 1e-7  # Euler-state rates by a tiny step of the packed state
        return (_euler_state(x + dt * dx) - _euler_state(x - dt * dx)) / (2 * dt)

    a = np.zeros((12, 12))
    b = np.zeros((12, 4))
    for k in range(12):
        delta = np.zeros(12)
        delta[k] = step
        a[:, k] = (f(e0 + delta, u0) - f(e0 - delta, u0)) / (2 * step)
    for k in range(4):
        delta = np.zeros(4)
        delta[k] = step
        b[:, k] = (f(e0, u0 + delta) - f(e0, u0 - delta)) / (2 * step)
    return a, b


LONGITUDINAL = (3, 5, 10, 7, 2)  # u, w, q, θ, p_d
LATERAL = (4, 9, 11, 6, 8)  # v, p, r, φ, ψ
