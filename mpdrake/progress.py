"""A dependency-free progress bar for simulations that take seconds."""

from __future__ import annotations

import sys
import time


def advance(simulator, t_end: float, label: str = "simulating", chunks: int = 40,
            stream=None, enabled: bool = True) -> float:
    """``simulator.AdvanceTo(t_end)`` in ``chunks`` pieces with a bar on ``stream`` (stderr).

    Redraws in place on a terminal and prints one closing line elsewhere (CI logs). Returns
    the wall time in seconds.
    """
    stream = sys.stderr if stream is None else stream
    interactive = enabled and getattr(stream, "isatty", lambda: False)()
    t0_sim = simulator.get_context().get_time()
    start = time.perf_counter()
    for k in range(1, chunks + 1):
        simulator.AdvanceTo(t0_sim + (t_end - t0_sim) * k / chunks)
        if interactive:
            bar = "#" * (30 * k // chunks)
            stream.write(f"\r{label:<28s} [{bar:<30s}] {100 * k // chunks:3d}%")
            stream.flush()
    wall = time.perf_counter() - start
    if enabled:
        stream.write(("\r" if interactive else "") +
                     f"{label:<28s} done: {t_end - t0_sim:.2f} s simulated in {wall:.2f} s\n")
    return wall


class Progress:
    """A counted progress bar: ``step(note)`` after each of ``total`` items.

    Redraws in place on a terminal; elsewhere (CI logs) prints a line at every tenth.
    """

    def __init__(self, total: int, label: str, stream=None, enabled: bool = True) -> None:
        self.total, self.label, self.done = max(int(total), 1), label, 0
        self.stream = sys.stderr if stream is None else stream
        self.enabled = enabled
        self.interactive = enabled and getattr(self.stream, "isatty", lambda: False)()
        self.start = time.perf_counter()

    def step(self, note: str = "") -> None:
        self.done += 1
        if not self.enabled:
            return
        bar = "#" * (30 * self.done // self.total)
        line = f"{self.label} [{bar:<30s}] {self.done:4d}/{self.total} {note:<34s}"
        if self.interactive:
            end = "\n" if self.done == self.total else ""
            self.stream.write("\r" + line + end)
        elif self.done == self.total or self.done % max(self.total // 10, 1) == 0:
            self.stream.write(f"{line} {time.perf_counter() - self.start:6.1f} s\n")
        self.stream.flush()
