"""How a sweep's runs are executed: one run in a worker (its BLAS limit, its result as JSON
text or its traceback) and the three backends (inline, process pool, Dask)."""

from __future__ import annotations

import abc
import concurrent.futures
import functools
import json
import multiprocessing
import traceback
from collections.abc import Callable, Iterator
from contextlib import nullcontext
from typing import TYPE_CHECKING, Any, NamedTuple

from .data import _numpy_to_python

if TYPE_CHECKING:  # annotations only: the API module imports this one
    from . import Stage, Sweep

class _Outcome(NamedTuple):
    """What a worker sends back: the result's JSON text, or the traceback text."""

    ok: bool
    text: str


def _run_one(fn: Callable[[Any], Any], spec: Any, blas_threads: int | None) -> _Outcome:
    """One run, in whichever process runs it; never raises for an error of ``fn``."""
    try:
        with _blas_limit(blas_threads):
            result = fn(spec)
        return _Outcome(True, json.dumps(result, default=_numpy_to_python))
    except Exception:  # noqa: BLE001 - reported to the caller with the whole traceback
        return _Outcome(False, traceback.format_exc())



@functools.cache
def _blas_controller():
    # Built at the first run of each process, when the run's modules have loaded their BLAS
    # libraries; listing them takes milliseconds, limiting them then microseconds.
    import mpdrake.common.threads  # noqa: F401  (loads numpy's and scipy's BLAS)
    from threadpoolctl import ThreadpoolController
    return ThreadpoolController().select(user_api="blas")


def _blas_limit(threads: int | None):
    return nullcontext() if threads is None else _blas_controller().limit(limits=threads)


def _init_worker(blas_threads: int | None) -> None:
    """Process-pool initializer: limit BLAS for the worker's whole life, imports included."""
    if blas_threads is not None:
        _blas_controller().limit(limits=blas_threads)  # kept: the worker is ours


# ------------------------------------------------------------------------------ backends

class _Backend(abc.ABC):
    @abc.abstractmethod
    def run(self, fn, specs: list, blas_threads) -> Iterator[tuple[int, _Outcome]]:
        """(index into ``specs``, outcome) for every spec, in the order they complete."""

    def close(self) -> None:
        pass


class _Inline(_Backend):
    def run(self, fn, specs, blas_threads):
        for i, spec in enumerate(specs):
            yield i, _run_one(fn, spec, blas_threads)


class _ProcessPool(_Backend):
    def __init__(self, workers: int, blas_threads: int | None) -> None:
        self.pool = concurrent.futures.ProcessPoolExecutor(
            max_workers=workers, mp_context=multiprocessing.get_context("spawn"),
            initializer=_init_worker, initargs=(blas_threads,))

    def run(self, fn, specs, blas_threads):
        futures = {self.pool.submit(_run_one, fn, spec, blas_threads): i
                   for i, spec in enumerate(specs)}
        try:
            for future in concurrent.futures.as_completed(futures):
                yield futures[future], _outcome_of(future.result)
        finally:  # interrupted (Ctrl-C, an error in the caller): drop what has not started
            for future in futures:
                future.cancel()

    def close(self) -> None:
        self.pool.shutdown(wait=True, cancel_futures=True)


class _Dask(_Backend):
    def __init__(self, workers: int | None, scheduler: str | None) -> None:
        try:
            from distributed import Client, LocalCluster
        except ImportError as err:
            raise ImportError('the "dask" backend needs Dask\'s distributed scheduler: '
                              'pip install "mpdrake[cluster]"') from err
        self.cluster = None
        if scheduler is None:
            # One single-threaded process per worker: the runs hold the GIL, and threads of
            # one process would share (and race on) the BLAS limit.
            self.cluster = LocalCluster(n_workers=workers, threads_per_worker=1,
                                        processes=True, dashboard_address=":0")
            self.client = Client(self.cluster)
        else:
            self.client = Client(scheduler)

    def run(self, fn, specs, blas_threads):
        from distributed import as_completed

        # pure=False: equal specs are still separate runs (and no stale cached results).
        futures = {self.client.submit(_run_one, fn, spec, blas_threads, pure=False): i
                   for i, spec in enumerate(specs)}
        try:
            for future in as_completed(futures):
                yield futures[future], _outcome_of(future.result)
        finally:
            pending = [f for f in futures if not f.done()]
            if pending:
                self.client.cancel(pending)

    def close(self) -> None:
        self.client.close()
        if self.cluster is not None:
            self.cluster.close()


def _open_backend(sweep: Sweep) -> _Backend:
    if sweep.backend == "inline":
        return _Inline()
    if sweep.backend == "process":
        return _ProcessPool(sweep.worker_count, sweep.blas_threads)
    return _Dask(sweep.worker_count, sweep.scheduler)


def _outcome_of(result: Callable[[], _Outcome]) -> _Outcome:
    """A future's outcome; a failure of the machinery itself (a worker killed, a spec that
    does not pickle) becomes the failure of that spec."""
    try:
        return result()
    except Exception as err:  # noqa: BLE001
        return _Outcome(False, "".join(traceback.format_exception(err)))


def _check_importable(stage: Stage, backend: str) -> None:
    """Workers import ``fn`` by name: a lambda or a nested function fails there with an
    obscure pickling error, so refuse it here (inline runs need no import)."""
    qualname = getattr(stage.fn, "__qualname__", "")
    if backend != "inline" and ("<" in qualname or not getattr(stage.fn, "__module__", None)):
        raise ValueError(f"stage {stage.name!r}: fn {qualname or stage.fn!r} is not a "
                         "top-level function of a module; workers import it by name")
