"""Campaign chunks flown on a Dask distributed cluster (the ``cluster`` extra: ``dask[distributed]``).

:func:`pncag_fdm.studies.campaign.run_campaign` with ``scheduler=ADDRESS`` connects a client (:func:`connect`)
before it makes the campaign folder, then :func:`fly_chunks` hands the chunks ``(start, stop)`` to the
cluster's workers as tasks. A worker builds what a campaign needs (its JSBSim aircraft, the encounter
model) once, through a :class:`distributed.WorkerPlugin` registered under the campaign's identity, and
reuses it for every chunk it flies; a task returns its rows (and trajectory files) to the client, which
writes them: the workers need no shared disk. A worker that dies has its tasks run again elsewhere by
the scheduler (up to ``distributed.scheduler.allowed-failures`` deaths per task, default 3); a task
that raises is tried ``RETRIES`` more times.

A ``tls://`` scheduler is reached with the client certificates of a :class:`distributed.Security`: the
Dask configuration's (``distributed.comm.tls.ca-file``, ``distributed.comm.tls.client.cert`` and
``.key``), or those of :func:`security_from` (``--tls-ca-file``, ``--tls-cert``, ``--tls-key``).

Importing this module imports ``distributed``; nothing else in the package does.
"""

from __future__ import annotations

import contextlib
import logging
import math
import re
import ssl
import threading
import uuid
from collections.abc import Callable, Iterator
from typing import Any, Protocol

import dask.config
from distributed import Client, Security, WorkerPlugin, as_completed, get_worker
from distributed.comm.core import CommClosedError, FatalCommClosedError

from ..core.errors import PncagError

__all__ = ["RETRIES", "ChunkFlyer", "check_address", "connect", "fly_chunks", "quiet_logging", "security_from"]

#: how many more times a chunk whose task raised is tried (a worker that dies is not counted here)
RETRIES = 2
#: the address forms :func:`check_address` accepts, by scheme (``HOST:PORT`` alone is ``tcp``)
SCHEMES = ("tcp", "tls", "ws", "wss", "ucx", "inproc")
_HOST_PORT = re.compile(r"(\[[0-9A-Fa-f:.]+\]|[A-Za-z0-9_.-]+):([0-9]{1,5})")
#: a client's TLS files: the :class:`distributed.Security` field, the command-line option, the Dask configuration key
TLS_FILES = (
    ("tls_ca_file", "--tls-ca-file", "distributed.comm.tls.ca-file"),
    ("tls_client_cert", "--tls-cert", "distributed.comm.tls.client.cert"),
    ("tls_client_key", "--tls-key", "distributed.comm.tls.client.key"),
)


class ChunkFlyer(Protocol):
    """What a campaign hands to :func:`fly_chunks`; pickled to every worker once."""

    def setup(self) -> Any:
        """A worker's state for the whole campaign (built once per worker thread that flies)."""

    def fly(self, state: Any, start: int, stop: int) -> Any:
        """Encounters ``start`` to ``stop - 1`` flown with ``state``: the result the client is given."""


def check_address(address: str) -> str:
    """``address`` with its scheme (``tcp://`` when it has none), or a one-line :class:`PncagError`.

    Accepted: ``HOST:PORT``, ``tcp://HOST:PORT``, ``tls://``, ``ws://``, ``wss://``, ``ucx://`` (each with
    a host and a port from 1 to 65535; an IPv6 host in brackets) and ``inproc://...`` (a scheduler in the
    same process).
    """
    expected = "expected HOST:PORT or SCHEME://HOST:PORT with SCHEME one of " + ", ".join(SCHEMES)
    if not isinstance(address, str) or not address or address != address.strip() or " " in address:
        raise PncagError(f"--scheduler {address!r}: {expected}")
    scheme, sep, loc = address.partition("://")
    if not sep:
        scheme, loc = "tcp", address
    if scheme not in SCHEMES:
        raise PncagError(f"--scheduler {address}: unknown scheme {scheme!r}; {expected}")
    if scheme == "inproc":
        if not loc:
            raise PncagError(f"--scheduler {address}: expected inproc://ADDRESS of a scheduler in this process")
        return address
    m = _HOST_PORT.fullmatch(loc)
    if m is None or not 1 <= int(m.group(2)) <= 65535:
        raise PncagError(f"--scheduler {address}: {expected}")
    return f"{scheme}://{loc}"


def _readable(name: str, path) -> str:
    """``path`` as a string if this process can read the file, else a one-line :class:`PncagError` naming ``name``."""
    path = str(path)
    try:
        with open(path, "rb") as f:
            f.read(1)
    except FileNotFoundError:
        raise PncagError(f"{name} {path}: no such file") from None
    except IsADirectoryError:
        raise PncagError(f"{name} {path}: is a folder, expected a PEM file") from None
    except PermissionError:
        raise PncagError(f"{name} {path}: cannot be read (permission denied)") from None
    except OSError as exc:
        raise PncagError(f"{name} {path}: cannot be read: {exc.strerror or exc}") from None
    return path


def security_from(ca_file=None, cert=None, key=None) -> Security:
    """The client's :class:`distributed.Security`: the Dask configuration's, with the files given in its place.

    ``ca_file`` (``--tls-ca-file``: the CA that signed the scheduler's and the workers' certificates),
    ``cert`` (``--tls-cert``: this client's certificate, signed by that CA) and ``key`` (``--tls-key``: its
    private key, unless it is in ``cert``) replace ``distributed.comm.tls.ca-file``,
    ``distributed.comm.tls.client.cert`` and ``distributed.comm.tls.client.key``. Every file, given or
    configured, must be one this process can read (a one-line :class:`PncagError` naming the option or
    the key). With any file given, encryption is required (no ``tcp://`` address) unless
    ``distributed.comm.require-encryption`` says otherwise: Dask's rule.
    """
    given = {}
    for (field, option, _), path in zip(TLS_FILES, (ca_file, cert, key), strict=True):
        if path is not None:
            given[field] = _readable(option, path)
    security = Security(**given)
    for field, _, config_key in TLS_FILES:
        value = getattr(security, field)
        if field not in given and isinstance(value, str) and "\n" not in value:  # a PEM text in the config is no file
            _readable(config_key, value)
    return security


def _configured_security(address: str):
    """The :class:`distributed.Security` a client of ``address`` has by Dask's configuration.

    That of the ``distributed.client.security-loader`` function if one is configured (as
    :class:`distributed.Client` would call it), else :func:`security_from` with no file given.
    """
    loader = dask.config.get("distributed.client.security-loader", None)
    if loader:
        from distributed.utils import import_term

        try:
            security = import_term(loader)({"address": address})
        except Exception as exc:  # noqa: BLE001 - the configured loader's failure, as one line
            raise PncagError(
                f"distributed.client.security-loader {loader}: {type(exc).__name__}: {' '.join(str(exc).split())}"
            ) from None
        if security is not None:
            return security
    return security_from()


def _check_security(address: str, scheme: str, security: Security) -> None:
    """A one-line :class:`PncagError` for what ``security`` cannot do with ``address``, before any connection.

    A ``tls://`` address needs a CA file and a client certificate; a ``tcp://`` one is refused when
    encryption is required. (Left to :class:`distributed.Client`, both fail after its connection
    machinery has started, and the half-made client then holds the process up to twice the timeout.)
    """
    if scheme == "tls":
        missing = [(option, key) for field, option, key in TLS_FILES[:2] if not getattr(security, field)]
        if missing:
            options = ", ".join(o for o, _ in missing) if len(missing) == 1 else "--tls-ca-file, --tls-cert, --tls-key"
            keys = ", ".join(k for _, k in missing) if len(missing) == 1 else ", ".join(k for *_, k in TLS_FILES)
            raise PncagError(
                f"--scheduler {address}: a tls:// scheduler needs this client's TLS certificates: "
                f"give {options} (or the Dask configuration {keys})"
            )
    elif scheme == "tcp" and security.require_encryption:
        configured = dask.config.get("distributed.comm.require-encryption", None)
        why = "distributed.comm.require-encryption" if configured else "TLS certificates given"
        raise PncagError(f"--scheduler {address}: encryption is required ({why}): expected a tls:// address")
    try:  # a CA, certificate or key that does not load: one line naming the files
        security.get_connection_args("client")
    except (OSError, ValueError) as exc:  # ssl.SSLError is an OSError
        files = ", ".join(f"{o} {getattr(security, f)}" for f, o, _ in TLS_FILES if getattr(security, f))
        raise PncagError(
            f"--scheduler {address}: cannot load the TLS files ({files}): {' '.join(str(exc).split())}"
        ) from None


def _tls_reason(exc: BaseException) -> str:
    """The :class:`ssl.SSLError` behind ``exc`` (itself or a cause) as one line, else ``exc``'s text."""
    seen: BaseException | None = exc
    while seen is not None:
        if isinstance(seen, ssl.SSLError):
            return " ".join(str(seen).split())
        seen = seen.__cause__ or seen.__context__
    text = re.sub(r"^in <[^>]*>: (SSLError: )?", "", " ".join(str(exc).split()))  # no "in <TLS (closed) ...>: "
    return text or type(exc).__name__


def connect(address: str, *, timeout_s: float = 10.0, security: Security | None = None) -> Client:
    """A client of the scheduler at ``address``; a one-line :class:`PncagError` if it cannot have one.

    ``security`` (a :class:`distributed.Security`, e.g. :func:`security_from`'s) holds the TLS files
    of a ``tls://`` address; ``None`` is the Dask configuration's (or its
    ``distributed.client.security-loader``'s). A ``tls://`` address without a CA file and a client
    certificate, or a ``tcp://`` one when encryption is required, is refused before any connection.
    A scheduler that does not answer within ``timeout_s``, one that closes the connection (a TLS
    scheduler given a ``tcp://`` address, or a client certificate not signed by its CA), or a TLS
    handshake that fails (a scheduler certificate not signed by the CA file, a scheduler without TLS)
    is a :class:`PncagError` too, within ``timeout_s``.
    """
    if isinstance(timeout_s, bool) or not isinstance(timeout_s, int | float) or not math.isfinite(timeout_s):
        raise PncagError(f"--connect-timeout {timeout_s!r}: expected a positive number of seconds")
    if timeout_s <= 0.0:
        raise PncagError(f"--connect-timeout {timeout_s!r}: expected a positive number of seconds")
    full = check_address(address)
    scheme = full.partition("://")[0]
    if security is None:
        security = _configured_security(full)
    if not isinstance(security, Security):
        raise TypeError(f"security: expected a distributed.Security or None, got {type(security).__name__}")
    _check_security(address, scheme, security)
    refused = "is this client's certificate (--tls-cert) signed by the scheduler's CA?"
    # held before it starts: a client whose start raised past its own clean-up is closed here, not by its
    # __del__ at exit (that waits twice the timeout for a loop already stopped, then prints a traceback)
    client = Client.__new__(Client)
    try:
        try:
            # not the default client of this process: nothing else picks it up, and closing it leaves no trace
            client.__init__(full, timeout=timeout_s, set_as_default=False, security=security)
        except BaseException:
            with contextlib.suppress(Exception):
                client.close(timeout=timeout_s)
            raise
        return client
    except FatalCommClosedError as exc:  # the TLS handshake failed
        reason = _tls_reason(exc)
        if "WRONG_VERSION_NUMBER" in reason:
            why = "the scheduler does not speak TLS (a tcp:// scheduler?)"
        elif "CERTIFICATE_VERIFY_FAILED" in reason:
            why = f"the scheduler's certificate is not signed by the CA of --tls-ca-file ({reason})"
        elif "ALERT" in reason:  # the scheduler's answer
            why = f"the scheduler refused this client's certificate ({reason}): {refused}"
        else:
            why = f"{reason} (check --tls-ca-file, --tls-cert, --tls-key)"
        raise PncagError(f"--scheduler {address}: the TLS handshake failed: {why}") from None
    except CommClosedError:  # the scheduler hung up on the handshake
        if scheme == "tls":
            why = refused
        else:
            why = "a scheduler that requires TLS needs a tls:// address and --tls-ca-file, --tls-cert, --tls-key"
        raise PncagError(f"--scheduler {address}: the scheduler closed the connection ({why})") from None
    except (OSError, TimeoutError):
        raise PncagError(
            f"--scheduler {address}: no Dask scheduler answered within {timeout_s:g} s "
            "(start one with 'dask scheduler', or give --connect-timeout)"
        ) from None
    except Exception as exc:  # noqa: BLE001 - whatever the handshake raised, as one line
        text = " ".join(str(exc).split())
        hint = " (a tcp:// scheduler?)" if scheme == "tls" and "SSL" in text else ""
        raise PncagError(f"--scheduler {address}: cannot connect: {type(exc).__name__}: {text}{hint}") from None


@contextlib.contextmanager
def quiet_logging(level: int = logging.WARNING) -> Iterator[None]:
    """distributed's loggers at ``level`` (default WARNING) or above for the duration, then as they were.

    ``distributed`` itself, and those of its loggers given a level of their own below ``level`` (by
    distributed's configuration, e.g. ``distributed.client``).
    """
    names = ["distributed"] + [n for n in logging.root.manager.loggerDict if n.startswith("distributed.")]
    loggers = [logging.getLogger(n) for n in names]
    before = [(lg, lg.level) for lg in loggers if lg.name == "distributed" or 0 < lg.level < level]
    for lg, was in before:
        lg.setLevel(max(level, was))
    try:
        yield
    finally:
        for lg, was in before:
            lg.setLevel(was)


class _CampaignPlugin(WorkerPlugin):
    """A worker's states of one campaign: one per task running at a time (one with ``--nthreads 1``)."""

    def __init__(self, flyer: ChunkFlyer):
        self.flyer = flyer
        self._free: list = []
        self._lock: threading.Lock | None = None

    def setup(self, worker) -> None:
        # nothing heavy here (this runs on the worker's event loop): the first chunk builds the state
        self._free, self._lock = [], threading.Lock()

    def teardown(self, worker) -> None:
        self._free = []

    def acquire(self):
        with self._lock:
            if self._free:
                return self._free.pop()
        return self.flyer.setup()

    def release(self, state) -> None:
        with self._lock:
            self._free.append(state)


def _plugin_name(identity: str) -> str:
    return f"pncag-campaign-{identity}"


def _fly_task(identity: str, start: int, stop: int):
    """The task: chunk ``(start, stop)`` flown on this worker with the campaign's reused state."""
    plugin = get_worker().plugins.get(_plugin_name(identity))
    if plugin is None:
        raise RuntimeError(f"this worker has no state for campaign {identity} (its plugin was removed)")
    state = plugin.acquire()
    try:
        return plugin.flyer.fly(state, start, stop)
    finally:
        plugin.release(state)


def fly_chunks(
    client: Client,
    flyer: ChunkFlyer,
    jobs: list[tuple[int, int]],
    on_result: Callable[[int, int, Any], None],
    *,
    identity: str,
    retries: int = RETRIES,
) -> None:
    """Fly every chunk of ``jobs`` on the cluster; ``on_result(start, stop, result)`` on the client as each arrives.

    ``identity`` names the campaign's state on the workers: a client run again on the same campaign
    replaces the state a killed one left. A chunk that fails for good (raised ``1 + retries`` times,
    or killed too many workers) stops the campaign with a :class:`PncagError`; the chunks not yet
    received are cancelled.
    """
    if not jobs:
        return
    name = _plugin_name(identity)
    try:
        client.register_plugin(_CampaignPlugin(flyer), name=name)
    except Exception as exc:  # noqa: BLE001 - a worker that cannot load the campaign, as one line
        raise PncagError(
            f"a Dask worker cannot take the campaign ({type(exc).__name__}: {exc}); "
            "is pncag_fdm installed on every worker (pip install '.[cluster]')?"
        ) from None
    run = uuid.uuid4().hex[:8]  # this run's task keys: never those of a killed client's tasks
    pending = {
        client.submit(_fly_task, identity, a, b, key=f"pncag-{a:09d}-{b:09d}-{run}", retries=retries): (a, b)
        for a, b in jobs
    }
    try:
        for future in as_completed(list(pending), loop=client.loop):
            a, b = pending.pop(future)
            try:
                result = future.result()
            except Exception as exc:  # noqa: BLE001 - the remote failure, as one line
                text = " ".join(str(exc).split())
                raise PncagError(
                    f"encounters {a}-{b - 1} failed on the cluster: {type(exc).__name__}: {text} "
                    "(the parts written are kept: the same command resumes)"
                ) from None
            on_result(a, b, result)
    finally:
        if pending:
            client.cancel(list(pending))
        with contextlib.suppress(Exception):  # a scheduler already gone has nothing to remove
            client.unregister_worker_plugin(name)
