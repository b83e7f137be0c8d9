"""Rollout benchmark: `modal.Dynamics` rolled 1,000 steps forward against the simulator.

    nice python -m bench.rollout [--sets A,B,C] [--dev] [--train-steps 200] [--quick]

Writes bench/results/rollout.md (or the file --out names).

Data, one run per held-out seed set of the frozen protocol
(`spatial.physics.HELDOUT`, sets A, B and C, never used while developing):
training on the set's three training seeds (the 40 configurations each,
200 steps a block; `--train-steps` runs the same blocks longer), testing on
its first test seed: the 40 configurations run for 1,000 steps, started
from the state each block starts from; the truth is the simulator (pymunk),
step for step. Development used training seeds `TRAIN_SEEDS` (0, 1, 2) with
test seeds 201, 202 and 100 (`--dev` runs those).

Models, each rolled forward from the block's first state with nothing but
its own predictions:

- `modal.Dynamics` (the ball's vx and vy as the paper's modal models, its x
  and y learned as modes of the next velocity), facts recomputed from every
  predicted state, with its default settings (`modal.dynamics.MODEL_DEFAULTS`, chosen
  on the development seeds below);
- no change: every state stays the start;
- HistGradientBoosting on raw + facts (scikit-learn): one regressor per
  velocity, of the change vx' - vx (vy' - vy), on the raw state and one 0/1
  feature per (relation, object, direction) of the ball's spatial facts
  (`intersect(ball,floor)`, `on_top(ball,box)`, ...); positions integrated
  as x' = x + dt * vx' with the room's dt (the rule the recorded data
  follow to rounding), facts recomputed from every predicted state.

Scored: the distance between the predicted and the simulated ball position
after 100 and 1,000 steps (mean over the 40 blocks, mm); blocks within 1 µm
at step 1,000, and at every step up to it; CPU steps per second of the
rollout (40 blocks side by side, and one block alone).
"""

from __future__ import annotations

import argparse
import datetime
import platform
import statistics
import sys
import time
from pathlib import Path

import numpy as np

from foilkit.fileio import atomic_write
from modal import Dynamics
from modal.dynamics import MODEL_DEFAULTS
from spatial import PREDICATES, block_facts
from spatial.physics import CONSTANTS, HELDOUT, TRAIN_SEEDS, fingerprint, generate

DEVELOPMENT = ((TRAIN_SEEDS, 201), (TRAIN_SEEDS, 202), (TRAIN_SEEDS, 100))
STEPS = 1000
EXACT = 1e-6
TARGETS = {"error_mm": 0.5, "factor": 10.0, "exact": 35, "speed": 20000}


def truth_paths(test) -> tuple[np.ndarray, np.ndarray]:
    """Start states (blocks, d) and simulated trajectories (blocks, steps + 1, d)."""
    paths = []
    for b in test.block_ids:
        rows = test.block == b
        paths.append(np.vstack([test.states[rows], test.next_states[rows][-1:]]))
    paths = np.stack(paths)
    return paths[:, 0].copy(), paths


class FactFeatures:
    """0/1 columns, one per (relation, object, direction) of the ball's facts."""

    def __init__(self, layout, focus: str = "ball") -> None:
        self.layout, self.focus = layout, focus
        others = [n for n in layout.names if n != focus]
        self.names = [f"{p.name}({a},{b})" for p in PREDICATES for o in others
                      for a, b in ((focus, o), (o, focus))]
        self.index = {name: i for i, name in enumerate(self.names)}

    def __call__(self, states: np.ndarray) -> np.ndarray:
        out = np.zeros((len(states), len(self.names)))
        for i, fs in enumerate(block_facts(states, self.layout, self.focus)):
            for atom in fs:
                if atom.arity == 2:
                    j = self.index.get(str(atom))
                    if j is not None:
                        out[i, j] = 1.0
        return out


class BoostedVelocities:
    """The practitioner's baseline: HistGradientBoosting of each velocity's change."""

    def __init__(self, layout, seed: int = 0) -> None:
        self.layout = layout
        self.features = FactFeatures(layout)
        self.vx, self.vy = layout.index("ball", "vx"), layout.index("ball", "vy")
        self.x, self.y = layout.index("ball", "x"), layout.index("ball", "y")
        self.seed = seed

    def fit(self, data) -> BoostedVelocities:
        from sklearn.ensemble import HistGradientBoostingRegressor

        F = self._inputs(data.states)
        self.models = []
        for col in (self.vx, self.vy):
            model = HistGradientBoostingRegressor(random_state=self.seed)
            model.fit(F, data.next_states[:, col] - data.states[:, col])
            self.models.append(model)
        return self

    def _inputs(self, states: np.ndarray) -> np.ndarray:
        return np.hstack([states, self.features(states)])

    def rollout(self, starts: np.ndarray, n: int) -> np.ndarray:
        out = np.empty((len(starts), n + 1, starts.shape[1]))
        out[:, 0] = S = starts.copy()
        dt = CONSTANTS.dt
        for t in range(n):
            F = self._inputs(S)
            S = S.copy()
            S[:, self.vx] += self.models[0].predict(F)
            S[:, self.vy] += self.models[1].predict(F)
            S[:, self.x] += dt * S[:, self.vx]
            S[:, self.y] += dt * S[:, self.vy]
            out[:, t + 1] = S
        return out


class NoChange:
    def rollout(self, starts: np.ndarray, n: int) -> np.ndarray:
        return np.repeat(starts[:, None, :], n + 1, axis=1)


def scores(pred: np.ndarray, truth: np.ndarray, layout) -> dict:
    x, y = layout.index("ball", "x"), layout.index("ball", "y")
    err = np.hypot(pred[:, :, x] - truth[:, :, x], pred[:, :, y] - truth[:, :, y])
    return {
        "at100": float(err[:, 100].mean() * 1e3),
        "at1000": float(err[:, STEPS].mean() * 1e3),
        "exact": int((err[:, STEPS] < EXACT).sum()),
        "exact_all": int((err[:, : STEPS + 1].max(axis=1) < EXACT).sum()),
        "first_off": [int(np.argmax(e >= EXACT)) if (e >= EXACT).any() else -1 for e in err],
    }


def cpu(fn):
    start = time.process_time()
    value = fn()
    return time.process_time() - start, value


def main() -> None:
    from threadpoolctl import threadpool_limits

    # One thread for every library: OpenMP's idle threads spin on a shared machine
    # and bill CPU seconds that do no work.
    with threadpool_limits(1):
        run()


def run() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sets", default=",".join(HELDOUT),
                        help="held-out seed sets to run (default: all, A,B,C)")
    parser.add_argument("--dev", action="store_true",
                        help="the development seeds instead (train 0-2; test 201, 202, 100)")
    parser.add_argument("--train-steps", type=int, default=200,
                        help="steps of each training block (200, the protocol's)")
    parser.add_argument("--quick", action="store_true",
                        help="a smoke run: 8 configurations, 200 steps, one set")
    parser.add_argument("--out", default=str(Path(__file__).parent / "results" / "rollout.md"))
    args = parser.parse_args()
    if args.dev:
        runs = [(f"development (test seed {test})", train, test) for train, test in DEVELOPMENT]
    else:
        runs = [(f"held-out {HELDOUT[n].name}", HELDOUT[n].train, HELDOUT[n].test[0])
                for n in args.sets.split(",")]
    configs = None if not args.quick else ["box-left/*-bounce-*", "box-right/wall-left"]
    if args.quick:
        runs = runs[:1]
    command = "python -m bench.rollout " + " ".join(sys.argv[1:])
    lines = [f"# bench.rollout — modal.Dynamics rolled {STEPS:,} steps against the simulator",
             "", f"Command: `{command.strip()}` (written by the script).", ""]
    lines += [
        f"Run {datetime.datetime.now(datetime.UTC):%Y-%m-%d %H:%M} UTC on {platform.node()}, "
        f"Python {platform.python_version()}, numpy {np.__version__}; CPU seconds "
        "(time.process_time), the machine shared with other work. Protocol fingerprint "
        f"`{fingerprint()[:16]}`.", "",
        f"{'All 40' if configs is None else 'Some'} configurations, {args.train_steps} "
        f"training steps a block, {STEPS:,} test steps a block. "
        + ("Development seeds: tuned on, not held out. " if args.dev else
           "Held-out sets: training on the set's training seeds, testing on its first "
           "test seed. ")
        + f"Dynamics settings: the defaults (`Dynamics()`: every model with "
        f"`{MODEL_DEFAULTS}` over ModalModel's own).", "",
    ]
    steps = STEPS if not args.quick else 200
    table = ["| seeds | model | mean position error at 100 / 1,000 steps (mm) "
             "| blocks exact (< 1 µm) at 1,000 | exact all the way | rollout steps/s CPU "
             "(40 side by side / 1 alone) |", "|---|---|---|---|---|---|"]
    summary: dict[str, list[dict]] = {}
    fits = []
    for label, train_seeds, seed in runs:
        train = generate(list(train_seeds), configs=configs, steps=args.train_steps)
        fit_dyn, dynamics = cpu(lambda train=train: Dynamics().fit(train))
        fit_hgb, boosted = cpu(lambda train=train: BoostedVelocities(train.layout).fit(train))
        fits.append(f"{label} (train {list(train_seeds)}, test {seed}): Dynamics "
                    f"{fit_dyn:.1f}, HistGradientBoosting {fit_hgb:.1f}")
        models = {"modal.Dynamics": dynamics, "no change": NoChange(),
                  "HistGradientBoosting on raw + facts": boosted}
        test = generate([seed], configs=configs, steps=steps)
        starts, truth = truth_paths(test)
        for name, model in models.items():
            seconds, pred = cpu(lambda model=model, starts=starts: model.rollout(starts, steps))
            s = scores(pred, truth, test.layout) if steps == STEPS else _short(pred, truth, test)
            rate = len(starts) * steps / seconds if seconds > 0 else float("inf")
            one = ""
            if name != "no change":
                single, _ = cpu(lambda model=model, starts=starts: model.rollout(starts[:1], 200))
                s["single"] = 200 / single
                one = f" / {s['single']:,.0f}"
            s["speed"] = rate
            summary.setdefault(name, []).append(s)
            table.append(f"| {label}: {seed} | {name} | {s['at100']:.4g} / {s['at1000']:.4g} | "
                         f"{s['exact']} of {len(starts)} | {s['exact_all']} | "
                         f"{rate:,.0f}{one} |")
        print(f"{label} done", file=sys.stderr)
    lines += ["Fit CPU seconds: " + "; ".join(fits) + ".", ""]
    lines += table + [""]
    lines += verdict(summary, len(starts))
    off = summary["modal.Dynamics"]
    lines += ["", "First step off by 1 µm or more, per block (-1: never), modal.Dynamics:", ""]
    for (label, _, seed), s in zip(runs, off, strict=True):
        lines.append(f"- {label}, seed {seed}: {s['first_off']}")
    lines += ["", f"The learned dynamics ({runs[-1][0]}):", "", "```", str(dynamics), "```",
              ""]
    atomic_write(Path(args.out), "\n".join(lines))
    print(f"wrote {args.out}", file=sys.stderr)


def _short(pred, truth, test) -> dict:
    x, y = test.layout.index("ball", "x"), test.layout.index("ball", "y")
    err = np.hypot(pred[:, :, x] - truth[:, :, x], pred[:, :, y] - truth[:, :, y])
    return {"at100": float(err[:, 100].mean() * 1e3), "at1000": float(err[:, -1].mean() * 1e3),
            "exact": int((err[:, -1] < EXACT).sum()),
            "exact_all": int((err.max(axis=1) < EXACT).sum()), "first_off": []}


def verdict(summary: dict[str, list[dict]], blocks: int) -> list[str]:
    """The issue's targets against the medians over the test sets, each met or not."""
    ours = summary["modal.Dynamics"]
    med = {k: statistics.median(s[k] for s in ours) for k in ("at1000", "exact", "speed")}
    baselines = {n: statistics.median(s["at1000"] for s in v) for n, v in summary.items()
                 if n != "modal.Dynamics"}
    best = min(baselines, key=baselines.get)
    factor = baselines[best] / med["at1000"] if med["at1000"] > 0 else float("inf")
    worst = {"at1000": max(s["at1000"] for s in ours), "exact": min(s["exact"] for s in ours),
             "speed": min(s["speed"] for s in ours)}

    def met(ok: bool) -> str:
        return "met" if ok else "NOT met"

    return [
        "Targets (medians over the seed sets; the worst set in brackets):", "",
        f"- mean position error at 1,000 steps <= {TARGETS['error_mm']} mm: "
        f"{med['at1000']:.4g} mm ({worst['at1000']:.4g}) — "
        f"{met(med['at1000'] <= TARGETS['error_mm'])}",
        f"- >= {TARGETS['factor']:g}x lower than the best baseline ({best}, "
        f"{baselines[best]:.4g} mm): {factor:,.0f}x — {met(factor >= TARGETS['factor'])}",
        f"- >= {TARGETS['exact']} of {blocks} blocks exact to 1 µm at 1,000 steps: "
        f"{med['exact']:g} ({worst['exact']}) — {met(med['exact'] >= TARGETS['exact'])}",
        f"- rollout >= {TARGETS['speed']:,} steps/s: {med['speed']:,.0f} steps/s with "
        f"{blocks} blocks side by side ({worst['speed']:,.0f}) — "
        f"{met(med['speed'] >= TARGETS['speed'])}; one block alone: "
        f"{statistics.median(s['single'] for s in ours):,.0f} steps/s",
    ]


if __name__ == "__main__":
    main()
