"""The designer server's outer ASGI layer: who may talk to it, and the headers of every answer.

Every request passes here before it reaches a route, and every answer (the page, static files,
404, 405, 413, errors) leaves through here, so the rules below hold for all of them:

1. **Host allow-list** (:mod:`omnikin.web.hosts`): a request whose ``Host`` is not one of the
   server's own names, or names another port, is answered 400 — a DNS-rebound page never reads
   an answer.  Bracketed IPv6 hosts (``[::1]:8050``) are parsed correctly.
2. **Cross-site requests** (CSRF): a ``POST`` must carry ``Content-Type: application/json``
   (``text/plain``, form and multipart bodies, which any web page can send without asking, are
   415), an ``Origin``, if present, equal to the server's own origin, a ``Sec-Fetch-Site``, if
   present, of ``same-origin`` or ``none``, and the per-start token of the page in
   ``X-Omnikin-Token`` (403 otherwise).  A ``GET`` another site's page makes (``Sec-Fetch-Site``
   ``cross-site`` or ``same-site``) is refused too, except a user following a link to the page.
3. **Headers on every answer**: ``X-Content-Type-Options: nosniff``, a strict
   ``Content-Security-Policy`` (``default-src 'self'``, no inline script, ``frame-ancestors
   'none'``), ``X-Frame-Options: DENY``, ``Referrer-Policy: no-referrer``,
   ``Cross-Origin-Resource-Policy: same-origin``, ``Cross-Origin-Opener-Policy: same-origin``,
   ``Cache-Control: no-store``; never a CORS header.

Refusals are JSON ``{"error": {"message", "field", "wheels", "kind"}}`` like the routes' own.
"""

from __future__ import annotations

import json
import secrets
from collections.abc import Callable

from .hosts import parse_host

__all__ = ["Guard", "SECURITY_HEADERS", "TOKEN_HEADER", "new_token"]

#: The request header that carries the page's per-start token.
TOKEN_HEADER = "x-omnikin-token"
#: The Content-Security-Policy of every answer (the page has no inline script or style).
CSP = (
    "default-src 'self'; script-src 'self'; style-src 'self'; img-src 'self' data: blob:; "
    "connect-src 'self'; object-src 'none'; base-uri 'none'; form-action 'self'; "
    "frame-ancestors 'none'"
)
#: Headers added to every answer (names lower case, as ASGI sends them).
SECURITY_HEADERS = (
    (b"x-content-type-options", b"nosniff"),
    (b"content-security-policy", CSP.encode()),
    (b"x-frame-options", b"DENY"),
    (b"referrer-policy", b"no-referrer"),
    (b"cross-origin-resource-policy", b"same-origin"),
    (b"cross-origin-opener-policy", b"same-origin"),
    (b"cache-control", b"no-store"),
)
_OURS = {name for name, _ in SECURITY_HEADERS}
_SAFE_SITES = ("same-origin", "none")


def new_token() -> str:
    """A fresh random token for one server start (``secrets.token_urlsafe``, 256 bits)."""
    return secrets.token_urlsafe(32)


def _headers(scope) -> dict[str, list[str]]:
    out: dict[str, list[str]] = {}
    for name, value in scope.get("headers", ()):
        out.setdefault(name.decode("latin-1").lower(), []).append(value.decode("latin-1"))
    return out


def _with_security_headers(headers) -> list:
    kept = [
        (n, v)
        for n, v in headers
        if n.lower() not in _OURS and not n.lower().startswith(b"access-control-")
    ]
    return kept + list(SECURITY_HEADERS)


class Guard:
    """ASGI middleware enforcing the module's rules around ``app``.

    Parameters
    ----------
    app : ASGI application
    hosts : collection of str
        Allowed host names, normalised (:func:`omnikin.web.hosts.allowed_hosts`).
    token : str
        The page's token, required in ``X-Omnikin-Token`` on every ``POST``.
    port : int or None
        The port the server listens on: a ``Host`` naming another port is refused (None: any
        port, for servers whose port is chosen after the app is built, such as tests on port 0).
    """

    #: Stops the app's running drives; set by :func:`omnikin.web.app.create_app` (the server
    #: calls it on SIGINT/SIGTERM).
    stop: Callable[[], None]

    def __init__(self, app, *, hosts, token: str, port: int | None = None):
        if not token or not isinstance(token, str):
            raise ValueError("Guard needs a non-empty token")
        if "*" in hosts:
            raise ValueError("hosts = ['*']: wildcards are never accepted: name each host")
        self.app, self.hosts, self.token, self.port = app, frozenset(hosts), token, port

    async def __call__(self, scope, receive, send):
        if scope["type"] != "http":
            if scope["type"] == "websocket":
                await send({"type": "websocket.close", "code": 1008})
                return
            await self.app(scope, receive, send)
            return

        async def secured(message):
            if message["type"] == "http.response.start":
                message = {**message, "headers": _with_security_headers(message.get("headers", []))}
            await send(message)

        refusal = self.check(scope)
        if refusal is not None:
            status, kind, text = refusal
            await _refuse(secured, status, kind, text)
            return
        await self.app(scope, receive, secured)

    # ------------------------------------------------------------------------ the rules
    def check(self, scope) -> tuple[int, str, str] | None:
        """``(status, kind, message)`` of the refusal of a request, or None to serve it."""
        h = _headers(scope)
        hosts = h.get("host", [])
        if len(hosts) != 1:
            return 400, "BadHost", "the request must carry exactly one Host header"
        parsed = parse_host(hosts[0])
        if parsed is None:
            return 400, "BadHost", "the Host header is not a host name or address"
        name, port = parsed
        if name not in self.hosts:
            return (
                400,
                "BadHost",
                (
                    "this server does not answer to that host name (start it "
                    "with --allow-host NAME to add one)"
                ),
            )
        if self.port is not None and (80 if port is None else port) != self.port:
            return 400, "BadHost", f"this server listens on port {self.port}, not {port or 80}"
        site = h.get("sec-fetch-site", [None])[-1]
        origin = h.get("origin", [None])[-1]
        if origin is not None and not self._same_origin(origin, hosts[0]):
            return (
                403,
                "CrossOrigin",
                ("a request from another site's page is refused (its Origin is not this server)"),
            )
        method = scope.get("method", "GET")
        if method in ("GET", "HEAD"):
            if site is not None and site.lower() not in _SAFE_SITES:
                mode = h.get("sec-fetch-mode", [""])[-1].lower()
                if not (scope.get("path") == "/" and mode == "navigate"):
                    return (
                        403,
                        "CrossOrigin",
                        (
                            "a request from another site's page is refused "
                            "(Sec-Fetch-Site: " + site[:40] + ")"
                        ),
                    )
            return None
        if method != "POST":
            return None  # the routes answer 405
        kinds = h.get("content-type", [])
        if len(kinds) != 1 or not _is_json(kinds[0]):
            return (
                415,
                "UnsupportedMediaType",
                ("a POST must be sent as Content-Type: application/json"),
            )
        if site is not None and site.lower() not in _SAFE_SITES:
            return (
                403,
                "CrossOrigin",
                (
                    "a request from another site's page is refused "
                    "(Sec-Fetch-Site: " + site[:40] + ")"
                ),
            )
        tokens = h.get(TOKEN_HEADER, [])
        if len(tokens) != 1 or not secrets.compare_digest(
            tokens[0].encode("latin-1"), self.token.encode()
        ):
            return (
                403,
                "BadToken",
                (
                    "the request lacks this server's page token (reload the "
                    "page: the token changes each time the server starts)"
                ),
            )
        return None

    def _same_origin(self, origin: str, host_header: str) -> bool:
        if not origin.lower().startswith("http://"):
            return False
        rest = origin[len("http://") :]
        if "/" in rest or "@" in rest:
            return False
        mine, theirs = parse_host(host_header), parse_host(rest)
        return theirs is not None and theirs == mine


def _is_json(value: str) -> bool:
    kind, _, params = value.partition(";")
    if kind.strip().lower() != "application/json":
        return False
    for param in params.split(";"):
        key, _, val = param.partition("=")
        if key.strip().lower() == "charset" and val.strip().strip('"').lower() not in (
            "utf-8",
            "utf8",
        ):
            return False
    return True


async def _refuse(send, status: int, kind: str, message: str) -> None:
    body = json.dumps(
        {"error": {"message": message, "field": None, "wheels": [], "kind": kind}}, allow_nan=False
    ).encode()
    await send(
        {
            "type": "http.response.start",
            "status": status,
            "headers": [
                (b"content-type", b"application/json"),
                (b"content-length", str(len(body)).encode()),
                (b"connection", b"close"),
            ],
        }
    )
    await send({"type": "http.response.body", "body": body})
