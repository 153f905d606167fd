"""Make the README's screenshot and GIF of the GUI (gui.png, gui.gif) in a folder.

    python examples/gui_media.py docs/images     # what the README shows
    python examples/gui_media.py                 # into ./gui-media

Starts the GUI, opens it in headless Chromium (Debian's ``chromium``), runs the default
flocking scenario and steers it: the heading turns east halfway through.
"""

from __future__ import annotations

import io
import shutil
import sys
import tempfile
import time
from pathlib import Path

from PIL import Image
from playwright.sync_api import sync_playwright

from aeroswarm.gui.app import serve


def main(images: Path) -> None:
    app = serve(port=0, out=Path(tempfile.mkdtemp()))
    frames = []
    with sync_playwright() as p:
        browser = p.chromium.launch(executable_path=shutil.which("chromium"), args=["--no-sandbox"])
        page = browser.new_page(viewport={"width": 1280, "height": 760})
        page.goto(app.url)
        page.get_by_label("Drones", exact=True).wait_for(timeout=30_000)
        page.get_by_role("button", name="Start").click()
        close = page.locator(".mantine-Notification-closeButton")
        if close.count():  # the notice about software WebGL in a headless browser
            close.first.click()
        while app.session is None or app.session.sim.time < 2.0:
            time.sleep(0.1)
        for k in range(36):
            if k == 18:
                app.sliders["heading"].value = 60
            time.sleep(0.5)
            shot = page.screenshot()
            frames.append(Image.open(io.BytesIO(shot)).convert("RGB"))
        images.mkdir(parents=True, exist_ok=True)
        frames[-1].save(images / "gui.png")
        small = [f.resize((800, 475)) for f in frames[::2]]
        small[0].save(images / "gui.gif", save_all=True, append_images=small[1:], duration=250,
                      loop=0, optimize=True)  # fmt: skip
        browser.close()
    app.close()
    app.server.stop()
    print(f"wrote {images / 'gui.png'} and {images / 'gui.gif'}")


if __name__ == "__main__":
    main(Path(sys.argv[1] if len(sys.argv) > 1 else "gui-media"))
