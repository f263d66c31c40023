"""Running the designer: the listening socket, uvicorn with deadlines, and how it stops.

* **Deadlines.**  A request must arrive whole — request line, headers and body — within
  :data:`REQUEST_SECONDS` of its first byte (of the connection, for the first request): a client
  sending one byte a second (slowloris) is cut.  uvicorn's own keep-alive timeout
  (:data:`KEEP_ALIVE_SECONDS`) closes idle connections between requests; the app also gives a
  body :data:`omnikin.web.app.BODY_SECONDS`.  uvicorn's own 400 answers carry the security
  headers too (:data:`omnikin.web.guard.SECURITY_HEADERS`).  At most :data:`MAX_CONNECTIONS`
  connections are served at once (503 beyond).
* **Stopping.**  The first Ctrl-C (SIGINT) or a SIGTERM stops the server gracefully: it stops
  listening, stops a running drive at its next progress report, waits at most
  :data:`GRACE_SECONDS` for answers in flight, and exits (status 130 for SIGINT, 143 for
  SIGTERM).  A second Ctrl-C exits at once, and so does the process if the graceful stop has
  not finished after :data:`GRACE_SECONDS` + 2 s (a watchdog).
"""

from __future__ import annotations

import os
import signal
import socket
import sys
import threading

from .guard import SECURITY_HEADERS
from .hosts import allowed_hosts

__all__ = [
    "REQUEST_SECONDS",
    "KEEP_ALIVE_SECONDS",
    "GRACE_SECONDS",
    "MAX_CONNECTIONS",
    "listen",
    "build_server",
    "serve",
]

#: A request (line, headers and body) must arrive within this many seconds of its first byte.
REQUEST_SECONDS = 15.0
#: An idle keep-alive connection is closed after this many seconds.
KEEP_ALIVE_SECONDS = 5.0
#: The graceful stop waits at most this long for answers in flight.
GRACE_SECONDS = 3.0
#: Beyond this many open connections (or requests in flight) new requests are answered 503.
MAX_CONNECTIONS = 64


def _protocol_class(request_seconds: float):
    """uvicorn's h11 protocol with a whole-request deadline and headers on its own 400s."""
    import h11
    from uvicorn.protocols.http.h11_impl import H11Protocol

    class DeadlineH11Protocol(H11Protocol):
        def connection_made(self, transport):
            self._request_timer = None
            super().connection_made(transport)
            self._arm()

        def connection_lost(self, exc):
            self._disarm()
            super().connection_lost(exc)

        def _arm(self):
            if self._request_timer is None:
                self._request_timer = self.loop.call_later(request_seconds, self._too_slow)

        def _disarm(self):
            if self._request_timer is not None:
                self._request_timer.cancel()
                self._request_timer = None

        def _follow(self):
            state = self.conn.their_state
            if state is h11.SEND_BODY or (state is h11.IDLE and self.conn.trailing_data[0]):
                self._arm()  # a request is arriving: it has a deadline
            else:
                self._disarm()  # received whole (or idle: the keep-alive timer)

        def _too_slow(self):
            self._request_timer = None
            state = self.conn.their_state
            if state is h11.SEND_BODY or state is h11.IDLE:
                self.transport.close()  # the app sees a disconnect if it was reading

        def data_received(self, data):
            super().data_received(data)
            self._follow()

        def on_response_complete(self):
            super().on_response_complete()
            if not self.transport.is_closing():
                self._follow()

        def send_400_response(self, msg):
            reason = b"Bad Request"
            headers = [
                (b"content-type", b"text/plain; charset=utf-8"),
                (b"connection", b"close"),
                *SECURITY_HEADERS,
            ]
            try:
                for event in (
                    h11.Response(status_code=400, headers=headers, reason=reason),
                    h11.Data(data=msg.encode("ascii", "replace")),
                    h11.EndOfMessage(),
                ):
                    self.transport.write(self.conn.send(event))
            except h11.LocalProtocolError:
                pass
            self.transport.close()

    return DeadlineH11Protocol


def listen(host: str, port: int) -> socket.socket:
    """A TCP socket bound to ``(host, port)`` (IPv6 if ``host`` has a colon) and listening.

    ``proto=IPPROTO_TCP``: asyncio then sets TCP_NODELAY on each connection (with proto 0 it
    does not, and Nagle + delayed ACK hold every answer's body back by ~40 ms).
    """
    family = socket.AF_INET6 if ":" in host else socket.AF_INET
    sock = socket.socket(family, socket.SOCK_STREAM, socket.IPPROTO_TCP)
    try:
        sock.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        sock.bind((host, port))  # an address in use is one OSError line, before serving
        sock.listen(128)  # connectable as soon as the address is printed
    except OSError:
        sock.close()
        raise
    return sock


def build_server(
    robot,
    host: str = "127.0.0.1",
    port: int = 0,
    allow_hosts=(),
    *,
    request_seconds: float = REQUEST_SECONDS,
    keep_alive_seconds: float = KEEP_ALIVE_SECONDS,
    drive_seconds=None,
):
    """``(server, sock, app)``: a :class:`uvicorn.Server` for the designer on a socket bound to
    ``host:port`` (port 0: any free one), answering to the names of
    :func:`omnikin.web.hosts.allowed_hosts`; run it with ``server.run(sockets=[sock])``."""
    import uvicorn

    from . import api
    from .app import create_app

    names = allowed_hosts(host, allow_hosts)  # before binding: a bad name binds nothing
    sock = listen(host, port)
    try:
        bound = sock.getsockname()[1]
        app = create_app(
            robot,
            allowed_hosts=names,
            port=bound,
            drive_seconds=api.DRIVE_SECONDS if drive_seconds is None else drive_seconds,
        )
        config = uvicorn.Config(
            app,
            log_level="warning",
            server_header=False,
            http=_protocol_class(request_seconds),
            ws="none",
            lifespan="off",
            # uvicorn annotates both int but takes seconds as float (asyncio timers)
            timeout_keep_alive=keep_alive_seconds,  # pyright: ignore[reportArgumentType]
            timeout_graceful_shutdown=GRACE_SECONDS,  # pyright: ignore[reportArgumentType]
            limit_concurrency=MAX_CONNECTIONS,
        )
        server = _Server(config, stop=app.stop)
    except BaseException:
        sock.close()
        raise
    return server, sock, app


def _exit_now(code: int) -> None:
    try:
        sys.stderr.flush()
        sys.stdout.flush()
    finally:
        os._exit(code)


class _Server:
    """A uvicorn server whose signals stop drives too, and whose second Ctrl-C (or a graceful
    stop that hangs) ends the process."""

    def __new__(cls, config, stop):
        import uvicorn

        class Server(uvicorn.Server):
            def handle_exit(self, sig, frame):
                stop()  # running drives end at once
                if sig == signal.SIGINT and self.should_exit:
                    os.write(2, b"omnikin: stopped (second Ctrl-C)\n")
                    _exit_now(130)
                if not self.should_exit:
                    timer = threading.Timer(GRACE_SECONDS + 2.0, _exit_now, (128 + int(sig),))
                    timer.daemon = True
                    timer.start()
                super().handle_exit(sig, frame)

        return Server(config)


def serve(robot, host: str, port: int, allow_hosts=(), echo=print) -> None:
    """Serve the designer until a signal stops it (module docs); ``echo`` prints the address."""
    server, sock, _ = build_server(robot, host, port, allow_hosts)
    try:
        shown = f"[{host}]" if ":" in host else host
        echo(f"omnikin: the designer is at http://{shown}:{sock.getsockname()[1]}/ (Ctrl-C stops)")
        server.run(sockets=[sock])
    finally:
        sock.close()
