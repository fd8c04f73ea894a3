"""Faults injected into campaigns on purpose: hooks called before each flight (``run_campaign(hook=...)``).

A hook is pickled to the worker processes (spawned: they import this module by name, from the test
folder on ``sys.path``), so each is a small class whose choice depends only on the encounter and the
law, never on which worker flies it.
"""

import os
import random
import signal
from pathlib import Path


class InjectedFault(RuntimeError):
    """The error a faulty flight raises."""


class RaiseShare:
    """Raise in a share of the flights, chosen at random from ``(seed, encounter, law)`` alone."""

    def __init__(self, share: float, seed: int = 0):
        self.share, self.seed = share, seed

    def chosen(self, encounter: int, law: str) -> bool:
        return random.Random(f"{self.seed}-{encounter}-{law}").random() < self.share

    def __call__(self, encounter: int, law: str) -> None:
        if self.chosen(encounter, law):
            raise InjectedFault(f"injected fault in encounter {encounter} ({law})")


class KillOnce:
    """Kill the worker process (SIGKILL) the first time it flies ``encounter``; a marker file remembers."""

    def __init__(self, encounter: int, marker: Path):
        self.encounter, self.marker = encounter, str(marker)

    def __call__(self, encounter: int, law: str) -> None:
        if encounter == self.encounter and not os.path.exists(self.marker):
            Path(self.marker).write_text("killed\n")
            os.kill(os.getpid(), signal.SIGKILL)


class KillAlways:
    """Kill the worker process every time it flies ``encounter``."""

    def __init__(self, encounter: int):
        self.encounter = encounter

    def __call__(self, encounter: int, law: str) -> None:
        if encounter == self.encounter:
            os.kill(os.getpid(), signal.SIGKILL)
