"""Where a campaign's chunks fly on this machine: in this process, or in worker processes.

Both executors have the interface of the Dask one (:func:`pncag_fdm.studies.cluster.fly_chunks`): a *flyer*
(``setup() -> state`` built once per worker, ``fly(state, start, stop) -> result``) flies chunks of
encounters ``(start, stop)``, and ``on_result(start, stop, result)`` is called in this process as each
chunk arrives, so that one process writes every part.

:func:`fly_pool` starts ``workers`` processes (``spawn``), each with a pipe of its own: a worker that
dies (killed, out of memory, a crash in a compiled library) breaks only its pipe. Its chunk is handed
to a new worker; a chunk whose worker died :data:`MAX_DEATHS` times stops the campaign with one line.
A worker whose parent has died exits within a second.
"""

from __future__ import annotations

import collections
import os
import threading
import time
from collections.abc import Callable
from typing import Any

from ..core.errors import PncagError

__all__ = ["MAX_DEATHS", "chunks", "fly_here", "fly_pool", "warm_jsbsim"]

#: how many workers a chunk may take down with it before the campaign stops (Dask's allowed-failures: 3)
MAX_DEATHS = 3


def chunks(n: int, size: int) -> list[tuple[int, int]]:
    """``(start, stop)`` ranges of at most ``size`` items covering ``0`` to ``n - 1``."""
    return [(a, min(a + size, n)) for a in range(0, n, size)]


def warm_jsbsim(scenario, airframe: str | None = None):
    """A worker's JSBSim aircraft for ``scenario``'s frame and rate, warmed by 0.1 s of it flown unequipped.

    A fresh JSBSim FDM flies its first flight a few micrometres apart from the same flight on a reused one,
    and a reused one keeps a trace of its earlier flights in the last bits (positions within 1e-8 m): one
    short flight, thrown away, makes every counted flight one on a used FDM, so that results do not depend
    on which worker flew them beyond those bits. ``airframe`` overrides the scenario's.
    """
    import dataclasses

    from ..core.geodesy import LocalFrame
    from ..fdm.aircraft import JSBSimAircraft
    from ..fdm.profile import load_profile
    from ..sim.loop import run

    aircraft = JSBSimAircraft(
        load_profile(airframe or scenario.ownship.airframe),
        frame=LocalFrame(scenario.origin_lat_deg, scenario.origin_lon_deg),
        dt_s=1.0 / scenario.jsbsim_rate_hz,
    )
    try:
        run(dataclasses.replace(scenario, duration_s=0.1), model="jsbsim", avoidance="none", sensor="truth",
            aircraft=aircraft)  # fmt: skip
    except Exception:  # noqa: BLE001 - a start that cannot be flown: its flights will say why; the FDM is warm
        pass
    return aircraft


def fly_here(flyer, jobs: list[tuple[int, int]], on_result: Callable[[int, int, Any], None]) -> None:
    """Every chunk of ``jobs`` flown in this process, in order."""
    if not jobs:
        return
    state = flyer.setup()
    for a, b in jobs:
        on_result(a, b, flyer.fly(state, a, b))


def _watch_parent(parent: int) -> None:
    while True:
        time.sleep(0.5)
        if os.getppid() != parent:
            os._exit(0)


def _worker(flyer, conn, parent: int) -> None:
    """One worker process: set up, then fly the chunks sent on ``conn`` until ``None``."""
    threading.Thread(target=_watch_parent, args=(parent,), daemon=True).start()
    try:
        state = flyer.setup()
    except Exception as exc:  # noqa: BLE001 - reported to the parent, which stops the campaign
        conn.send(("error", f"{type(exc).__name__}: {exc}"))
        return
    while True:
        try:
            job = conn.recv()
        except (EOFError, OSError):
            return
        if job is None:
            return
        a, b = job
        try:
            result = flyer.fly(state, a, b)
        except Exception as exc:  # noqa: BLE001 - reported to the parent, which stops the campaign
            conn.send(("error", f"encounters {a}-{b - 1}: {type(exc).__name__}: {exc}"))
            return
        conn.send(("done", a, b, result))


class _Worker:
    def __init__(self, ctx, flyer):
        self.conn, child = ctx.Pipe()
        self.proc = ctx.Process(target=_worker, args=(flyer, child, os.getpid()), daemon=True)
        self.proc.start()
        child.close()
        self.job: tuple[int, int] | None = None


def fly_pool(
    flyer,
    jobs: list[tuple[int, int]],
    on_result: Callable[[int, int, Any], None],
    *,
    workers: int,
    max_deaths: int = MAX_DEATHS,
) -> None:
    """Every chunk of ``jobs`` flown by ``workers`` processes; ``on_result`` here as each arrives (see the module).

    A worker that reports an error (its setup or a chunk raised) stops the campaign with a
    :class:`PncagError`; so does a chunk whose worker died ``max_deaths`` times. Either way the
    workers are stopped and what ``on_result`` was given is kept.
    """
    import multiprocessing as mp
    from multiprocessing.connection import wait

    pending = collections.deque(jobs)
    if not pending:
        return
    ctx = mp.get_context("spawn")
    deaths: collections.Counter = collections.Counter()
    finished: set[tuple[int, int]] = set()
    active: list[_Worker] = []

    def give(w: _Worker) -> None:
        w.job = pending.popleft() if pending else None
        try:
            w.conn.send(w.job)
        except OSError:  # it died meanwhile: found below
            pass

    try:
        for _ in range(min(workers, len(pending))):
            w = _Worker(ctx, flyer)
            active.append(w)
            give(w)
        while active:
            wait([w.conn for w in active] + [w.proc.sentinel for w in active], timeout=1.0)
            for w in list(active):
                msg = None
                try:
                    if w.conn.poll():
                        msg = w.conn.recv()
                except (EOFError, OSError):
                    msg = None
                if msg is not None:
                    if msg[0] == "error":
                        raise PncagError(f"a campaign worker failed: {msg[1]}")
                    _, a, b, result = msg
                    w.job = None
                    if (a, b) not in finished:
                        finished.add((a, b))
                        on_result(a, b, result)
                    give(w)
                    continue
                if w.proc.is_alive():
                    continue
                w.proc.join()
                active.remove(w)
                w.conn.close()
                job = w.job
                if job is None or job in finished:
                    continue
                deaths[job] += 1
                if deaths[job] >= max_deaths:
                    raise PncagError(
                        f"encounters {job[0]}-{job[1] - 1}: the worker flying them died {deaths[job]} times "
                        f"(last exit code {w.proc.exitcode}); the campaign stopped (the parts written are kept: "
                        "the same command resumes)"
                    )
                pending.appendleft(job)
                nw = _Worker(ctx, flyer)
                active.append(nw)
                give(nw)
    finally:
        for w in active:
            if w.proc.is_alive():
                w.proc.terminate()
        for w in active:
            w.proc.join()
            w.conn.close()
