"""The GUI's controls called as the page would call them, without a browser."""

from __future__ import annotations

import json
import time

import pytest

from aeroswarm.gui.session import GUI_LIMITS, SetupChoices
from aeroswarm.scenarios.loading import load_scenario


def set_up(gui, **values) -> None:
    defaults = {"scenario": "flocking", "drones": 12, "fidelity": "fast", "duration": 8.0}
    for name, value in {**defaults, **values}.items():
        gui.inputs[name].value = value


def wait_for(condition, timeout=60.0) -> None:
    end = time.monotonic() + timeout
    while not condition():
        assert time.monotonic() < end, "timed out"
        time.sleep(0.05)


@pytest.mark.parametrize(
    ("values", "message"),
    [({"drones": 0}, "drones"), ({"drones": 2_000_000}, "drones"), ({"duration": 0}, "duration")],
)
def test_bad_input_shows_in_the_page_and_the_gui_stays_usable(gui, values, message):
    set_up(gui, **values)
    gui._guarded(gui.start)
    assert gui.error.content.startswith("⚠") and message in gui.error.content
    assert gui.session is None
    set_up(gui)  # fixed: the same page starts a run
    gui._guarded(gui.start)
    assert gui.error.content == "" and gui.session is not None


def test_start_steer_pause_reset(gui):
    set_up(gui, wind_speed=5.0)
    gui._guarded(gui.start)
    session = gui.session
    wait_for(lambda: session.sim.time > 0.5)
    gui.sliders["wind_level"].value = 40  # as the page does: the slider's callback runs
    gui._guarded(lambda: gui.press_remote("15° ▶"))
    gui._guarded(lambda: gui.press_remote("faster"))
    wait_for(lambda: session.wind.level_pct == 40.0)
    wait_for(lambda: session.flock.heading_deg == pytest.approx(15.0))
    assert gui.sliders["heading"].value == 15 and gui.sliders["speed"].value == 4.0
    gui._guarded(gui.toggle_pause)
    assert session.paused and gui.pause_button.label == "Resume"
    frozen = session.sim.time
    time.sleep(0.4)
    assert session.sim.time == frozen
    gui._guarded(gui.toggle_pause)
    assert not session.paused
    wait_for(lambda: gui.view_updates > 5)
    wait_for(lambda: "running" in gui.status.content or "finished" in gui.status.content, 5)
    gui._guarded(gui.reset)
    assert gui.session is None and session.result is not None
    assert json.loads((session.result.folder / "summary.json").read_text())["drones"] == 12


def test_exports(gui):
    set_up(gui, duration=4.0)
    gui.pacing.value = "as fast as possible"
    gui._guarded(gui.start)
    session = gui.session
    assert session.speed_factor is None
    assert session.wait(120)
    gif = gui.download(None, "gif")
    assert gif.read_bytes()[:6] in (b"GIF89a", b"GIF87a")
    html = gui.write_html()
    assert "const D = {" in html.read_text()
    folder = gui.save()
    assert (folder / "summary.json").is_file() and (folder / "plots").is_dir()


def test_controller_run_has_no_flock_to_steer(gui):
    set_up(gui, scenario="controller", drones=1, fidelity="default")
    gui._guarded(gui.start)
    gui._guarded(lambda: gui.session.steer(heading_deg=30.0))
    assert "only flocking runs" in gui.error.content
    gui._guarded(gui.reset)
    assert gui.error.content == ""


def test_the_page_opens_with_the_defaults_of_aeroswarm_run(gui):
    assert gui.choices() == SetupChoices.defaults("flocking")
    assert gui.choices().config() == load_scenario("flocking", overrides={"video": False})


def test_choosing_a_scenario_fills_its_defaults_and_shows_only_its_choices(gui):
    visible = lambda: {name for name, handle in gui.inputs.items() if handle.visible}  # noqa: E731
    assert {"algorithm", "obstacles"} <= visible()
    assert not {"path_type", "planner"} & visible()
    gui.inputs["scenario"].value = "path-planner"  # as the page does: the callback runs
    assert gui.choices() == SetupChoices.defaults("path-planner")
    assert "planner" in visible() and not {"path_type", "algorithm", "obstacles"} & visible()
    gui.inputs["seed"].value = 7  # the user's own choice
    gui.inputs["vehicle"].value = "fixed-wing"  # its own duration, the same drones
    fixed_wing = load_scenario("path-planner", overrides={"vehicle": "fixed-wing"})
    assert gui.inputs["duration"].value == fixed_wing.duration != 120.0
    assert gui.inputs["seed"].value == 7
    gui.inputs["scenario"].value = "flocking"
    assert gui.inputs["drones"].value == 40 and gui.inputs["seed"].value == 7


def test_number_fields_are_bounded_in_the_page(gui):
    for name, (least, most, _) in GUI_LIMITS.items():
        assert (gui.inputs[name].min, gui.inputs[name].max) == (least, most)


def test_pause_is_disabled_once_the_run_is_over(gui):
    set_up(gui, duration=1.0)
    gui.pacing.value = "as fast as possible"
    gui._guarded(gui.start)
    assert not gui.pause_button.disabled
    assert gui.session.wait(120)
    wait_for(lambda: gui.pause_button.disabled, 10)
    assert not gui.reset_button.disabled  # Reset still clears the finished run
    gui._guarded(gui.reset)
    assert gui.pause_button.disabled and gui.reset_button.disabled
