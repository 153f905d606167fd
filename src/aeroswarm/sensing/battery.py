"""Battery of each drone: SwarmLab's discharge curve, drawn by the rotors' power.

Terminal voltage at charge drawn Q [Ah] and current i [A] (SwarmLab, Soria et al. 2020):

    V = E(Q) − R i,   E(Q) = e₀ + e₁ (Q/Q_f) + e₂ (Q/Q_f)² − A e^(−B (Q_f − Q))

(a 3S lithium-polymer pack: E = 12.69 V full, 9.6 V at Q = Q_f). E falls monotonically
over [0, Q_f], so a constant current never raises the voltage. A load of power P draws
the current that solves P = (E − R i) i, the smaller root
i = (E − √(E² − 4RP)) / (2R); beyond the pack's maximum E²/(4R) it delivers that.

Power drawn (what the caller passes in, one value per drone):

* quadcopter, :func:`rotor_power`: P = Σ k_Q Ωᵢ³ / η + P_avionics. k_Q Ω² is the rotor's
  drag torque in the vehicle model, so k_Q Ω³ is exactly the shaft power the model's
  rotors absorb; η is the efficiency of motor and speed controller. SwarmLab suggests a
  polynomial in rpm² fitted to a motor; this form needs no fit and stays consistent with
  the torque coefficient of any preset;
* aircraft, :func:`throttle_power`: P = P_max δ_t³: with the motor voltage
  V_in = V_max δ_t of the book's companion propulsion model the propeller speed grows
  about like δ_t and its shaft power like Ω³.

Each quadcopter preset flies its own pack (:data:`BATTERY_PACKS`, picked by ``battery:
true``): SwarmLab's 3S 1.2 Ah pack for ``swarmlab`` (and every preset without one of its
own), the Crazyflie's 1S 250 mAh pack and the Hummingbird's 3S 2.1 Ah pack. Both are
SwarmLab's discharge curve scaled: per-cell voltages (÷3 for one cell), the end-of-discharge
rate B and the resistance with the capacity (B Q_f and R Q_f per cell kept), so only the
capacity, the cell count and the drive differ. The Crazyflie's brushed coreless motors
are taken at η = 0.35 with 0.3 W of avionics, which gives its published hover time of
about 7 minutes (Bitcraze); the Hummingbird's brushless drive at SwarmLab's η = 0.7
(about 21 minutes; AscTec quotes up to 20).

The charge is integrated with explicit Euler, dQ = i dt/3600. A pack is *empty* (and
stays so, delivering no current) once Q reaches Q_f or the loaded voltage falls to
``cutoff_voltage``; :attr:`Battery.endurance` is the time left at the present current.
"""

from __future__ import annotations

import numpy as np

from aeroswarm.config.base import StrictModel, quantity


class BatteryParameters(StrictModel):
    """SwarmLab's 3S lithium-polymer pack and the drive efficiency."""

    e0: float = quantity(12.69, "V", "open-circuit voltage polynomial, constant term")
    e1: float = quantity(-3.14, "V", "polynomial term in Q/Q_f")
    e2: float = quantity(1.58, "V", "polynomial term in (Q/Q_f)²")
    exponential_amplitude: float = quantity(1.53, "V", "A of the end-of-discharge drop", ge=0)
    exponential_rate: float = quantity(29.89, "1/Ah", "B of the end-of-discharge drop", ge=0)
    capacity: float = quantity(1.2, "Ah", "full charge Q_f", gt=0)
    resistance: float = quantity(0.061, "ohm", "internal resistance R", gt=0)
    cutoff_voltage: float = quantity(9.0, "V", "loaded voltage at which the pack is empty", ge=0)
    efficiency: float = quantity(0.7, "-", "motor and speed-controller efficiency η", gt=0, le=1)
    avionics_power: float = quantity(2.0, "W", "power of everything but the motors", ge=0)


def scaled_pack(cells: int, capacity: float, **drive: float) -> BatteryParameters:
    """SwarmLab's pack scaled to ``cells`` cells in series and ``capacity`` [Ah] (see above),
    with the ``drive`` fields (``efficiency``, ``avionics_power``) given."""
    base = BatteryParameters()
    volts, size = cells / 3.0, base.capacity / capacity
    return BatteryParameters(
        e0=base.e0 * volts,
        e1=base.e1 * volts,
        e2=base.e2 * volts,
        exponential_amplitude=base.exponential_amplitude * volts,
        exponential_rate=base.exponential_rate * size,
        capacity=capacity,
        resistance=base.resistance * volts * size,
        cutoff_voltage=base.cutoff_voltage * volts,
        **drive,
    )


BATTERY_PACKS: dict[str, BatteryParameters] = {
    "swarmlab": BatteryParameters(),
    "crazyflie": scaled_pack(1, 0.25, efficiency=0.35, avionics_power=0.3),
    "hummingbird": scaled_pack(3, 2.1),
}
"""Each vehicle preset's pack, by preset name (a preset not listed flies SwarmLab's)."""


class Battery:
    """Packs of N drones: charge drawn, current, voltage, state of charge, empty flag."""

    def __init__(self, parameters: BatteryParameters, n: int) -> None:
        self.parameters = parameters
        self.charge_drawn = np.zeros(n)  # Ah
        self.current = np.zeros(n)  # A
        self.voltage = self.open_circuit_voltage()  # V
        self.empty = np.zeros(n, dtype=bool)

    def open_circuit_voltage(self) -> np.ndarray:
        """E(Q) (N,) [V] at the present charge drawn."""
        b = self.parameters
        x = self.charge_drawn / b.capacity
        drop = b.exponential_amplitude * np.exp(
            -b.exponential_rate * (b.capacity - self.charge_drawn)
        )
        return b.e0 + b.e1 * x + b.e2 * x * x - drop

    @property
    def state_of_charge(self) -> np.ndarray:
        """1 − Q/Q_f (N,), 1 when full, 0 when Q_f has been drawn."""
        return np.clip(1.0 - self.charge_drawn / self.parameters.capacity, 0.0, 1.0)

    @property
    def endurance(self) -> np.ndarray:
        """Time (N,) [s] until Q_f is drawn at the present current (inf at no current)."""
        left = np.maximum(self.parameters.capacity - self.charge_drawn, 0.0) * 3600.0
        with np.errstate(divide="ignore"):
            return np.where(self.current > 0.0, left / self.current, np.inf)

    def discharge(
        self,
        dt: float,
        power: np.ndarray | float | None = None,
        current: np.ndarray | float | None = None,
    ) -> None:
        """Draw ``power`` (N,) [W] or ``current`` (N,) [A] for ``dt`` [s]; updates every array."""
        if (power is None) == (current is None):
            raise ValueError("battery.discharge: give either power or current")
        b = self.parameters
        emf = self.open_circuit_voltage()
        if current is None:
            power = np.maximum(np.broadcast_to(power, emf.shape), 0.0)
            discriminant = np.maximum(emf * emf - 4.0 * b.resistance * power, 0.0)
            current = (emf - np.sqrt(discriminant)) / (2.0 * b.resistance)
        current = np.where(self.empty, 0.0, np.broadcast_to(current, emf.shape))
        self.current[:] = current
        self.voltage[:] = emf - b.resistance * current
        self.charge_drawn += current * dt / 3600.0
        self.empty |= (self.charge_drawn >= b.capacity) | (self.voltage <= b.cutoff_voltage)


def rotor_power(
    rotor_speed: np.ndarray, torque_coefficient: np.ndarray | float, parameters: BatteryParameters
) -> np.ndarray:
    """Electrical power (N,) [W] of rotors at speeds (N, 4) [rad/s]: Σ k_Q Ω³/η + P_avionics."""
    omega = np.abs(np.asarray(rotor_speed, dtype=np.float64))
    shaft = np.asarray(torque_coefficient) * np.sum(omega**3, axis=1)
    return shaft / parameters.efficiency + parameters.avionics_power


def throttle_power(
    throttle: np.ndarray, max_power: float, parameters: BatteryParameters
) -> np.ndarray:
    """Electrical power (N,) [W] at throttle δ_t ∈ [0, 1]: P_max δ_t³ + P_avionics."""
    delta = np.clip(np.asarray(throttle, dtype=np.float64), 0.0, 1.0)
    return max_power * delta**3 + parameters.avionics_power
