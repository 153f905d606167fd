"""Scenarios ``downwash`` and ``ground-effect``: the ``aero`` effects measured in flight.

* ``downwash``: two drones of a preset flown by the position autopilot; the upper one
  crosses ``downwash.separation_m`` above the lower one, north at
  ``downwash.crossing_speed``, while the lower one holds its position. ``summary.json``
  gets ``downwash.altitude_dip_m`` (the lower drone's largest drop below its altitude
  when the crossing starts) and ``downwash.predicted_dip_m`` beside it: the jet model
  (:mod:`~aeroswarm.vehicles.quadcopter.aero`) at the lower drone as the upper one passes
  at the crossing speed, its force (body drag ½ρS w², rotor drag k_z ΣΩ w when on) fed
  through the vertical position and velocity loops of the cascade, linearised (PI
  velocity loop, P position loop, rotor lag neglected); also the jet's speed there,
  modelled and measured. Plot: ``downwash.png``, both altitudes and the downwash felt.
* ``ground-effect``: one drone per height of ``ground_effect.heights_m`` holding its
  position; ``summary.json`` gets ``ground_effect.rotor_speed_ratio`` per height (the
  mean rotor speed over the last ``average_s`` over the hover speed √(mg/4k_T) out of
  ground effect) and ``ground_effect.model_ratio``, √(1 − (R/4z)²), the rotor speed that
  gives the same thrust with Cheeseman and Bennett's ratio. Plot: ``ground_effect.png``.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from aeroswarm.core.simulation import Simulation
from aeroswarm.errors import ConfigError
from aeroswarm.io.recorder import Recording
from aeroswarm.scenarios.aero_config import DownwashScenario, GroundEffectScenario
from aeroswarm.scenarios.groups import vehicle_group
from aeroswarm.scenarios.schema import ScenarioConfig
from aeroswarm.scenarios.types import Assembly
from aeroswarm.vehicles.quadcopter.aero import ground_effect_ratio, jet_velocity


class Crossing:
    """The crossing drone's position command: north along a line at a constant speed."""

    name = "command"

    def __init__(self, group, settings: DownwashScenario, rate_hz: float) -> None:
        self.group, self.settings, self.rate_hz = group, settings, rate_hz
        self.start = group.state.position_ned[1].copy()

    def __call__(self, sim: Simulation) -> None:
        s = self.settings
        travelled = min(max(sim.time - s.start_time, 0.0) * s.crossing_speed, 2 * s.half_length)
        self.group.command.position_ned[1, 0] = self.start[0] + travelled


def _one_quadcopter_group(config: ScenarioConfig, drones: int):
    if config.vehicle != "quadcopter" or config.fidelity != "realistic" or config.groups:
        raise ConfigError(f"{config.scenario}: flies one group of realistic quadcopters")
    if config.autopilot != "position":
        raise ConfigError(f"{config.scenario}: needs autopilot=position (the drones hold)")
    return vehicle_group(config.model_copy(update={"drones": drones}), "quadcopters")


def heights(config: ScenarioConfig) -> list[float]:
    """The ground-effect scenario's hover heights [m]."""
    settings = config.ground_effect or GroundEffectScenario()
    if settings.heights_m is not None:
        return list(settings.heights_m)
    radius = config.quadcopter.rotor_radius
    return [radius, 2.0 * radius, 4.0 * radius, 8.0 * radius, 1.0]


def build(config: ScenarioConfig) -> Assembly:
    """Two drones, one crossing above the other; or one drone per hover height."""
    if config.scenario == "downwash":
        settings = config.downwash or DownwashScenario()
        group = _one_quadcopter_group(config, 2)
        low, above = -config.start.altitude, -config.start.altitude - settings.separation_m
        group.place(np.array([[0.0, 0.0, low], [-settings.half_length, 0.0, above]]))
        assembly = Assembly(groups=[group])
        assembly.add(Crossing(group, settings, config.rates.command_hz), "rates.command_hz")
        return assembly
    ladder = heights(config)
    group = _one_quadcopter_group(config, len(ladder))
    position = np.zeros((len(ladder), 3))
    position[:, 1] = config.start.spacing * np.arange(len(ladder))
    position[:, 2] = -np.asarray(ladder)
    group.place(position)
    return Assembly(groups=[group])


def predicted_dip(sim: Simulation, config: ScenarioConfig) -> tuple[float | None, float]:
    """The linearised cascade's largest drop [m] under the modelled jet, and the jet's
    speed [m/s] straight below the crossing drone (see the module docstring)."""
    group = sim.groups["quadcopters"]
    s = config.downwash or DownwashScenario()
    p, density = group.physics[0], config.environment.air_density
    thrust = p["mass"] * config.environment.gravity
    hover_speed = math.sqrt(thrust / (4.0 * p["thrust_coefficient"]))
    axial = 4.0 * hover_speed * p["rotor_drag"][1] if group.aero.rotor_drag else 0.0
    peak = jet_velocity(thrust, p["rotor_radius"], density, s.separation_m, 0.0)
    gains = getattr(group.controller, "gains", None)
    if gains is None or "velocity_vertical" not in gains.dtype.names:
        return None, peak
    k_p, k_v = gains["position_vertical"][0], gains["velocity_vertical"][0]
    k_i = gains["velocity_integral_vertical"][0]
    dt, drop, rate, integral, largest = 1e-3, 0.0, 0.0, 0.0, 0.0
    for k in range(round((2 * s.half_length / s.crossing_speed + 3.0) / dt)):
        across = abs(-s.half_length + s.crossing_speed * k * dt)
        w = jet_velocity(thrust, p["rotor_radius"], density, s.separation_m, across)
        push = (0.5 * density * p["drag_area"] * w * w + axial * w) / p["mass"]
        error = -(k_p * drop + rate)  # the velocity loop's error, down positive
        integral += error * dt
        rate += (push + k_v * error + k_i * integral) * dt
        drop += rate * dt
        largest = max(largest, drop)
    return largest, peak


def summarize(sim: Simulation, config: ScenarioConfig, recording: Recording) -> dict:
    """``downwash`` or ``ground_effect`` (see the module docstring)."""
    fields = recording.group("quadcopters")
    time = recording.time
    if config.scenario == "downwash":
        s = config.downwash or DownwashScenario()
        altitude = -fields["position_ned"][:, 0, 2]
        crossing = time >= s.start_time
        start = float(np.interp(s.start_time, time, altitude))
        predicted, peak = predicted_dip(sim, config)
        felt = fields["aero/downwash_d"][:, 0] if "aero/downwash_d" in fields else None
        return {"downwash": {
            "separation_m": s.separation_m,
            "altitude_dip_m": float(start - altitude[crossing].min()),
            "predicted_dip_m": predicted,
            "peak_downwash_m_s": None if felt is None else float(felt.max()),
            "predicted_downwash_m_s": peak,
        }}  # fmt: skip
    p = sim.groups["quadcopters"].physics[0]
    settings = config.ground_effect or GroundEffectScenario()
    late = time >= time[-1] - settings.average_s
    hover = math.sqrt(p["mass"] * config.environment.gravity / (4.0 * p["thrust_coefficient"]))
    ratio = fields["rotor_speed"][late].mean(axis=(0, 2)) / hover
    altitude = -fields["position_ned"][late, :, 2].mean(axis=0)
    model = [1.0 / math.sqrt(ground_effect_ratio(z, p["rotor_radius"])) for z in altitude]
    return {"ground_effect": {
        "heights_m": heights(config),
        "heights_r": [h / p["rotor_radius"] for h in heights(config)],
        "altitude_m": altitude.tolist(),
        "rotor_speed_ratio": ratio.tolist(),
        "model_ratio": model,
    }}  # fmt: skip


def plot(recording: Recording, config: ScenarioConfig, folder: Path) -> list[Path]:
    """``downwash.png`` (altitudes, downwash felt) or ``ground_effect.png`` (ratios)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fields, time = recording.group("quadcopters"), recording.time
    folder.mkdir(parents=True, exist_ok=True)
    figure, axes = plt.subplots(1, 2, figsize=(11, 4), constrained_layout=True)
    if config.scenario == "downwash":
        altitude = -fields["position_ned"][..., 2]
        axes[0].plot(time, altitude[:, 1], label="crossing drone")
        axes[0].plot(time, altitude[:, 0], label="drone below")
        axes[0].set(xlabel="time [s]", ylabel="altitude [m]", title="altitudes")
        axes[0].legend()
        if "aero/downwash_d" in fields:
            axes[1].plot(time, fields["aero/downwash_d"][:, 0])
        axes[1].set(xlabel="time [s]", ylabel="downwash [m/s]", title="downwash on the lower drone")
        path = folder / "downwash.png"
    else:
        p = (config.quadcopter.rotor_radius, config.quadcopter.thrust_coefficient)
        late = time >= time[-1] - (config.ground_effect or GroundEffectScenario()).average_s
        z = -fields["position_ned"][late, :, 2].mean(axis=0) / p[0]
        hover = math.sqrt(config.quadcopter.mass * config.environment.gravity / (4.0 * p[1]))
        ratio = fields["rotor_speed"][late].mean(axis=(0, 2)) / hover
        grid = np.geomspace(0.5, max(z.max(), 8.0), 200)  # even on the log axis
        axes[0].plot(grid, np.sqrt(1.0 - (1.0 / (4.0 * grid)) ** 2), label="model")
        axes[0].plot(z, ratio, "o", label="flown")
        axes[0].set(xscale="log", xlabel="height z/R", ylabel="Ω / Ω_hover (out of ground effect)")
        axes[0].legend()
        lines = axes[1].plot(time, fields["rotor_speed"].mean(axis=2) / hover)
        axes[1].legend(lines, [f"z = {height:.2g} R" for height in z], fontsize="small")
        axes[1].set(xlabel="time [s]", ylabel="Ω / Ω_hover", title="rotor speed at each height")
        path = folder / "ground_effect.png"
    figure.savefig(path, dpi=100)
    plt.close(figure)
    return [path]
