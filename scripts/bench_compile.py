"""The cold compile of the compiled point-mass path: numba's compile time per function, with its cache empty.

Flies one encounter of each case compiled (the unequipped ownship, PNCAG and MVP on perfect information, radar,
ADS-B and both sensors, the 2D and the 3D law's settings of ``bench_campaign.py``), with ``NUMBA_CACHE_DIR`` set
to a new empty folder so that nothing is loaded from a cache, and prints the wall time of it all and, for the
functions that took longest, the time numba spent compiling each (exclusive of the compiled functions it
called, which are listed on their own) and how many type signatures it compiled. numba optimises a compiled
function's callees again inside it (it links their code into the caller's and optimises the whole), so a
signature compiled twice, or a thin layer over a large function, costs the large function's optimisation
again: the count column shows the first, the listed layers the second.

    python scripts/bench_compile.py [--top N] [--cases truth,radar,adsb,radar+adsb]

Prints ``cold compile s [truth, radar, ...]: X`` (the sensors flown) and then a line per function: seconds, ``xK``
signatures, name.
"""

from __future__ import annotations

import argparse
import collections
import os
import sys
import tempfile
import time
from collections.abc import Callable


def compile_times(action: Callable[[], None]) -> tuple[float, dict[str, float], dict[str, int]]:
    """``action()`` run with numba's compile events recorded: its wall time, and per compiled function
    (``module.qualname``) the seconds spent compiling it, exclusive of the compiled callees, and the number of
    signatures compiled."""
    from numba.core import event

    stack: list[list] = []
    exclusive: collections.Counter = collections.Counter()
    count: collections.Counter = collections.Counter()

    class Listener(event.Listener):
        def on_start(self, ev):
            f = ev.data["dispatcher"].py_func
            stack.append([f"{f.__module__}.{f.__qualname__}", time.perf_counter(), 0.0])

        def on_end(self, ev):
            name, t0, inner = stack.pop()
            took = time.perf_counter() - t0
            exclusive[name] += took - inner
            count[name] += 1
            if stack:
                stack[-1][2] += took

    listener = Listener()
    event.register("numba:compile", listener)
    try:
        t0 = time.perf_counter()
        action()
        wall = time.perf_counter() - t0
    finally:
        event.unregister("numba:compile", listener)
    return wall, dict(exclusive), dict(count)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--top", type=int, default=20, help="functions listed, the longest first")
    ap.add_argument("--cases", default="truth,radar,adsb,radar+adsb", help="the sensors flown, comma-separated")
    args = ap.parse_args(argv)
    sensors = [s for s in args.cases.split(",") if s]
    bad = [s for s in sensors if s not in ("truth", "radar", "adsb", "radar+adsb")]
    if bad:
        print(f"bench_compile.py: --cases: expected truth, radar, adsb or radar+adsb, not {bad[0]!r}", file=sys.stderr)
        return 2
    if "numba" in sys.modules:
        print("bench_compile.py: numba was imported before the cache could be moved", file=sys.stderr)
        return 2
    with tempfile.TemporaryDirectory() as cache:
        os.environ["NUMBA_CACHE_DIR"] = cache
        import bench_campaign as bench  # beside this script, on its path

        from pncag_fdm.studies import compiled

        flat = bench.encounters(1, 0, {})[0]
        three = bench.encounters(1, 0, bench.CASES["3d-truth"][0])[0]

        def fly_all() -> None:
            for sensor in sensors:
                for law in ("none", "pncag", "mvp"):
                    compiled.fly(flat, law, sensor=sensor)
                compiled.fly(three, "pncag", sensor=sensor)

        wall, exclusive, count = compile_times(fly_all)
    print(f"cold compile s [{', '.join(sensors)}]: {wall:.1f} (numba's compile events {sum(exclusive.values()):.1f})")
    for name, s in sorted(exclusive.items(), key=lambda kv: -kv[1])[: args.top]:
        print(f"{s:8.2f} s  x{count[name]}  {name}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
