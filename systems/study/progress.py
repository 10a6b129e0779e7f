"""A one-line progress bar on stderr for long batches of simulations."""
from __future__ import annotations

import logging
import math
import sys
import time


def quiet() -> bool:
    """Whether a command was asked for -q (its "esec" logger set above INFO); outside the
    commands (a script using ChainSource) progress is shown."""
    return logging.getLogger("esec").level > logging.INFO


class Progress:
    """A one-line progress bar on stderr: label, done/total, elapsed, ETA."""

    def __init__(self, label: str, total: int, stream=None):
        self.label, self.total, self.done = label, total, 0
        self.stream = stream or sys.stderr
        # redrawn on every step on a terminal; in a log file every 10 s at most
        self.period = 0.0 if getattr(self.stream, "isatty", lambda: False)() else 10.0
        self.start = self.shown = time.perf_counter()
        self.closed = False
        self.show()

    def show(self, end: str = "") -> None:
        if quiet():
            return
        now = time.perf_counter()
        if not end and self.done and now - self.shown < self.period:
            return
        self.shown = now
        elapsed = now - self.start
        eta = elapsed / self.done * (self.total - self.done) if self.done else float("nan")
        width = 24
        filled = int(width * self.done / self.total) if self.total else width
        bar = "#" * filled + "." * (width - filled)
        eta_text = "--" if math.isnan(eta) else f"{eta:.0f}s"
        self.stream.write(f"\r{self.label} [{bar}] {self.done}/{self.total}  "
                          f"elapsed {elapsed:.0f}s  ETA {eta_text}   {end}")
        self.stream.flush()

    def step(self) -> None:
        self.done += 1
        self.show()

    def close(self) -> None:
        if not self.closed:
            self.closed = True
            self.show("\n")
