"""The paper's experiments on the pymunk room: learning curves of the modal model and baselines.

The protocol of Xu & Laird's "Experiments" section: 40 configurations x 3
seeds = 120 training blocks of 200 steps, 120 test blocks from other seeds,
and 5 presentation orders of the training blocks. At each point of the
learning curve (a number of training blocks, taken in the order's sequence)

- the modal model (`modal.ModalModel`, one per velocity) has learned online
  from those blocks; it predicts the test steps' next vx and vy, and its mode
  classifier ("FOIL") names each test step's mode;
- locally weighted regression (k = 300, d^-2, ball-centred) is fitted on the
  same blocks and predicts the same steps;
- an SVM (quadratic kernel) and a 1-NN classifier learn the steps' true
  modes from the ball-centred state.

Prediction is scored by the paper's error ratio (MAE / no-change MAE), vx on
the "hard" steps (ramp and vertical-bounce modes) and vy on all steps; mode
classification by accuracy, "All" and "Hard". A pick counts as right when
its mode's function reproduces the step as well as the best mode does (two
modes can agree on a step: at vx = 0, vx' = vx and vx' = -0.81 vx coincide).
The classifiers' true modes are Table 1's (`spatial.physics.predict`); the
modal model's are its own learned modes, as the paper scores its classifier.

    >>> results = run(Settings.tiny(), jobs=1)              # doctest: +SKIP
    >>> results.curves["fig5"]["vy"]["lwr"]["median"]       # doctest: +SKIP

The baselines are batch learners: they see the training blocks of a curve
point as a set, so identical sets (every order at the last point) are
trained once. The model learns online, in each order's sequence.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from modal.errors import ModalError
from modal.experiment_context import (
    Context,
    correct_picks,
    init_worker,
)
from modal.experiment_settings import (
    MODEL_PARAMS,
    MODELS,
    TARGETS,
    Settings,
    check_settings,
    model_class,
)
from modal.experiment_tasks import classifier_task, learned_modes, lwr_task, model_task
from modal.task_pool import BACKENDS, cpu_seconds, default_jobs, run_tasks, session

__all__ = [
    "MODEL_PARAMS", "MODELS", "TARGETS", "Context", "Results", "Settings", "build_context",
    "check_settings", "correct_picks", "learned_modes", "model_class", "protocol_record", "run",
]

@dataclass
class Results:
    """What `run` measured: raw per-order curves, their bands, Table 1, times."""

    settings: Settings
    blocks: list[int]
    raw: dict[str, dict[str, list[list[float]] | None]]
    table1: list[dict[str, Any]]
    timing: dict[str, Any]
    data: dict[str, Any]
    seeds: dict[str, Any]
    model_available: bool
    errors: list[str]
    model_orders: dict[str, list[int]]
    model_texts: dict[str, list[str]]
    mode_counts: dict[str, list[list[int]]]
    seconds: float = 0.0
    baselines: dict[str, Any] = field(default_factory=dict)

    def curves(self) -> dict[str, Any]:
        """fig5 and fig6 as the results file stores them (median and 5-95 band per point)."""
        from modal.metrics import band

        def summary(values: list[list[float]] | None) -> dict[str, Any] | None:
            return None if values is None else {**band(values), "runs": values,
                                                "orders": len(values)}

        names = self.baselines.get("strongest", {})
        fig5 = {
            m: {"blocks": self.blocks, "mm": summary(self.raw[f"ratio_{m}"]["mm"]),
                "lwr": summary(self.raw[f"ratio_{m}"]["lwr"]),
                "best": summary(self.raw[f"ratio_{m}"].get("best")),
                "best_name": names.get(f"reg {m}")}
            for m in MODELS
        }
        fig6 = {
            cond: {"blocks": self.blocks,
                   **{c: summary(self.raw[f"acc_{cond}"].get(c))
                      for c in ("foil", "svm", "nn", "best")},
                   "best_name": names.get(f"clf {cond[:2]}")}
            for cond in ("vx_all", "vx_hard", "vy_all")
        }
        return {"fig5": fig5, "fig6": fig6}


def build_context(settings: Settings, progress: bool = False) -> tuple[Context, float]:
    """Simulate the protocol's blocks; also returns the wall seconds it took."""
    from spatial.physics import protocol

    start = time.perf_counter()
    proto = protocol(
        settings.train_seeds, settings.test_seeds, orders=settings.orders,
        order_seed=settings.seed, configs=list(settings.configs) if settings.configs else None,
        steps=settings.steps, progress=progress,
    )
    check_settings(settings, len(proto.train.block_ids))
    ctx = Context(settings, proto.train, proto.test, proto.orders)
    return ctx, time.perf_counter() - start


def run(
    settings: Settings, jobs: int | None = None, progress: bool = False,
    context: Context | None = None, backend: str = "processes",
) -> Results:
    """Run the whole protocol, `jobs` tasks at a time (default: all cores) on `backend`.

    "processes" (the default) is a pool of spawned processes on this machine, and one job
    runs in this process; "loky", "dask" and "ray" are `foilkit.fit_each`'s joblib
    backends (a running Dask client, or a local cluster of `jobs` workers; a running or
    local Ray). The tasks are seeded, so every backend gives the same results.
    """
    check_settings(settings)
    start = time.perf_counter()
    cpu_start = cpu_seconds()
    jobs = default_jobs() if jobs is None else jobs
    if isinstance(jobs, bool) or not isinstance(jobs, int) or jobs < 1:
        raise ModalError(f"jobs must be a positive integer, got {jobs!r}")
    if backend not in BACKENDS:
        raise ModalError(f"unknown backend {backend!r}: choose one of {', '.join(BACKENDS)}")
    data_seconds = 0.0
    if context is None:
        context, data_seconds = build_context(settings, progress)
    ctx = context
    ctx.lwr_workers = 1 if jobs > 1 else -1
    points = list(settings.points)
    keys = [
        [tuple(sorted(int(b) for b in order[:n])) for n in points] for order in ctx.orders
    ]
    unique = sorted({k for row in keys for k in row}, key=len, reverse=True)
    has_model = model_class() is not None
    tasks: list[tuple[str, tuple]] = []
    if has_model:
        tasks += [("mm", (m, o)) for o in range(len(ctx.orders)) for m in MODELS]
    for key in unique:
        tasks += [("svm", ("svm", m, key)) for m in MODELS]
        tasks.append(("lwr", (key,)))
        tasks += [("nn", ("nn", m, key)) for m in MODELS]
    from modal import experiment_baselines as eb

    last_keys = sorted({row[-1] for row in keys})
    for key in last_keys:
        tasks += eb.last_point_tasks(key)
    with session(backend, jobs):
        done = _execute(ctx, tasks, jobs, progress, backend)
        best = eb.strongest(done, keys[0][-1])
        more = [t for t in eb.curve_tasks(best, unique) if t not in done]
        done.update(_execute(ctx, more, jobs, progress, backend))
    results = _collect(ctx, keys, done, has_model)
    results.baselines = {"strongest": {k: eb.label(*v) for k, v in best.items()},
                         "last_point": eb.summary(done, keys[0][-1]),
                         "svm_budget": eb.svm_budget(done, settings)}
    for m in MODELS:
        results.raw[f"ratio_{m}"]["best"] = [
            [done["preg", (*best[f"reg {m}"], k)]["ratio"][m] for k in row] for row in keys]
        kind, facts = best[f"clf {m}"]
        for cond in (("all", "hard") if m == "vx" else ("all",)):
            results.raw[f"acc_{m}_{cond}"]["best"] = [
                [done["pclf", (kind, facts, m, k)]["accuracy"][cond] for k in row] for row in keys]
    results.timing["simulate protocol"] = {"wall": data_seconds}
    results.timing["jobs"] = jobs
    results.timing["backend"] = backend
    results.seconds = time.perf_counter() - start
    results.timing["total experiment wall"] = results.seconds
    results.timing["total experiment cpu"] = cpu_seconds() - cpu_start
    return results


def _practical_regression(*args: Any) -> dict[str, Any]:
    from modal import experiment_baselines as eb

    return eb.regression_task(*args)


def _practical_classifier(*args: Any) -> dict[str, Any]:
    from modal import experiment_baselines as eb

    return eb.classifier_task(*args)


_FUNCS: dict[str, Callable[..., dict[str, Any]]] = {
    "mm": model_task, "lwr": lwr_task, "svm": classifier_task, "nn": classifier_task,
    "preg": _practical_regression, "pclf": _practical_classifier,
}


def _execute(ctx: Context, tasks: list[tuple[str, tuple]], jobs: int, progress: bool,
             backend: str) -> dict[tuple[str, tuple], dict[str, Any]]:
    return run_tasks(tasks, _FUNCS, jobs, progress, init_worker, ctx, _failed, backend)


def _failed(kind: str, args: tuple, err: Exception) -> dict[str, Any]:
    """A model task's failure is recorded so the baselines' hours are not lost; ours raise."""
    if kind != "mm":
        raise err
    model, order = args
    return {"error": f"ModalModel({TARGETS[model]!r}), order {order}: "
                     f"{type(err).__name__}: {err}", "time": {}}


def _collect(ctx: Context, keys: list[list[tuple[int, ...]]], done: dict, has_model: bool
             ) -> Results:
    n_orders = len(ctx.orders)
    errors = [r["error"] for r in done.values() if "error" in r]
    raw: dict[str, dict[str, Any]] = {f"ratio_{m}": {"mm": None, "lwr": []} for m in MODELS}
    raw.update({c: {"foil": None, "svm": [], "nn": []}
                for c in ("acc_vx_all", "acc_vx_hard", "acc_vy_all")})
    for o in range(n_orders):
        lwr = [done["lwr", (k,)] for k in keys[o]]
        for m in MODELS:
            raw[f"ratio_{m}"]["lwr"].append([r["ratio"][m] for r in lwr])
        for kind in ("svm", "nn"):
            for m in MODELS:
                accs = [done[kind, (kind, m, k)]["accuracy"] for k in keys[o]]
                raw[f"acc_{m}_all"][kind].append([a["all"] for a in accs])
                if m == "vx":
                    raw["acc_vx_hard"][kind].append([a["hard"] for a in accs])
    records: list[dict[str, Any]] = [{} for _ in range(n_orders)]
    texts, counts = {m: [] for m in MODELS}, {m: [] for m in MODELS}
    ok = {m: [o for o in range(n_orders) if has_model and "error" not in done["mm", (m, o)]]
          for m in MODELS}
    has_model = all(ok[m] for m in MODELS)
    if has_model:
        for m in MODELS:
            per = [done["mm", (m, o)] for o in ok[m]]
            raw[f"ratio_{m}"]["mm"] = [r["ratio"] for r in per]
            raw[f"acc_{m}_all"]["foil"] = [[a["all"] for a in r["accuracy"]] for r in per]
            texts[m] = [r["text"] for r in per]
            counts[m] = [r["mode_counts"] for r in per]
            for o, r in zip(ok[m], per, strict=True):
                records[o][m] = r["modes"]
        raw["acc_vx_hard"]["foil"] = [
            [a["hard"] for a in done["mm", ("vx", o)]["accuracy"]] for o in ok["vx"]
        ]
    from modal.report import ideal_table1, match_table1

    table = (match_table1(records, ctx.train.constants) if has_model
             else ideal_table1(ctx.train.constants))
    return Results(
        settings=ctx.settings,
        blocks=list(ctx.settings.points),
        raw=raw,
        table1=table,
        timing=_timing(done),
        data=_data_summary(ctx),
        seeds={
            **protocol_record(ctx.settings),
            "train": list(ctx.settings.train_seeds), "test": list(ctx.settings.test_seeds),
            "order_seed": ctx.settings.seed, "learner_seed": ctx.settings.seed,
            "orders": [[int(b) for b in order] for order in ctx.orders],
        },
        model_available=has_model,
        errors=errors,
        model_orders={m: ok[m] for m in MODELS},
        model_texts=texts,
        mode_counts=counts,
    )


def protocol_record(settings: Settings) -> dict[str, Any]:
    """The frozen protocol a run measured: version, content hash, whether its seeds are held out."""
    from spatial.physics import PROTOCOL_VERSION, fingerprint, seed_status

    train, test = seed_status(settings.train_seeds), seed_status(settings.test_seeds)
    return {
        "protocol_version": PROTOCOL_VERSION,
        "protocol_hash": fingerprint(),
        "status": train if train == test else "development",
    }


def _timing(done: dict) -> dict[str, Any]:
    parts: dict[str, list[float]] = {}
    for result in done.values():
        for name, (wall, cpu) in result["time"].items():
            acc = parts.setdefault(name, [0.0, 0.0])
            acc[0] += wall
            acc[1] += cpu
    return {
        "tasks": len(done),
        "parts": {k: {"wall": w, "cpu": c} for k, (w, c) in sorted(parts.items())},
    }


def _data_summary(ctx: Context) -> dict[str, Any]:
    from spatial.physics import MODES

    out: dict[str, Any] = {
        "train_blocks": len(ctx.train.block_ids), "test_blocks": len(ctx.test.block_ids),
        "train_steps": len(ctx.train), "test_steps": len(ctx.test),
        "hard_vx_test_steps": int(ctx.hard["vx"].sum()),
        "hard_vx_share": float(ctx.hard["vx"].mean()),
        "mode_steps": {},
    }
    for m in MODELS:
        err = np.abs(ctx.y("test", m) - ctx.y_prev(m))
        out[f"no_change_mae_{m}"] = float(err.mean())
        out[f"no_change_mae_{m}_scored"] = float(err[ctx.hard[m]].mean())
        for split in ("train", "test"):
            labels = np.bincount(ctx.true[split, m], minlength=len(MODES[m]))
            out["mode_steps"][f"{split} {m}"] = {
                name: int(labels[i]) for i, name in enumerate(MODES[m])
            }
    return out
