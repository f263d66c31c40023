"""Which ``Host`` names the designer's server answers to, and how a ``Host`` header is read.

A web page on another site can make the browser send requests to the server, and with DNS
rebinding (a name of the attacker's that first points at the attacker, then at 127.0.0.1) it
can even read the answers — unless the server refuses every request whose ``Host`` is not one of
its own names.  The allow-list is therefore always on:

* bound to ``127.0.0.1`` (the default) or ``localhost``: ``127.0.0.1`` and ``localhost``;
* bound to anything else (``0.0.0.0``, ``::``, ``127.0.0.2``, ``::1``, a LAN address): that
  address, ``localhost``, the machine's host name and fully qualified name and their addresses
  (and the loopback address of a wildcard bind), plus each ``--allow-host NAME``.

No wildcard is ever accepted.  A ``Host`` with a port must name the port the server listens on
(one without a port means 80).  IPv6 addresses are bracketed in ``Host`` (``[::1]:8050``) and are
compared in their compressed form, so ``[0:0:0:0:0:0:0:1]`` is ``::1``.

>>> parse_host("[::1]:8050")
('::1', 8050)
>>> parse_host("LocalHost.")
('localhost', None)
>>> parse_host("evil.example:80:80") is None
True
>>> sorted(allowed_hosts("127.0.0.1"))
['127.0.0.1', 'localhost']
"""

from __future__ import annotations

import ipaddress
import re
import socket

from ..errors import ConfigError

__all__ = ["parse_host", "normalise_name", "allowed_hosts", "LOOPBACK_HOSTS"]

#: The names answered when the server listens on 127.0.0.1 (the default).
LOOPBACK_HOSTS = frozenset({"127.0.0.1", "localhost"})
_NAME = re.compile(
    r"^(?=.{1,253}$)[a-z0-9_](?:[a-z0-9_-]{0,62})(?:\.[a-z0-9_](?:[a-z0-9_-]{0,62}))*$"
)
_PORT = re.compile(r"^[0-9]{1,5}$")


def normalise_name(name: str) -> str | None:
    """A host name or address in the form it is compared in (lower case, no trailing dot, IPv6
    compressed without brackets), or None if it is neither a DNS name nor an IP address.

    >>> normalise_name("[0:0::1]"), normalise_name("Vm.Local."), normalise_name("a b")
    ('::1', 'vm.local', None)
    """
    if not isinstance(name, str):
        return None
    text = name.strip().lower()
    if text.startswith("[") and text.endswith("]"):
        try:
            return str(ipaddress.IPv6Address(text[1:-1]))
        except ValueError:
            return None
    if ":" in text:
        try:
            return str(ipaddress.IPv6Address(text))
        except ValueError:
            return None
    if text.endswith("."):
        text = text[:-1]
    try:
        return str(ipaddress.IPv4Address(text))
    except ValueError:
        pass
    return text if _NAME.match(text) else None


def parse_host(value: str) -> tuple[str, int | None] | None:
    """``(name, port)`` of a ``Host`` header (port None when absent), or None when malformed.

    IPv6 addresses must be bracketed (``[::1]:8050``); the name is normalised
    (:func:`normalise_name`).
    """
    if not isinstance(value, str) or not value or len(value) > 300:
        return None
    if value.startswith("["):
        end = value.find("]")
        if end < 0:
            return None
        name, rest = value[: end + 1], value[end + 1 :]
        if rest and not rest.startswith(":"):
            return None
        port_text = rest[1:] if rest else None
    else:
        name, sep, port_text = value.partition(":")
        if not sep:
            port_text = None
        if ":" in (port_text or ""):
            return None
    if port_text is not None:
        if not _PORT.match(port_text) or not 0 < int(port_text) <= 65535:
            return None
    host = normalise_name(name)
    if host is None or (":" in host and not name.startswith("[")):
        return None
    return host, None if port_text is None else int(port_text)


def _addresses(name: str) -> set[str]:
    try:
        infos = socket.getaddrinfo(name, None, proto=socket.IPPROTO_TCP)
    except (OSError, UnicodeError):
        return set()
    out = set()
    for info in infos:
        address = info[4][0]  # an IPv4 or IPv6 address (a str) for these TCP families
        if not isinstance(address, str):
            continue
        n = normalise_name(address.split("%")[0])
        if n is not None:
            out.add(n)
    return out


def allowed_hosts(bind: str, extra=()) -> frozenset[str]:
    """The host names (normalised) a server bound to ``bind`` answers to (module docs).

    ``extra`` are the names given with ``--allow-host``; a wildcard or a malformed name is a
    :class:`~omnikin.ConfigError`.

    >>> "vm.example" in allowed_hosts("127.0.0.1", ["VM.example"])
    True
    >>> allowed_hosts("127.0.0.1", ["*"])
    Traceback (most recent call last):
    ...
    omnikin.errors.ConfigError: --allow-host '*': not a host name or address (wildcards are never accepted: name each host)
    """
    names = set()
    for item in extra:
        n = normalise_name(item)
        if n is None:
            shown = repr(item)[:80] if isinstance(item, str) else type(item).__name__
            raise ConfigError(
                f"--allow-host {shown}: not a host name or address (wildcards are "
                f"never accepted: name each host)"
            )
        names.add(n)
    bound = normalise_name(bind)
    if bound is None:
        raise ConfigError(f"--host {repr(bind)[:80]}: not a host name or address")
    if bound in LOOPBACK_HOSTS:
        return frozenset(LOOPBACK_HOSTS | names)
    names |= {bound, "localhost"}
    if bound == "0.0.0.0":
        names.add("127.0.0.1")
    elif bound == "::":
        names |= {"::1", "127.0.0.1"}
    for machine in {socket.gethostname(), socket.getfqdn()}:
        n = normalise_name(machine)
        if n is not None:
            names.add(n)
            names |= _addresses(machine)
    return frozenset(names)
