"""``aeroswarm gui``: set up, run, steer and watch any scenario in the browser (viser).

The page has four panels: **Set-up** (what is fixed for a run, the seed's figure 13,
with Start, Pause / Resume and Reset), **Live** (wind and gust level, wind direction,
the flock's heading, speed and spacing, pacing, trails, camera follow and a remote pad),
**Plots** (drone 0's speed and altitude; the flock's order, union and minimum distance)
and **Export** (the run folder, a GIF or MP4 to download, a standalone HTML replay).
Every control calls a method of :class:`GuiApp`; the methods are what the tests drive
without a browser. Errors (a bad setting, 0 drones) appear in the page, which stays
usable.
"""

from __future__ import annotations

import threading
import time as wall_clock
from pathlib import Path
from typing import Any

import numpy as np

from aeroswarm.errors import ConfigError
from aeroswarm.gui.access import open_server
from aeroswarm.gui.scene import SceneView, framing
from aeroswarm.gui.session import (
    GUI_LIMITS,
    GUI_SCENARIOS,
    RunSession,
    SetupChoices,
    applies,
    autopilot_choices,
)
from aeroswarm.swarm.config import RULES
from aeroswarm.vehicles import VEHICLES

VIEW_HZ = 30.0  # view updates per second
PLOT_HZ = 4.0
PACING = {
    "real time": 1.0,
    "×0.25": 0.25,
    "×0.5": 0.5,
    "×2": 2.0,
    "×5": 5.0,
    "×10": 10.0,
    "as fast as possible": None,
}


def bounds(name: str) -> dict[str, float]:
    """The ``min`` and ``max`` of a set-up number field (:data:`GUI_LIMITS`)."""
    least, most, _ = GUI_LIMITS[name]
    return {"min": least, "max": most}


class GuiApp:
    """The controls, the view and the current :class:`RunSession` of one viser server."""

    def __init__(self, server: Any, out: Path, url: str = "") -> None:
        self.server = server
        self.out = Path(out)
        self.url = url  # the address to open, with the token (see gui/access.py)
        self.session: RunSession | None = None
        self.view = SceneView(server)
        self.view_updates = 0
        self._synced: dict[str, float] = {}  # slider values set from the run, not the user
        self._camera_centres: dict[int, tuple[RunSession, np.ndarray]] = {}
        self._closing = threading.Event()
        self._lock = threading.RLock()
        self._defaults: SetupChoices | None = None  # what fill_defaults last filled in
        self._build_controls()
        self.fill_defaults()
        self._draw_idle_scene()
        self._loop = threading.Thread(
            target=self._view_loop, name="aeroswarm-gui-view", daemon=True
        )
        self._loop.start()

    # -- the page -----------------------------------------------------------------------

    def _build_controls(self) -> None:
        gui = self.server.gui
        defaults = SetupChoices.defaults()
        self.status = gui.add_markdown("**aeroswarm**: choose a scenario and press Start.")
        self.error = gui.add_markdown("")
        with gui.add_folder("Set-up"):
            self.inputs = {
                "scenario": gui.add_dropdown(
                    "Scenario", GUI_SCENARIOS, initial_value=defaults.scenario
                ),
                "vehicle": gui.add_dropdown(
                    "Vehicle", ("default", *VEHICLES.names()), initial_value="default"
                ),
                "drones": gui.add_number("Drones", defaults.drones, step=1, **bounds("drones")),
                "autopilot": gui.add_dropdown(
                    "Autopilot", ("default", *autopilot_choices()), initial_value="default"
                ),
                "fidelity": gui.add_dropdown(
                    "Fidelity", ("default", "realistic", "fast"), initial_value="default"
                ),
                "path_type": gui.add_dropdown(
                    "Path type", ("lines", "fillet", "dubins"), initial_value=defaults.path_type
                ),
                "planner": gui.add_dropdown(
                    "Planner", ("rrt", "rrt-dubins"), initial_value=defaults.planner
                ),
                "algorithm": gui.add_dropdown(
                    "Flocking rule", RULES.names(), initial_value=defaults.algorithm
                ),
                "city": gui.add_checkbox("City", defaults.city),
                "obstacles": gui.add_checkbox("Obstacles", defaults.obstacles),
                "duration": gui.add_number(
                    "Duration [s]", defaults.duration, step=1.0, **bounds("duration")
                ),
                "wind_speed": gui.add_number(
                    "Wind speed [m/s]", defaults.wind_speed, step=0.5, **bounds("wind_speed")
                ),
                "turbulence": gui.add_dropdown(
                    "Turbulence",
                    ("none", "light", "moderate", "severe"),
                    initial_value=defaults.turbulence,
                ),
                "aero": gui.add_dropdown(
                    "Aerodynamics (aero.*)", ("default", "none", "all"), initial_value="default"
                ),
                "seed": gui.add_number("Seed", defaults.seed, step=1, **bounds("seed")),
            }
            self.start_button = gui.add_button("Start", color="green")
            self.pause_button = gui.add_button("Pause", disabled=True)
            self.reset_button = gui.add_button("Reset", disabled=True)
        with gui.add_folder("Live"):
            self.sliders = {
                "wind_level": gui.add_slider("Wind level [%]", 0, 200, 5, 100),
                "gust_level": gui.add_slider("Gust level [%]", 0, 200, 5, 100),
                "wind_direction": gui.add_slider("Wind from [deg]", 0, 355, 5, 0),
                "heading": gui.add_slider("Heading [deg]", 0, 355, 5, 0),
                "speed": gui.add_slider("Speed [m/s]", 0.0, 15.0, 0.5, 3.0),
                "spacing": gui.add_slider("Distance [m]", 2.0, 30.0, 0.5, 7.0),
            }
            self.pacing = gui.add_dropdown("Pacing", tuple(PACING), initial_value="real time")
            self.trails = gui.add_checkbox("Trails", True)
            self.follow = gui.add_checkbox("Camera follows", True)
            self.remote = gui.add_button_group("Remote", ("◀ 15°", "slower", "faster", "15° ▶"))
        with gui.add_folder("Plots"):
            self.plot_drone = self._plot("Drone 0", ("speed [m/s]", "commanded", "altitude [m]"))
            self.plot_flock = self._plot("Flock", ("order", "union", "min distance / 10 m"))
        with gui.add_folder("Export", expand_by_default=False):
            self.save_button = gui.add_button("Save run folder", disabled=True)
            self.gif_button = gui.add_button("Download GIF", disabled=True)
            self.mp4_button = gui.add_button("Download MP4", disabled=True)
            self.html_button = gui.add_button("Write HTML replay", disabled=True)
        self._connect()

    def _plot(self, title: str, labels: tuple[str, ...]) -> Any:
        """A live plot of three series against the simulated time [s] (not a clock time)."""
        from viser import uplot

        colors = ("#2868e6", "#e67814", "#28a050")
        return self.server.gui.add_uplot(
            data=(np.zeros(2),) * 4,
            series=(
                uplot.Series(label="time [s]"),
                *(
                    uplot.Series(label=label, stroke=color, width=1.5)
                    for label, color in zip(labels, colors, strict=True)
                ),
            ),
            scales={"x": uplot.Scale(time=False)},
            axes=(uplot.Axis(label="time [s]"), uplot.Axis()),
            title=title,
            aspect=1.6,
        )

    def _connect(self) -> None:
        for name in ("scenario", "vehicle"):
            self.inputs[name].on_update(lambda _: self._guarded(self.fill_defaults))
        self.start_button.on_click(lambda _: self._guarded(self.start))
        self.pause_button.on_click(lambda _: self._guarded(self.toggle_pause))
        self.reset_button.on_click(lambda _: self._guarded(self.reset))
        actions = {
            "wind_level": lambda v: self.session.set_wind_level(v),
            "gust_level": lambda v: self.session.set_gust_level(v),
            "wind_direction": lambda v: self.session.set_wind_direction(v),
            "heading": lambda v: self.session.steer(heading_deg=v),
            "speed": lambda v: self.session.steer(speed=v),
            "spacing": lambda v: self.session.set_spacing(v),
        }
        for name, slider in self.sliders.items():
            slider.on_update(self._slider_callback(name, actions[name]))
        self.pacing.on_update(lambda _: self._guarded(self.apply_pacing))
        self.trails.on_update(lambda _: setattr(self.view, "show_trails", self.trails.value))
        self.remote.on_click(
            lambda event: self._guarded(lambda: self.press_remote(event.target.value))
        )
        self.save_button.on_click(lambda _: self._guarded(self.save))
        self.gif_button.on_click(
            lambda event: self._guarded(lambda: self.download(event.client, "gif"))
        )
        self.mp4_button.on_click(
            lambda event: self._guarded(lambda: self.download(event.client, "mp4"))
        )
        self.html_button.on_click(lambda _: self._guarded(self.write_html))

    def _slider_callback(self, name: str, action):
        """A slider's callback: apply its value to the run (not when it was only synced)."""

        def apply() -> None:  # under the lock: the last callback reads the last value
            value = self.sliders[name].value
            if self._synced.pop(name, None) != value:
                self._live(action, value)

        def callback(_event: Any) -> None:
            self._guarded(apply)  # viser runs callbacks in a pool, in any order

        return callback

    def _guarded(self, action) -> None:
        """Run a control's action; show a ConfigError (or any error) in the page."""
        try:
            with self._lock:
                action()
            self.error.content = ""
        except ConfigError as error:
            self.error.content = f"⚠ {error}"
        except Exception as error:  # the page must stay usable
            self.error.content = f"⚠ {type(error).__name__}: {error}"

    def _live(self, action, value: float) -> None:
        if self.session is not None:
            action(float(value))

    # -- actions (what the controls do) ------------------------------------------------

    def choices(self) -> SetupChoices:
        return SetupChoices(**{name: handle.value for name, handle in self.inputs.items()})

    def fill_defaults(self) -> None:
        """Show only the choices that apply to the chosen scenario, and give each the
        value ``aeroswarm run SCENARIO`` (with the chosen vehicle) would use where that
        differs from the last scenario's and vehicle's (the user's other choices stay)."""
        scenario = self.inputs["scenario"].value
        defaults = SetupChoices.defaults(scenario, self.inputs["vehicle"].value)
        for name, handle in self.inputs.items():
            value, chosen = getattr(defaults, name), name in ("scenario", "vehicle")
            if not chosen and (self._defaults is None or value != getattr(self._defaults, name)):
                handle.value = value
            handle.visible = applies(name, scenario)
        self._defaults = defaults

    def start(self) -> None:
        """Validate the set-up, build the run and start it (the old run ends first)."""
        choices = self.choices()
        session = RunSession(choices, self.out)  # raises ConfigError before anything runs
        self._end_session()
        self.session = session
        self.apply_pacing()
        self._apply_live_sliders()
        self.view.clear()
        self.view.draw_static(session.scene_geometry(), self._extent(session))
        session.start()
        self.pause_button.disabled = self.reset_button.disabled = False
        for button in (self.save_button, self.gif_button, self.mp4_button, self.html_button):
            button.disabled = False
        self.pause_button.label = "Pause"
        self.status.content = f"**running** {choices.scenario}: {session.sim.drones} drones"

    def toggle_pause(self) -> None:
        if self.session is None:
            return
        if self.session.paused:
            self.session.resume()
            self.pause_button.label = "Pause"
        else:
            self.session.pause()
            self.pause_button.label = "Resume"

    def reset(self) -> None:
        """End the run (its folder is kept) and clear the view."""
        self._end_session()
        self.view.clear()
        self._draw_idle_scene()
        self.pause_button.disabled = self.reset_button.disabled = True
        self.pause_button.label = "Pause"
        self.status.content = "**reset**: choose a scenario and press Start."

    def apply_pacing(self) -> None:
        if self.session is not None:
            self.session.set_speed_factor(PACING[self.pacing.value])

    def press_remote(self, key: str) -> None:
        """The remote pad: turn the flock by 15° or change its speed by 1 m/s."""
        heading, speed = self.sliders["heading"], self.sliders["speed"]
        if key.startswith("◀"):
            heading.value = (heading.value - 15) % 360
        elif key.endswith("▶"):
            heading.value = (heading.value + 15) % 360
        elif key == "faster":
            speed.value = min(speed.value + 1.0, 15.0)
        elif key == "slower":
            speed.value = max(speed.value - 1.0, 0.0)  # the sliders' callbacks steer

    def save(self) -> Path:
        """End the run and write its folder (summary, plots); returns the folder."""
        session = self._need_session()
        result = session.stop()
        self.status.content = f"**saved** {result.folder}"
        return result.folder

    def download(self, client: Any, kind: str) -> Path:
        """Render the flight so far as a GIF or MP4 and send it to ``client``."""
        from aeroswarm.io.flock_plots import flight_gif

        session = self._need_session()
        path = session.planned.folder / "plots" / f"flight.{kind}"
        flight_gif(session.recording(), path, title=session.choices.scenario)
        if client is not None:
            client.send_file_download(path.name, path.read_bytes())
        self.status.content = f"**wrote** {path}"
        return path

    def write_html(self) -> Path:
        """A standalone HTML replay of the run so far, in its folder."""
        from aeroswarm.gui.replay import write_html_replay

        session = self._need_session()
        path = write_html_replay(
            session.recording(),
            session.planned.folder / "replay.html",
            title=session.choices.scenario,
        )
        self.status.content = f"**wrote** {path}"
        return path

    def close(self) -> None:
        """Stop drawing and end the run (before the server stops)."""
        self._closing.set()
        self._loop.join(2.0)
        self._end_session()

    # -- helpers ------------------------------------------------------------------------

    def _need_session(self) -> RunSession:
        if self.session is None:
            raise ConfigError("no run yet: press Start first")
        return self.session

    def _end_session(self) -> None:
        if self.session is not None:
            self.session.stop()
            self.session = None

    def _apply_live_sliders(self) -> None:
        """Show the new run's values on the sliders (without steering the run)."""
        session, values = self.session, {}
        if session.wind is not None:
            values["wind_level"] = session.wind.level_pct
            values["gust_level"] = session.wind.gust_level_pct
            values["wind_direction"] = session.config.wind.direction_deg % 360
        if session.flock is not None:
            values["heading"] = round(session.flock.heading_deg / 5) * 5 % 360
            velocity = session.flock.objective.migration_velocity or (0.0, 0.0, 0.0)
            values["speed"] = round(float(np.hypot(velocity[0], velocity[1])) * 2) / 2
            if hasattr(type(session.flock.rule), "spacing"):
                values["spacing"] = min(max(round(session.flock.spacing * 2) / 2, 2.0), 30.0)
        for name, value in values.items():
            if self.sliders[name].value != value:
                self._synced[name] = value
                self.sliders[name].value = value

    def _extent(self, session: RunSession) -> float:
        positions = np.concatenate([g.position_ned for g in session.sim.groups.values()])
        return 4.0 * float(np.ptp(positions[:, :2]) + 50.0)

    def _draw_idle_scene(self) -> None:
        self.view.draw_static({}, 200.0)

    def _view_loop(self) -> None:
        """Draw each new state of the run (at most VIEW_HZ) and its plots at PLOT_HZ."""
        next_plot, drawn, last_frame = 0.0, None, 0.0
        while not self._closing.is_set():
            session = self.session
            if session is None:
                self._closing.wait(0.05)
                continue
            session.new_state.wait(0.1)  # set by the run thread after every chunk
            session.new_state.clear()
            pause = last_frame + 1.0 / VIEW_HZ - wall_clock.perf_counter()
            if pause > 0 and self._closing.wait(pause):
                return
            last_frame = wall_clock.perf_counter()
            try:
                snapshot = session.snapshot()
                if snapshot is drawn:  # paused or finished: nothing new to send
                    self._update_status(session, snapshot)
                    continue
                drawn = snapshot
                with self.server.atomic():
                    self.view.update(snapshot)
                self.view_updates += 1
                if self.follow.value:
                    self._follow(snapshot, session)
                now = wall_clock.perf_counter()
                if now >= next_plot:
                    next_plot = now + 1.0 / PLOT_HZ
                    self._update_status(session, snapshot)
                    self._update_plots(session)
            except Exception as error:  # keep drawing the next frame
                self.error.content = f"⚠ view: {type(error).__name__}: {error}"

    def _follow(self, snapshot: dict[str, Any], session: RunSession) -> None:
        """Keep every camera's offset from the flock's centre (new cameras: behind it)."""
        position, centre = framing(snapshot)
        for client_id, client in self.server.get_clients().items():
            previous = self._camera_centres.get(client_id)
            if previous is None or previous[0] is not session:
                client.camera.position = position
            else:
                client.camera.position = np.asarray(client.camera.position) + centre - previous[1]
            client.camera.look_at = centre
            self._camera_centres[client_id] = (session, centre)

    def _update_status(self, session: RunSession, snapshot: dict[str, Any]) -> None:
        counts = snapshot["counts"]
        state = "finished" if session.finished else ("paused" if session.paused else "running")
        text = (
            f"**{state}** {session.choices.scenario}: t = {snapshot['time']:.1f} / "
            f"{session.config.duration:g} s, {session.sim.drones} drones (flying "
            f"{counts['flying']}, landed {counts['landed']}, crashed {counts['crashed']})"
        )
        if session.finished and session.result is not None:
            text += f"  \nrun folder: `{session.result.folder}`"
        if session.error:
            text += f"  \n⚠ {session.error}"
        self.status.content = text
        if session.finished and not self.pause_button.disabled:  # nothing left to pause
            self.pause_button.disabled = True
            self.pause_button.label = "Pause"

    def _update_plots(self, session: RunSession) -> None:
        history = session.history
        if len(history.time) < 2:
            return
        time = np.array(history.time)
        column = lambda key: np.array(history.series.get(key, [np.nan] * time.size))  # noqa: E731
        self.plot_drone.data = (time, column("speed"), column("speed_cmd"), column("altitude"))
        self.plot_flock.data = (
            time,
            column("order"),
            column("union"),
            column("distance_min") / 10.0,
        )


def serve(host: str = "127.0.0.1", port: int = 8080, out: Path = Path("runs")) -> GuiApp:
    """Start the server (``port`` 0: a free one) and the GUI on it; returns at once (the
    server runs in threads). Raises ConfigError for a busy port or an unusable host."""
    server, url = open_server(host, port, label="aeroswarm")
    server.gui.configure_theme(control_width="large")
    return GuiApp(server, out, url)
