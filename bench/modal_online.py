"""Online updates of ModalModel: revising the classifier block by block, against refitting.

    nice python -m bench.modal_online [--every 1] [--quick]

Writes bench/results/modal_online.md (or the file --out names).

The protocol's 120 training blocks (seeds 0, 1, 2) in its first
presentation order are fed one block at a time to `ModalModel.partial_fit`
(`update="revise"`: each pair of modes keeps its FOIL clauses and revises
them) for ball.vx and ball.vy. Measured against it:

- refitting after each block: `ModalModel.fit` on all the blocks seen so
  far, after every block (with `--every K`, after every K-th block only,
  and the total for every block estimated by the trapezoid rule over the
  block counts: say so when quoting it);
- `update="retrain"`, the previous online rule (every pair learned afresh
  when the modes change or the labelled examples grew by 25%);
- a batch fit on all 120 blocks, whose test scores the online models must
  match: mode accuracy (against the learned mode that fits each test step
  best) and error ratio (MAE over no-change MAE; vx on its ramp and bounce
  steps, vy on all), on the protocol's 120 test blocks.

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

from foilkit.fileio import atomic_write
from modal import ModalModel, error_ratio
from modal.model import dataset_facts
from spatial import physics

TARGETS = ("ball.vx", "ball.vy")
GOALS = {"ratio": 0.2, "close": 0.001}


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
    parser.add_argument("--quick", action="store_true", help="10 configurations, for a smoke run")
    parser.add_argument("--out",
                        default=str(Path(__file__).parent / "results" / "modal_online.md"))
    args = parser.parse_args()
    configs = ["box-left/*"] if args.quick else None
    p = physics.protocol(configs=configs)
    order = [int(b) for b in p.orders[0]]
    blocks = {b: p.train.blocks([b]) for b in order}
    facts = {b: dataset_facts(blocks[b], "ball") for b in order}
    test, test_facts = p.test, dataset_facts(p.test, "ball")
    from bench.modal_model import hard_steps

    hard = hard_steps(physics.classify(test), test.states)["vx"]
    n = len(order)
    command = "python -m bench.modal_online " + " ".join(sys.argv[1:])
    lines = [
        "# bench.modal_online — revising ModalModel's classifier block by block", "",
        f"Command: `{command.strip()}` (written by the script).", "",
        f"Run {datetime.datetime.now(datetime.UTC):%Y-%m-%d %H:%M} UTC on {platform.node()}, "
        f"Python {platform.python_version()}; CPU seconds (time.process_time) of the updates, "
        "one BLAS/OpenMP thread, the machine shared with other work.", "",
        f"{n} training blocks (seeds 0, 1, 2, presentation order 0), fed one at a time; "
        f"test: the protocol's {len(test.block_ids)} test blocks (seeds 100-102).", "",
    ]
    table = ["| target | way | CPU s in all | modes | mode accuracy | error ratio |",
             "|---|---|---|---|---|---|"]
    verdicts = []
    for target in TARGETS:
        runs = {}
        for update in ("revise", "retrain"):
            model = ModalModel(target, update=update)
            total, outcomes = 0.0, {}
            for i, b in enumerate(order):
                step = model.fit if i == 0 else model.partial_fit
                seconds, _ = cpu(lambda step=step, b=b: step(blocks[b], facts=facts[b]))
                total += seconds
                for how in getattr(model.classifier_, "revised_", []) if update == "revise" \
                        and i else []:
                    outcomes[how] = outcomes.get(how, 0) + 1
            runs[update] = (model, total, outcomes)
        points = sorted({*range(args.every, n + 1, args.every), n})
        costs = {}
        batch = None
        for k in points:
            ids = order[:k]
            data = p.train.blocks(ids)
            rows = [f for b in ids for f in facts[b]]
            seconds, batch = cpu(lambda data=data, rows=rows, target=target:
                                 ModalModel(target).fit(data, facts=rows))
            costs[k] = seconds
        refit = _trapezoid(costs, n)
        estimated = "" if args.every == 1 else f" (estimated from {len(points)} refits)"
        results = {way: scores(m, test, test_facts, hard) for way, (m, _, _) in runs.items()}
        results["batch"] = scores(batch, test, test_facts, hard)
        for way, label, seconds in (("revise", "partial_fit, update='revise'",
                                     runs["revise"][1]),
                                    ("retrain", "partial_fit, update='retrain'",
                                     runs["retrain"][1]),
                                    ("batch", f"refit after each block{estimated}", refit)):
            r = results[way]
            table.append(f"| {target} | {label} | {seconds:.1f} | {r['modes']} | "
                         f"{r['accuracy']:.4f} | {r['ratio']:.4g} |")
        share = runs["revise"][1] / refit
        d_acc = abs(results["revise"]["accuracy"] - results["batch"]["accuracy"])
        d_ratio = abs(results["revise"]["ratio"] - results["batch"]["ratio"])
        verdicts += [
            f"- {target}: revising took {share:.3f} of refitting after each block "
            f"(target <= {GOALS['ratio']}) — {'met' if share <= GOALS['ratio'] else 'NOT met'}; "
            f"accuracy {d_acc:.4f} and error ratio {d_ratio:.4g} from the batch fit "
            f"(target <= {GOALS['close']} each, absolute) — "
            f"{'met' if max(d_acc, d_ratio) <= GOALS['close'] else 'NOT met'}. "
            f"Pair updates: {runs['revise'][2]}.",
        ]
        print(f"{target} done", file=sys.stderr)
    lines += table + ["", "Targets:", "", *verdicts, ""]
    atomic_write(Path(args.out), "\n".join(lines))
    print(f"wrote {args.out}", file=sys.stderr)


def _trapezoid(costs: dict[int, float], n: int) -> float:
    """The sum over k = 1..n of the refit cost after k blocks, from the measured points."""
    ks = sorted(costs)
    if len(ks) == n:
        return sum(costs.values())
    grid = np.arange(1, n + 1)
    return float(np.interp(grid, [0, *ks], [0.0, *(costs[k] for k in ks)]).sum())


if __name__ == "__main__":
    main()
