"""The fast 1 kHz path of the discrete ``Dmp`` block: the next steps computed at once.

Between changes of its goal, tempo or coupling a DMP is an exact, precomputable trajectory:
the phase follows its law and the transformation system is linear. So instead of one step
per update, the block computes ``lookahead`` steps at once with the exact rollout
(``TransformationFilter``: an IIR filter over all samples and DOFs) and then copies one row
a step. A ``Segment`` is that table and its cursor; it lives in the block's cache entry, so
every Context (every simulator, clone or Monte Carlo run) has its own and none evicts
another's. It is a memo of a pure function of the block's state and inputs: each step the
block checks that the state in the Context is the row the table expects (so any edit of the
state through the Context is followed at once), and the inputs it was built for are the
cache entry's prerequisites (so a changed tempo, goal or start rebuilds it).
"""

from __future__ import annotations

import numpy as np

from mpdrake.common.threads import small_linear_algebra

from .transformation import Discretization, TransformationFilter


class Segment:
    """The validated inputs of a ``Dmp`` block, and the table of steps built for them.

    ``nu`` (tempo), ``goal``, ``start`` (y0 of the (g − y0) factor), ``coupled`` (whether the
    coupling input is connected): the key. ``rows``: (L + 1, m) state rows, ``row_bytes``
    their bytes (the cheapest exact comparison), ``cursor``: the row the state should equal,
    ``phases`` the phase of each row (for a block driven by an external phase).
    """

    __slots__ = ("nu", "goal", "start", "coupled", "key", "rows", "row_bytes", "phase_bytes",
                 "cursor", "horizon", "limit", "_filter", "_step")

    def __init__(self, nu: float, goal: np.ndarray, start: np.ndarray, coupled: bool,
                 horizon: int, limit: int) -> None:
        self.nu, self.goal, self.start, self.coupled = nu, goal, start, coupled
        self.key = (nu, goal.tobytes(), start.tobytes(), coupled)
        self.rows = self.row_bytes = self.phase_bytes = None
        self.cursor = 0
        # Steps the next table holds. Inputs that have just changed may change again at the
        # next step (a tempo or goal driven by another system), so a new segment starts with
        # single exact steps and its tables grow 4x each time one is used up, to ``limit``.
        self.horizon, self.limit = min(horizon, limit), limit
        self._filter = self._step = None

    def grow(self) -> None:
        self.horizon = min(self.limit, max(16, 4 * self.horizon))

    def adopt_solvers(self, other: "Segment | None") -> None:
        """Keep the other segment's discretisation when the tempo is the same."""
        if other is not None and other.nu == self.nu:
            self._filter, self._step = other._filter, other._step

    def filter(self, system, h: float) -> TransformationFilter:
        if self._filter is None:
            with small_linear_algebra():
                self._filter = TransformationFilter(system, self.nu, h)
        return self._filter

    def step(self, system, h: float) -> Discretization:
        if self._step is None:
            self._step = self.filter(system, h).discretization
        return self._step

    def expects(self, state_bytes: bytes, phase_bytes: bytes | None = None) -> bool:
        """Whether the table has the row after the cursor and the state is the cursor's row."""
        k = self.cursor
        if self.rows is None or k + 1 >= len(self.rows) or self.row_bytes[k] != state_bytes:
            return False
        return phase_bytes is None or self.phase_bytes[k] == phase_bytes

    def store(self, rows: np.ndarray, phases: np.ndarray | None) -> None:
        self.rows = rows
        self.row_bytes = [row.tobytes() for row in rows]
        self.phase_bytes = None if phases is None else [p.tobytes() for p in phases]
        self.cursor = 0

    def advance(self) -> np.ndarray:
        """The next row (and move the cursor to it)."""
        self.cursor += 1
        return self.rows[self.cursor]


__all__ = ["Segment"]
