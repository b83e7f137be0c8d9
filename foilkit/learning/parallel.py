"""Independent learning jobs side by side, through joblib: processes on this machine by
default, a Dask or Ray cluster when asked.

    >>> from foilkit import FOIL, fit_each
    >>> from foilkit.learning.task import read_tasks
    >>> models = fit_each(FOIL(), read_tasks("family.d"), jobs=2)  # doctest: +SKIP

Each job gets its own copy of the unfitted estimator, and the jobs share nothing, so
the models are those a loop of `fit` calls gives, in the order of the tasks, whatever
the backend. `jobs=1` with the default backend is that loop, without joblib.
"""

from __future__ import annotations

import copy
import importlib.util
from collections.abc import Callable, Iterable, Sequence
from typing import Any

from ..errors import FoilkitError

BACKENDS = ("loky", "dask", "ray")
# The extra that installs each backend's packages.
_EXTRA = {"loky": "parallel", "dask": "dask", "ray": "ray"}


class ParallelError(FoilkitError):
    """A parallel backend that is unknown or not installed."""


def run_each(fn: Callable[[Any], Any], items: Iterable[Any], jobs: int = 1,
             backend: str = "loky") -> list[Any]:
    """`[fn(item) for item in items]`, `jobs` at a time on `backend`.

    With "dask", a running `distributed.Client` is used if there is one; otherwise a local
    cluster of `jobs` single-threaded worker processes lives for this call. With "ray", a
    running Ray is used, or a local one is started.
    """
    items = list(items)
    if backend not in BACKENDS:
        raise ParallelError(f"unknown backend {backend!r}: choose one of {', '.join(BACKENDS)}")
    if not isinstance(jobs, int) or isinstance(jobs, bool) or jobs < 1:
        raise ParallelError(f"jobs must be a positive integer, not {jobs!r}")
    if backend == "loky" and (jobs == 1 or len(items) <= 1):
        return [fn(item) for item in items]
    _require(backend)
    import joblib

    if backend == "dask":
        return _on_dask(fn, items, jobs)
    if backend == "ray":
        from ray.util.joblib import register_ray

        register_ray()
    with joblib.parallel_config(backend=backend, n_jobs=jobs):
        return joblib.Parallel()(joblib.delayed(fn)(item) for item in items)


def fit_each(estimator: Any, tasks: Sequence[Any], jobs: int = 1,
             backend: str = "loky") -> list[Any]:
    """One copy of the unfitted `estimator` fitted on each task, in the order of `tasks`."""
    return run_each(_Fit(estimator), tasks, jobs, backend)


class _Fit:
    """A picklable `fit` of a fresh copy (a closure would not travel to a worker)."""

    def __init__(self, estimator: Any) -> None:
        self.estimator = estimator

    def __call__(self, task: Any) -> Any:
        return copy.deepcopy(self.estimator).fit(task)


def _on_dask(fn: Callable[[Any], Any], items: list[Any], jobs: int) -> list[Any]:
    import joblib
    from distributed import Client, LocalCluster

    try:
        Client.current()
        own = None
    except ValueError:
        # No client yet: a cluster for this call only, one thread per worker because
        # FOIL's work holds the GIL.
        own = LocalCluster(n_workers=jobs, threads_per_worker=1, processes=True,
                           dashboard_address=None)
    try:
        client = Client(own) if own is not None else None
        try:
            with joblib.parallel_config(backend="dask", n_jobs=jobs):
                return joblib.Parallel()(joblib.delayed(fn)(item) for item in items)
        finally:
            if client is not None:
                client.close()
    finally:
        if own is not None:
            own.close()


def _require(backend: str) -> None:
    needed = {"loky": ("joblib",), "dask": ("joblib", "distributed"),
              "ray": ("joblib", "ray")}[backend]
    missing = [name for name in needed if importlib.util.find_spec(name) is None]
    if missing:
        raise ParallelError(
            f"the {backend} backend needs {', '.join(missing)}: "
            f"pip install 'foilkit[{_EXTRA[backend]}]'"
        )
