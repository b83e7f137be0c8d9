"""Running the reproduction's tasks: in this process, or in a pool of spawned workers.

`run_tasks` runs `(kind, args)` tasks through `funcs[kind]` and returns
their results by task. With more than one job the workers are spawned
processes, each set up by `initializer`; a Ctrl-C (or any failure that
escapes) ends them at once rather than after their running tasks.
"""

from __future__ import annotations

import os
import signal
import threading
from collections.abc import Callable
from concurrent.futures import ProcessPoolExecutor, as_completed
from multiprocessing import get_context
from typing import Any

Task = tuple[str, tuple]


def run_tasks(tasks: list[Task], funcs: dict[str, Callable[..., dict[str, Any]]], jobs: int,
              progress: bool, initializer: Callable[[Any, int | None], None], context: Any,
              failed: Callable[[str, tuple, Exception], dict[str, Any]],
              ) -> dict[Task, dict[str, Any]]:
    """Each task's result; a task that raises gets `failed(kind, args, err)` (which may
    raise). In this process `initializer(context, None)` sets up; each worker runs
    `initializer(context, 1)` (one BLAS thread)."""
    from tqdm import tqdm

    bar = tqdm(total=len(tasks), desc="reproduce", unit="task", disable=None if progress else True)
    done = {}
    try:
        if jobs == 1:
            initializer(context, None)
            for kind, args in tasks:
                try:
                    done[kind, args] = funcs[kind](*args)
                except Exception as err:
                    done[kind, args] = failed(kind, args, err)
                bar.update()
            return done
        pool = ProcessPoolExecutor(
            max_workers=min(jobs, len(tasks)), mp_context=get_context("spawn"),
            initializer=initializer, initargs=(context, 1),
        )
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
    finally:
        bar.close()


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

