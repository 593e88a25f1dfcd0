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
