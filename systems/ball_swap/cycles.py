"""Cycle selection (the Dexterous Manipulation thesis, Sec. 4.2): the recorded joint angles are
cut into cycles of the hand's period (4 s); each is replayed in a loop with a 1 s linear
reset from its end back to its start ("the hand is paused for this duration and arm movement
is linearly interpolated between end to start"); cycles that fail any replay are dropped and
the one "with the flattest joint space acceleration" is kept. Flatness is ours to define:
the mean squared joint acceleration, sum_j mean_t q̈_j², from finite differences.
"""

from __future__ import annotations

import numpy as np

PERIOD = 4.0   # s, the finger sines' period 1/ω
RESET = 1.0    # s


def cut_cycles(t, Q, period: float = PERIOD, start: float = 0.0) -> list[tuple[np.ndarray,
                                                                                np.ndarray]]:
    """The whole cycles [start + k period, start + (k + 1) period] of (t, Q) (Q: T × d), each
    as (t − its start, Q), both ends included."""
    t, Q = np.asarray(t, float), np.asarray(Q, float)
    if t.ndim != 1 or Q.ndim != 2 or Q.shape[0] != t.size:
        raise ValueError(f"t must be (T,) and Q (T, d), got {t.shape} and {Q.shape}")
    if not (np.all(np.isfinite(t)) and np.all(np.isfinite(Q))) or np.any(np.diff(t) <= 0):
        raise ValueError("t must be finite and increasing, Q finite")
    if not period > 0:
        raise ValueError(f"period must be > 0, got {period}")
    cycles, k = [], 0
    while start + (k + 1) * period <= t[-1] + 1e-9:
        a = start + k * period
        mask = (t >= a - 1e-9) & (t <= a + period + 1e-9)
        cycles.append((t[mask] - a, Q[mask]))
        k += 1
    return cycles


def acceleration_cost(t, Q) -> float:
    """sum_j mean_t q̈_j² (finite differences, ``numpy.gradient`` twice)."""
    t, Q = np.asarray(t, float), np.asarray(Q, float)
    if Q.shape[0] < 3:
        raise ValueError("a cycle needs at least 3 samples")
    acc = np.gradient(np.gradient(Q, t, axis=0), t, axis=0)
    return float(np.sum(np.mean(acc ** 2, axis=0)))


def flattest(cycles, successes) -> int | None:
    """Index of the flattest cycle among those whose every replay succeeded (None if none)."""
    successes = list(successes)
    if len(successes) != len(cycles):
        raise ValueError("one success list per cycle")
    good = [k for k, s in enumerate(successes) if len(s) and all(s)]
    if not good:
        return None
    return min(good, key=lambda k: acceleration_cost(*cycles[k]))


def looped(t_cycle, Q_cycle, repeats: int, reset: float = RESET, dt: float = 4e-3
           ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The replay of one cycle ``repeats`` times: each followed by ``reset`` s of linear
    motion from its end back to its start (the last one too, so the run ends at the start).
    Returns (t, Q, paused): samples every ``dt``, paused True during the resets."""
    t_cycle, Q_cycle = np.asarray(t_cycle, float), np.asarray(Q_cycle, float)
    if repeats < 1:
        raise ValueError("repeats must be >= 1")
    period = t_cycle[-1] - t_cycle[0]
    one = np.arange(0.0, period + reset, dt)
    inside = one < period - 1e-12
    Q_one = np.empty((one.size, Q_cycle.shape[1]))
    for j in range(Q_cycle.shape[1]):
        Q_one[inside, j] = np.interp(one[inside], t_cycle - t_cycle[0], Q_cycle[:, j])
    s = np.clip((one[~inside] - period) / reset, 0.0, 1.0)[:, None]
    Q_one[~inside] = (1 - s) * Q_cycle[-1] + s * Q_cycle[0]
    t = np.concatenate([one + k * (period + reset) for k in range(repeats)])
    Q = np.tile(Q_one, (repeats, 1))
    paused = np.tile(~inside, repeats)
    return np.append(t, t[-1] + dt), np.vstack([Q, Q_cycle[:1]]), np.append(paused, True)
