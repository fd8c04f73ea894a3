"""A small progress bar for long runs, written to standard error.

On a terminal it redraws one line; otherwise (a log, CI) it prints one line per item.
"""

from __future__ import annotations

import sys
import time


class Progress:
    """Count ``total`` items of work, showing a bar, the item's label and the time left."""

    def __init__(self, total: int, *, stream=None, width: int = 30, enabled: bool = True, unit: str = ""):
        self.total = max(int(total), 1)
        self.stream = stream if stream is not None else sys.stderr
        self.width = width
        self.enabled = enabled
        self.unit = unit
        self.done = 0
        self._t0 = time.perf_counter()
        self._tty = bool(self.stream.isatty())

    def advance(self, count: int | str = 1, label: str = "") -> None:
        """``count`` more items finished (a label alone counts one)."""
        if isinstance(count, str):
            count, label = 1, count
        self.done += count
        if not self.enabled:
            return
        elapsed = time.perf_counter() - self._t0
        left = elapsed / self.done * (self.total - self.done)
        filled = round(self.width * self.done / self.total)
        bar = "#" * filled + "." * (self.width - filled)
        rate = f", {self.done / elapsed:.3g} {self.unit}/s" if self.unit and elapsed > 0.0 else ""
        line = f"[{bar}] {self.done}/{self.total} {elapsed:5.0f} s{rate}, ~{left:4.0f} s left  {label}"
        if self._tty:
            self.stream.write("\r" + line[:120].ljust(120))
            if self.done == self.total:
                self.stream.write("\n")
        else:
            self.stream.write(line + "\n")
        self.stream.flush()
