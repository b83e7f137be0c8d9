"""Benchmark of FOIL: learning time on the shared ILP tasks, their 10x and 100x versions,
and the FOIL 6 sample files.

    python -m bench.foil [--repeats 5] [--noise-seeds 10] [--data ../shared/data]
                         [--out bench/results/foil.md]

Targets (issue 3): each shared task under 0.5 s of learning; a 10x version of
each (10x individuals and examples, `bench.foil_tasks`) under 5 s; never slower
than 10x FOIL 6 on tasks of 10,000 examples or more (FOIL 6 learns every
sample task in <= 0.33 s, `data/reference.md`, so 3.3 s); faster than the
solver-based system's CPU seconds on every task. Times are medians over
repeats of `FOIL().fit(task)` alone (reading the files excluded), in wall-clock
(perf_counter) and the thread's CPU time (thread_time), which leaves out time
spent waiting for a core on a busy machine.
"""

from __future__ import annotations

import argparse
import dataclasses
import os
import platform
import statistics
import subprocess
import sys
import time
from datetime import UTC, datetime
from pathlib import Path

import numpy as np

from bench.foil_tasks import GENERATORS
from foilkit import FOIL, Task
from foilkit.fileio import atomic_write

# CPU seconds of the solver-based system on comparable tasks (data/reference.md).
SOLVER = {"grandparent": 0.9, "ancestor": 3.1, "path": 1.3, "eastbound": 1.1, "zendo": 1.7}
FOIL6_SECONDS = 0.33

NOTES = """## Notes

- FOIL 6 itself is not installed here (no package in a registry), so the
  "10x FOIL 6" bound uses its published sample-task figure (every sample task
  learned in <= 0.33 s wall, `data/reference.md`), not a side-by-side run.
- The solver-based figures are that system's CPU seconds on comparable tasks
  (`data/reference.md`); aunt has no figure there.
- The 100x path task (18,000 examples, recursion over a 2,700-node DAG) is the
  slowest at about 1.3 s CPU, well inside the 3.3 s bound (it was 3.3 s before
  the speed work of `results/foil_speed.md`).
- ncm (choose/3) learns a recursive definition with training accuracy 1.000:
  `choose(A,B,C) :- mult(B,C,D), dec(B,E), dec(A,F), choose(F,E,G), mult(A,G,D).`
  (k * C(n,k) = n * C(n-1,k-1); with the base case C(n,0) = 1 it derives every
  binomial coefficient, which tests/test_foil.py checks up to n = 9) and the
  base clause `choose(A,B,C) :- dec(C,D), mult(A,B,E), mult(C,D,E).`
  (C(C-1) = AB), true of every example but a coincidence beyond them (it also
  says choose(3,4,4)): its two determinate literals cost nothing, so it
  encodes shorter than `B = 0, C = 1`.
- Noise: the runs under 0.95 are on aunt (39 training examples, 13 of them
  positive: 5% is two labels) and zendo seed 7. Aunt
  seed 6: theory pruning drops `parent(C,B)` (about 5 bits, it saves 3.7 bits
  of exceptions on 39 examples); seeds 7 and 9: tuple-weighted gain prefers
  `parent(C,B)` / `sibling(A,D)`, literals that multiply bindings, by more
  than the one-bit near-tie margin; zendo seed 7 takes the piece's colour for
  its neighbour's. On the 10x generated tasks, where 5% is tens of labels,
  every run stays >= 0.95 (the noisy 10x table), but 3 of the 30 runs of the
  recursive tasks take 5.8-8.1 s, over the 5 s that the clean 10x tasks meet
  (up to 25 s and 66 s earlier in this session): their time is theory
  pruning, mostly trials that leave a head variable unbound, which the
  Datalog engine refuses, so the theory is evaluated top-down with calls
  over the whole active domain (`python -m bench.foil_noise_speed`).
"""


def timed(task: Task, repeats: int):
    walls, cpus, model = [], [], None
    for _ in range(repeats):
        w, c = time.perf_counter(), time.thread_time()
        model = FOIL().fit(task)
        cpus.append(time.thread_time() - c)
        walls.append(time.perf_counter() - w)
    return statistics.median(walls), statistics.median(cpus), model


def verdict(ok: bool) -> str:
    return "met" if ok else "**missed**"


def shared_rows(data: Path, repeats: int):
    rows = []
    for name in sorted(GENERATORS):
        train = Task.from_directory(data / "ilp" / name / "train")
        test = Task.from_directory(data / "ilp" / name / "test")
        wall, cpu, model = timed(train, repeats)
        acc = model.theory_.score(test)["accuracy"]
        solver = SOLVER.get(name)
        rows.append((
            name, f"{len(train.pos)}+/{len(train.neg)}-", f"{wall:.3f}", f"{cpu:.3f}",
            f"{acc:.3f}", len(model.theory_),
            f"{solver / cpu:.0f}x" if solver else "", verdict(cpu < 0.5),
        ))
    return rows


def generated_rows(scale: int, repeats: int, target: float, min_examples: int = 0):
    rows = []
    for name, make in sorted(GENERATORS.items()):
        train, test = make(scale, 0), make(scale, 1)
        n = len(train.pos) + len(train.neg)
        wall, cpu, model = timed(train, repeats)
        acc = model.theory_.score(test)["accuracy"]
        judged = n >= min_examples
        rows.append((
            name, f"{len(train.pos)}+/{len(train.neg)}-", f"{wall:.3f}", f"{cpu:.3f}",
            f"{acc:.3f}", len(model.theory_), verdict(cpu < target) if judged else "(< 10k ex.)",
        ))
    return rows


def foil6_rows(data: Path, repeats: int):
    rows = []
    for name in ("member", "ncm", "hinton"):
        tasks = Task.from_foil6(data / "foil6" / f"{name}.d")
        walls, cpus, accs, sizes = [], [], [], []
        for task in tasks:
            wall, cpu, model = timed(task, repeats)
            walls.append(wall)
            cpus.append(cpu)
            scored = task
            if task.test_pos is not None:
                scored = dataclasses.replace(task, pos=task.test_pos, neg=task.test_neg)
            accs.append(model.theory_.score(scored)["accuracy"])
            sizes.append(len(model.theory_))
        rows.append((
            name, len(tasks), f"{sum(walls):.3f}", f"{sum(cpus):.3f}", f"{min(accs):.3f}",
            sum(sizes), verdict(sum(cpus) < 10 * FOIL6_SECONDS),
        ))
    return rows


# The project's shared data sits beside the checkout, in ../shared.
SHARED_DATA = Path(__file__).resolve().parents[2] / "shared" / "data"


def flip_labels(task: Task, fraction: float, seed: int) -> Task:
    """The task with `fraction` of its example labels flipped, chosen by `seed`."""
    examples = [(e, True) for e in task.pos] + [(e, False) for e in task.neg]
    rng = np.random.default_rng(seed)
    chosen = set(rng.choice(len(examples), max(1, round(fraction * len(examples))), False))
    flipped = [(e, label != (i in chosen)) for i, (e, label) in enumerate(examples)]
    return dataclasses.replace(
        task, pos=[e for e, lab in flipped if lab], neg=[e for e, lab in flipped if not lab]
    )


def noisy_generated_table(scale: int, seeds: int, target: float) -> str:
    """5% of the labels flipped on the generated tasks: accuracy on the clean test set,
    clauses and CPU seconds per seed."""
    rows, slow = [], 0
    for name, make in sorted(GENERATORS.items()):
        train, test = make(scale, 0), make(scale, 1)
        cells = []
        for seed in range(seeds):
            _, cpu, model = timed(flip_labels(train, 0.05, seed), 1)
            acc = model.theory_.score(test)["accuracy"]
            slow += cpu >= target
            shown = f"{acc:.3f}" if acc >= 0.95 else f"**{acc:.3f}**"
            seconds = f"{cpu:.2f} s" if cpu < target else f"**{cpu:.2f} s**"
            cells.append(f"{shown} ({len(model.theory_)}, {seconds})")
        rows.append((name, *cells))
    runs = len(rows) * seeds
    return "\n".join([
        table(("task", *(f"seed {i}" for i in range(seeds))), rows),
        "",
        f"{runs - slow} of {runs} runs under {target:g} s CPU.",
    ])


def noise_table(data: Path, seeds: int) -> str:
    rows = noise_rows(data, seeds)
    cells = [cell for row in rows for cell in row[1:]]
    met = sum(not cell.startswith("**") for cell in cells)
    return "\n".join([
        table(("task", *(f"seed {i}" for i in range(seeds))), rows),
        "",
        f"{met} of {len(cells)} runs at or above 0.95.",
    ])


def noise_rows(data: Path, seeds: int):
    rows = []
    for name in sorted(GENERATORS):
        train = Task.from_directory(data / "ilp" / name / "train")
        test = Task.from_directory(data / "ilp" / name / "test")
        cells = []
        for seed in range(seeds):
            theory = FOIL().fit(flip_labels(train, 0.05, seed)).theory_
            acc = theory.score(test)["accuracy"]
            shown = f"{acc:.3f}" if acc >= 0.95 else f"**{acc:.3f}**"
            cells.append(f"{shown} ({len(theory)})")
        rows.append((name, *cells))
    return rows


def table(header: tuple, rows: list) -> str:
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(map(str, r)) + " |" for r in rows]
    return "\n".join(lines)


def command_line(module: str, argv: list[str] | None) -> str:
    """The command a results file says made it: `nice python -m MODULE` and the options,
    from sys.argv when run as a module (`main()` then gets argv None)."""
    given = sys.argv[1:] if argv is None else argv
    return f"nice python -m {module}" + (" " + " ".join(given) if given else "")


def machine() -> str:
    mem = subprocess.run(["free", "-h"], capture_output=True, text=True).stdout.split("\n")[1]
    load = os.getloadavg()
    return (
        f"Machine: {os.cpu_count()} cores (`nproc`), memory `{' '.join(mem.split()[:2])}` "
        f"(`free -h`), Python {platform.python_version()}, numpy {np.__version__}; "
        f"load average {load[0]:.1f} / {load[1]:.1f} / {load[2]:.1f} when the run started "
        "(the machine is shared: read the CPU column)."
    )


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        prog="python -m bench.foil", description=__doc__.split("\n")[0]
    )
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--noise-seeds", type=int, default=10)
    parser.add_argument("--data", type=Path, default=SHARED_DATA)
    parser.add_argument("--out", type=Path, default=Path(__file__).parent / "results" / "foil.md")
    args = parser.parse_args(argv)
    started = datetime.now(UTC).strftime("%Y-%m-%d %H:%M UTC")
    head = machine()
    common = ("task", "examples", "wall s", "CPU s", "test acc.", "clauses")
    parts = [
        "# bench.foil — FOIL learning time",
        "",
        f"Run: `python -m bench.foil --repeats {args.repeats} --noise-seeds {args.noise_seeds}`, "
        f"{started}.",
        head,
        "",
        "## Shared tasks (`data/ilp/*/train`, accuracy on `test`), target < 0.5 s",
        "",
        table((*common, "vs solver CPU", "target"), shared_rows(args.data, args.repeats)),
        "",
        "## Generated 10x versions (`bench.foil_tasks`, scale 10, test set seed 1), "
        "target < 5 s",
        "",
        table((*common, "target"), generated_rows(10, args.repeats, 5.0)),
        "",
        "## Generated 100x versions, target < 10x FOIL 6 = "
        f"{10 * FOIL6_SECONDS:.1f} s on >= 10,000 examples",
        "",
        table((*common, "target"), generated_rows(100, max(1, args.repeats // 2),
                                                   10 * FOIL6_SECONDS, 10_000)),
        "",
        "## FOIL 6 sample files (all targets of each file; accuracy: worst target, on the "
        "file's test cases when it has them, else on training)",
        "",
        table(("file", "targets", "wall s", "CPU s", "worst acc.", "clauses", "< 10x FOIL 6"),
              foil6_rows(args.data, args.repeats)),
        "",
        "## 5% of the training labels flipped: test accuracy (clauses) per seed, target >= 0.95",
        "",
        noise_table(args.data, args.noise_seeds),
        "",
        "## 5% of the labels flipped on the 10x generated tasks: test accuracy (clauses, CPU s) "
        "per seed, targets >= 0.95 and < 5 s",
        "",
        noisy_generated_table(10, 5, 5.0),
        "",
        NOTES,
    ]
    text = "\n".join(parts)
    print(text)
    if args.out:
        args.out.parent.mkdir(parents=True, exist_ok=True)
        atomic_write(args.out, text)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
