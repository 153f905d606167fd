"""View updates per second of the GUI with a browser attached, for a large point-mass flock.

    python benchmarks/gui_view_rate.py [--drones 10000] [--seconds 10]

Starts ``aeroswarm gui`` on a free port, opens it in headless Chromium, starts a fast
(point-mass) flocking run without obstacles and counts the view updates the server sent
and the simulated seconds per wall second while the page is connected.
"""

from __future__ import annotations

import argparse
import shutil
import tempfile
import time
from pathlib import Path

from playwright.sync_api import sync_playwright

from aeroswarm.gui.app import serve


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--drones", type=int, default=10_000)
    parser.add_argument("--seconds", type=float, default=10.0)
    parser.add_argument(
        "--pacing", default="real time", help="real time, ×2, … as fast as possible"
    )
    args = parser.parse_args()
    app = serve(port=0, out=Path(tempfile.mkdtemp()))
    with sync_playwright() as p:
        browser = p.chromium.launch(executable_path=shutil.which("chromium"), args=["--no-sandbox"])
        page = browser.new_page(viewport={"width": 1280, "height": 800})
        page.goto(app.url)
        page.get_by_label("Drones", exact=True).wait_for(timeout=30_000)
        for name, value in {"drones": args.drones, "fidelity": "fast", "obstacles": False,
                            "duration": 600.0, "turbulence": "none"}.items():  # fmt: skip
            app.inputs[name].value = value
        app.pacing.value = args.pacing
        app._guarded(app.start)
        session = app.session
        while session.sim.time < 1.0:  # compiled kernels loaded, flock formed
            time.sleep(0.1)
        updates, simulated, started = app.view_updates, session.sim.time, time.perf_counter()
        time.sleep(args.seconds)
        elapsed = time.perf_counter() - started
        rate = (app.view_updates - updates) / elapsed
        speed = (session.sim.time - simulated) / elapsed
        browser.close()
    app.close()
    app.server.stop()
    print(
        f"{args.drones} point masses, {args.pacing}: {rate:.1f} view updates/s, "
        f"{speed:.2f}× real time"
    )


if __name__ == "__main__":
    main()
