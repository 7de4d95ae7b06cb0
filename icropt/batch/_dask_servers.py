"""The servers of the embedded Dask cluster of a batch, without HTTP servers.

distributed's ``Scheduler`` and ``Worker`` always start an HTTP server besides
their Dask port (health checks, Prometheus metrics, the scheduler's info and
JSON pages), even without a dashboard; nothing there asks who is reading, so
on a shared machine every user can. The embedded cluster of
:func:`icropt.batch.dask_client` runs these subclasses instead, which start
none (``--dashboard`` brings the scheduler's back, on the address asked for).

This module imports distributed: ``icropt/batch/_cluster.py`` loads it only when
it starts a cluster. The worker class must be importable by name, as the
nannies send it to the worker processes they spawn.
"""

from __future__ import annotations

import distributed


class Scheduler(distributed.Scheduler):
    """A ``distributed.Scheduler`` that starts no HTTP server (no dashboard either)."""

    def start_http_server(self, routes, dashboard_address, default_port=0, ssl_options=None):
        """Start nothing: no route is served, no port is opened."""


class Worker(distributed.Worker):
    """A ``distributed.Worker`` that starts no HTTP server."""

    def start_http_server(self, routes, dashboard_address, default_port=0, ssl_options=None):
        """Start nothing: no route is served, no port is opened."""
