"""Dask (``dask.distributed``) clients for studies: a cluster by address, or a ``LocalCluster``
of worker processes on this machine bound to the loopback interface.

Dask is optional (``pip install "omnikin[cluster]"``); it is imported only here, on use.
"""

from __future__ import annotations

import contextlib
import importlib.util
import logging
import os

from ..errors import MissingDependencyError, SimulationError, install_hint
from .._checks import show

__all__ = [
    "ClusterUnavailableError",
    "INSTALL_HINT",
    "dask_available",
    "dask_client",
    "dashboard_link",
    "cpu_count",
    "CONNECT_TIMEOUT",
]

INSTALL_HINT = install_hint("cluster")
#: Seconds to wait for a scheduler before giving up.
CONNECT_TIMEOUT = 5.0


class ClusterUnavailableError(MissingDependencyError):
    """dask.distributed is not installed."""


def dask_available() -> bool:
    """Whether ``dask.distributed`` can be imported (without importing it)."""
    return importlib.util.find_spec("distributed") is not None


def cpu_count() -> int:
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # pragma: no cover - not Linux
        return os.cpu_count() or 1


def _distributed():
    try:
        import distributed
    except ImportError:
        raise ClusterUnavailableError(
            f"running on Dask needs dask.distributed ({INSTALL_HINT})"
        ) from None
    return distributed


@contextlib.contextmanager
def dask_client(
    scheduler: str | None = None,
    *,
    workers: int | None = None,
    timeout: float = CONNECT_TIMEOUT,
    dashboard: bool = True,
):
    """Yield a ``distributed.Client``: on the scheduler at ``scheduler`` (``tcp://HOST:PORT``), or
    on a new ``LocalCluster`` of ``workers`` processes (default: the cores this process may use),
    one thread each, on 127.0.0.1.  The client (and a cluster started here) is closed on exit.

    A scheduler that does not answer within ``timeout`` seconds is a
    :class:`~omnikin.SimulationError`, not a hang.
    """
    distributed = _distributed()
    if scheduler is not None:
        if not isinstance(scheduler, str) or not scheduler.strip():
            raise SimulationError(
                f"--scheduler {show(scheduler)}: expected an address such as tcp://HOST:8786"
            )
        try:
            _probe(scheduler, timeout)
            client = distributed.Client(scheduler, timeout=timeout, set_as_default=False)
        except (OSError, TimeoutError, ValueError, TypeError) as exc:
            why = " ".join(str(exc).split()) or type(exc).__name__
            raise SimulationError(
                f"--scheduler {scheduler}: no Dask scheduler answered within {timeout:g} s ({why})"
            ) from None
        try:
            yield client
        finally:
            client.close()
        return
    n = cpu_count() if workers is None else workers
    if isinstance(n, bool) or not isinstance(n, int) or not 1 <= n <= 1024:
        raise SimulationError(f"--workers {show(workers)}: must be a whole number from 1 to 1024")
    # the scheduler's HTTP server (the dashboard, if bokeh is there) on a free loopback port
    serve_dashboard = bool(dashboard and importlib.util.find_spec("bokeh"))
    cluster = distributed.LocalCluster(
        n_workers=n,
        threads_per_worker=1,
        processes=True,
        host="127.0.0.1",
        dashboard_address="127.0.0.1:0",
        scheduler_kwargs={"dashboard": serve_dashboard},
        silence_logs=logging.ERROR,
    )
    try:
        client = distributed.Client(cluster, set_as_default=False)
        try:
            yield client
        finally:
            client.close()
    finally:
        cluster.close()


def _probe(address: str, timeout: float) -> None:
    """Ask the scheduler at ``address`` for its identity, every step bounded by ``timeout``.

    ``distributed.Client(address, timeout=...)`` bounds the TCP connection but waits without end
    for the handshake of a server that accepts and never answers; this probe does not.
    """
    import asyncio
    from concurrent.futures import ThreadPoolExecutor

    from distributed.comm.core import connect

    async def ask():
        comm = await asyncio.wait_for(connect(address, timeout=timeout), timeout)
        try:
            await asyncio.wait_for(comm.write({"op": "identity", "reply": True}), timeout)
            return await asyncio.wait_for(comm.read(), timeout)
        finally:
            comm.abort()

    with ThreadPoolExecutor(1) as pool:  # its own event loop, whatever the caller runs
        try:
            reply = pool.submit(asyncio.run, ask()).result()
        except TimeoutError:
            raise TimeoutError("no reply") from None
    if not isinstance(reply, dict) or reply.get("type") != "Scheduler":
        raise ValueError("the server there is not a Dask scheduler")


def dashboard_link(client) -> str | None:
    """The address of the Dask dashboard of ``client``'s scheduler, or None if it serves none."""
    try:
        services = client.scheduler_info().get("services", {})
    except Exception:
        return None
    if "dashboard" not in services:
        return None
    if getattr(client, "cluster", None) is not None and importlib.util.find_spec("bokeh") is None:
        return None  # a local scheduler serves only its health routes without bokeh
    return client.dashboard_link
