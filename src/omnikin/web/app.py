"""The designer's server: a small Starlette (ASGI) app around :mod:`omnikin.web.api`.

Routes (all answers JSON unless said otherwise; errors are ``{"error": {"message", "field",
"wheels", "kind"}}`` with status 422, 413 for a body over the size cap, 408 for a body that does
not arrive in time, 429 while another drive runs; the outer layer :class:`omnikin.web.guard.Guard`
answers 400 for a foreign ``Host``, 415 for a ``POST`` that is not JSON, 403 for a cross-site
request or a missing page token):

==========================  =====================================================================
``GET /``                   the page (static HTML + JS + CSS from this package; the JS only draws)
``GET /api/initial``        the robot given on the command line (or a preset) and the preset list
``POST /api/analyse``       rank, conditioning, G(θ), feasible region, wheel speeds for a twist
``POST /api/drive``         a scenario run with :func:`omnikin.simulate` (cost bounded first)
``POST /api/robot``         the robot file (YAML text) of the design
``POST /api/scenario``      the scenario file (YAML text) of a drive
``POST /api/swerve``        a swerve robot's module states for a twist and its limits (swerve panel)
``POST /api/swerve-robot``  the robot file (YAML text) of the swerve panel's robot
``POST /api/upload``        ``{"content_base64"}``: a robot file's contents → its wheel table
                            (a swerve robot's: the swerve panel's module table)
==========================  =====================================================================

The server never reads or writes a path the page names; it serves only its own package files.
Requests are read with a size cap (:data:`omnikin.web.api.MAX_BODY_BYTES`) and a deadline
(:data:`BODY_SECONDS`) before any parsing, as bounded JSON (:mod:`omnikin.web.json_input`);
drives run one at a time, bounded before they start and stopped after
:data:`omnikin.web.api.DRIVE_SECONDS`.  Every ``POST`` needs the page's per-start token
(``X-Omnikin-Token``, embedded in the page as ``<meta name="omnikin-token">``).  Starlette and
uvicorn are the optional extra ``omnikin[web]``.
"""

from __future__ import annotations

import asyncio
import logging
import threading
import warnings
from importlib import resources

from ..data import example_path
from ..errors import ConfigError, MissingDependencyError, OmnikinError
from . import api
from .guard import Guard, new_token
from .hosts import LOOPBACK_HOSTS, normalise_name
from .json_input import parse_request

__all__ = ["create_app", "WebUnavailableError", "require_web_stack", "DEFAULT_EXAMPLES"]

_log = logging.getLogger("omnikin.web")

#: The example robots shipped with the package (the page lists them beside the presets).
DEFAULT_EXAMPLES = example_path("robots")
#: A request larger than this is read to its end (and dropped) before the refusal, so that a
#: browser still uploading sees the answer; beyond it the connection is simply closed.
DRAIN_LIMIT = 64 * 1024 * 1024
#: A request body must arrive within this many seconds (a client sending 1 byte/s is cut).
BODY_SECONDS = 10.0


class WebUnavailableError(MissingDependencyError):
    """The web stack (Starlette, uvicorn) is not installed (``pip install "omnikin[web]"``)."""


def require_web_stack():
    """Import Starlette and uvicorn, or raise :class:`WebUnavailableError` with the install hint."""
    try:
        import starlette  # noqa: F401
        import uvicorn  # noqa: F401
    except ImportError as exc:
        raise WebUnavailableError(
            f"omnikin serve needs Starlette and uvicorn, which cannot be imported ({exc}); "
            f"install them with `pip install \"omnikin[web]\"`"
        ) from None


class _TooLarge(Exception):
    def __init__(self, size: int):
        self.size = size


async def _read(request) -> bytes:
    declared = request.headers.get("content-length")
    if declared is not None and declared.isdigit() and int(declared) > DRAIN_LIMIT:
        raise _TooLarge(int(declared))
    chunks, size = [], 0
    async for chunk in request.stream():
        size += len(chunk)
        if size <= api.MAX_BODY_BYTES + 1:
            chunks.append(chunk)
        elif size > DRAIN_LIMIT:
            raise _TooLarge(size)
    if size > api.MAX_BODY_BYTES:
        raise _TooLarge(size)
    return b"".join(chunks)


async def _body(request, seconds: float = BODY_SECONDS) -> bytes:
    """The request body, refused beyond :data:`api.MAX_BODY_BYTES` without keeping more, and
    :class:`TimeoutError` if it has not arrived within ``seconds``."""
    async with asyncio.timeout(seconds):
        return await _read(request)


def _robot_relative(path: str) -> str:
    """The analysis names a robot's fields from the robot (``wheels[0].x``)."""
    return path[len("robot.") :] if path.startswith("robot.") else path


def _warm_up(robot_table) -> None:
    try:
        api.analyse({"robot": robot_table})
    except Exception:
        _log.debug("omnikin serve: warm-up failed", exc_info=True)


def create_app(
    robot=None,
    *,
    examples_dir=DEFAULT_EXAMPLES,
    allowed_hosts=None,
    port=None,
    token=None,
    drive_seconds=api.DRIVE_SECONDS,
):
    """The designer as an ASGI application (a :class:`~omnikin.web.guard.Guard` around the
    routes; its ``token`` attribute is the page's token).

    Parameters
    ----------
    robot : Robot or None
        The design the page opens with (default: the paper's four-mecanum robot).
    examples_dir : path or None
        A folder of robot files to offer as presets (read once, here, by the server).
    allowed_hosts : collection of str or None
        Host names the server answers to (default ``127.0.0.1``, ``localhost``; see
        :func:`omnikin.web.hosts.allowed_hosts` for the names of other binds); requests for
        other hosts are refused, which keeps other web sites from reaching the server through a
        rebound DNS name.  Wildcards are refused (ValueError).
    port : int or None
        The port the server listens on; a ``Host`` naming another port is refused (None: any).
    token : str or None
        The page's token required on every ``POST`` (default: a new random one).
    drive_seconds : float
        A drive still running after this many seconds is stopped.
    """
    require_web_stack()
    from starlette.applications import Starlette
    from starlette.concurrency import run_in_threadpool
    from starlette.requests import ClientDisconnect
    from starlette.responses import HTMLResponse, JSONResponse, PlainTextResponse, Response
    from starlette.routing import Mount, Route
    from starlette.staticfiles import StaticFiles

    from ..kinematics.presets import four_mecanum

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        initial = api.robot_table(robot if robot is not None else four_mecanum())
    preset_list = api.presets(examples_dir)
    from .swerve_api import swerve_analyse, swerve_presets, swerve_robot_yaml

    swerve_list = swerve_presets(examples_dir)

    static = resources.files("omnikin.web") / "static"
    token = new_token() if token is None else token
    page = (static / "index.html").read_text(encoding="utf-8")
    marker = '<meta name="omnikin-token" content="">'
    if page.count(marker) != 1:
        raise RuntimeError("index.html must hold the token's meta element exactly once")
    page = page.replace(marker, f'<meta name="omnikin-token" content="{token}">')
    drive_lock = threading.Lock()
    stopping = threading.Event()  # set when the server stops: running drives end
    headers = {}  # the Guard adds the security headers to every answer

    def error(exc: OmnikinError, status: int = 422) -> JSONResponse:
        body = {"error": api.error_report(exc)}
        body.update(getattr(exc, "report", None) or {})
        return JSONResponse(body, status_code=status, headers=headers)

    def endpoint(compute, *, text: bool = False, source: str = api.SOURCE, lock=None, rename=None):
        async def handler(request):
            try:
                raw = await _body(request)
            except _TooLarge as exc:
                return error(
                    ConfigError(
                        f"{source}: the request is {exc.size} bytes; the limit "
                        f"is {api.MAX_BODY_BYTES} bytes"
                    ),
                    status=413,
                )
            except ClientDisconnect:  # gone (or cut by the server's deadline)
                return Response(status_code=400, headers={"Connection": "close"})
            except TimeoutError:
                body = {
                    "error": {
                        "message": f"{source}: the request did not arrive within "
                        f"{BODY_SECONDS:g} s",
                        "field": None,
                        "wheels": [],
                        "kind": "Timeout",
                    }
                }
                return JSONResponse(body, status_code=408, headers={"Connection": "close"})
            try:
                arg = parse_request(raw, source, rename)
                if lock is not None and not lock.acquire(blocking=False):
                    return JSONResponse(
                        {
                            "error": {
                                "message": "another drive is running on this server; try again when it "
                                "has finished",
                                "field": None,
                                "wheels": [],
                                "kind": "Busy",
                            }
                        },
                        status_code=429,
                        headers=headers,
                    )
                try:
                    result = await run_in_threadpool(compute, arg)
                finally:
                    if lock is not None:
                        lock.release()
            except OmnikinError as exc:
                return error(exc)
            except Exception as exc:
                _log.exception("omnikin serve: %s failed", request.url.path)
                return JSONResponse(
                    {
                        "error": {
                            "message": f"internal error: {type(exc).__name__} (see the server's log)",
                            "field": None,
                            "wheels": [],
                            "kind": "InternalError",
                        }
                    },
                    status_code=500,
                    headers=headers,
                )
            if text:
                return PlainTextResponse(result, headers=headers, media_type="application/yaml")
            return JSONResponse(api.strict_json(result), headers=headers)

        return handler

    # The first analysis imports what the feasible region needs (scipy.spatial, 0.5-1 s cold).
    # It starts when the page is first asked for, so that it runs while the browser loads the
    # page and its script — not before the server listens, which it would delay.
    warm_up = threading.Thread(
        target=_warm_up, args=(initial,), daemon=True, name="omnikin-web-warm-up"
    )
    warm_up_lock = threading.Lock()

    async def index(request):
        with warm_up_lock:
            if warm_up.ident is None:
                warm_up.start()
        return HTMLResponse(page, headers=headers)

    async def initial_state(request):  # nothing secret, and the Guard refuses other sites
        return JSONResponse(
            {
                "robot": initial,
                "presets": preset_list,
                "swerve_presets": swerve_list,
                "limits": {
                    "max_wheels": api.MAX_WHEELS,
                    "max_drive_steps": api.MAX_DRIVE_STEPS,
                    "max_drive_wheel_steps": api.MAX_DRIVE_WHEEL_STEPS,
                    "max_drive_work": api.MAX_DRIVE_WORK,
                    "drive_seconds": drive_seconds,
                    "max_request_bytes": api.MAX_BODY_BYTES,
                    "max_upload_bytes": api.MAX_UPLOAD_BYTES,
                },
            },
            headers=headers,
        )

    async def no_icon(request):
        return Response(status_code=204)

    routes = [
        Route("/", index),
        Route("/favicon.ico", no_icon),
        Route("/api/initial", initial_state),
        Route("/api/analyse", endpoint(api.analyse, rename=_robot_relative), methods=["POST"]),
        Route(
            "/api/drive",
            endpoint(
                lambda data: api.drive(data, time_limit=drive_seconds, cancel=stopping.is_set),
                lock=drive_lock,
            ),
            methods=["POST"],
        ),
        Route("/api/swerve", endpoint(swerve_analyse), methods=["POST"]),
        Route("/api/swerve-robot", endpoint(swerve_robot_yaml, text=True), methods=["POST"]),
        Route("/api/robot", endpoint(api.robot_yaml, text=True), methods=["POST"]),
        Route("/api/scenario", endpoint(api.scenario_yaml, text=True), methods=["POST"]),
        Route("/api/upload", endpoint(api.upload, source="upload"), methods=["POST"]),
        Mount("/static", app=StaticFiles(directory=str(static)), name="static"),
    ]
    names = set()
    for name in LOOPBACK_HOSTS if allowed_hosts is None else allowed_hosts:
        n = normalise_name(name)
        if n is None:
            raise ValueError(
                f"allowed_hosts: {str(name)[:80]!r} is not a host name or address "
                f"(wildcards are never accepted)"
            )
        names.add(n)
    guarded = Guard(Starlette(routes=routes), hosts=names, token=token, port=port)
    guarded.stop = stopping.set  # called by the server on SIGINT/SIGTERM
    return guarded
