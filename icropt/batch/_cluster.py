"""The Dask cluster of a batch: :func:`dask_client` starts a local one (TLS, workers
bounded by cores, memory and open files) or connects to a scheduler given by address
or scheduler file, probing it first so that a wrong address says what listens there.
"""

from __future__ import annotations

import contextlib
import json
import logging
import os
import signal
import sys
import threading
import time

from .._messages import one_line
from ..errors import MissingExtraError, ParameterError
from ._watchdog import check_seconds

#: Times a task may lose its worker (killed, out of memory) before it is given up
#: (``distributed.scheduler.allowed-failures`` of the embedded cluster).
ALLOWED_FAILURES = 3


#: Seconds a scheduler given by address has to answer (``connect_timeout``).
CONNECT_TIMEOUT = 10.0
#: Longest ``connect_timeout``, in seconds.
MAX_CONNECT_TIMEOUT = 3600.0
#: Port of a Dask scheduler's address given without one.
SCHEDULER_PORT = 8786
#: Where the dashboard listens when asked for without an address (loopback only).
DASHBOARD_ADDRESS = "127.0.0.1:8787"
#: Memory counted per worker process when bounding ``workers`` by the memory
#: available (an idle worker holds about 70 MiB, one solving glyphs 170 MiB).
WORKER_MEMORY = 200 * 2**20
#: Open files counted per worker when bounding ``workers`` by ``ulimit -n``
#: (connections and pipes in the client's process, which runs the scheduler and
#: the nannies), and those kept for everything else.
WORKER_FILES, OTHER_FILES = 12, 64


def import_distributed():
    """The ``distributed`` module, or a :class:`MissingExtraError` naming the extra to install."""
    try:
        import distributed
    except ImportError:
        raise MissingExtraError(
            "batches run on dask.distributed, which is not installed; pip install 'icropt[batch]'"
        ) from None
    return distributed


@contextlib.contextmanager
def _sigint_ignored():
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    previous = signal.signal(signal.SIGINT, signal.SIG_IGN)
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, previous)


def _worker_plugin(distributed):
    """A plugin for the local cluster's workers: the worker process ignores SIGINT (Ctrl-C
    is the client's), and a heartbeat that fails while the worker is closing (the
    scheduler went first, as at the end of a batch or on Ctrl-C) logs no traceback."""

    class ClosingHeartbeat(logging.Filter):
        def __init__(self, worker) -> None:
            super().__init__()
            self.worker = worker

        def filter(self, record: logging.LogRecord) -> bool:
            closing = str(getattr(self.worker.status, "name", "")).startswith("clos")
            return not (closing and "during heartbeat" in str(record.msg))

    class BatchWorker(distributed.WorkerPlugin):  # defined here: distributed loads lazily
        def setup(self, worker) -> None:
            with contextlib.suppress(ValueError):  # not the main thread: nothing to do
                signal.signal(signal.SIGINT, signal.SIG_IGN)
            logging.getLogger("distributed.worker").addFilter(ClosingHeartbeat(worker))

    return BatchWorker()


@contextlib.contextmanager
def dask_client(
    client=None,
    workers: int | None = None,
    *,
    security=None,
    connect_timeout: float = CONNECT_TIMEOUT,
    dashboard: str | bool | None = None,
):
    """A ``distributed.Client`` for a batch, closed afterwards if made here.

    Parameters
    ----------
    client : distributed.Client, str or None
        An existing client (kept open); a scheduler address such as
        ``"tcp://10.0.0.5:8786"`` or ``"tls://10.0.0.5:8786"`` (``HOST:PORT``
        alone is ``tcp://``, or ``tls://`` when ``security`` requires
        encryption), or the path of a scheduler file (``dask scheduler
        --scheduler-file``); or None for a local cluster of ``workers``
        processes with one thread each, started here and closed afterwards.
    workers : int, optional
        Worker processes of the local cluster; default the number of cores,
        at most what the memory available and ``ulimit -n`` allow (see
        :data:`WORKER_MEMORY`).
    security : distributed.Security, optional
        TLS settings for a scheduler given by address or file; default
        dask's configuration (``distributed.comm.tls.*``). The local cluster
        makes its own.
    connect_timeout : float
        Seconds a scheduler given by address or file has to answer, > 0.
    dashboard : str or bool, optional
        Serve the local cluster's dashboard on ``"HOST:PORT"`` (True: on
        :data:`DASHBOARD_ADDRESS`; a port alone or ``":PORT"`` listens on
        127.0.0.1 too); see ``client.dashboard_link``. Default: the local
        cluster opens no HTTP server.

    Raises
    ------
    icropt.errors.ParameterError
        For a bad option, a ``workers`` beyond what the machine can start, or
        a scheduler that cannot be reached; the message says what answered
        at the address, if anything did.
    MissingExtraError
        When dask.distributed or cryptography is not installed.

    Notes
    -----
    The local cluster accepts only this process: its scheduler, nannies and
    workers listen on 127.0.0.1 over TLS with credentials made for it
    (``distributed.Security.temporary()``), and connections without them are
    refused during the TLS handshake. No HTTP server runs unless
    ``dashboard`` asks for one (that one is not authenticated). See the
    "Security" section of ``docs/batch.md``.
    """
    distributed = import_distributed()
    if isinstance(client, distributed.Client):
        yield client
        return
    if client is not None and not isinstance(client, (str, os.PathLike)):
        raise ParameterError(
            "client must be a distributed.Client, a scheduler address or a scheduler "
            f"file; got {type(client).__name__}"
        )
    connect_timeout = check_seconds("connect_timeout", connect_timeout, MAX_CONNECT_TIMEOUT)
    if security is not None and not isinstance(security, distributed.Security):
        raise ParameterError(
            f"security must be a distributed.Security; got {type(security).__name__}"
        )
    with contextlib.ExitStack() as stack:
        if client is None:
            if security is not None:
                raise ParameterError(
                    "security is for a scheduler given by address: the local cluster makes "
                    "its own credentials"
                )
            c = _local_client(stack, distributed, workers, dashboard)
        else:
            if dashboard not in (None, False):
                raise ParameterError(
                    "dashboard is for the local cluster: a scheduler given by address "
                    "serves its own"
                )
            c = _remote_client(distributed, os.fspath(client), security, connect_timeout)
            stack.enter_context(c)
        yield c


def _worker_limit() -> tuple[int, str]:
    """How many worker processes this machine can start now, and what sets the bound."""
    bounds = []
    try:
        import psutil  # a dependency of distributed

        free = psutil.virtual_memory().available
        bounds.append(
            (
                max(1, free // WORKER_MEMORY),
                f"{free / 2**30:.1f} GiB of memory available, {WORKER_MEMORY // 2**20} MiB "
                "counted per worker",
            )
        )
    except (ImportError, OSError):
        pass
    try:
        import resource
    except ImportError:  # Windows
        resource = None
    files = resource.getrlimit(resource.RLIMIT_NOFILE)[0] if resource else -1
    if resource and files != resource.RLIM_INFINITY:
        bounds.append(
            (
                max(1, (files - OTHER_FILES) // WORKER_FILES),
                f"{files} open files allowed (ulimit -n), {WORKER_FILES} counted per worker",
            )
        )
    return min(bounds) if bounds else (sys.maxsize, "no bound known")


def worker_count(workers: int | None) -> int:
    """The local cluster's number of workers, or a ParameterError past :func:`_worker_limit`."""
    n = workers or os.cpu_count() or 1
    limit, why = _worker_limit()
    if n > limit:
        raise ParameterError(f"workers must be at most {limit} on this machine ({why}); got {n}")
    return n


def _temporary_security(distributed):
    """TLS credentials made now, in memory, for the local cluster alone."""
    try:
        return distributed.Security.temporary()
    except ImportError:
        raise MissingExtraError(
            "the local cluster's TLS credentials need the cryptography package, which is "
            "not installed; pip install 'icropt[batch]'"
        ) from None


def _host_port(text: str, default_port: int | None) -> tuple[str, int]:
    """``(host, port)`` of ``HOST:PORT``, ``[IPv6]:PORT`` or ``HOST``; ValueError says why not."""
    if text.startswith("["):
        host, sep, tail = text[1:].partition("]")
        if not sep:
            raise ValueError("an IPv6 address needs its closing ']'")
        if tail and not tail.startswith(":"):
            raise ValueError(f"{tail!r} after the host, where ':PORT' was expected")
        port_text = tail[1:] if tail else None
    elif text.count(":") > 1:
        raise ValueError("an IPv6 address goes in brackets, as [::1]:8786")
    else:
        host, sep, port_text = text.partition(":")
        port_text = port_text if sep else None
    if not host or any(ch.isspace() or ch in "/?#@[]" for ch in host):
        raise ValueError(f"{host!r} is not a host name or an IP address" if host else "no host")
    if port_text is None and default_port is not None:
        return host, default_port
    if port_text is None or not port_text.isdigit() or not 0 <= int(port_text) <= 65535:
        raise ValueError(f"the port {port_text or ''!r} is not a number in 0..65535")
    return host, int(port_text)


def dashboard_address(dashboard: str | bool) -> str:
    """``HOST:PORT`` for the dashboard (127.0.0.1 unless a host is given)."""
    if dashboard is True:
        return DASHBOARD_ADDRESS
    if not isinstance(dashboard, str):
        raise ParameterError(f"dashboard must be 'HOST:PORT' or True; got {dashboard!r}")
    text = dashboard.strip()
    if text.isdigit() or text.startswith(":"):
        text = "127.0.0.1:" + text.lstrip(":")
    try:
        host, port = _host_port(text, None)
    except ValueError as e:
        raise ParameterError(f"dashboard {dashboard!r} is not HOST:PORT: {e}") from None
    return f"[{host}]:{port}" if ":" in host else f"{host}:{port}"


def _local_client(stack: contextlib.ExitStack, distributed, workers, dashboard):
    """A client of a local cluster that accepts only this process (see :func:`dask_client`)."""
    import warnings

    import dask

    from . import _dask_servers

    n = worker_count(workers)
    http = None if dashboard in (None, False) else dashboard_address(dashboard)
    security = _temporary_security(distributed)
    common = {"host": "127.0.0.1", "protocol": "tls://", "security": security}
    scheduler = {
        "cls": _dask_servers.Scheduler if http is None else distributed.Scheduler,
        "options": {**common, "port": 0, "dashboard": http is not None, "dashboard_address": http},
    }
    worker = {
        "cls": distributed.Nanny,
        "options": {
            **common,
            "nthreads": 1,
            "worker_class": _dask_servers.Worker,
            "dashboard": False,
            "dashboard_address": None,
            "memory_limit": 1.0 / n,  # a share of the machine's memory, as LocalCluster's
            "silence_logs": logging.ERROR,
        },
    }
    # Ctrl-C is the client's to handle: the workers ignore SIGINT (inherited by
    # the processes spawned now, set by a plugin in any started later)
    with (
        _sigint_ignored(),
        dask.config.set({"distributed.scheduler.allowed-failures": ALLOWED_FAILURES}),
        warnings.catch_warnings(),
    ):
        # a dashboard port in use: distributed takes another, which the caller reads
        warnings.filterwarnings("ignore", message="Port .* is already in use")
        try:
            cluster = distributed.SpecCluster(
                scheduler=scheduler,
                workers=dict.fromkeys(range(n), worker),
                worker=worker,
                security=security,
                silence_logs=logging.ERROR,
                name="icropt-batch",
            )
        except (OSError, RuntimeError) as e:  # e.g. no listening on the dashboard's address
            where = f" (dashboard {http})" if http is not None else ""
            raise ParameterError(
                f"the local Dask cluster did not start{where}: {one_line(e)}"
            ) from None
    stack.enter_context(cluster)
    c = stack.enter_context(distributed.Client(cluster, security=security, set_as_default=False))
    c.register_plugin(_worker_plugin(distributed), name="icropt-batch-worker")
    return c


#: Largest scheduler file read, in bytes.
_MAX_SCHEDULER_FILE = 2**20
#: Seconds a silent server has to answer the HTTP request that asks what it is.
_HTTP_PROBE_SECONDS = 2.0
#: A Dask greeting starts with the length of its message, well under this.
_DASK_GREETING_BYTES = 2**24
#: Seconds a ``tls://`` server is given to greet in plain text (as a Dask server
#: without TLS does at once) before the TLS handshake is sent.
_PLAIN_GREETING_SECONDS = 0.25


def _cannot(spec: str, why: str) -> ParameterError:
    return ParameterError(f"cannot connect to the Dask scheduler at {spec!r}: {why}")


def _scheduler_address(spec: str) -> str:
    """The address ``spec`` is, or the one the scheduler file ``spec`` holds."""
    if "://" in spec or not (os.path.exists(spec) or spec.endswith(".json") or os.sep in spec):
        return spec
    if not os.path.exists(spec):
        raise ParameterError(f"cannot read the scheduler file {spec!r}: no such file")
    if not os.path.isfile(spec):
        raise ParameterError(f"cannot use {spec!r} as a scheduler file: not a regular file")
    try:
        with open(spec, "rb") as fh:
            raw = fh.read(_MAX_SCHEDULER_FILE + 1)
    except OSError as e:
        raise ParameterError(
            f"cannot read the scheduler file {spec!r}: {one_line(e.strerror or e)}"
        ) from None
    what = "a Dask scheduler file (as dask scheduler --scheduler-file writes)"
    try:
        data = json.loads(raw) if len(raw) <= _MAX_SCHEDULER_FILE else None
    except ValueError:
        raise ParameterError(f"{spec!r} is not {what}: it is not JSON") from None
    address = data.get("address") if isinstance(data, dict) else None
    if not isinstance(address, str) or not address:
        raise ParameterError(f"{spec!r} is not {what}: no 'address' in it")
    return address


def _remote_client(distributed, spec: str, security, timeout: float):
    """A client of the scheduler at ``spec``, checked first by :func:`_probe_scheduler`."""
    address = _scheduler_address(spec)
    if security is None:
        security = distributed.Security()  # dask's configuration
    scheme, sep, rest = address.partition("://")
    if not sep:
        scheme, rest = ("tls" if security.require_encryption else "tcp"), address
    scheme = scheme.lower()
    if scheme not in ("tcp", "tls"):
        raise _cannot(
            spec,
            f"icropt connects over tcp:// or tls://, not {scheme}:// (pass solve_many a "
            "distributed.Client for other protocols)",
        )
    if scheme == "tcp" and security.require_encryption:
        raise _cannot(
            spec, "TLS settings are given (or required by dask's configuration): use tls://"
        )
    try:
        host, port = _host_port(rest, SCHEDULER_PORT)
        if port == 0:
            raise ValueError("port 0 is no scheduler's port")
    except ValueError as e:
        raise _cannot(
            spec, f"not an address ({e}); give tcp://HOST:PORT, tls://HOST:PORT or a scheduler file"
        ) from None
    url = f"{scheme}://[{host}]:{port}" if ":" in host else f"{scheme}://{host}:{port}"
    _probe_scheduler(spec, scheme, host, port, security, timeout)
    try:
        return distributed.Client(url, security=security, timeout=timeout, set_as_default=False)
    except Exception as e:  # distributed raises many kinds; say which, on one line
        raise _cannot(spec, one_line(f"{type(e).__name__}: {e}")) from None


def _read_some(sock, n: int, deadline: float) -> tuple[bytes, str]:
    """Up to ``n`` bytes from ``sock`` before ``deadline`` (``time.monotonic``), and why it
    stopped: ``"full"``, ``"closed"`` or ``"timeout"``. TLS errors propagate."""
    import ssl

    data = b""
    while len(data) < n:
        left = deadline - time.monotonic()
        if left <= 0:
            return data, "timeout"
        sock.settimeout(left)
        try:
            chunk = sock.recv(n - len(data))
        except TimeoutError:
            return data, "timeout"
        except ssl.SSLError:
            raise
        except OSError:  # reset by the peer
            return data, "closed"
        if not chunk:
            return data, "closed"
        data += chunk
    return data, "full"


def _tls_failure(e: BaseException) -> str:
    """What a TLS error from a scheduler means, in one line."""
    text = f"{getattr(e, 'reason', '') or ''} {e}".upper()
    if "CERTIFICATE_VERIFY_FAILED" in text:
        detail = getattr(e, "verify_message", "") or "verify failed"
        return f"its TLS certificate is not signed by the CA given ({detail})"
    if "ALERT" in text and ("CERTIFICATE" in text or "UNKNOWN_CA" in text or "HANDSHAKE" in text):
        return "it refused this client's TLS certificate (one not signed by the cluster's CA?)"
    if any(w in text for w in ("WRONG_VERSION_NUMBER", "RECORD_LAYER", "PACKET_LENGTH", "HTTP")):
        return "it does not speak TLS (a tcp:// scheduler? then give tcp:// and no TLS settings)"
    return f"TLS failed: {one_line(e)}"


def _printable(data: bytes) -> str:
    text = data.split(b"\n", 1)[0].decode("ascii", "replace").strip()
    return "".join(ch if ch.isprintable() else "?" for ch in text)[:60]


def _greeting_says(data: bytes, why: str, scheme: str) -> str | None:
    """What a server's first bytes say it is, or None for a Dask server's greeting."""
    if why == "full" and 0 < int.from_bytes(data[:8], "little") < _DASK_GREETING_BYTES:
        return None  # the length of a Dask handshake message
    if data:
        return f"not a Dask scheduler: the server there greeted with {_printable(data)!r}"
    hint = " (a TLS scheduler? give tls:// and its TLS settings)" if scheme == "tcp" else ""
    return f"the server there closed the connection without a Dask greeting{hint}"


def _probe_scheduler(spec: str, scheme: str, host: str, port: int, security, timeout: float):
    """Connect to ``host:port`` as a Dask client would, within ``timeout`` seconds, and read
    its greeting; raise a ParameterError saying what answered unless it was a Dask scheduler.

    A Dask server speaks first: the length of its handshake message (8 bytes,
    little-endian). A server that greets otherwise (SSH sends its version) is
    named by its greeting; one that stays silent is sent an HTTP request to see
    whether it is a web server (a dashboard, say). Over ``tls://``, a server
    that greets in plain text within :data:`_PLAIN_GREETING_SECONDS` is not
    sent a TLS handshake (a plain Dask server would read it as the length of
    a message of petabytes). distributed itself would read an SSH greeting as
    a message of exabytes, or wait for an HTTP server's greeting until its own
    timeouts ran out.
    """
    import socket
    import ssl

    ctx = None
    if scheme == "tls":
        try:
            ctx = security.get_connection_args("client")["ssl_context"]
        except (OSError, ValueError) as e:  # ssl.SSLError is an OSError
            raise _cannot(spec, f"cannot load the TLS settings: {one_line(e)}") from None
        if ctx is None:
            raise _cannot(
                spec,
                "tls:// needs the cluster's TLS settings: its CA file, this client's "
                "certificate and key (tls_ca_file, tls_client_cert, tls_client_key or "
                "dask's distributed.comm.tls configuration)",
            )
    deadline = time.monotonic() + timeout
    try:
        sock = socket.create_connection((host, port), timeout=timeout)
    except socket.gaierror as e:
        raise _cannot(spec, f"cannot resolve the host name {host!r} ({e.strerror})") from None
    except ConnectionRefusedError:
        why = f"nothing listens on port {port} of {host} (connection refused)"
        raise _cannot(spec, why) from None
    except TimeoutError:
        raise _cannot(spec, f"no answer within {timeout:g} s (connect_timeout)") from None
    except OSError as e:
        raise _cannot(spec, one_line(e.strerror or e)) from None
    with contextlib.ExitStack() as stack:
        stack.callback(sock.close)
        try:
            if ctx is not None:
                early = time.monotonic() + min(_PLAIN_GREETING_SECONDS, timeout)
                data, why = _read_some(sock, 80, early)
                if data or why == "closed":
                    said = _greeting_says(data, "full" if len(data) >= 8 else why, scheme)
                    raise _cannot(
                        spec,
                        said
                        or "it does not speak TLS: a Dask scheduler without TLS answered "
                        "(give tcp:// and no TLS settings)",
                    )
                sock.settimeout(max(deadline - time.monotonic(), 0.001))
                sock = ctx.wrap_socket(sock)
                stack.callback(sock.close)
            data, why = _read_some(sock, 8, deadline)
        except ssl.SSLError as e:
            raise _cannot(spec, _tls_failure(e)) from None
        except TimeoutError:
            raise _cannot(spec, f"no TLS answer within {timeout:g} s (connect_timeout)") from None
        except OSError as e:
            raise _cannot(spec, f"the connection failed: {one_line(e.strerror or e)}") from None
        if why != "timeout":
            if data and b"\n" not in data:  # show the greeting's whole first line
                more, _ = _read_some(sock, 72, time.monotonic() + 0.2)
                data += more
            said = _greeting_says(data, why, scheme)
            if said is None:
                return
            raise _cannot(spec, said)
        # silent for the whole timeout, unlike a Dask server: is it a web server?
        reply = b""
        with contextlib.suppress(OSError):
            sock.sendall(
                b"GET / HTTP/1.0\r\nHost: " + host.encode("ascii", "replace") + b"\r\n\r\n"
            )
            reply, _ = _read_some(sock, 80, time.monotonic() + _HTTP_PROBE_SECONDS)
        if reply.startswith(b"HTTP/"):
            raise _cannot(
                spec,
                f"an HTTP server answered ({_printable(reply)!r}), not a Dask scheduler (a "
                "dashboard's address? a scheduler's port is usually 8786)",
            )
        if reply[:1] == b"\x15":  # a TLS alert record
            raise _cannot(spec, "a TLS server answered: give tls:// and the cluster's TLS settings")
        hint = " (a TLS scheduler? give tls:// and its TLS settings)" if scheme == "tcp" else ""
        raise _cannot(
            spec,
            f"no Dask greeting within {timeout:g} s (connect_timeout): whatever listens there "
            f"does not speak first, as a Dask scheduler does{hint}",
        )
