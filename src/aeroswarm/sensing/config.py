"""The ``estimation`` and ``battery`` sections: which estimators run, and each drone's pack.

The sensors (:class:`aeroswarm.sensing.sensors.SensorsConfig`) have their section in
their own module; these two sections pick the estimators and the battery::

    estimation: {enabled: true}          # record the estimates beside the truth
    use_estimates: true                  # quadcopter autopilots fly on them
    battery: true                        # the preset's pack, drones land when it is low
    battery: {capacity: 0.5, land_at_charge: 0.1}
"""

from __future__ import annotations

from pydantic import Field

from aeroswarm.config.base import StrictModel, quantity
from aeroswarm.sensing.battery import BatteryParameters
from aeroswarm.sensing.estimators import AttitudeEkfConfig, GpsWindEkfConfig
from aeroswarm.sensing.navigation_ekf import NavigationEkfConfig


class EstimationConfig(StrictModel):
    """State estimators, run at the IMU rate (``sensors.gyro.rate_hz``)."""

    enabled: bool = Field(
        False, description="run the sensors and estimators (implied by use_estimates)"
    )
    navigation: NavigationEkfConfig = Field(
        default_factory=NavigationEkfConfig, description="quadcopters: the navigation EKF"
    )
    attitude: AttitudeEkfConfig = Field(
        default_factory=AttitudeEkfConfig, description="aircraft: the attitude EKF (book §8.6)"
    )
    gps_wind: GpsWindEkfConfig = Field(
        default_factory=GpsWindEkfConfig, description="aircraft: the GPS and wind EKF (§8.7)"
    )
    altitude_cutoff_hz: float = quantity(
        2.0, "Hz", "aircraft: low-pass cutoff of the barometric altitude (§8.2)", gt=0
    )
    airspeed_cutoff_hz: float = quantity(
        2.0, "Hz", "aircraft: low-pass cutoff of the pitot airspeed (§8.2)", gt=0
    )


class BatteryConfig(BatteryParameters):
    """A battery per drone (the preset's pack by default) and what happens when it runs low.

    Integrated at ``rates.command_hz``, where it also overrides the commands of the
    drones that are landing.
    """

    land_when_empty: bool = Field(
        True, description="drones land when the charge falls to land_at_charge"
    )
    land_at_charge: float = quantity(
        0.05, "-", "state of charge at which a drone starts to land", ge=0, lt=1
    )
    descent_speed: float = quantity(1.0, "m/s", "landing descent speed", gt=0)
    aircraft_max_power: float = quantity(
        600.0, "W", "aircraft: electrical power at full throttle (P = P_max δ_t³)", gt=0
    )
