"""Online updates of ModalModel: revising the classifier block by block, against refitting.

    nice python -m bench.modal_online [--every 1] [--sets A,B,C] [--dev] [--quick]

Writes bench/results/modal_online.md (or the file --out names).

One run per held-out seed set of the frozen protocol (`spatial.physics.HELDOUT`,
never used while developing): its 120 training blocks (the set's three
training seeds) in the protocol's first presentation order are fed one
block at a time to `ModalModel.partial_fit` (`update="revise"`: each pair
of modes keeps its FOIL clauses and revises them) for ball.vx and ball.vy;
the test is the set's 120 test blocks. Development used the protocol's
default seeds (train 0-2, test 100-102; `--dev` runs those). Two settings:
`ModalModel`'s defaults (the paper's nearest-point LDAs) and the ones
`modal.Dynamics` gives every model (`modal.dynamics.MODEL_DEFAULTS`: sparse
LDAs, lda_fp_rate 0.001), which a planner that learns online uses.
Measured against it:

- refitting after each block: `ModalModel.fit` on all the blocks seen so
  far, after every block (with `--every K`, after every K-th block only,
  and the total for every block estimated by the trapezoid rule over the
  block counts: say so when quoting it);
- `update="retrain"`, the previous online rule (every pair learned afresh
  when the modes change or the labelled examples grew by 25%);
- a batch fit on all 120 blocks, whose test scores the online models must
  match: mode accuracy (against the learned mode that fits each test step
  best) and error ratio (MAE over no-change MAE; vx on its ramp and bounce
  steps, vy on all), on the test blocks. Where the revised model and the
  batch fit pick different modes, the steps are listed with whose pick fits
  (a difference of one step on the hard mask moves the error ratio by a few
  thousandths). The batch fits of the same blocks in the protocol's other four
  presentation orders show how far two batch fits differ among themselves.

CPU seconds (time.process_time) of the updates only; the spatial facts of
every block are computed once beforehand and shared.
"""

from __future__ import annotations

import argparse
import datetime
import platform
import sys
import time
from pathlib import Path

import numpy as np

from bench.modal_model import hard_steps
from foilkit.fileio import atomic_write
from modal import ModalModel, error_ratio
from modal.dynamics import MODEL_DEFAULTS
from modal.model import dataset_facts
from spatial import physics
from spatial.physics import HELDOUT, TEST_SEEDS, TRAIN_SEEDS, fingerprint

TARGETS = ("ball.vx", "ball.vy")
GOALS = {"ratio": 0.2, "close": 0.001}
SETTINGS = {"ModalModel defaults": {}, "Dynamics defaults": dict(MODEL_DEFAULTS)}
MAX_LISTED = 10


def cpu(fn):
    start = time.process_time()
    value = fn()
    return time.process_time() - start, value


def scores(model, test, facts, hard) -> dict:
    """Mode accuracy and error ratio of `model` on the test steps."""
    col = test.layout.index("ball", model.target.split(".")[1])
    y, prev = test.next_states[:, col], test.states[:, col]
    pred = model.predict(test, facts=facts)
    modes = model.predict_mode(test, facts=facts)
    X = test.states[:, model.feature_columns_]
    cand = np.stack([X @ m.coef_ + m.intercept_ for m in model.modes_], axis=1)
    err = np.abs(cand - y[:, None])
    right = np.zeros(len(y), bool)
    known = modes >= 0
    right[known] = err[known, modes[known]] <= err.min(axis=1)[known] + 1e-12
    mask = hard if model.target == "ball.vx" else None
    return {"accuracy": float(right.mean()), "ratio": float(error_ratio(y, pred, prev, mask)),
            "modes": len(model.modes_)}


def main() -> None:
    from threadpoolctl import threadpool_limits

    with threadpool_limits(1):
        run()


def run() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--every", type=int, default=1,
                        help="refit after every K-th block only (default 1: after every block)")
    parser.add_argument("--sets", default=",".join(HELDOUT),
                        help="held-out seed sets to run (default: all, A,B,C)")
    parser.add_argument("--dev", action="store_true",
                        help="the development seeds instead (train 0-2, test 100-102)")
    parser.add_argument("--quick", action="store_true", help="10 configurations, for a smoke run")
    parser.add_argument("--out",
                        default=str(Path(__file__).parent / "results" / "modal_online.md"))
    args = parser.parse_args()
    configs = ["box-left/*"] if args.quick else None
    if args.dev:
        runs = [("development", TRAIN_SEEDS, TEST_SEEDS)]
    else:
        runs = [(f"held-out {HELDOUT[n].name}", HELDOUT[n].train, HELDOUT[n].test)
                for n in args.sets.split(",")]
    command = "python -m bench.modal_online " + " ".join(sys.argv[1:])
    lines = [
        "# bench.modal_online — revising ModalModel's classifier block by block", "",
        f"Command: `{command.strip()}` (written by the script).", "",
        f"Run {datetime.datetime.now(datetime.UTC):%Y-%m-%d %H:%M} UTC on {platform.node()}, "
        f"Python {platform.python_version()}; CPU seconds (time.process_time) of the updates, "
        "one BLAS/OpenMP thread, the machine shared with other work. "
        f"Protocol fingerprint `{fingerprint()[:16]}`.", "",
        ("Development seeds: tuned on, not held out. " if args.dev else
         "Held-out sets: training on the set's training seeds (presentation order 0), "
         "testing on its test seeds. ")
        + "Settings: " + "; ".join(f"{name} `{params}`" for name, params in SETTINGS.items())
        + ".", "",
    ]
    table = ["| seeds | setting | target | way | CPU s in all | modes | mode accuracy "
             "| error ratio |", "|---|---|---|---|---|---|---|---|"]
    verdicts = []
    for label, train_seeds, test_seeds in runs:
        p = physics.protocol(train_seeds, test_seeds, configs=configs)
        order = [int(b) for b in p.orders[0]]
        blocks = {b: p.train.blocks([b]) for b in order}
        facts = {b: dataset_facts(blocks[b], "ball") for b in order}
        test, test_facts = p.test, dataset_facts(p.test, "ball")
        hard = hard_steps(physics.classify(test), test.states)["vx"]
        seeds = f"{label}: {list(train_seeds)} / {list(test_seeds)}"
        for setting, params in SETTINGS.items():
            for target in TARGETS:
                row, verdict = compare(target, params, p, order, blocks, facts, test,
                                       test_facts, hard, args.every)
                table += [f"| {seeds} | {setting} | {r}" for r in row]
                verdicts.append(f"- {label}, {setting}, {verdict}")
                print(f"{label} {setting} {target} done", file=sys.stderr)
    lines += table + ["", "Targets (revise against refitting after each block: time <= "
                      f"{GOALS['ratio']} of it; against the batch fit: accuracy and error "
                      f"ratio within {GOALS['close']} each, absolute):", "", *verdicts, ""]
    atomic_write(Path(args.out), "\n".join(lines))
    print(f"wrote {args.out}", file=sys.stderr)


def compare(target, params, p, order, blocks, facts, test, test_facts, hard,
            every) -> tuple[list[str], str]:
    """One target in one setting: revise, retrain and refit; table rows and the verdict."""
    n = len(order)
    runs = {}
    for update in ("revise", "retrain"):
        model = ModalModel(target, update=update, **params)
        total, outcomes = 0.0, {}
        for i, b in enumerate(order):
            step = model.fit if i == 0 else model.partial_fit
            seconds, _ = cpu(lambda step=step, b=b: step(blocks[b], facts=facts[b]))
            total += seconds
            for how in getattr(model.classifier_, "revised_", []) if update == "revise" \
                    and i else []:
                outcomes[how] = outcomes.get(how, 0) + 1
        runs[update] = (model, total, outcomes)
    points = sorted({*range(every, n + 1, every), n})
    costs = {}
    batch = None
    for k in points:
        ids = order[:k]
        data = p.train.blocks(ids)
        rows = [f for b in ids for f in facts[b]]
        seconds, batch = cpu(lambda data=data, rows=rows: ModalModel(target, **params).fit(
            data, facts=rows))
        costs[k] = seconds
    refit = _trapezoid(costs, n)
    # The yardstick of "close to a batch fit": batch fits of the same blocks presented in
    # the protocol's other orders (the segmenter's EM goes through the examples in order).
    others = [scores(ModalModel(target, **params).fit(
        p.train.blocks([int(b) for b in o]), facts=[f for b in o for f in facts[int(b)]]),
        test, test_facts, hard) for o in p.orders[1:]]
    estimated = "" if every == 1 else f" (estimated from {len(points)} refits)"
    results = {way: scores(m, test, test_facts, hard) for way, (m, _, _) in runs.items()}
    results["batch"] = scores(batch, test, test_facts, hard)
    rows = []
    for way, label, seconds in (("revise", "partial_fit, update='revise'", runs["revise"][1]),
                                ("retrain", "partial_fit, update='retrain'",
                                 runs["retrain"][1]),
                                ("batch", f"refit after each block{estimated}", refit)):
        r = results[way]
        rows.append(f"{target} | {label} | {seconds:.1f} | {r['modes']} | "
                    f"{r['accuracy']:.4f} | {r['ratio']:.4g} |")
    spread = [results["batch"], *others]
    span = {k: (min(r[k] for r in spread), max(r[k] for r in spread))
            for k in ("accuracy", "ratio")}
    rows.append(f"{target} | batch fits in the {len(spread)} presentation orders (min-max) | "
                f"| {'-'.join(str(m) for m in sorted({r['modes'] for r in spread}))} | "
                f"{span['accuracy'][0]:.4f}-{span['accuracy'][1]:.4f} | "
                f"{span['ratio'][0]:.4g}-{span['ratio'][1]:.4g} |")
    no_worse = (results["revise"]["accuracy"] >= span["accuracy"][0]
                and results["revise"]["ratio"] <= span["ratio"][1])
    share = runs["revise"][1] / refit
    # Signed, revise minus batch: the target is absolute, but a reader should see which
    # way a miss goes (the revised model can be the better one).
    d_acc = results["revise"]["accuracy"] - results["batch"]["accuracy"]
    d_ratio = results["revise"]["ratio"] - results["batch"]["ratio"]
    verdict = (
        f"{target}: revising took {share:.3f} of refitting after each block — "
        f"{'met' if share <= GOALS['ratio'] else 'NOT met'}; revised minus batch: accuracy "
        f"{d_acc:+.4f}, error ratio {d_ratio:+.4g} — "
        f"{'met' if max(abs(d_acc), abs(d_ratio)) <= GOALS['close'] else 'NOT met'}"
        f"{disagreements(runs['revise'][0], batch, test, test_facts, hard)}; the batch fits "
        f"of the {len(spread)} orders span accuracy {span['accuracy'][1] - span['accuracy'][0]:.4f}"
        f" and error ratio {span['ratio'][1] - span['ratio'][0]:.4g}; the revised model is "
        f"{'no worse' if no_worse else 'worse'} than the worst of them in both. "
        f"Pair updates: {runs['revise'][2]}.")
    return rows, verdict


def disagreements(revised, batch, test, facts, hard) -> str:
    """The test steps where the revised model and the batch fit pick different modes."""
    picks = revised.predict_mode(test, facts=facts), batch.predict_mode(test, facts=facts)
    differ = np.flatnonzero(picks[0] != picks[1])
    if not differ.size:
        return "; the two pick the same mode at every test step"
    col = revised.target_column_
    y = test.next_states[:, col]
    right = [np.abs(m.predict(test, facts=facts)[differ] - y[differ])
             <= 1e-9 for m in (revised, batch)]
    shown = differ[:MAX_LISTED]
    listed = ", ".join(
        f"{i} ({'hard, ' if revised.target == 'ball.vx' and hard[i] else ''}"
        f"{_whose(right[0][j], right[1][j])})" for j, i in enumerate(shown))
    more = f" and {differ.size - MAX_LISTED} more" if differ.size > MAX_LISTED else ""
    return (f"; they pick different modes at {differ.size} test step(s), {listed}{more} "
            "(step: whose pick gives the simulated value)")


def _whose(revised_right: bool, batch_right: bool) -> str:
    return {(True, True): "both", (True, False): "revised only",
            (False, True): "batch only", (False, False): "neither"}[revised_right, batch_right]


def _trapezoid(costs: dict[int, float], n: int) -> float:
    """The sum over k = 1..n of the refit cost after k blocks, from the measured points."""
    ks = sorted(costs)
    if len(ks) == n:
        return sum(costs.values())
    grid = np.arange(1, n + 1)
    return float(np.interp(grid, [0, *ks], [0.0, *(costs[k] for k in ks)]).sum())


if __name__ == "__main__":
    main()
