"""Running the reproduction's tasks: in this process, in a pool of spawned workers, or on
one of `foilkit.learning.parallel`'s joblib backends (loky, a Dask or a Ray cluster).

`run_tasks` runs `(kind, args)` tasks through `funcs[kind]` and returns
their results by task. With more than one job on the default backend,
"processes", the workers are spawned processes, each set up once by
`initializer`; a Ctrl-C (or any failure that escapes) ends them at once
rather than after their running tasks. On the joblib backends each task
carries the context, and a worker process sets itself up from the first
task that brings one it has not seen.
"""

from __future__ import annotations

import os
import signal
import threading
import uuid
from collections.abc import Callable, Iterator
from concurrent.futures import ProcessPoolExecutor, as_completed
from contextlib import contextmanager
from multiprocessing import get_context
from typing import Any

Task = tuple[str, tuple]

BACKENDS = ("processes", "loky", "dask", "ray")
"""Where the tasks run: the spawned pool of this module (the default), or the joblib
backend of `foilkit.learning.parallel` of that name."""


def run_tasks(tasks: list[Task], funcs: dict[str, Callable[..., dict[str, Any]]], jobs: int,
              progress: bool, initializer: Callable[[Any, int | None], None], context: Any,
              failed: Callable[[str, tuple, Exception], dict[str, Any]],
              backend: str = "processes") -> dict[Task, dict[str, Any]]:
    """Each task's result; a task that raises gets `failed(kind, args, err)` (which may
    raise). In this process `initializer(context, None)` sets up; each worker runs
    `initializer(context, 1)` (one BLAS thread). One job on this machine ("processes" or
    "loky") runs in this process."""
    from tqdm import tqdm

    bar = tqdm(total=len(tasks), desc="reproduce", unit="task", disable=None if progress else True)
    try:
        if jobs == 1 and backend in ("processes", "loky"):
            return _here(tasks, funcs, initializer, context, failed, bar)
        if backend == "processes":
            return _on_pool(tasks, funcs, jobs, initializer, context, failed, bar)
        job = _Job(funcs, initializer, context, failed)
        from foilkit.learning.parallel import run_each

        done = dict(zip(tasks, run_each(job, tasks, jobs, backend), strict=True))
        # joblib hands the results back together: the bar moves once.
        bar.update(len(tasks))
        return done
    finally:
        bar.close()


def _here(tasks: list[Task], funcs: dict, initializer: Callable, context: Any,
          failed: Callable, bar: Any) -> dict[Task, Any]:
    initializer(context, None)
    done = {}
    for kind, args in tasks:
        done[kind, args] = _run(funcs, failed, kind, args)
        bar.update()
    return done


def _run(funcs: dict, failed: Callable, kind: str, args: tuple) -> dict[str, Any]:
    """The task's result, or what `failed` makes of its error (in the process it ran in)."""
    try:
        return funcs[kind](*args)
    except Exception as err:
        return failed(kind, args, err)


def _on_pool(tasks: list[Task], funcs: dict, jobs: int, initializer: Callable, context: Any,
             failed: Callable, bar: Any) -> dict[Task, Any]:
    pool = ProcessPoolExecutor(
        max_workers=min(jobs, len(tasks)), mp_context=get_context("spawn"),
        initializer=initializer, initargs=(context, 1),
    )
    done = {}
    try:
        futures = _submit_all(pool, tasks, funcs)
        for future in as_completed(futures):
            kind, args = futures[future]
            try:
                done[kind, args] = future.result()
            except Exception as err:
                done[kind, args] = failed(kind, args, err)
            bar.update()
    except BaseException:
        _stop(pool)
        raise
    pool.shutdown()
    return done


@contextmanager
def session(backend: str, jobs: int) -> Iterator[None]:
    """The cluster a run's rounds of tasks share: on "dask" with no running client, a local
    cluster of `jobs` single-threaded workers, made current for the run (each
    `run_each` call would otherwise start and end one of its own, seconds each time)."""
    if backend != "dask":
        yield
        return
    try:
        from distributed import Client, LocalCluster
    except ImportError:  # run_each names the extra to install
        yield
        return
    try:
        Client.current()
    except ValueError:
        with LocalCluster(n_workers=jobs, threads_per_worker=1, processes=True,
                          dashboard_address=None) as cluster, Client(cluster):
            yield
        return
    yield


# The context a worker process last set itself up with (its `_Job.token`): later tasks
# that bring the same one use the installed copy, with whatever it has cached since.
_installed: str | None = None


class _Job:
    """One task in a joblib worker (picklable, unlike a closure): set up the process for
    this run's context unless it already is, run the task, and record or raise its
    failure there, as the spawned pool does."""

    def __init__(self, funcs: dict, initializer: Callable, context: Any,
                 failed: Callable) -> None:
        self.funcs, self.initializer, self.context, self.failed = (
            funcs, initializer, context, failed)
        self.token = uuid.uuid4().hex

    def __call__(self, task: Task) -> dict[str, Any]:
        global _installed
        if _installed != self.token:
            self.initializer(self.context, 1)
            _installed = self.token
        import joblib

        kind, args = task
        # joblib's Dask backend sends the joblib calls inside a task (scikit-learn's grid
        # searches, even at n_jobs=1) back to the cluster, where they ran beside the other
        # tasks and took 2 to 15 times their CPU; a task is one job, as in the pool.
        with joblib.parallel_config(backend="sequential"):
            return _run(self.funcs, self.failed, kind, args)


def cpu_seconds() -> float:
    """CPU seconds of this process and of its finished children (the worker processes)."""
    import resource

    own = resource.getrusage(resource.RUSAGE_SELF)
    kids = resource.getrusage(resource.RUSAGE_CHILDREN)
    return own.ru_utime + own.ru_stime + kids.ru_utime + kids.ru_stime


def default_jobs() -> int:
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:  # not on Linux
        return max(1, os.cpu_count() or 1)


def _submit_all(pool: ProcessPoolExecutor, tasks: list[Task], funcs: dict) -> dict:
    """Submit every task from a thread that blocks Ctrl-C: the workers it starts inherit
    the mask, so a Ctrl-C to the whole process group reaches only this process, which ends
    them (each would print a traceback of its own); this thread stays free to take it."""
    futures: dict = {}

    def submit() -> None:
        signal.pthread_sigmask(signal.SIG_BLOCK, {signal.SIGINT})
        try:
            for kind, args in tasks:
                futures[pool.submit(funcs[kind], *args)] = (kind, args)
        except RuntimeError:
            pass  # the pool was shut down by an interrupt meanwhile

    thread = threading.Thread(target=submit, name="submit", daemon=True)
    thread.start()
    thread.join()
    return futures


# The manager threads of pools ended by `_stop`, kept to the end of the process. A
# thread object dropped as its thread finishes takes the last reference to the pool's
# queues with it, in a thread the interpreter may freeze at exit between unlinking a
# semaphore and telling multiprocessing's resource tracker, which then warns on stderr
# of a leak. Kept, the semaphores are released by multiprocessing's exit handler in the
# main thread.
_STOPPED: list = []


def _stop(pool: ProcessPoolExecutor) -> None:
    """End the workers now (an interrupt, a failed task), not after their running tasks."""
    _STOPPED.append(pool._executor_manager_thread)
    # The pool's own table (shutdown forgets it; a submit starting a worker meanwhile adds to it).
    table = pool._processes or {}
    pool.shutdown(wait=False, cancel_futures=True)
    processes = list(table.values())
    for process in processes:
        process.terminate()
    for process in processes:
        process.join(1)
        if process.is_alive():
            process.kill()

