"""End to end in real headless Chromium (Debian's chromium, driven by Playwright).

The page is driven as a user would: fill the set-up, press Start, move the wind slider
and the heading with the keyboard, pause, reset; the assertions are on the Python side
(the simulation's wind and migration changed). Screenshots go to
``$AEROSWARM_ARTIFACTS`` (default: ``aeroswarm-test-artifacts`` in the system's
temporary folder, never into the repository).
"""

from __future__ import annotations

import contextlib
import functools
import http.server
import os
import re
import shutil
import tempfile
import threading
import time
from pathlib import Path

import numpy as np
import pytest

playwright = pytest.importorskip("playwright.sync_api")
CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")
pytestmark = pytest.mark.skipif(
    CHROMIUM is None, reason="needs Debian's chromium (.ci/run installs it)"
)
ARTIFACTS = Path(
    os.environ.get("AEROSWARM_ARTIFACTS")
    or Path(tempfile.gettempdir()) / "aeroswarm-test-artifacts"
)


def wait_for(condition, timeout=60.0) -> None:
    end = time.monotonic() + timeout
    while not condition():
        assert time.monotonic() < end, "timed out"
        time.sleep(0.05)


@pytest.fixture
def page():
    with playwright.sync_playwright() as p:
        browser = p.chromium.launch(executable_path=CHROMIUM, args=["--no-sandbox"])
        page = browser.new_page(viewport={"width": 1400, "height": 900})
        yield page
        browser.close()


def choose(page, label: str, option: str) -> None:
    page.get_by_label(label, exact=True).click()
    page.get_by_role("option", name=option, exact=True).click()


def press_slider(page, label: str, key: str, times: int) -> None:
    slider = page.get_by_text(label, exact=True).locator("xpath=ancestor::div[2]")
    thumb = slider.get_by_role("slider")
    thumb.focus()
    for _ in range(times):
        thumb.press(key)


OPEN_SOCKET = """url => new Promise(done => {
    const socket = new WebSocket(url, ["viser-v%s"]);
    socket.onopen = () => { socket.close(); done("open"); };
    socket.onerror = () => done("refused");
})"""


def test_page_opens_only_through_the_printed_address(gui, page, tmp_path):
    import viser

    bare = gui.url.split("?")[0]
    assert page.goto(bare).status == 403
    assert page.goto(gui.url).status == 200
    page.get_by_label("Drones", exact=True).wait_for(timeout=30_000)
    wait_for(lambda: len(gui.server.get_clients()) == 1)  # its websocket, by the cookie
    script = OPEN_SOCKET % viser.__version__
    socket_url = bare.replace("http://", "ws://")
    assert page.evaluate(script, socket_url) == "open"
    # Another site's page in the same browser: the cookie goes with it, its Origin does not pass.
    (tmp_path / "evil.html").write_text("<title>another site</title>")
    with serve_folder(tmp_path) as evil:
        page.goto(f"{evil}/evil.html")
        assert page.evaluate(script, socket_url) == "refused"
        assert page.evaluate(script, gui.url.replace("http://", "ws://")) == "refused"


@contextlib.contextmanager
def serve_folder(folder: Path):
    """A plain HTTP server of ``folder`` on another port of 127.0.0.1 (another origin)."""
    handler = functools.partial(http.server.SimpleHTTPRequestHandler, directory=str(folder))
    server = http.server.ThreadingHTTPServer(("127.0.0.1", 0), handler)
    thread = threading.Thread(target=server.serve_forever, daemon=True)
    thread.start()
    try:
        yield f"http://127.0.0.1:{server.server_address[1]}"
    finally:
        server.shutdown()
        server.server_close()


def open_fast_flock(gui, page, drones: int) -> None:
    """Open the GUI's page and set a flock of ``drones`` fast point masses."""
    page.goto(gui.url)
    page.get_by_label("Drones", exact=True).wait_for(timeout=30_000)
    page.get_by_label("Drones", exact=True).fill(str(drones))
    choose(page, "Fidelity", "fast")


def test_start_steer_pause_reset_in_chromium(gui, page):
    open_fast_flock(gui, page, 12)
    page.get_by_label("Wind speed [m/s]", exact=True).fill("4")
    page.get_by_label("Duration [s]", exact=True).fill("600")  # not over before the steering
    page.get_by_role("button", name="Start").click()
    wait_for(lambda: gui.session is not None and gui.session.sim.time > 0.5)
    session = gui.session
    assert session.sim.drones == 12 and session.config.vehicle_model.group_name == "point_masses"

    press_slider(page, "Wind level [%]", "ArrowLeft", 4)  # 100 % → 80 %
    wait_for(lambda: session.wind.level_pct == 80.0)
    wind = session.sim.group.wind_ned
    press_slider(page, "Heading [deg]", "ArrowRight", 6)  # 0° → 30°
    wait_for(lambda: session.flock.heading_deg == pytest.approx(30.0))
    migration = np.array(session.flock.objective.migration_velocity[:2])
    assert np.degrees(np.arctan2(migration[1], migration[0])) == pytest.approx(30.0)
    assert np.all(np.isfinite(wind))

    wait_for(lambda: gui.view_updates > 10)
    page.get_by_role("button", name="Pause").click()
    wait_for(lambda: session.paused)
    page.get_by_role("button", name="Resume").wait_for()
    ARTIFACTS.mkdir(parents=True, exist_ok=True)
    time.sleep(1.0)  # let the page draw the last view update
    page.screenshot(path=str(ARTIFACTS / "gui.png"))
    page.get_by_role("button", name="Resume").click()
    wait_for(lambda: not session.paused)
    page.get_by_role("button", name="Reset").click()
    wait_for(lambda: gui.session is None)
    assert session.result is not None and (session.result.folder / "summary.json").is_file()


def test_bad_input_is_shown_in_the_page(gui, page):
    page.goto(gui.url)
    drones = page.get_by_label("Drones", exact=True)
    drones.wait_for(timeout=30_000)
    drones.fill("5000000")  # beyond the field's bound: the page keeps it at its maximum
    drones.blur()
    wait_for(lambda: gui.inputs["drones"].value == 1_000_000, 10)
    drones.fill("8")
    choose(page, "Vehicle", "fixed-wing")
    choose(page, "Autopilot", "position")  # not one of a fixed-wing's
    page.get_by_role("button", name="Start").click()
    page.get_by_text("autopilot: 'position' is not an autopilot", exact=False).wait_for()
    assert gui.session is None
    choose(page, "Autopilot", "default")
    choose(page, "Fidelity", "fast")
    page.get_by_role("button", name="Start").click()
    wait_for(lambda: gui.session is not None)
    assert gui.session.sim.drones == 8


def test_standalone_html_replay_draws(tmp_path, page):
    from aeroswarm import Simulation
    from aeroswarm.gui.replay import write_html_replay

    sim = Simulation.from_scenario("flocking", sets=["fidelity=fast", "drones=20", "duration=5"])
    sim.run()
    path = write_html_replay(sim.recording, tmp_path / "replay.html", title="replay test")
    page.goto(path.as_uri())
    page.get_by_text("replay test").wait_for()
    time.sleep(0.5)
    ARTIFACTS.mkdir(parents=True, exist_ok=True)
    shot = ARTIFACTS / "replay.png"
    page.screenshot(path=str(shot))
    from PIL import Image

    pixels = np.asarray(Image.open(shot).convert("RGB"), dtype=float)
    blue = (pixels[..., 2] > 150) & (pixels[..., 0] < 120)  # the drones' colour
    assert blue.sum() > 50


def test_plots_show_seconds_and_a_later_tab_sees_the_runs_buttons(gui, page):
    open_fast_flock(gui, page, 8)
    page.get_by_label("Duration [s]", exact=True).fill("3")
    choose(page, "Pacing", "as fast as possible")
    page.get_by_role("button", name="Start").click()
    wait_for(lambda: gui.session is not None and gui.session.wait(0.1))
    wait_for(lambda: gui.pause_button.disabled)
    legend = page.locator(".u-legend").first
    legend.wait_for()
    assert "1/1/70" not in page.content()
    page.locator(".u-over").first.hover()  # the legend shows the time under the cursor
    assert re.search(r"time \[s\]\s*\d", legend.inner_text())
    later = page.context.browser.new_page()  # a tab opened after the run
    later.goto(gui.url)
    later.get_by_role("button", name="Pause").wait_for(timeout=30_000)
    assert later.get_by_role("button", name="Pause").is_disabled()
    assert later.get_by_role("button", name="Reset").is_enabled()


def test_replay_opens_on_the_flock(tmp_path, page):
    from PIL import Image
    from typer.testing import CliRunner

    from aeroswarm.cli import app
    from aeroswarm.gui.replay import replay

    folder = tmp_path / "run"
    sets = ["fidelity=fast", "drones=20", "duration=5", "video=false", "plots=false"]
    args = ["run", "flocking", "-q", "--out", str(folder), *[a for s in sets for a in ("-s", s)]]
    assert CliRunner().invoke(app, args).exit_code == 0
    viewer = replay(folder, port=0)
    try:
        viewer.playing.value = False
        page.goto(viewer.url)
        page.get_by_text("Sample", exact=True).wait_for(timeout=30_000)
        time.sleep(2.0)  # let the page draw
        ARTIFACTS.mkdir(parents=True, exist_ok=True)
        shot = ARTIFACTS / "replay-viewer.png"
        page.screenshot(path=str(shot))
        pixels = np.asarray(Image.open(shot).convert("RGB"), dtype=float)
        blue = (pixels[..., 2] > 150) & (pixels[..., 0] < 120)  # the drones' colour
        assert blue.sum() > 200, "the flock is not in view"
    finally:
        viewer.close()
        viewer.server.stop()
