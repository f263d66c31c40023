"""The designer's server: a small Starlette (ASGI) app around :mod:`omnikin.web.api`.

Routes (all answers JSON unless said otherwise; errors are ``{"error": {"message", "field",
"wheels", "kind"}}`` with status 422, or 413 for a body over the size cap):

=====================  ==========================================================================
``GET /``              the page (static HTML + JS + CSS from this package; the JS only draws)
``GET /api/initial``   the robot given on the command line (or a preset) and the preset list
``POST /api/analyse``  rank, conditioning, G(θ), feasible region, wheel speeds for a twist
``POST /api/drive``    a scenario run with :func:`omnikin.simulate` (cost bounded first)
``POST /api/robot``    the robot file (YAML text) of the design
``POST /api/scenario`` the scenario file (YAML text) of a drive
``POST /api/upload``   a robot file's bytes → its wheel table (strict reader, size cap)
=====================  ==========================================================================

The server never reads or writes a path the page names; it serves only its own package files.
Requests are read with a size cap (:data:`omnikin.web.api.MAX_BODY_BYTES`) before any parsing;
drives run one at a time.  Starlette and uvicorn are the optional extra ``omnikin[web]``.
"""

from __future__ import annotations

import json
import logging
import threading
import warnings
from importlib import resources

from ..data import example_path
from ..errors import ConfigError, MissingDependencyError, OmnikinError
from . import api

__all__ = ["create_app", "WebUnavailableError", "require_web_stack", "DEFAULT_EXAMPLES"]

_log = logging.getLogger("omnikin.web")

#: The example robots shipped with the package (the page lists them beside the presets).
DEFAULT_EXAMPLES = example_path("robots")
#: A request larger than this is read to its end (and dropped) before the refusal, so that a
#: browser still uploading sees the answer; beyond it the connection is simply closed.
DRAIN_LIMIT = 64 * 1024 * 1024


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
            f"install them with `pip install \"omnikin[web]\"`") from None


class _TooLarge(Exception):
    def __init__(self, size: int):
        self.size = size


async def _body(request) -> bytes:
    """The request body, refused beyond :data:`api.MAX_BODY_BYTES` without keeping more."""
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


def _json(raw: bytes):
    try:
        return json.loads(raw.decode("utf-8"))
    except UnicodeDecodeError:
        raise ConfigError(f"{api.SOURCE}: the request is not UTF-8 text") from None
    except RecursionError:
        raise ConfigError(f"{api.SOURCE}: the request is nested too deeply") from None
    except ValueError as exc:     # json.JSONDecodeError, and integers of > 4300 digits
        raise ConfigError(f"{api.SOURCE}: the request is not valid JSON ({exc})") from None


def _warm_up(robot_table) -> None:
    try:
        api.analyse({"robot": robot_table})
    except Exception:  # noqa: BLE001 - only a head start; the first request reports any error
        _log.debug("omnikin serve: warm-up failed", exc_info=True)


def create_app(robot=None, *, examples_dir=DEFAULT_EXAMPLES, allowed_hosts=None):
    """The designer as an ASGI application.

    Parameters
    ----------
    robot : Robot or None
        The design the page opens with (default: the paper's four-mecanum robot).
    examples_dir : path or None
        A folder of robot files to offer as presets (read once, here, by the server).
    allowed_hosts : list of str or None
        Host names the server answers to (default ``127.0.0.1``, ``localhost``); requests for
        other hosts are refused, which keeps other web sites from reaching the server through a
        rebound DNS name.  ``["*"]`` answers any.
    """
    require_web_stack()
    from starlette.applications import Starlette
    from starlette.concurrency import run_in_threadpool
    from starlette.middleware import Middleware
    from starlette.middleware.trustedhost import TrustedHostMiddleware
    from starlette.responses import HTMLResponse, JSONResponse, PlainTextResponse, Response
    from starlette.routing import Mount, Route
    from starlette.staticfiles import StaticFiles

    from ..kinematics.presets import four_mecanum

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        initial = api.robot_table(robot if robot is not None else four_mecanum())
    preset_list = api.presets(examples_dir)

    static = resources.files("omnikin.web") / "static"
    page = (static / "index.html").read_text(encoding="utf-8")
    drive_lock = threading.Lock()
    headers = {"Content-Security-Policy": "default-src 'self'; img-src 'self' data: blob:; "
                                          "frame-ancestors 'none'",
               "X-Content-Type-Options": "nosniff", "Cache-Control": "no-store"}

    def error(exc: OmnikinError, status: int = 422) -> JSONResponse:
        body = {"error": api.error_report(exc)}
        body.update(getattr(exc, "report", None) or {})
        return JSONResponse(body, status_code=status, headers=headers)

    def endpoint(compute, *, text: bool = False, raw_body: bool = False, lock=None):
        async def handler(request):
            try:
                raw = await _body(request)
            except _TooLarge as exc:
                return error(ConfigError(f"{'upload' if raw_body else api.SOURCE}: the request is "
                                         f"{exc.size} bytes; the limit is {api.MAX_BODY_BYTES} "
                                         f"bytes"), status=413)
            try:
                arg = raw if raw_body else _json(raw)
                if lock is not None and not lock.acquire(blocking=False):
                    return JSONResponse({"error": {
                        "message": "another drive is running on this server; try again when it "
                                   "has finished", "field": None, "wheels": [],
                        "kind": "Busy"}}, status_code=429, headers=headers)
                try:
                    result = await run_in_threadpool(compute, arg)
                finally:
                    if lock is not None:
                        lock.release()
            except OmnikinError as exc:
                return error(exc)
            except Exception as exc:  # noqa: BLE001 - a bug must not take the server down
                _log.exception("omnikin serve: %s failed", request.url.path)
                return JSONResponse({"error": {
                    "message": f"internal error: {type(exc).__name__} (see the server's log)",
                    "field": None, "wheels": [], "kind": "InternalError"}}, status_code=500,
                    headers=headers)
            if text:
                return PlainTextResponse(result, headers=headers,
                                         media_type="application/yaml")
            return JSONResponse(api.strict_json(result), headers=headers)
        return handler

    # The first analysis imports what the feasible region needs (scipy.spatial, 0.5-1 s cold).
    # It starts when the page is first asked for, so that it runs while the browser loads the
    # page and its script — not before the server listens, which it would delay.
    warm_up = threading.Thread(target=_warm_up, args=(initial,), daemon=True,
                               name="omnikin-web-warm-up")
    warm_up_lock = threading.Lock()

    async def index(request):
        with warm_up_lock:
            if warm_up.ident is None:
                warm_up.start()
        return HTMLResponse(page, headers=headers)

    async def initial_state(request):
        return JSONResponse({"robot": initial, "presets": preset_list,
                             "limits": {"max_wheels": api.MAX_WHEELS,
                                        "max_drive_steps": api.MAX_DRIVE_STEPS,
                                        "max_drive_wheel_steps": api.MAX_DRIVE_WHEEL_STEPS,
                                        "max_upload_bytes": api.MAX_BODY_BYTES}},
                            headers=headers)

    async def no_icon(request):
        return Response(status_code=204)

    routes = [
        Route("/", index),
        Route("/favicon.ico", no_icon),
        Route("/api/initial", initial_state),
        Route("/api/analyse", endpoint(api.analyse), methods=["POST"]),
        Route("/api/drive", endpoint(api.drive, lock=drive_lock), methods=["POST"]),
        Route("/api/robot", endpoint(api.robot_yaml, text=True), methods=["POST"]),
        Route("/api/scenario", endpoint(api.scenario_yaml, text=True), methods=["POST"]),
        Route("/api/upload", endpoint(api.read_upload, raw_body=True), methods=["POST"]),
        Mount("/static", app=StaticFiles(directory=str(static)), name="static"),
    ]
    hosts = list(allowed_hosts) if allowed_hosts else ["127.0.0.1", "localhost"]
    return Starlette(routes=routes,
                     middleware=[Middleware(TrustedHostMiddleware, allowed_hosts=hosts)])
