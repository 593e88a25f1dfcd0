"""One BLAS thread for small linear algebra.

A DMP rollout or fit multiplies matrices of a few thousand by a few dozen entries. OpenBLAS
splits such products over all cores and its threads then spin-wait; as soon as two processes
do this at once (sweep workers, a user's parallel jobs) they fight over the cores and the
same 1.5 ms rollout takes 8 ms in each. With one BLAS thread the work is as fast alone and
does not slow down in parallel, so mpdrake runs its small linear algebra under this limit.
"""

from __future__ import annotations

import contextlib
import threading

import numpy  # noqa: F401  (loads numpy's BLAS library)
import scipy.linalg  # noqa: F401  (loads scipy's)
from threadpoolctl import ThreadpoolController

# Listing the loaded BLAS libraries takes a few milliseconds, so it is done once, here, after
# numpy and scipy have loaded theirs; limiting them then costs about 10 µs.
_CONTROLLER = ThreadpoolController().select(user_api="blas")
_depth = threading.local()


@contextlib.contextmanager
def small_linear_algebra():
    """Run the body with one BLAS thread (nested uses cost nothing)."""
    depth = getattr(_depth, "value", 0)
    if depth:
        _depth.value = depth + 1
        try:
            yield
        finally:
            _depth.value = depth
        return
    _depth.value = 1
    try:
        with _CONTROLLER.limit(limits=1):
            yield
    finally:
        _depth.value = 0
