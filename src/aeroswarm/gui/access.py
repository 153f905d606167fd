"""Who may open the GUI's server: a token and an Origin check, as a notebook server does.

Every HTTP request and websocket handshake must carry the server's token, as ``?token=``
or in the cookie that the first page load with the token sets (``HttpOnly``,
``SameSite=Strict``, one per port). A websocket handshake must also come from the
server's own page: an ``Origin`` other than ``http://HOST:PORT`` (``localhost``,
``127.0.0.1`` and ``[::1]`` count as one; with ``--host 0.0.0.0`` the address the browser
used) is refused, so another web page open in the same browser cannot drive the GUI even
though the browser would send it the cookie. A client that sends no ``Origin`` (a script,
not a browser) needs the token alone. Refusals are HTTP 403 before any message is sent.

Why a patch: viser (checked against 1.1.1) has no hook for the opening handshake; its
server thread hands its own ``process_request`` (the function that serves the page) to
``websockets.asyncio.server.serve``. :func:`open_server` wraps that one call for as long
as ``viser.ViserServer(...)`` takes to bind (the constructor waits for it) and fails
closed when a viser that no longer goes through it starts without the check.
"""

from __future__ import annotations

import contextlib
import errno
import http
import http.cookies
import io
import ipaddress
import secrets
import socket
import threading
from collections.abc import Callable, Iterator
from typing import Any
from urllib.parse import parse_qs, urlsplit

from aeroswarm.errors import ConfigError

LOOPBACK_NAMES = frozenset({"127.0.0.1", "localhost", "::1"})
_SERVE_LOCK = threading.Lock()  # one server at a time goes through the wrapped serve


def is_loopback(host: str) -> bool:
    """True for an address only this machine can reach (127.0.0.0/8, ::1, localhost)."""
    if host in LOOPBACK_NAMES:
        return True
    with contextlib.suppress(ValueError):
        return ipaddress.ip_address(host).is_loopback
    return False


def is_wildcard(host: str) -> bool:
    """True for an address that listens on every interface (0.0.0.0, ::)."""
    return host in ("", "0.0.0.0", "::")


class AccessGuard:
    """Checks the token and the Origin of each request to one server (``host``)."""

    def __init__(self, host: str, token: str) -> None:
        self.host = host
        self.token = token
        self.installed = False

    def cookie_name(self, port: int) -> str:
        return f"aeroswarm-token-{port}"  # cookies ignore ports: two servers, two cookies

    def refusal(self, connection: Any, request: Any) -> str | None:
        """Why ``request`` is refused (one line), or None when it may go on."""
        port = connection.local_address[1]
        if not self._has_token(request, port):
            return "no valid token: open the address that aeroswarm printed (with ?token=)"
        origin = request.headers.get("Origin")
        if origin is not None and not self._own_origin(origin, request, port):
            return f"Origin {origin} refused: only this server's own page may connect"
        return None

    def _has_token(self, request: Any, port: int) -> bool:
        given = parse_qs(urlsplit(request.path).query).get("token", [])
        cookies = http.cookies.SimpleCookie()
        with contextlib.suppress(http.cookies.CookieError):
            cookies.load(request.headers.get("Cookie", ""))
        if self.cookie_name(port) in cookies:
            given.append(cookies[self.cookie_name(port)].value)
        return any(secrets.compare_digest(value, self.token) for value in given)

    def _own_origin(self, origin: str, request: Any, port: int) -> bool:
        try:
            parts = urlsplit(origin)
            origin_port = parts.port or 80
        except ValueError:
            return False
        names = {self.host.lower()}
        if is_loopback(self.host) or is_wildcard(self.host):
            names |= LOOPBACK_NAMES
        if is_wildcard(self.host):  # reachable at any of its addresses: the one used
            names.add(urlsplit(f"http://{request.headers.get('Host', '')}").hostname or "")
        return parts.scheme == "http" and origin_port == port and parts.hostname in names

    def wrap(self, process_request: Callable | None) -> Callable:
        """viser's ``process_request`` with the check before it (and the cookie after)."""

        def guarded(connection: Any, request: Any) -> Any:
            refusal = self.refusal(connection, request)
            if refusal is not None:
                return connection.respond(http.HTTPStatus.FORBIDDEN, f"aeroswarm: {refusal}\n")
            response = None if process_request is None else process_request(connection, request)
            if response is not None:  # the page (or a file of it) for a valid token
                cookie = f"{self.cookie_name(connection.local_address[1])}={self.token}"
                response.headers["Set-Cookie"] = f"{cookie}; Path=/; HttpOnly; SameSite=Strict"
            return response

        self.installed = True
        return guarded


@contextlib.contextmanager
def _guarded_serve(guard: AccessGuard) -> Iterator[None]:
    """``websockets.asyncio.server.serve`` with ``guard`` in front of its process_request,
    for the duration of the block (see the module's docstring for why)."""
    import websockets.asyncio.server as ws_server

    original = ws_server.serve

    class GuardedServe(original):  # type: ignore[misc, valid-type]
        def __init__(self, *args: Any, process_request: Any = None, **kwargs: Any) -> None:
            super().__init__(*args, process_request=guard.wrap(process_request), **kwargs)

    with _SERVE_LOCK:
        ws_server.serve = GuardedServe
        try:
            yield
        finally:
            ws_server.serve = original


def _busy(port: int, host: str) -> ConfigError:
    return ConfigError(
        f"--port {port}: {host}:{port} is already in use "
        "(choose another port, or --port 0 for a free one)"
    )


def _check_bindable(host: str, port: int) -> None:
    """Raise ConfigError naming the flag when ``host:port`` cannot be served on (bound
    and released at once, with the reuse flag the server's own socket has)."""
    try:
        family, kind, _, _, where = socket.getaddrinfo(
            host or None, port, type=socket.SOCK_STREAM, flags=socket.AI_PASSIVE
        )[0]
        with socket.socket(family, kind) as probe:
            probe.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
            probe.bind(where)
            probe.listen()
    except OSError as error:
        if error.errno == errno.EADDRINUSE:
            raise _busy(port, host) from None
        raise ConfigError(f"--host {host}: cannot serve on it ({error.strerror})") from None


def address(host: str, port: int, token: str) -> str:
    """The address to open: the server's own host (127.0.0.1 for every interface)."""
    shown = "127.0.0.1" if is_wildcard(host) else host
    if ":" in shown:
        shown = f"[{shown}]"  # an IPv6 literal
    return f"http://{shown}:{port}/?token={token}"


def open_server(host: str, port: int, label: str) -> tuple[Any, str]:
    """A viser server on ``host:port`` (0: a free port) that only the token opens; returns
    the server and its address with the token. Raises ConfigError for a busy port or a
    host this machine cannot serve on."""
    import viser

    _check_bindable(host, port)
    guard = AccessGuard(host, secrets.token_urlsafe(24))
    # viser prints its own address, without the token, even when not verbose: hidden.
    with _guarded_serve(guard), contextlib.redirect_stdout(io.StringIO()):
        server = viser.ViserServer(host=host, port=port, label=label, verbose=False)
    bound = server.get_port()
    if not guard.installed:
        server.stop()
        raise RuntimeError(f"viser {viser.__version__}: the GUI's access check is missing")
    if port != 0 and bound != port:  # taken between the check and viser's bind
        server.stop()
        raise _busy(port, host)
    return server, address(host, bound, guard.token)
