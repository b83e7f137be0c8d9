"""The reproduction's tasks, each run in a worker process on the context it was
given (`modal.experiment_context`): the modal model learning online in one order,
and the paper's baselines (LWR, SVM, 1-NN) trained on one curve point's blocks."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

from modal.errors import ModalError
from modal.experiment_context import (
    accuracies,
    best_modes,
    correct_picks,
    timed,
    worker_context,
)
from modal.experiment_settings import MODELS, TARGETS, Settings, model_class


def lwr_task(key: tuple[int, ...]) -> dict[str, Any]:
    """Locally weighted regression trained on the blocks `key`: its error ratios."""
    from modal.baselines import LocallyWeightedRegression
    from modal.metrics import error_ratio

    ctx = worker_context()
    train = ctx.prefix(key)
    Y = np.c_[[train.next_states[:, ctx.column[m]] for m in MODELS]].T
    lwr = LocallyWeightedRegression(
        k=ctx.settings.lwr_k, center=ctx.center, positions=ctx.positions,
        workers=ctx.lwr_workers, seed=ctx.settings.seed,
    )
    fit_w, fit_c, _ = timed(lambda: lwr.fit(train.states, Y, groups=train.block))
    pred_w, pred_c, pred = timed(lambda: lwr.predict(ctx.test.states))
    ratio = {
        m: error_ratio(ctx.y("test", m), pred[:, i], ctx.y_prev(m), mask=ctx.hard[m])
        for i, m in enumerate(MODELS)
    }
    return {
        "ratio": ratio,
        "ridge": [float(r) for r in lwr.ridge_],
        "time": {"lwr fit": (fit_w, fit_c), "lwr predict": (pred_w, pred_c)},
    }


def classifier_task(kind: str, model: str, key: tuple[int, ...]) -> dict[str, Any]:
    """The paper's SVM or 1-NN mode classifier trained on the blocks `key`: its accuracy."""
    from modal.baseline_classifiers import NearestNeighbourModeClassifier, SVMModeClassifier
    from spatial.physics import predict

    ctx = worker_context()
    train = ctx.prefix(key)
    y = train.next_states[:, ctx.column[model]]
    modes = best_modes(predict(train.states, train.constants)[model], y)
    if kind == "svm":
        clf = SVMModeClassifier(
            center=ctx.center, positions=ctx.positions, max_train=ctx.settings.svm_max_train,
            max_iter=ctx.settings.svm_max_iter, seed=ctx.settings.seed,
        )
    else:
        clf = NearestNeighbourModeClassifier(center=ctx.center, positions=ctx.positions)
    fit_w, fit_c, _ = timed(lambda: clf.fit(train.states, modes))
    pred_w, pred_c, picks = timed(lambda: clf.predict(ctx.test.states))
    right = correct_picks(ctx.candidates["test"][model], ctx.y("test", model), picks)
    out = {
        "accuracy": accuracies(ctx, model, right),
        "time": {f"{kind} fit": (fit_w, fit_c), f"{kind} predict": (pred_w, pred_c)},
    }
    if kind == "svm":
        out["svm fit"] = {"rows": len(train), "converged": clf.converged_}
    return out


def model_task(model: str, order: int) -> dict[str, Any]:
    from modal.metrics import error_ratio

    ctx = worker_context()
    cls = model_class()
    if cls is None:
        raise ModalError("modal.model.ModalModel is not available")
    sequence = ctx.orders[order]
    mm = cls(target=TARGETS[model], **_model_kwargs(cls, ctx.settings))
    focus, k = TARGETS[model].split(".")[0], getattr(mm, "k", 1)
    w, c, (train_facts, test_facts) = timed(lambda: ctx.facts(focus, k))
    times = {"spatial facts": [w, c], "model fit": [0.0, 0.0], "model predict": [0.0, 0.0]}
    y = ctx.y("test", model)
    ratios, accs, counts = [], [], []
    seen = 0
    for n in ctx.settings.points:
        ids = sequence[seen:n]
        chunk = ctx.train.blocks(ids)
        facts = [f for b in ids for f in train_facts[int(b)]]
        step = mm.fit if seen == 0 else mm.partial_fit
        w, c, _ = timed(lambda step=step, chunk=chunk, facts=facts: step(chunk, facts=facts))
        times["model fit"][0] += w
        times["model fit"][1] += c
        w, c, (pred, picks) = timed(lambda: (
            mm.predict(ctx.test, facts=test_facts), mm.predict_mode(ctx.test, facts=test_facts)
        ))
        times["model predict"][0] += w
        times["model predict"][1] += c
        pred = np.asarray(pred, dtype=np.float64)
        if not np.isfinite(pred).all():
            raise ModalError(f"ModalModel({TARGETS[model]!r}).predict returned non-finite values")
        ratios.append(error_ratio(y, pred, ctx.y_prev(model), mask=ctx.hard[model]))
        modes = learned_modes(mm, ctx.names)
        candidates = _mode_predictions(modes, ctx.test.states)
        accs.append(accuracies(ctx, model, correct_picks(candidates, y, np.asarray(picks))))
        counts.append(len(modes))
        seen = n
    return {
        "ratio": ratios,
        "accuracy": accs,
        "modes": [_mode_record(m) for m in learned_modes(mm, ctx.names)],
        "mode_counts": counts,
        "text": str(mm),
        "time": {key: tuple(v) for key, v in times.items()},
    }


def _model_kwargs(cls: type, settings: Settings) -> dict[str, Any]:
    import inspect

    params = dict(settings.model_params)
    accepted = inspect.signature(cls.__init__).parameters
    if "seed" in accepted and "seed" not in params:
        params["seed"] = settings.seed
    return params


def learned_modes(model: Any, names: Sequence[str]) -> list[dict[str, Any]]:
    """The model's modes as {"coef": array over the state columns `names`, "intercept", ...}.

    A mode's coefficients are over the columns its regression may use; they
    are placed by name (the modeled object's own columns are named without
    its prefix, "vx" for "ball.vx").
    """
    focus = model.target.split(".")[0]
    where = {n: j for j, n in enumerate(names)}
    where.update({n[len(focus) + 1:]: j for j, n in enumerate(names) if n.startswith(focus + ".")})
    out = []
    for mode in model.modes_:
        coef = np.asarray(mode.coef_, dtype=np.float64)
        unknown = [n for n in mode.feature_names if n not in where]
        if unknown or coef.shape != (len(mode.feature_names),):
            raise ModalError(
                f"a learned mode uses columns {unknown or mode.feature_names!r} that the state "
                f"does not have"
            )
        full = np.zeros(len(names))
        full[[where[n] for n in mode.feature_names]] = coef
        members = getattr(mode, "members_", None)
        out.append({
            "coef": full,
            "intercept": float(mode.intercept_),
            "members": None if members is None else int(np.size(members)),
            "names": tuple(names),
        })
    return out


def _mode_predictions(modes: Sequence[dict[str, Any]], X: np.ndarray) -> np.ndarray:
    if not modes:
        return np.zeros((len(X), 0))
    coef = np.stack([m["coef"] for m in modes], axis=1)
    return X @ coef + np.array([m["intercept"] for m in modes])


def _mode_record(mode: dict[str, Any]) -> dict[str, Any]:
    coefs = {n: float(c) for n, c in zip(mode["names"], mode["coef"], strict=True) if c != 0}
    return {"coefficients": coefs, "intercept": mode["intercept"], "members": mode["members"]}


# ------------------------------------------------------------------------- run
