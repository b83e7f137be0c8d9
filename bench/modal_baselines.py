"""Speed and accuracy of the modal layer's numeric parts on the physics room.

    python -m bench.modal_baselines [--train-seeds 0 1 2] [--test-seeds 100 101 102]
                                    [--out bench/results/modal_baselines.md]

Simulates the paper's protocol scale (3 seeds x 40 configurations x 200 steps
= 24,000 training and as many test steps), then measures:

- FisherLDA: fit time, and predict time per example in batches and alone;
- LocallyWeightedRegression (k=300, d^-2, ball-centred): fit and predict time
  for 24,000 queries, split into neighbour search and local fits, brute force
  against cKDTree, and the error ratios next to the reference figures;
- SVM (quadratic kernel) and 1-NN mode classifiers on the ball-centred state:
  time and accuracy ("All" and "Hard" steps) and the error ratio they give.

Prints a markdown report and writes it to --out.
"""

from __future__ import annotations

import argparse
import os
import platform
import subprocess
import time
from collections.abc import Callable
from datetime import UTC, datetime
from pathlib import Path

import numpy as np

from foilkit.fileio import atomic_write
from modal.baseline_classifiers import (
    NearestNeighbourModeClassifier,
    SVMModeClassifier,
    true_modes,
)
from modal.baselines import LocallyWeightedRegression, NoChange
from modal.lda import DECISIONS, FisherLDA
from modal.metrics import accuracy, error_ratio

# Reference figures measured on a prototype of the same room (physics-room.md).
REFERENCE = {
    "lwr v'": (24.5, 4.03),
    "lwr v'-v": (4.06, 3.02),
    "svm": (1.34, 6.21),
    "nn": (30.4, 17.3),
    "svm acc vx": 0.833,
    "nn acc vx": 0.809,
}


def timed(fn: Callable[[], object], repeat: int = 1) -> tuple[float, object]:
    """Median wall time of ``repeat`` calls, and the last result."""
    times, result = [], None
    for _ in range(repeat):
        start = time.perf_counter()
        result = fn()
        times.append(time.perf_counter() - start)
    return float(np.median(times)), result


def cpu_timed(fn: Callable[[], object]) -> tuple[float, float, object]:
    """Wall and CPU (all threads) seconds of one call, and its result.

    The machine is shared: CPU time is the steadier figure when others load it.
    """
    wall, cpu = time.perf_counter(), time.process_time()
    result = fn()
    return time.perf_counter() - wall, time.process_time() - cpu, result


def machine() -> str:
    free = subprocess.run(["free", "-h"], capture_output=True, text=True).stdout.strip()
    threads = os.environ.get("OPENBLAS_NUM_THREADS", "unset (OpenBLAS uses every core)")
    load = " ".join(f"{x:.1f}" for x in os.getloadavg())
    return (
        f"{datetime.now(UTC):%Y-%m-%d %H:%M} UTC, {platform.processor() or platform.machine()}, "
        f"nproc {os.cpu_count()}, numpy {np.__version__}, OPENBLAS_NUM_THREADS {threads}, "
        f"load average at the start {load} (the machine is shared)\n\n```\n{free}\n```"
    )


class Room:
    """Train and test data of the room with the columns the baselines need."""

    def __init__(self, train_seeds: list[int], test_seeds: list[int]) -> None:
        from spatial import physics

        self.physics = physics
        self.train = physics.generate(train_seeds)
        self.test = physics.generate(test_seeds)
        lay = self.train.layout
        self.vx, self.vy = lay.index("ball", "vx"), lay.index("ball", "vy")
        self.center = (lay.index("ball", "x"), lay.index("ball", "y"))
        self.positions = [(lay.index(o.name, "x"), lay.index(o.name, "y")) for o in lay]
        self.modes = {}
        for name, ds in (("train", self.train), ("test", self.test)):
            cand = physics.predict(ds.states)
            for model, col in (("vx", self.vx), ("vy", self.vy)):
                self.modes[name, model] = true_modes(cand[model], ds.next_states[:, col])
        self.candidates = physics.predict(self.test.states)
        # The paper's "hard" vx steps: ramp and vertical-bounce modes.
        self.hard = self.modes["test", "vx"] != 0

    def target(self, split: str, model: str) -> np.ndarray:
        ds = self.train if split == "train" else self.test
        return ds.next_states[:, self.vx if model == "vx" else self.vy]


def bench_lda(room: Room, lines: list[str]) -> None:
    X = room.train.states
    # A real numeric split: the vy model's flat vs flying steps.
    modes = room.modes["train", "vy"]
    keep = modes != 2
    X, y = X[keep], modes[keep] == 0
    Xt = room.test.states
    lines += [
        "## FisherLDA",
        "",
        f"Fit on {len(X)} room states ({X.shape[1]} columns), vy flat vs flying; "
        "predict on the 24,000 test states.",
        "",
        "| rule | fit ms | batch 24,000: µs/example | batch 100: µs/example | one row: µs |",
        "|---|---|---|---|---|",
    ]
    for decision in DECISIONS:
        t_fit, lda = timed(lambda d=decision: FisherLDA(d).fit(X, y), repeat=5)
        t_big, _ = timed(lambda lda=lda: lda.predict(Xt), repeat=7)
        t_100, _ = timed(lambda lda=lda: lda.predict(Xt[:100]), repeat=50)
        t_one, _ = timed(lambda lda=lda: lda.predict(Xt[:1]), repeat=200)
        lines.append(
            f"| {decision} | {t_fit * 1e3:.1f} | {t_big / len(Xt) * 1e6:.3f} | "
            f"{t_100 / 100 * 1e6:.2f} | {t_one * 1e6:.1f} |"
        )
    lines.append("")


def ratios(room: Room, pred_vx: np.ndarray, pred_vy: np.ndarray) -> tuple[float, float]:
    prev = room.test.states
    rx = error_ratio(room.target("test", "vx"), pred_vx, prev[:, room.vx], mask=room.hard)
    ry = error_ratio(room.target("test", "vy"), pred_vy, prev[:, room.vy])
    return rx, ry


def bench_lwr(room: Room, lines: list[str]) -> None:
    X, Xt = room.train.states, room.test.states
    Y = np.c_[room.target("train", "vx"), room.target("train", "vy")]
    groups = room.train.block
    common = {"k": 300, "power": 2.0, "center": room.center, "positions": room.positions}
    lines += [
        "## Locally weighted regression (k = 300, d⁻², ball-centred)",
        "",
        f"{len(X)} training rows ({len(np.unique(groups))} blocks), {len(Xt)} queries, "
        "both targets (vx', vy') in one call. Wall seconds (CPU seconds, all threads).",
        "",
        "| variant | ridge chosen (vx, vy) | fit s | predict s | neighbours s | local fits s | "
        "ratio vx (hard) | ratio vy | reference vx / vy |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    variants = (
        ("plain WLS, target v'", {"ridge": 1e-10}, REFERENCE["lwr v'"]),
        ("ridge by validation, target v'", {}, REFERENCE["lwr v'"]),
        (
            "ridge by validation, target v' − v",
            {"offset_column": [room.vx, room.vy]},
            REFERENCE["lwr v'-v"],
        ),
    )
    for label, extra, ref in variants:
        lwr = LocallyWeightedRegression(**common, **extra)
        fit_wall, fit_cpu, lwr = cpu_timed(lambda m=lwr: m.fit(X, Y, groups=groups))
        wall, cpu, pred = cpu_timed(lambda m=lwr: m.predict(Xt))
        rx, ry = ratios(room, pred[:, 0], pred[:, 1])
        chosen = ", ".join(f"{r:g}" for r in lwr.ridge_)
        lines.append(
            f"| {label} | {chosen} | {fit_wall:.1f} ({fit_cpu:.1f}) | {wall:.1f} ({cpu:.1f}) | "
            f"{lwr_split(lwr, Xt)} | {rx:.3g} | {ry:.3g} | {ref[0]} / {ref[1]} |"
        )
    n_q = 3000
    scale = len(Xt) / n_q
    search = []
    preds = {}
    for name, kwargs in (
        ("brute force", {"algorithm": "brute"}),
        ("cKDTree, all cores", {"algorithm": "kd_tree"}),
        ("cKDTree, one core", {"algorithm": "kd_tree", "workers": 1}),
    ):
        lwr = LocallyWeightedRegression(**common, ridge=1e-10, **kwargs).fit(X, Y)
        Q = lwr._centred(Xt[:n_q])[:, lwr.columns_]
        wall, cpu, idx = cpu_timed(
            lambda m=lwr, Q=Q: [
                m._neighbours(Q[i : i + m.chunk_size], m.k) for i in range(0, n_q, m.chunk_size)
            ]
        )
        preds[name] = np.sort(np.concatenate(idx), axis=1)
        search.append(f"{name} {wall * scale:.1f} s ({cpu * scale:.1f} s CPU)")
    same = np.mean(np.all(preds["brute force"] == preds["cKDTree, all cores"], axis=1))
    lines += [
        "",
        f"Neighbour search alone for {len(Xt)} queries (measured on {n_q}, scaled): "
        + "; ".join(search)
        + f". Brute force and the tree return the same 300 neighbours for {same:.2%} of queries.",
        "",
    ]
    row = []
    for n in (2400, 12000, len(X)):
        lwr = LocallyWeightedRegression(**common)
        fit_wall, _, _ = cpu_timed(lambda m=lwr, n=n: m.fit(X[:n], Y[:n], groups=groups[:n]))
        wall, cpu, _ = cpu_timed(lambda m=lwr: m.predict(Xt[:n_q]))
        row.append(f"| {n} | {fit_wall:.1f} | {wall * scale:.1f} ({cpu * scale:.1f}) |")
    lines += [
        "Cost against the training-set size (validated ridge, both targets, "
        f"{len(Xt)} queries scaled from {n_q}):",
        "",
        "| training rows | fit s (with validation) | predict s (CPU) |",
        "|---|---|---|",
        *row,
        "",
    ]


def lwr_split(lwr: LocallyWeightedRegression, Xt: np.ndarray) -> str:
    """Wall seconds of neighbour search and of the local fits over the whole query set."""
    Q = lwr._centred(Xt)[:, lwr.columns_]
    k = min(lwr.k, lwr.X_.shape[0])
    ridges = np.unique(lwr.ridge_)
    t_nb = t_fit = 0.0
    for start in range(0, len(Q), lwr.chunk_size):
        q = Q[start : start + lwr.chunk_size]
        t, idx = timed(lambda q=q: lwr._neighbours(q, k))
        t_nb += t
        t_fit += timed(lambda q=q, idx=idx: lwr._local_fits(q, idx, ridges))[0]
    return f"{t_nb:.1f} | {t_fit:.1f}"


def bench_classifiers(room: Room, lines: list[str]) -> None:
    X, Xt = room.train.states, room.test.states
    lines += [
        "## Mode classifiers on the ball-centred state (trained on true modes)",
        "",
        f"Trained on all {len(X)} training steps, tested on {len(Xt)}. Wall seconds (CPU seconds).",
        "",
        "| classifier | model | fit s | predict s | accuracy all | accuracy hard | "
        "error ratio | reference |",
        "|---|---|---|---|---|---|---|---|",
    ]
    makers = {
        "SVM poly 2": lambda: SVMModeClassifier(center=room.center, positions=room.positions),
        "1-NN": lambda: NearestNeighbourModeClassifier(
            center=room.center, positions=room.positions
        ),
    }
    refs = {
        ("SVM poly 2", "vx"): f"ratio {REFERENCE['svm'][0]}, acc {REFERENCE['svm acc vx']}",
        ("SVM poly 2", "vy"): f"ratio {REFERENCE['svm'][1]}",
        ("1-NN", "vx"): f"ratio {REFERENCE['nn'][0]}, acc {REFERENCE['nn acc vx']}",
        ("1-NN", "vy"): f"ratio {REFERENCE['nn'][1]}",
    }
    for name, make in makers.items():
        for model in ("vx", "vy"):
            fit_wall, fit_cpu, clf = cpu_timed(
                lambda m=model, make=make: make().fit(X, room.modes["train", m])
            )
            wall, cpu, pred = cpu_timed(lambda clf=clf: clf.predict(Xt))
            true = room.modes["test", model]
            hard = room.hard if model == "vx" else true != 1
            value = room.candidates[model][np.arange(len(Xt)), pred]
            col = room.vx if model == "vx" else room.vy
            mask = room.hard if model == "vx" else None
            ratio = error_ratio(room.target("test", model), value, Xt[:, col], mask=mask)
            lines.append(
                f"| {name} | {model} | {fit_wall:.1f} ({fit_cpu:.1f}) | {wall:.1f} ({cpu:.1f}) | "
                f"{accuracy(true, pred):.3f} | "
                f"{accuracy(true, pred, mask=hard):.3f} | {ratio:.3g} | {refs[name, model]} |"
            )
    lines += [
        "",
        "Hard steps: vx ramp and vertical-bounce modes (as the paper's Figure 6); "
        "for vy, the non-flying modes. Error ratio: vx on hard steps, vy on all.",
        "",
    ]


SECTIONS = {"lda": bench_lda, "lwr": bench_lwr, "classifiers": bench_classifiers}


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--train-seeds", type=int, nargs="+", default=[0, 1, 2])
    parser.add_argument("--test-seeds", type=int, nargs="+", default=[100, 101, 102])
    parser.add_argument("--out", type=Path, default=Path("bench/results/modal_baselines.md"))
    parser.add_argument(
        "--sections", nargs="+", choices=SECTIONS, default=list(SECTIONS), help="what to run"
    )
    args = parser.parse_args(argv)
    t_data, room = timed(lambda: Room(args.train_seeds, args.test_seeds))
    prev = room.test.states
    base_vx = NoChange(room.vx).fit(prev).predict(prev)
    base_vy = NoChange(room.vy).fit(prev).predict(prev)
    lines = [
        "# modal baselines: LDA, LWR, SVM and 1-NN on the physics room",
        "",
        machine(),
        "",
        f"Data: train seeds {args.train_seeds}, test seeds {args.test_seeds}, "
        f"{len(room.train)} / {len(room.test)} steps, {room.train.states.shape[1]} state "
        f"columns; simulated in {t_data:.1f} s. Hard vx test steps: {int(room.hard.sum())} "
        f"({room.hard.mean():.1%}). No-change MAE: vx (hard) "
        f"{np.mean(np.abs(room.target('test', 'vx') - base_vx)[room.hard]):.3g}, vx (all) "
        f"{np.mean(np.abs(room.target('test', 'vx') - base_vx)):.3g}, vy "
        f"{np.mean(np.abs(room.target('test', 'vy') - base_vy)):.3g}.",
        "",
    ]
    for name in args.sections:
        SECTIONS[name](room, lines)
    text = "\n".join(lines)
    print(text)
    args.out.parent.mkdir(parents=True, exist_ok=True)
    atomic_write(args.out, text)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
