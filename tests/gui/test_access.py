"""Who may open the GUI: the token, the Origin check, the port and the host, through real
websockets, real HTTP requests and the real ``aeroswarm gui`` process."""

from __future__ import annotations

import asyncio
import re
import signal
import socket
import subprocess
import sys
import urllib.error
import urllib.request
from urllib.parse import urlsplit

import pytest
import viser
from websockets.asyncio.client import connect
from websockets.exceptions import InvalidStatus

CLI = [sys.executable, "-m", "aeroswarm"]
ADDRESS = re.compile(r"open (http://127\.0\.0\.1:(\d+)/\?token=([\w-]+)) in a browser")


def handshake(url: str, *, token: str | None, origin: str | None, cookie: str | None = None):
    """Open the page's websocket as a browser would; the HTTP status of a refusal (403)
    or, once connected, 101 after the first message from the server."""
    parts = urlsplit(url)
    uri = f"ws://{parts.netloc}/" + ("" if token is None else f"?token={token}")
    headers = {} if cookie is None else {"Cookie": cookie}

    async def attempt() -> int:
        try:
            async with connect(
                uri,
                origin=origin,
                additional_headers=headers,
                subprotocols=[f"viser-v{viser.__version__}"],
            ) as websocket:
                await asyncio.wait_for(websocket.recv(), 10)
                return 101
        except InvalidStatus as refused:
            return refused.response.status_code

    return asyncio.run(attempt())


def token_of(url: str) -> str:
    return url.split("?token=")[1]


def test_websocket_refuses_a_foreign_origin_and_a_missing_or_wrong_token(gui):
    port, token = urlsplit(gui.url).port, token_of(gui.url)
    own = f"http://127.0.0.1:{port}"
    assert handshake(gui.url, token=token, origin="http://evil.example") == 403
    assert handshake(gui.url, token=token, origin="http://127.0.0.1:1") == 403  # another port
    assert handshake(gui.url, token=token, origin="null") == 403  # a sandboxed frame
    assert handshake(gui.url, token=None, origin=own) == 403
    assert handshake(gui.url, token=token[:-1] + "x", origin=own) == 403
    assert handshake(gui.url, token=None, origin=own, cookie=f"aeroswarm-token-{port}=x") == 403
    assert gui.server.get_clients() == {}


def test_websocket_accepts_the_token_from_the_servers_own_page(gui):
    port, token = urlsplit(gui.url).port, token_of(gui.url)
    assert handshake(gui.url, token=token, origin=f"http://127.0.0.1:{port}") == 101
    assert handshake(gui.url, token=token, origin=f"http://localhost:{port}") == 101
    assert handshake(gui.url, token=token, origin=None) == 101  # a script, not a browser
    cookie = f"aeroswarm-token-{port}={token}"
    assert handshake(gui.url, token=None, origin=f"http://localhost:{port}", cookie=cookie) == 101


def test_page_needs_the_token_and_sets_the_cookie_for_its_websocket(gui):
    with pytest.raises(urllib.error.HTTPError) as refused:
        urllib.request.urlopen(gui.url.split("?")[0], timeout=10)
    assert refused.value.code == 403 and b"token" in refused.value.read()
    with urllib.request.urlopen(gui.url, timeout=10) as page:
        assert page.status == 200
        cookie = page.headers["Set-Cookie"]
    port = urlsplit(gui.url).port
    assert cookie.startswith(f"aeroswarm-token-{port}={token_of(gui.url)};")
    assert "HttpOnly" in cookie and "SameSite=Strict" in cookie


def serve_in_process(*args: str, tmp_path) -> tuple[subprocess.Popen, str, str]:
    """Start ``aeroswarm gui ARGS``; the process and what it printed up to its address."""
    process = subprocess.Popen(
        [*CLI, "gui", "--out", str(tmp_path / "runs"), *args],
        stderr=subprocess.PIPE,
        stdout=subprocess.PIPE,
        text=True,
    )
    printed = ""
    for line in process.stderr:
        printed += line
        if ADDRESS.search(line):
            return process, printed, ADDRESS.search(line).group(1)
    process.wait(60)
    pytest.fail(f"no address printed (exit {process.returncode}): {printed}")


def stop(process: subprocess.Popen) -> int:
    process.send_signal(signal.SIGTERM)
    return process.wait(30)


def test_port_0_serves_on_the_free_port_it_prints(tmp_path):
    process, printed, url = serve_in_process("--port", "0", tmp_path=tmp_path)
    try:
        assert printed.count("\n") == 1 and "warning" not in printed
        with urllib.request.urlopen(url, timeout=10) as page:
            assert page.status == 200
        assert handshake(url, token=token_of(url), origin=url.split("/?")[0]) == 101
    finally:
        assert stop(process) == 0


def test_a_host_other_than_loopback_warns_and_prints_an_address_that_works(tmp_path):
    process, printed, url = serve_in_process("--host", "0.0.0.0", "--port", "0", tmp_path=tmp_path)
    try:
        warning = printed.splitlines()[0]
        assert warning.startswith("warning: --host 0.0.0.0 is not a loopback address")
        assert "token" in warning and len(printed.splitlines()) == 2
        assert handshake(url, token=token_of(url), origin="http://evil.example") == 403
        assert handshake(url, token=token_of(url), origin=url.split("/?")[0]) == 101
    finally:
        stop(process)


def busy_port_error(*command: str) -> tuple[subprocess.CompletedProcess, int]:
    """Run ``aeroswarm COMMAND --port P`` with P taken by another socket."""
    with socket.create_server(("127.0.0.1", 0)) as taken:
        port = taken.getsockname()[1]
        result = subprocess.run(
            [*CLI, *command, "--port", str(port)], capture_output=True, text=True, timeout=120
        )
    return result, port


def test_a_busy_port_is_an_error_naming_the_port(tmp_path):
    result, port = busy_port_error("gui", "--out", str(tmp_path / "runs"))
    assert result.returncode == 2 and result.stdout == ""
    assert result.stderr.splitlines() == [
        f"error: --port {port}: 127.0.0.1:{port} is already in use "
        "(choose another port, or --port 0 for a free one)"
    ]
    assert not (tmp_path / "runs").exists()
