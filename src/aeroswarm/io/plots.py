"""PNG plots of a recording (matplotlib, no display needed).

:func:`state_plot` is the seed's state plot (its figure 6): one drone's position,
velocity, acceleration, attitude, body rates and actuators against time, the true
value as a solid line, the commanded or set-point value dashed and, when the run
estimated its state (``estimate/*`` datasets), the estimate as a thin green line.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from aeroswarm.io.recorder import Recording

COLORS = ("tab:blue", "tab:orange", "tab:purple", "tab:red")
ESTIMATE_COLOR = "tab:green"


def _matplotlib():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _panel(axis, time, true, commanded, labels, title, unit, estimated=None) -> None:
    for k, label in enumerate(labels):
        axis.plot(time, true[:, k], color=COLORS[k], lw=1.4, label=label)
        if estimated is not None:
            axis.plot(time, estimated[:, k], color=ESTIMATE_COLOR, lw=0.9,
                      label="estimated" if k == 0 else None)  # fmt: skip
        if commanded is not None and np.isfinite(commanded[:, k]).any():
            axis.plot(
                time,
                commanded[:, k],
                color=COLORS[k],
                lw=1.1,
                ls="--",
                alpha=0.8,
                label=f"{label} cmd",
            )
    axis.set_title(title, fontsize=10, loc="left")
    axis.set_ylabel(unit)
    axis.grid(alpha=0.3)
    axis.legend(fontsize=7, ncol=2, loc="best", framealpha=0.7)


def _pick(fields: dict[str, np.ndarray], key: str, drone: int) -> np.ndarray | None:
    array = fields.get(key)
    return None if array is None else np.asarray(array[:, drone], dtype=np.float64)


def state_plot(
    recording: Recording, path: Path, *, group: str | None = None, drone: int = 0, title: str = ""
) -> Path:
    """Write the six-panel state plot of one drone to ``path`` (groups that record an
    airspeed, aircraft, get their own panels)."""
    name = group or next(iter(recording.groups))
    if "airspeed" in recording.group(name):
        return aircraft_state_plot(recording, path, group=name, drone=drone, title=title)
    plt = _matplotlib()
    fields = recording.group(group)
    time = recording.time
    degrees = 180.0 / np.pi

    position = _pick(fields, "position_ned", drone).copy()
    position[:, 2] *= -1.0
    position_cmd = _pick(fields, "setpoint/position_ned", drone)
    if position_cmd is None and "command/position_ned" in fields:
        position_cmd = _pick(fields, "command/position_ned", drone)
    if position_cmd is not None:
        position_cmd = position_cmd.copy()
        position_cmd[:, 2] *= -1.0

    position_est = _pick(fields, "estimate/position_ned", drone)
    if position_est is not None:
        position_est[:, 2] *= -1.0

    figure, axes = plt.subplots(3, 2, figsize=(13, 9.5), sharex=True)
    _panel(axes[0, 0], time, position, position_cmd, ("north", "east", "altitude"), "Position",
           "m", position_est)  # fmt: skip
    _panel(
        axes[0, 1],
        time,
        _pick(fields, "velocity_ned", drone),
        _pick(fields, "setpoint/velocity_ned", drone),
        ("v_n", "v_e", "v_d"),
        "Velocity (NED)",
        "m/s",
        _pick(fields, "estimate/velocity_ned", drone),
    )
    _panel(
        axes[1, 0],
        time,
        _pick(fields, "acceleration_ned", drone),
        _pick(fields, "setpoint/acceleration_ned", drone),
        ("a_n", "a_e", "a_d"),
        "Acceleration (NED)",
        "m/s²",
    )
    attitude_cmd = _pick(fields, "setpoint/attitude_euler", drone)
    attitude_est = _pick(fields, "estimate/attitude_euler", drone)
    _panel(
        axes[1, 1],
        time,
        np.unwrap(_pick(fields, "attitude_euler", drone), axis=0) * degrees,
        None if attitude_cmd is None else np.unwrap(attitude_cmd, axis=0) * degrees,
        ("roll φ", "pitch θ", "yaw ψ"),
        "Attitude",
        "deg",
        None if attitude_est is None else np.unwrap(attitude_est, axis=0) * degrees,
    )
    rates = _pick(fields, "angular_velocity_body", drone)
    if rates is not None:
        rates_cmd = _pick(fields, "setpoint/angular_velocity_body", drone)
        _panel(
            axes[2, 0],
            time,
            rates * degrees,
            None if rates_cmd is None else rates_cmd * degrees,
            ("p", "q", "r"),
            "Body rates",
            "deg/s",
        )
    else:
        axes[2, 0].text(
            0.5,
            0.5,
            "no attitude dynamics (point mass)",
            ha="center",
            transform=axes[2, 0].transAxes,
        )
        axes[2, 0].set_title("Body rates", fontsize=10, loc="left")
        axes[2, 0].set_yticks([])
    speed = _pick(fields, "rotor_speed", drone)
    if speed is not None:
        max_speed = np.atleast_1d(
            recording.attributes.get(group or next(iter(recording.groups)), {}).get(
                "rotor_max_speed", [1.0]
            )
        )[drone]
        _panel(
            axes[2, 1],
            time,
            speed / max_speed,
            _pick(fields, "rotor_command", drone),
            ("rotor 1", "rotor 2", "rotor 3", "rotor 4"),
            "Actuators (rotor speed / max)",
            "-",
        )
    else:
        axes[2, 1].text(
            0.5, 0.5, "no actuators (point mass)", ha="center", transform=axes[2, 1].transAxes
        )
        axes[2, 1].set_title("Actuators", fontsize=10, loc="left")
        axes[2, 1].set_yticks([])
    for axis in axes[2]:
        axis.set_xlabel("time [s]")
    return _save(plt, figure, path, title or "State of drone 0", "estimate/position_ned" in fields)


def _save(plt, figure, path: Path, title: str, estimated: bool, twins: bool = False) -> Path:
    figure.suptitle(title, fontsize=12)
    legend = "solid: true   dashed: commanded / set-point"
    figure.text(0.99, 0.005, legend + ("   green: estimated" if estimated else ""),
                ha="right", fontsize=8, color="0.4")  # fmt: skip
    # Fixed margins (room for twin axes' labels): tight_layout costs a whole draw.
    right, wspace = (0.93, 0.32) if twins else (0.985, 0.14)
    figure.subplots_adjust(left=0.055, right=right, bottom=0.065, top=0.935, wspace=wspace,
                           hspace=0.17)  # fmt: skip
    path.parent.mkdir(parents=True, exist_ok=True)
    figure.savefig(path, dpi=110)
    plt.close(figure)
    return path


def _note(axis, text: str, title: str) -> None:
    axis.text(0.5, 0.5, text, ha="center", transform=axis.transAxes)
    axis.set_title(title, fontsize=10, loc="left")
    axis.set_yticks([])


def aircraft_state_plot(
    recording: Recording, path: Path, *, group: str, drone: int = 0, title: str = ""
) -> Path:
    """The state plot of one aircraft: position, air data, attitude, course, rates, surfaces."""
    plt = _matplotlib()
    fields = recording.group(group)
    time = recording.time
    degrees = 180.0 / np.pi
    figure, axes = plt.subplots(3, 2, figsize=(13, 9.5), sharex=True)

    position = _pick(fields, "position_ned", drone)
    altitude_cmd = _pick(fields, "command/altitude", drone)
    position_est = _pick(fields, "estimate/position_ned", drone)
    _panel(axes[0, 0], time, -position[:, 2:3],
           None if altitude_cmd is None else altitude_cmd[:, None], ("altitude",), "Position",
           "altitude [m]", None if position_est is None else -position_est[:, 2:3])  # fmt: skip
    track = axes[0, 0].twinx()
    track.plot(time, position[:, 0], color=COLORS[1], lw=0.9, alpha=0.6, label="north")
    track.plot(time, position[:, 1], color=COLORS[2], lw=0.9, alpha=0.6, label="east")
    track.set_ylabel("north, east [m]")
    track.legend(fontsize=7, loc="lower right", framealpha=0.7)

    airspeed = _pick(fields, "airspeed", drone)
    airspeed_cmd = _pick(fields, "command/airspeed", drone)
    airspeed_est = _pick(fields, "estimate/airspeed", drone)
    _panel(
        axes[0, 1],
        time,
        airspeed[:, None],
        None if airspeed_cmd is None else airspeed_cmd[:, None],
        ("V_a",),
        "Air data",
        "m/s",
        None if airspeed_est is None else airspeed_est[:, None],
    )
    air_data = _pick(fields, "air_data", drone)
    if air_data is not None:
        angles = axes[0, 1].twinx()
        angles.plot(time, air_data[:, 1] * degrees, color=COLORS[1], lw=1.0, label="α")
        angles.plot(time, air_data[:, 2] * degrees, color=COLORS[2], lw=1.0, label="β")
        angles.set_ylabel("α, β [deg]")
        angles.legend(fontsize=7, loc="lower right", framealpha=0.7)

    attitude = np.unwrap(_pick(fields, "attitude_euler", drone), axis=0) * degrees
    attitude_est = _pick(fields, "estimate/attitude_euler", drone)
    if attitude_est is not None:
        attitude_est = np.unwrap(attitude_est, axis=0) * degrees
    attitude_cmd = np.full_like(attitude, np.nan)
    for k, key in enumerate(("setpoint/roll", "setpoint/pitch")):
        if key in fields:
            attitude_cmd[:, k] = _pick(fields, key, drone) * degrees
    _panel(
        axes[1, 0],
        time,
        attitude[:, :2],
        attitude_cmd[:, :2],
        ("roll φ", "pitch θ"),
        "Attitude",
        "deg",
        None if attitude_est is None else attitude_est[:, :2],
    )

    course = np.unwrap(_pick(fields, "course", drone)) * degrees
    course_cmd = _pick(fields, "command/course", drone)
    course_cmd = None if course_cmd is None else np.unwrap(course_cmd) * degrees
    shift = (
        360.0 * np.round((np.nanmean(course_cmd) - np.mean(course)) / 360.0)
        if (course_cmd is not None)
        else 0.0
    )
    _panel(
        axes[1, 1],
        time,
        np.column_stack([course + shift, attitude[:, 2] + shift]),
        None if course_cmd is None else np.column_stack([course_cmd, course_cmd * np.nan]),
        ("course χ", "heading ψ"),
        "Course and heading",
        "deg",
    )

    rates = _pick(fields, "angular_velocity_body", drone)
    if rates is None:
        _note(axes[2, 0], "no body rates (fast guidance model)", "Body rates")
        _note(axes[2, 1], "no control surfaces (fast guidance model)", "Controls")
    else:
        _panel(axes[2, 0], time, rates * degrees, None, ("p", "q", "r"), "Body rates", "deg/s")
        controls = _pick(fields, "controls", drone)
        _panel(
            axes[2, 1],
            time,
            controls[:, :3] * degrees,
            None,
            ("δe", "δa", "δr"),
            "Control surfaces and throttle",
            "deg",
        )
        throttle = axes[2, 1].twinx()
        throttle.plot(time, controls[:, 3], color=COLORS[3], lw=1.2, label="δt")
        throttle.set_ylim(-0.05, 1.05)
        throttle.set_ylabel("throttle δt")
        throttle.legend(fontsize=7, loc="lower right", framealpha=0.7)
    for axis in axes[2]:
        axis.set_xlabel("time [s]")
    estimated = "estimate/position_ned" in fields
    return _save(plt, figure, path, title or f"State of aircraft {drone}", estimated, twins=True)
