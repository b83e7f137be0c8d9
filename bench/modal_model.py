"""Benchmark of the mode classifier and ModalModel on the paper's physics room.

    python -m bench.modal_model [--repeats 3] [--quick] [--model-only]
        [--features state] [--sigma2 1e-22] [--fit-threshold 1e-10] [--min-mode-size 40]
        [--set A] [--results bench/results/modal_model.md]

The protocol's 120 training and 120 test blocks (`spatial.physics.protocol()`:
the development seeds, or with `--set` a held-out seed set of
`spatial.physics.HELDOUT`). With `--results` the report goes to that file,
headed by the command, the commit, the machine and the seeds.
Part 1 trains the `ModeClassifier` on Table 1's true modes (so it is judged
alone, without the segmenter's mistakes) in three settings: the original
system's constants, this package's defaults, and LDAs on the ball's velocities
only. Part 2 fits `ModalModel("ball.vx")` and `ModalModel("ball.vy")` on the
training blocks in the first presentation order and scores them on the test
blocks: error ratio (MAE / no-change MAE; vx on its hard steps, vy on all),
mode accuracy against the learned mode that fits each step best, and the
same ratio for an oracle that always picks that mode (what segmentation
alone allows). Part 3 times prediction per example, facts included.
Hard steps are the ramp and bounce steps: vx in the ramp or vertical mode,
vy in the ramp mode or bouncing (flat mode with vy != 0).
"""

from __future__ import annotations

import argparse
import statistics
import time

import numpy as np

from modal import ModalModel, ModeClassifier, error_ratio, stepwise_regression
from modal.model import dataset_facts
from spatial import physics

SETTINGS = {
    "original: fp cap 0.1, no min accuracy, no MDL, LDA on the state": (
        dict(max_fp_rate=0.1, min_accuracy=0.0, mdl=False), "state"),
    "fp cap 0.5, min accuracy 0.5, FOIL's MDL, LDA on the state": (
        dict(max_fp_rate=0.5, min_accuracy=0.5, mdl=True), "state"),
    "fp cap 0.5, min accuracy 0.5, no MDL, LDA on the state": (
        dict(max_fp_rate=0.5, min_accuracy=0.5, mdl=False), "state"),
    "defaults: fp cap 0.5, min accuracy 0.5, no MDL, LDA on ball.vx, ball.vy": (
        dict(max_fp_rate=0.5, min_accuracy=0.5, mdl=False), "velocity"),
}


def hard_steps(labels: physics.ModeLabels, states: np.ndarray) -> dict[str, np.ndarray]:
    vx, vy = labels.labels("vx"), labels.labels("vy")
    names_x, names_y = physics.MODES["vx"], physics.MODES["vy"]
    vy_col = physics.LAYOUT.index("ball", "vy")
    bounce = (vy == names_y.index("flat")) & (states[:, vy_col] != 0)
    return {
        "vx": (vx == names_x.index("ramp")) | (vx == names_x.index("vertical")),
        "vy": (vy == names_y.index("ramp")) | bounce,
    }


def timed(fn):
    w, c = time.perf_counter(), time.process_time()
    out = fn()
    return time.perf_counter() - w, time.process_time() - c, out


def classifier_part(p, facts_train, facts_test) -> None:
    train, test = p.train, p.test
    labels_train, labels_test = physics.classify(train), physics.classify(test)
    hard = hard_steps(labels_test, test.states)
    vel = [train.layout.index("ball", "vx"), train.layout.index("ball", "vy")]
    print("## Classifier alone, trained on Table 1's modes (120 training blocks)\n")
    print("| setting | model | fit s (wall / CPU) | accuracy all | accuracy hard "
          "| predict µs/row (facts given) | ratio with these modes |")
    print("|---|---|---|---|---|---|---|")
    for name, (params, lda_cols) in SETTINGS.items():
        cols = list(range(train.layout.size)) if lda_cols == "state" else vel
        names = [train.layout.labels[c] for c in cols]
        for model in ("vx", "vy"):
            clf = ModeClassifier(**params)
            w, c, _ = timed(lambda clf=clf, cols=cols, names=names, model=model: clf.fit(
                train.states[:, cols], facts_train, labels_train.labels(model), "ball", names))
            pw, _, pred = timed(lambda clf=clf, cols=cols: clf.predict(test.states[:, cols],
                                                                       facts_test))
            true = labels_test.labels(model)
            ratio = _ratio_with_modes(train, test, labels_train.labels(model), pred, model,
                                      hard["vx"] if model == "vx" else None)
            print(f"| {name} | {model} | {w:.1f} / {c:.1f} | {np.mean(pred == true):.4f} | "
                  f"{np.mean(pred[hard[model]] == true[hard[model]]):.4f} "
                  f"| {1e6 * pw / len(test):.1f} | {ratio:.3g} |")
            if model == "vx" and name.startswith("defaults"):
                rules = "\n".join(f"    {r.describe(names)}" for r in clf.pairs_)
                rules_vx = rules
    print(f"\nRules (defaults, vx):\n\n{rules_vx}\n")


def _ratio_with_modes(train, test, labels, pred, model: str, mask) -> float:
    """The error ratio when each mode's function is fitted (stepwise, on ball.vx and
    ball.vy) to its Table 1 members and the classifier's picks choose among them."""
    cols = [train.layout.index("ball", "vx"), train.layout.index("ball", "vy")]
    col = train.layout.index("ball", model)
    fits = [stepwise_regression(train.states[labels == m][:, cols],
                                train.next_states[labels == m, col])
            for m in range(int(labels.max()) + 1)]
    out = np.empty(len(test))
    for m, fit in enumerate(fits):
        rows = pred == m
        out[rows] = fit.predict(test.states[rows][:, cols])
    return error_ratio(test.next_states[:, col], out, test.states[:, col], mask)


def model_part(p, facts_train, facts_test, repeats: int, **params) -> None:
    train = p.ordered(0)
    order = np.concatenate([np.flatnonzero(p.train.block == b) for b in p.orders[0]])
    facts_train = [facts_train[i] for i in order]
    test = p.test
    hard = hard_steps(physics.classify(test), test.states)
    shown = ", ".join(f"{k}={v!r}" for k, v in params.items())
    print(f"## ModalModel({shown}): segmentation, then classification (training order 0)\n")
    print("| target | modes | fit s (wall / CPU) | classifier fit s (wall / CPU) "
          "| ratio (vx: hard, vy: all) "
          "| oracle ratio | mode accuracy | accuracy hard | fallback rows |")
    print("|---|---|---|---|---|---|---|---|---|")
    texts, models = [], {}
    for target in ("ball.vx", "ball.vy"):
        model = ModalModel(target, **params)
        w, c, _ = timed(lambda model=model: model.fit(train, facts=facts_train))
        cw, cc, _ = timed(model._train_classifier)
        col = test.layout.index("ball", target[-2:])
        y, prev = test.next_states[:, col], test.states[:, col]
        pred, flags = model.predict(test, facts=facts_test, return_flags=True)
        modes = model.predict_mode(test, facts=facts_test)
        X = test.states[:, model.feature_columns_]
        cand = np.stack([X @ m.coef_ + m.intercept_ for m in model.modes_], axis=1)
        err = np.abs(cand - y[:, None])
        best = err.min(axis=1)
        right = np.zeros(len(y), bool)
        known = modes >= 0
        right[known] = err[known, modes[known]] <= best[known] + 1e-12
        mask = hard["vx"] if target == "ball.vx" else None
        ratio = error_ratio(y, pred, prev, mask)
        oracle = error_ratio(y, cand[np.arange(len(y)), err.argmin(axis=1)], prev, mask)
        h = hard[target[-2:]]
        print(f"| {target} | {len(model.modes_)} | {w:.1f} / {c:.1f} | {cw:.1f} / {cc:.1f} "
              f"| {ratio:.4g} "
              f"| {oracle:.3g} | {right.mean():.4f} | {right[h].mean():.4f} | {flags.sum()} |")
        texts.append(str(model))
        models[target] = model
    print("\n```\n" + "\n\n".join(texts) + "\n```\n")

    print("## Prediction speed (24,000 test rows, median of", repeats, "runs)\n")
    print("| target | facts µs/row | classify + predict µs/row | total µs/row |")
    print("|---|---|---|---|")
    for target, model in models.items():
        facts_t, rest, total = [], [], []
        for _ in range(repeats):
            fw, _, f = timed(lambda: dataset_facts(test, "ball", 1))
            pw, _, _ = timed(lambda f=f, model=model: model.predict(test, facts=f))
            tw, _, _ = timed(lambda model=model: model.predict(test))
            facts_t.append(fw)
            rest.append(pw)
            total.append(tw)
        n = len(test)
        print(f"| {target} | {1e6 * statistics.median(facts_t) / n:.1f} | "
              f"{1e6 * statistics.median(rest) / n:.1f} | "
              f"{1e6 * statistics.median(total) / n:.1f} |")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--quick", action="store_true", help="one seed each, for a smoke run")
    parser.add_argument("--min-mode-size", type=int, default=40,
                        help="the segmenter's smallest mode (40, the paper's)")
    parser.add_argument("--features", default="properties",
                        help='columns of the regressions: "properties" (default) or "state"')
    parser.add_argument("--sigma2", type=float, default=1e-10, help="the segmenter's sigma^2")
    parser.add_argument("--fit-threshold", type=float, default=1e-4,
                        help="the segmenter's fit threshold")
    parser.add_argument("--model-only", action="store_true", help="skip the classifier part")
    parser.add_argument("--set", choices=sorted(physics.HELDOUT), default=None,
                        help="a held-out seed set instead of the development seeds")
    parser.add_argument("--results", default=None, help="write the report to this file")
    args = parser.parse_args()
    if args.results is None:
        run(args)
        return
    import contextlib
    import io
    from pathlib import Path

    from foilkit.fileio import atomic_write

    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        run(args)
    atomic_write(Path(args.results), header(args) + out.getvalue())


def header(args) -> str:
    import os
    import platform
    import subprocess
    import sys
    from datetime import UTC, datetime

    commit = subprocess.run(["git", "rev-parse", "--short", "HEAD"], capture_output=True,
                            text=True).stdout.strip() or "unknown"
    seeds = (f"held-out set {args.set}" if args.set else
             "the development seeds (`spatial.physics.TRAIN_SEEDS`, `TEST_SEEDS`): tuned on")
    load = " ".join(f"{x:.1f}" for x in os.getloadavg())
    return (f"# bench.modal_model — the mode classifier and ModalModel on the physics room\n\n"
            f"Written by `python -m bench.modal_model {' '.join(sys.argv[1:])}` on commit "
            f"{commit}, {datetime.now(UTC):%Y-%m-%d %H:%M} UTC; {os.cpu_count()} cores, Python "
            f"{platform.python_version()}, numpy {np.__version__}; load average {load} at the "
            f"end (a shared machine: CPU seconds are the figure to read). Seeds: {seeds}.\n\n")


def run(args) -> None:
    if args.quick:
        p = physics.protocol(train_seeds=[0], test_seeds=[100])
    elif args.set:
        sets = physics.HELDOUT[args.set]
        p = physics.protocol(train_seeds=sets.train, test_seeds=sets.test)
    else:
        p = physics.protocol()
    fw, _, facts_train = timed(lambda: dataset_facts(p.train, "ball", 1))
    facts_test = dataset_facts(p.test, "ball", 1)
    print(f"protocol: {len(p.train)} training, {len(p.test)} test steps; "
          f"facts of the training steps {fw:.1f} s\n")
    if not args.model_only:
        classifier_part(p, facts_train, facts_test)
    model_part(p, facts_train, facts_test, args.repeats, min_mode_size=args.min_mode_size,
               features=args.features, sigma2=args.sigma2, fit_threshold=args.fit_threshold)


if __name__ == "__main__":
    main()
