"""``omnikin serve [ROBOT.yaml]``: the robot designer in the browser (docs/web.md)."""

from __future__ import annotations

import click

from ..formats.robot_file import load_robot
from ._lists import Whole
from ._common import echo


@click.command()
@click.argument("robot_file", required=False, type=click.Path())
@click.option(
    "--port",
    type=Whole(0, 65535),
    default=8050,
    show_default=True,
    help="TCP port (0: any free port).",
)
@click.option(
    "--host",
    default="127.0.0.1",
    show_default=True,
    help="Address to listen on (::1 for IPv6 loopback); anything but loopback makes "
    "the page reachable from other machines.",
)
@click.option(
    "--allow-host",
    "allow_hosts",
    multiple=True,
    metavar="NAME",
    help="Another host name (or address) the server answers to, besides its own "
    "(repeatable; never a wildcard).",
)
def serve(robot_file: str | None, port: int, host: str, allow_hosts: tuple[str, ...]) -> None:
    """Serve the robot designer page: edit wheels, see rank, G(θ), feasible speeds, drive it.

    ROBOT_FILE (optional) is the design the page opens with.  Ctrl-C stops (a second Ctrl-C
    at once).
    """
    from ..web.app import require_web_stack

    require_web_stack()  # one line with the install hint if missing
    robot = None if robot_file is None else load_robot(robot_file)
    import ipaddress

    from ..web.hosts import LOOPBACK_HOSTS, normalise_name
    from ..web.server import serve as run

    name = normalise_name(host)
    try:
        loopback = name in LOOPBACK_HOSTS or (
            name is not None and ipaddress.ip_address(name).is_loopback
        )
    except ValueError:
        loopback = False
    if not loopback:
        echo(
            f"omnikin: warning: listening on {host}: the page (and the server's CPU) is "
            f"reachable from other machines",
            err=True,
        )
    run(robot, host, port, allow_hosts, echo=lambda line: echo(line, err=True))
