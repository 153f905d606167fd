"""A GUI on a free port for each test, shut down afterwards."""

from __future__ import annotations

import pytest

from aeroswarm.gui.app import serve


@pytest.fixture
def gui(tmp_path):
    app = serve(port=0, out=tmp_path / "runs")
    yield app
    app.close()
    app.server.stop()
