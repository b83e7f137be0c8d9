"""The practitioner's baselines in the reproduction: tasks, and the strongest of them.

Each baseline comes in two variants: the paper's (the ball-centred
continuous state only) and with the spatial facts the modal model sees, as
0/1 columns (`modal.baselines_practical.FactEncoder`, vocabulary from all
training blocks). Regressors predict both velocities:

- `lwr v'` (the paper's LWR) and `lwr v'-v` (the same predicting the change);
- `linear`: least squares on facts × (1, vx, vy) (without facts: on 1, vx, vy);
- `hgb v'-v`: gradient boosting on the state (and facts) predicting the change.

Mode classifiers learn the Table 1 mode of each step: `svm` (quadratic, the
paper's), `rbf` (tuned, balanced class weights), `1nn` (the paper's) and
`knn` (tuned k).

All are trained once on the last curve point's blocks (the same set in every
order); the strongest regressor per velocity and the strongest classifier
per velocity are then run at every curve point, for Figures 5 and 6.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

from modal.experiment_context import accuracies, correct_picks, timed, worker_context

REGRESSORS = ("lwr v'", "lwr v'-v", "linear", "hgb v'-v")
CLASSIFIERS = ("svm", "rbf", "1nn", "knn")
VARIANTS = (False, True)
"""Without and with the spatial facts as columns."""


def label(name: str, facts: bool) -> str:
    """`"hgb v'-v + facts"` and the like: how reports name a variant."""
    return f"{name} + facts" if facts else name


def fact_matrices(ctx: Any) -> tuple[np.ndarray, np.ndarray, tuple[str, ...]]:
    """The facts of every training row (in the training set's row order) and test row, as columns.

    Computed once per process and kept on the context.
    """
    cache = ctx.__dict__.get("_fact_columns")
    if cache is None:
        from modal.baselines_practical import FactEncoder

        train_facts, test_facts = ctx.facts("ball", 1)
        rows = [None] * len(ctx.train)
        for b, facts in train_facts.items():
            for r, f in zip(np.flatnonzero(ctx.train.block == b), facts, strict=True):
                rows[r] = f
        enc = FactEncoder().fit(rows)
        cache = (enc.transform(rows), enc.transform(test_facts), enc.columns_)
        ctx.__dict__["_fact_columns"] = cache
    return cache


def prefix_rows(ctx: Any, key: Sequence[int]) -> np.ndarray:
    """Rows of the training set that `ctx.prefix(key)` holds, in the same order."""
    return np.concatenate([np.flatnonzero(ctx.train.block == b) for b in key])


def _inputs(ctx: Any, key: Sequence[int], facts: bool):
    from modal.baselines import center_on

    rows = prefix_rows(ctx, key)
    train, test = ctx.train.states[rows], ctx.test.states
    Xtr, Xte = (center_on(s, ctx.center, ctx.positions) for s in (train, test))
    Ftr = Fte = None
    if facts:
        F_train, Fte, _ = fact_matrices(ctx)
        Ftr = F_train[rows]
    return rows, train, Xtr, Xte, Ftr, Fte


def regression_task(name: str, facts: bool, key: tuple[int, ...]) -> dict[str, Any]:
    """Error ratios (vx on the hard steps, vy on all) of regressor `name` trained on `key`."""
    from modal.baselines import LocallyWeightedRegression
    from modal.baselines_practical import BoostedChange, FactLinearRegression
    from modal.metrics import error_ratio

    ctx = worker_context()
    models = ("vx", "vy")
    cols = [ctx.column[m] for m in models]
    rows, states, Xtr, Xte, Ftr, Fte = _inputs(ctx, key, facts)
    Y = ctx.train.next_states[rows][:, cols]

    def fit_predict() -> np.ndarray:
        if name.startswith("lwr"):
            A, B = (Xtr, Xte) if Ftr is None else (np.hstack([Xtr, Ftr]), np.hstack([Xte, Fte]))
            lwr = LocallyWeightedRegression(
                k=ctx.settings.lwr_k, offset_column=cols if name == "lwr v'-v" else None,
                workers=ctx.lwr_workers, seed=ctx.settings.seed)
            return lwr.fit(A, Y, groups=ctx.train.block[rows]).predict(B)
        if name == "linear":
            lin = FactLinearRegression(cols).fit(states, Y, Ftr)
            return lin.predict(ctx.test.states, Fte)
        if name == "hgb v'-v":
            return np.column_stack([
                BoostedChange(c, seed=ctx.settings.seed).fit(Xtr, Y[:, i], Ftr).predict(Xte, Fte)
                for i, c in enumerate(cols)
            ])
        raise ValueError(f"unknown regressor {name!r}")

    wall, cpu, pred = timed(fit_predict)
    ratio = {m: error_ratio(ctx.y("test", m), pred[:, i], ctx.y_prev(m), mask=ctx.hard[m])
             for i, m in enumerate(models)}
    return {"ratio": ratio, "time": {f"{label(name, facts)}": (wall, cpu)}}


def classifier_task(kind: str, facts: bool, model: str, key: tuple[int, ...]) -> dict[str, Any]:
    """Accuracy (All, and Hard for vx) of mode classifier `kind` trained on `key`."""
    from modal.baseline_classifiers import NearestNeighbourModeClassifier, SVMModeClassifier
    from modal.baselines_practical import TunedModeClassifier

    ctx = worker_context()
    rows, _, Xtr, Xte, Ftr, Fte = _inputs(ctx, key, facts)
    modes = ctx.true["train", model][rows]

    def fit_predict() -> tuple[np.ndarray, Any]:
        cap = {"max_train": ctx.settings.svm_max_train, "max_iter": ctx.settings.svm_max_iter}
        if kind in ("rbf", "knn"):
            clf = TunedModeClassifier(kind, seed=ctx.settings.seed,
                                      **(cap if kind == "rbf" else {}))
            clf.fit(Xtr, modes, ctx.train.block[rows], Ftr)
            return clf, clf.predict(Xte, Fte), clf.best_params_ if clf.estimator_ else None
        A, B = (Xtr, Xte) if Ftr is None else (np.hstack([Xtr, Ftr]), np.hstack([Xte, Fte]))
        if kind == "svm":
            clf = SVMModeClassifier(**cap, seed=ctx.settings.seed)
        elif kind == "1nn":
            clf = NearestNeighbourModeClassifier()
        else:
            raise ValueError(f"unknown classifier {kind!r}")
        return clf, clf.fit(A, modes).predict(B), None

    wall, cpu, (clf, picks, params) = timed(fit_predict)
    right = correct_picks(ctx.candidates["test"][model], ctx.y("test", model), picks)
    out = {"accuracy": accuracies(ctx, model, right), "params": params,
           "time": {f"{label(kind, facts)} ({model})": (wall, cpu)}}
    if kind in ("svm", "rbf"):
        out["svm fit"] = {"rows": len(rows), "converged": clf.converged_}
    return out


def svm_budget(done: dict, settings: Any) -> dict[str, Any]:
    """The SVM baselines' training bound and how often it bit: fits sampled, fits stopped."""
    fits = [r["svm fit"] for r in done.values() if "svm fit" in r]
    cap = settings.svm_max_train
    return {
        "max_train": cap, "max_iter": settings.svm_max_iter, "fits": len(fits),
        "sampled": sum(cap is not None and f["rows"] > cap for f in fits),
        "stopped_at_max_iter": sum(not f["converged"] for f in fits),
        "most_rows": max((f["rows"] for f in fits), default=0),
    }


def last_point_tasks(key: tuple[int, ...]) -> list[tuple[str, tuple]]:
    """Every baseline variant at the last curve point."""
    tasks = [("preg", (name, facts, key)) for name in REGRESSORS for facts in VARIANTS]
    tasks += [("pclf", (kind, facts, m, key)) for kind in CLASSIFIERS for facts in VARIANTS
              for m in ("vx", "vy")]
    return tasks


def strongest(done: dict, key: tuple[int, ...]) -> dict[str, tuple]:
    """The strongest regressor per velocity and classifier per velocity at `key`.

    Regressors by the lower error ratio, classifiers by the higher accuracy
    (vx on the hard steps, vy on all); ties go to the earlier in the lists.
    """
    out = {}
    for m in ("vx", "vy"):
        regs = [(done["preg", (n, f, key)]["ratio"][m], i, (n, f))
                for i, (n, f) in enumerate((n, f) for n in REGRESSORS for f in VARIANTS)]
        out[f"reg {m}"] = min(regs)[2]
        cond = "hard" if m == "vx" else "all"
        clfs = [(-done["pclf", (k, f, m, key)]["accuracy"][cond], i, (k, f))
                for i, (k, f) in enumerate((k, f) for k in CLASSIFIERS for f in VARIANTS)]
        out[f"clf {m}"] = min(clfs)[2]
    return out


def curve_tasks(best: dict[str, tuple], keys: Sequence[tuple[int, ...]]) -> list[tuple[str, tuple]]:
    """The strongest baselines at the other curve points."""
    tasks = set()
    for key in keys:
        for m in ("vx", "vy"):
            tasks.add(("preg", (*best[f"reg {m}"], key)))
            kind, facts = best[f"clf {m}"]
            tasks.add(("pclf", (kind, facts, m, key)))
    return sorted(tasks, key=repr)


def summary(done: dict, key: tuple[int, ...]) -> dict[str, Any]:
    """Every variant's numbers at the last point, for results.json."""
    regs = {label(n, f): done["preg", (n, f, key)]["ratio"] for n in REGRESSORS for f in VARIANTS}
    clfs = {}
    for k in CLASSIFIERS:
        for f in VARIANTS:
            entry = {}
            for m in ("vx", "vy"):
                r = done["pclf", (k, f, m, key)]
                entry[m] = r["accuracy"]
                if r.get("params"):
                    entry[f"{m} params"] = r["params"]
            clfs[label(k, f)] = entry
    return {"regressors": regs, "classifiers": clfs}
