"""Objects an experiment's runs share within one worker thread."""

from __future__ import annotations

import threading

_cache = threading.local()


def per_thread(factory, key=None):
    """``factory()`` built once per worker thread (and kept under ``key``, default the factory
    itself): a DMP fit or a kinematics plant costs more than a run's bookkeeping, and a
    plant's context must not be shared by threads."""
    built = getattr(_cache, "built", None)
    if built is None:
        built = _cache.built = {}
    key = factory if key is None else key
    if key not in built:
        built[key] = factory()
    return built[key]
