"""``omnikin serve [ROBOT.yaml]``: the robot designer in the browser (docs/web.md)."""

from __future__ import annotations

import socket

import click

from ..formats.robot_file import load_robot
from ._lists import Whole
from ._common import echo


@click.command()
@click.argument("robot_file", required=False, type=click.Path())
@click.option("--port", type=Whole(0, 65535), default=8050, show_default=True,
              help="TCP port (0: any free port).")
@click.option("--host", default="127.0.0.1", show_default=True,
              help="Address to listen on; anything but loopback makes the page reachable from "
                   "other machines.")
def serve(robot_file: str | None, port: int, host: str) -> None:
    """Serve the robot designer page: edit wheels, see rank, G(θ), feasible speeds, drive it.

    ROBOT_FILE (optional) is the design the page opens with.  Stop with Ctrl-C.
    """
    from ..web.app import create_app, require_web_stack

    require_web_stack()                      # one line with the install hint if missing
    robot = None if robot_file is None else load_robot(robot_file)
    import uvicorn

    loopback = host in ("127.0.0.1", "localhost", "::1")
    app = create_app(robot, allowed_hosts=None if loopback else ["*"])
    family = socket.AF_INET6 if ":" in host else socket.AF_INET
    # proto=IPPROTO_TCP: asyncio then sets TCP_NODELAY on each connection (with proto 0 it does
    # not, and Nagle + delayed ACK hold every answer's body back by ~40 ms)
    sock = socket.socket(family, socket.SOCK_STREAM, socket.IPPROTO_TCP)
    try:
        sock.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        sock.bind((host, port))          # an address in use is one OSError line, before serving
    except OSError:
        sock.close()
        raise
    bound = sock.getsockname()[1]
    if not loopback:
        echo(f"omnikin: warning: listening on {host}: the page (and the server's CPU) is "
             f"reachable from other machines", err=True)
    shown = f"[{host}]" if ":" in host else host
    echo(f"omnikin: the designer is at http://{shown}:{bound}/ (Ctrl-C stops)", err=True)
    server = uvicorn.Server(uvicorn.Config(app, log_level="warning", server_header=False))
    try:
        server.run(sockets=[sock])
    finally:
        sock.close()
