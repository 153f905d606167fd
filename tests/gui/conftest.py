"""A GUI on a free port for each test, shut down afterwards."""

from __future__ import annotations

import socket

import pytest

from aeroswarm.gui.app import serve


def free_port() -> int:
    with socket.socket() as probe:
        probe.bind(("127.0.0.1", 0))
        return probe.getsockname()[1]


@pytest.fixture
def gui(tmp_path):
    port = free_port()
    app = serve(port=port, out=tmp_path / "runs")
    app.port = port
    yield app
    app.close()
    app.server.stop()
