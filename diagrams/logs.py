"""What a run's ``VectorLogSink``s recorded, as plain arrays."""

from __future__ import annotations

import numpy as np


def collect_logs(logs: dict, context) -> dict[str, np.ndarray]:
    """``t`` (the samples' times, shared by the logs: they must log at one period) and, per
    name, that log's data as (T, n) — copies, as a log's ``data()`` is a view that the next
    run overwrites."""
    out = {}
    for name, sink in logs.items():
        log = sink.FindLog(context)
        t = log.sample_times()
        if "t" in out and t.shape != out["t"].shape:
            raise ValueError(f"log {name!r} has {t.size} samples, the others "
                             f"{out['t'].size}: log them at one period")
        out["t"] = t.copy()
        out[name] = log.data().T.copy()
    return out
