"""The data every task of a reproduction run shares (`Context`), how a mode pick is
scored, and the context each worker process holds."""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from modal.experiment_settings import MODELS, TIE_TOL, Settings


@dataclass
class Context:
    """The protocol's data and everything derived from it that every task needs."""

    settings: Settings
    train: Any
    test: Any
    orders: tuple[np.ndarray, ...]
    lwr_workers: int = -1

    def __post_init__(self) -> None:
        from spatial.physics import predict

        lay = self.train.layout
        self.column = {m: lay.index("ball", m) for m in MODELS}
        self.center = (lay.index("ball", "x"), lay.index("ball", "y"))
        self.positions = [(lay.index(o.name, "x"), lay.index(o.name, "y")) for o in lay]
        self.names = tuple(lay.labels)
        self.candidates = {
            split: predict(ds.states, ds.constants)
            for split, ds in (("train", self.train), ("test", self.test))
        }
        self.true = {
            (split, m): best_modes(self.candidates[split][m], self.y(split, m))
            for split in ("train", "test")
            for m in MODELS
        }
        # The paper's hard vx steps: ramp and vertical bounces (not flat rolling or flying).
        vx_true = self.true["test", "vx"]
        self.hard = {"vx": vx_true != 0, "vy": np.ones(len(self.test), dtype=bool)}

    def y(self, split: str, model: str) -> np.ndarray:
        ds = self.train if split == "train" else self.test
        return ds.next_states[:, self.column[model]]

    def y_prev(self, model: str) -> np.ndarray:
        return self.test.states[:, self.column[model]]

    def prefix(self, key: tuple[int, ...]) -> Any:
        return self.train.blocks(np.array(key, dtype=np.int64))

    def facts(self, focus: str, k: int) -> tuple[dict[int, list], list]:
        """Spatial facts of every step: training ones per block id, test ones in row order.

        Computed once per process: every curve point of every order reuses them.
        """
        cache = self.__dict__.setdefault("_facts", {})
        if (focus, k) not in cache:
            from spatial import block_facts

            train = {
                int(b): block_facts(self.train.blocks([b]).states, self.train.layout, focus, k)
                for b in self.train.block_ids
            }
            test: list = [None] * len(self.test)
            for b in self.test.block_ids:
                rows = np.flatnonzero(self.test.block == b)
                for r, f in zip(rows, block_facts(self.test.states[rows], self.test.layout,
                                                  focus, k), strict=True):
                    test[r] = f
            cache[focus, k] = (train, test)
        return cache[focus, k]

    def __getstate__(self) -> dict[str, Any]:
        # Facts are cheaper to recompute in a worker than to pickle to it.
        return {k: v for k, v in self.__dict__.items() if k != "_facts"}


def best_modes(candidates: np.ndarray, y: np.ndarray) -> np.ndarray:
    """Per step, the mode whose prediction is nearest the true next value."""
    return np.argmin(np.abs(candidates - y[:, None]), axis=1)


def correct_picks(candidates: np.ndarray, y: np.ndarray, picks: np.ndarray) -> np.ndarray:
    """Whether each pick's function errs no more than the best mode's (+ TIE_TOL).

    `candidates[i, m]` is mode m's prediction for step i; a pick of -1 (no
    mode) or out of range is wrong.

        >>> correct_picks(np.array([[1.0, 1.0], [0.0, 2.0]]), np.array([1.0, 2.0]),
        ...               np.array([1, 0])).tolist()
        [True, False]
    """
    picks = np.asarray(picks).astype(np.int64)
    if candidates.shape[1] == 0:
        return np.zeros(len(y), dtype=bool)
    err = np.abs(candidates - y[:, None])
    valid = (picks >= 0) & (picks < candidates.shape[1])
    chosen = err[np.arange(len(y)), np.where(valid, picks, 0)]
    return valid & (chosen <= err.min(axis=1) + TIE_TOL)


_CTX: Context | None = None


def worker_context() -> Context | None:
    """The context `init_worker` gave this process (None before)."""
    return _CTX


def init_worker(ctx: Context, threads: int | None) -> None:
    """Set this worker process's context, with `threads` BLAS threads (None: any)."""
    global _CTX
    if threads is not None:
        from threadpoolctl import threadpool_limits

        # Orders run side by side; one BLAS thread each keeps the cores from thrashing.
        threadpool_limits(threads)
    _CTX = ctx


def accuracies(ctx: Context, model: str, right: np.ndarray) -> dict[str, float]:
    """Mode-classification accuracy of `right` picks: on all test steps, and on the hard
    ones for vx."""
    out = {"all": float(right.mean())}
    if model == "vx":
        out["hard"] = float(right[ctx.hard["vx"]].mean())
    return out


def timed(fn: Callable[[], Any]) -> tuple[float, float, Any]:
    """(wall seconds, CPU seconds, result) of calling `fn`: how every task times its parts."""
    wall, cpu = time.perf_counter(), time.process_time()
    out = fn()
    return time.perf_counter() - wall, time.process_time() - cpu, out
