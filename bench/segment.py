"""Benchmark of the EM segmenter on a physics-like training set.

    python -m bench.segment [--blocks 120] [--steps 200] [--seed 0] [--room train.npz]
    python -m bench.segment --report bench/results/segment.md

The data imitate the paper's room (see shared/reference/physics-room.md):
120 blocks of 200 steps of a ball under the exact linear modes measured in
pymunk (free flight, wall bounce, floor/box bounce and rolling, ramp), in
shuffled block order, with a few steps that match no mode. Each dimension
(vx', vy') is segmented online, row by row, with the thesis' RANSAC search
(the default: samples of 3 to 6 rows), with the thesis' RANSAC (samples of
6) and with the original's subset search; then single online updates that
fit an existing mode are timed. With `--room FILE` (a dataset written by
`foilkit world`) the same runs use the real pymunk room, on the ball's own
columns (x, y, rotation, sx, sy, vx, vy), or with `--whole-state` on all 37
columns of the state (the paper's choice); `--sigma2` and `--fit-threshold`
override the original's 1e-10 and 1e-4. `--report FILE` runs all of it (the
room simulated from held-out seeds) and writes the results file. Every run
tells the segmenter each row's episode, its trajectory, as `ModalModel` does
(`modal.segment.trajectory_episodes`).
"""

from __future__ import annotations

import argparse
import statistics
import time
from pathlib import Path

import numpy as np

import modal.segment as segment_module
from modal.segment import Segmenter, trajectory_episodes

DT = 1e-4
GRAVITY = 9.8
RESTITUTION = 0.81
SLOPE_NORMAL = np.array([1.0, 2.0]) / np.sqrt(5.0)
RAMP_A = np.eye(2) - (1.0 + RESTITUTION) * np.outer(SLOPE_NORMAL, SLOPE_NORMAL)
RAMP_B = (np.eye(2) - np.outer(SLOPE_NORMAL, SLOPE_NORMAL)) @ np.array([0.0, -GRAVITY * DT])
FEATURES = (
    "ball_x", "ball_y", "ball_rot", "ball_sx", "ball_sy", "vx", "vy",
    "box_x", "box_y", "box_rot", "box_sx", "box_sy",
    "ramp_x", "ramp_y", "ramp_rot", "ramp_sx", "ramp_sy",
)  # fmt: skip
# Block kinds and how many of the 120 blocks each gets (scaled for other sizes).
KINDS = {"wall": 50, "floor": 40, "ramp": 15, "roll": 10, "fly": 5}


def step(kind: str, v: np.ndarray) -> np.ndarray:
    """The next velocity under one of the room's modes."""
    vx, vy = v
    if kind == "fly":
        return np.array([vx, vy - GRAVITY * DT])
    if kind == "wall":
        return np.array([-RESTITUTION * vx, vy - GRAVITY * DT])
    if kind == "floor":
        return np.array([vx, -RESTITUTION * vy])
    if kind == "ramp":
        return RAMP_A @ v + RAMP_B
    raise ValueError(kind)


def block(kind: str, steps: int, rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
    """One block: states (steps x features) and next velocities (steps x 2)."""
    speed = rng.uniform(0.05, 0.3)
    angle = rng.uniform(0, 2 * np.pi)
    v = speed * np.array([np.cos(angle), np.sin(angle)])
    hit = int(rng.integers(20, 150))
    if kind == "wall":
        v[0] = np.copysign(max(abs(v[0]), 0.05), v[0])
    if kind == "floor":
        v[1] = -max(abs(v[1]), 0.05)
    if kind == "roll":
        v[1] = 0.0
    if kind == "ramp":
        tangent = np.array([2.0, -1.0]) / np.sqrt(5.0)
        v = rng.uniform(0.05, 0.3) * tangent - rng.uniform(0.01, 0.1) * SLOPE_NORMAL
    pos = rng.uniform(0.1, 0.9, size=2)
    radius = rng.uniform(0.02, 0.05)
    box = [*rng.uniform(0.3, 0.8, size=2), 0.0, *rng.uniform([0.15, 0.1], [0.2, 0.2])]
    h = rng.uniform(0.15, 0.22)
    ramp = [h, h / 2, 0.0, 2 * h, h]
    states, targets = [], []
    for t in range(steps):
        if kind in ("wall", "floor"):
            mode = kind if t == hit else "fly"
        elif kind == "roll":
            mode = "floor"
        else:
            mode = kind
        nxt = step(mode, v)
        states.append([*pos, 0.0, radius, radius, *v, *box, *ramp])
        targets.append(nxt)
        pos = pos + nxt * DT
        v = nxt
    return np.array(states), np.array(targets)


def training_set(
    blocks: int = 120, steps: int = 200, noise: int = 10, seed: int = 0
) -> tuple[np.ndarray, np.ndarray]:
    """States X and next velocities Y (columns vx', vy') in shuffled block order."""
    rng = np.random.default_rng(seed)
    kinds = [k for k, count in KINDS.items() for _ in range(round(count * blocks / 120))]
    kinds = [kinds[i] for i in rng.permutation(len(kinds))]
    parts = [block(kind, steps, rng) for kind in kinds]
    X = np.vstack([p[0] for p in parts])
    Y = np.vstack([p[1] for p in parts])
    # Steps that match no mode (the box-vertex hits of the real room).
    for i in rng.choice(len(X), size=noise, replace=False):
        Y[i] = rng.uniform(-0.3, 0.3, size=2)
    return X, Y


# The variants measured: the default, the thesis' RANSAC, the original's
# search, and the original's search with its order of ties.
VARIANTS = {
    "ransac": {},
    "thesis": {"ransac_min_sample": 6},
    "subset": {"search": "subset"},
    "original": {"search": "subset", "prefer_larger": False},
}
BALL = ("x", "y", "rotation", "sx", "sy", "vx", "vy")


def timed_search():
    """Wrap the segmenter's mode search to record (noise examples, seconds) of every call."""
    original = segment_module.search_new_mode
    durations: list[tuple[int, float]] = []

    def wrapper(X, *args, **kwargs):
        start = time.perf_counter()
        try:
            return original(X, *args, **kwargs)
        finally:
            durations.append((X.shape[0], time.perf_counter() - start))

    segment_module.search_new_mode = wrapper
    return durations, lambda: setattr(segment_module, "search_new_mode", original)


def room_set(source, whole: bool) -> tuple[np.ndarray, np.ndarray, tuple[str, ...]]:
    """States (the ball's columns, or all), next (vx, vy) and column names of a
    `spatial.physics.Dataset` or the file of one."""
    from spatial.physics.dataset import Dataset

    ds = Dataset.load(source) if isinstance(source, str | Path) else source
    if whole:
        names = tuple(p if o == "ball" else f"{o}_{p}" for o, p in ds.layout.columns)
        cols = list(range(len(names)))
    else:
        names, cols = BALL, [ds.layout.index("ball", p) for p in BALL]
    targets = [ds.layout.index("ball", p) for p in ("vx", "vy")]
    return ds.states[:, cols], ds.next_states[:, targets], names


def run(
    variant: str, X: np.ndarray, y: np.ndarray, target: str, names: tuple[str, ...], **kw
) -> dict:
    durations, restore = timed_search()
    seg = Segmenter(feature_names=names, target_name=target, **VARIANTS[variant], **kw)
    # Each row's trajectory, as ModalModel tells its segmenter.
    groups = trajectory_episodes(X[:, names.index(target.rstrip("'"))], y)
    start_wall, start_cpu = time.perf_counter(), time.process_time()
    try:
        for i in range(X.shape[0]):
            seg.partial_fit(X[i : i + 1], y[i : i + 1], groups[i : i + 1])
    finally:
        restore()
    wall, cpu = time.perf_counter() - start_wall, time.process_time() - start_cpu
    seconds = [t for _, t in durations]
    return {
        "seg": seg,
        "wall": wall,
        "cpu": cpu,
        "searches": len(durations),
        "search_median": statistics.median(seconds) if seconds else 0.0,
        "search_max": max(seconds, default=0.0),
        "search_total": sum(seconds),
        "pool_max": max((n for n, _ in durations), default=0),
    }


def update_cost(seg: Segmenter, X: np.ndarray, y: np.ndarray, count: int = 2000) -> float:
    """Median seconds of one `partial_fit` row that an existing mode fits."""
    fits = np.flatnonzero(seg.true_modes(X, y) >= 0)[:count]
    times = []
    for i in fits:
        start = time.perf_counter()
        seg.partial_fit(X[i : i + 1], y[i : i + 1])
        times.append(time.perf_counter() - start)
    return statistics.median(times)


# The segmenter was developed on the room of seeds 0-2; the report uses these.
REPORT_SEEDS = (7001, 7002, 7003)
# Tolerances matched to the room's exact formulas, for the whole state.
TIGHT = {"sigma2": 1e-22, "fit_threshold": 1e-10}
COLUMNS = (
    "| variant | dim | CPU s | wall s | modes | noise left | searches | search median / max ms "
    "| largest noise pool | fitting update ms |",
    "|---|---|---|---|---|---|---|---|---|---|",
)


def measured(method, X, Y, X_test, Y_test, names, label="", **kw) -> tuple[list[str], list[str]]:
    """Table rows and the modes found (members, equation) of one variant, both dimensions."""
    rows, modes, method_name = [], [], f"{method} {label}".strip()
    for d, target in enumerate(("vx'", "vy'")):
        r = run(method, X, Y[:, d], target, names, **kw)
        seg = r["seg"]
        noise = int(np.count_nonzero(seg.labels_ == -1))
        # Before the timed updates, which add their rows to the modes.
        modes += [f"[{method_name}] {len(m.members_):6d}  {m}" for m in seg.modes_]
        found = len(seg.modes_)
        upd = update_cost(seg, X_test, Y_test[:, d])
        rows.append(
            f"| {method_name} | {target} | {r['cpu']:.2f} | {r['wall']:.1f} | {found} "
            f"| {noise} | {r['searches']} | {r['search_median'] * 1e3:.1f} / "
            f"{r['search_max'] * 1e3:.0f} | {r['pool_max']} | {upd * 1e3:.3f} |"
        )
    return rows, modes


def section(title: str, text: str, runs: list[tuple[list[str], list[str]]]) -> list[str]:
    rows = [row for r, _ in runs for row in r]
    modes = [mode for _, m in runs for mode in m]
    return ["", f"## {title}", "", text, "", *COLUMNS, *rows, "",
            "Modes found (members, equation):", "", "```", *modes, "```"]


def report(out: Path, variants: list[str], seed: int) -> None:
    import os
    import platform
    from datetime import UTC, datetime

    from spatial.physics import classify, generate, summary

    load = os.getloadavg()
    lines = [
        "# bench.segment — EM segmentation into linear modes",
        "",
        f"Written by `python -m bench.segment --report {out}` on "
        f"{datetime.now(UTC):%Y-%m-%d %H:%M} UTC; {os.cpu_count()} cores, Python "
        f"{platform.python_version()}, numpy {np.__version__}; load average "
        f"{load[0]:.1f} / {load[1]:.1f} / {load[2]:.1f} at the start (a shared machine: CPU "
        "seconds are the figure to read). One run of each variant.",
        "",
        "Each dimension is fed online, one row per `partial_fit` call, as the paper trains. "
        "\"Fitting update\" is the median wall time of one `partial_fit` row that an existing "
        "mode already fits (up to 2,000 such rows). Variants: `ransac` = the default (RANSAC "
        "over samples of 3-6 rows, ties of equal-size functions to the larger mode); `thesis` "
        "= the later thesis' RANSAC (samples of 6 only); `subset` = the original's reweighted "
        "subset search; `original` = subset search and the original's tie order. Each row's "
        "episode (its trajectory: a row whose value is the row before's next value continues "
        "it) is given to the segmenter, as `ModalModel` gives it.",
    ]
    dataset = generate(REPORT_SEEDS, None, 200)
    truth = summary(classify(dataset), dataset.constants)
    X, Y, names = room_set(dataset, whole=False)
    lines += section(
        f"Real pymunk room, the ball's {len(names)} columns ({', '.join(names)})",
        f"The room simulated from seeds {', '.join(map(str, REPORT_SEEDS))} (40 configurations "
        f"each: {len(dataset.block_ids)} blocks, {len(X):,} steps); the segmenter was developed "
        "on seeds 0-2. The simulator's own count of steps per Table 1 formula, which a "
        "right segmentation reproduces as its modes' member counts:\n\n```\n"
        + "\n".join(truth) + "\n```",
        [measured(m, X, Y, X, Y, names, seed=seed) for m in variants],
    )
    X, Y, names = room_set(dataset, whole=True)
    fast = [m for m in variants if m in ("ransac", "thesis")]
    lines += section(
        f"The whole {len(names)}-column state (the paper's choice)",
        "With the original's tolerances (sigma^2 = 1e-10, fit threshold 1e-4), then with "
        "tolerances matched to data that every Table 1 formula fits to 1e-12 (sigma^2 = 1e-22, "
        "threshold 1e-10; rows marked `tight`). The subset search is left out here: on the "
        "whole state it seeds every restart with one more example than there are columns "
        "and had not finished vx' after 7 min of CPU when tried.",
        [measured(m, X, Y, X, Y, names, seed=seed) for m in fast[:1]]
        + [measured(m, X, Y, X, Y, names, "tight", seed=seed, **TIGHT) for m in fast],
    )
    X, Y = training_set(seed=seed)
    X_test, Y_test = training_set(seed=seed + 1000)
    lines += section(
        "Synthetic room-like set (17 columns, `training_set` in bench/segment.py)",
        "120 blocks x 200 steps of the exact modes (wall 50, floor 40, ramp 15, rolling 10, "
        "flight 5 blocks, shuffled), plus 10 steps that match no mode; the fitting update is "
        "timed on a second set of the same kind.",
        [measured(m, X, Y, X_test, Y_test, FEATURES, seed=seed) for m in variants],
    )
    from foilkit.fileio import atomic_write

    atomic_write(out, "\n".join(lines) + "\n")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--report", type=Path, help="run everything and write this results file")
    parser.add_argument("--blocks", type=int, default=120)
    parser.add_argument("--steps", type=int, default=200)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--variants", default=",".join(VARIANTS))
    parser.add_argument("--room", help="a room dataset (.npz of foilkit world) instead")
    parser.add_argument("--whole-state", action="store_true", help="all columns of the room")
    parser.add_argument("--sigma2", type=float, default=1e-10)
    parser.add_argument("--fit-threshold", type=float, default=1e-4)
    args = parser.parse_args()
    if args.report:
        report(args.report, args.variants.split(","), args.seed)
        return
    kw = {"seed": args.seed, "sigma2": args.sigma2, "fit_threshold": args.fit_threshold}
    if args.room:
        X, Y, names = room_set(args.room, args.whole_state)
        X_test, Y_test = X, Y
    else:
        X, Y = training_set(args.blocks, args.steps, seed=args.seed)
        X_test, Y_test = training_set(args.blocks, args.steps, seed=args.seed + 1000)
        names = FEATURES
    print(f"{X.shape[0]} examples x {X.shape[1]} columns per dimension")
    for method in args.variants.split(","):
        for d, target in enumerate(("vx'", "vy'")):
            result = run(method, X, Y[:, d], target, names, **kw)
            seg = result["seg"]
            noise = int(np.count_nonzero(seg.labels_ == -1))
            modes = [f"    {len(mode.members_):6d}  {mode}" for mode in seg.modes_]
            upd = update_cost(seg, X_test, Y_test[:, d])
            print(
                f"\n[{method}] {target}: {result['wall']:.2f} s wall, {result['cpu']:.2f} s CPU;"
                f" {len(seg.modes_)} modes, {noise} examples left in noise;"
                f" {result['searches']} mode searches (median {result['search_median'] * 1e3:.1f}"
                f" ms, max {result['search_max'] * 1e3:.1f} ms, total"
                f" {result['search_total']:.2f} s, largest noise pool {result['pool_max']});"
                f" fitting update median {upd * 1e3:.3f} ms"
            )
            print("\n".join(modes))


if __name__ == "__main__":
    main()
