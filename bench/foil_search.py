"""FOIL's clause search compared: "greedy" (with FOIL 6's backups) against "auto" and
"beam", and the `FOIL.foil6()` preset, on every task of the shared data and under 5%
label noise.

    nice python -m bench.foil_search [--searches greedy auto foil6] [--noise-seeds 10]
                                     [--only NAME ...] [--out bench/results/foil_search.md]

For each setting, `FOIL(search=...)` or "foil6" for `FOIL.foil6()`: training accuracy (pooled over a
file's targets; foilkit's own scorer, `Theory.score`), accuracy on the test
split or the file's test cases, and CPU seconds of `fit` alone (process time,
reading excluded), on `ilp/*` (learned on `train`), `popper/*` and
`foil6/*.d`. Then the issue's noise target: on each shared ILP task, 5% of the
training labels flipped (`bench.foil.flip_labels`, seeds 0..N-1), test
accuracy >= 0.95 in >= 9 of 10 seeds. Development tasks (settings were tuned
on them): popper trains1, zendo1, iggp-rps-next-score and foil6 qs44.
"""

from __future__ import annotations

import argparse
import dataclasses
import time
from datetime import UTC, datetime
from pathlib import Path

from bench.development import marked
from bench.foil import SHARED_DATA, command_line, flip_labels, machine, table
from foilkit import FOIL, Task
from foilkit.fileio import atomic_write
from foilkit.learning.task import read_tasks

NOISE = 0.05


def cases(data: Path) -> list[tuple[str, list[Task], list[Task | None]]]:
    """(name, training tasks, their held-out tasks or None) of every shared task."""
    out = []
    for folder in sorted((data / "ilp").iterdir()):
        out.append((f"ilp/{folder.name}", [Task.from_directory(folder / "train")],
                    [Task.from_directory(folder / "test")]))
    for folder in sorted(p for p in (data / "popper").iterdir() if p.is_dir()):
        out.append((f"popper/{folder.name}", read_tasks(folder)[:1], [None]))
    for path in sorted((data / "foil6").glob("*.d")):
        tasks = read_tasks(path)
        tests = [dataclasses.replace(t, pos=t.test_pos, neg=t.test_neg)
                 if t.test_pos is not None else None for t in tasks]
        out.append((f"foil6/{path.stem}", tasks, tests))
    return out


def _pooled(scores: list[dict]) -> float | None:
    if not scores:
        return None
    right = sum(s["tp"] + s["tn"] for s in scores)
    return right / sum(s["tp"] + s["tn"] + s["fp"] + s["fn"] for s in scores)


def learner(setting: str) -> FOIL:
    """`FOIL.foil6()` for "foil6", else `FOIL(search=setting)`."""
    return FOIL.foil6() if setting == "foil6" else FOIL(search=setting)


def measure(tasks: list[Task], tests: list[Task | None], search: str):
    """Training accuracy, test accuracy (None without a test split), CPU s, clauses."""
    train, held, cpu, size = [], [], 0.0, 0
    for task, test in zip(tasks, tests, strict=True):
        start = time.process_time()
        theory = learner(search).fit(task).theory_
        cpu += time.process_time() - start
        size += len(theory)
        train.append(theory.score(task))
        if test is not None:
            held.append(theory.score(test))
    return _pooled(train), _pooled(held), cpu, size


def _acc(value: float | None) -> str:
    return "–" if value is None else f"{value:.4f}"


def noise_rows(data: Path, searches: list[str], seeds: int, only) -> tuple[list, dict]:
    rows, passed = [], {s: 0 for s in searches}
    for folder in sorted((data / "ilp").iterdir()):
        if only and f"ilp/{folder.name}" not in only:
            continue
        train = Task.from_directory(folder / "train")
        test = Task.from_directory(folder / "test")
        row = [f"ilp/{folder.name}"]
        for search in searches:
            accs, cpu = [], 0.0
            for seed in range(seeds):
                start = time.process_time()
                theory = learner(search).fit(flip_labels(train, NOISE, seed)).theory_
                cpu += time.process_time() - start
                accs.append(theory.score(test)["accuracy"])
            good = sum(a >= 0.95 for a in accs)
            ok = good >= 0.9 * seeds
            passed[search] += ok
            row += [f"{good} of {seeds}" + ("" if ok else " (**missed**)"),
                    f"{min(accs):.3f}", f"{cpu:.2f}"]
        rows.append(row)
    return rows, passed


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m bench.foil_search",
                                     description=__doc__.split("\n")[0])
    parser.add_argument("--searches", nargs="+", default=["greedy", "auto"])
    parser.add_argument("--noise-seeds", type=int, default=10)
    parser.add_argument("--data", type=Path, default=SHARED_DATA)
    parser.add_argument("--only", nargs="*", help="only these cases (e.g. popper/zendo2)")
    parser.add_argument("--out", type=Path,
                        default=Path(__file__).parent / "results" / "foil_search.md")
    args = parser.parse_args(argv)
    started = datetime.now(UTC).strftime("%Y-%m-%d %H:%M UTC")
    head = machine()
    header = ["task"]
    for s in args.searches:
        header += [f"{s}: train", f"{s}: test", f"{s}: CPU s", f"{s}: clauses"]
    rows, cpus = [], {s: [] for s in args.searches}
    for name, tasks, tests in cases(args.data):
        if args.only and name not in args.only:
            continue
        group, task = name.split("/")
        row = [f"{group}/{marked(task)}"]
        for search in args.searches:
            train, held, cpu, size = measure(tasks, tests, search)
            cpus[search].append(cpu)
            row += [_acc(train), _acc(held), f"{cpu:.2f}", str(size)]
        rows.append(row)
        print(" | ".join(row), flush=True)
    noise_header = ["task"]
    for s in args.searches:
        noise_header += [f"{s}: seeds >= 0.95", f"{s}: worst", f"{s}: CPU s (all seeds)"]
    noisy, passed = noise_rows(args.data, args.searches, args.noise_seeds, args.only)
    command = command_line("bench.foil_search", argv)
    lines = [
        "# bench.foil_search — greedy clause search against the beam, and FOIL 6's preset",
        "",
        f"Run: `{command}` at {started}.",
        head,
        "",
        "Accuracy by foilkit's scorer (`Theory.score`), pooled over a file's targets; CPU "
        "seconds of `FOIL(search=...).fit` alone (`foil6`: `FOIL.foil6().fit`, FOIL 6.4's "
        "defaults, greedy search). `(dev.)`: a development task, tuned on.",
        "",
        table(header, rows),
        "",
        "Total CPU s: " + ", ".join(f"{s} {sum(c):.2f}" for s, c in cpus.items()) + ".",
        "",
        f"## {NOISE:.0%} label noise on the shared ILP tasks (test accuracy, "
        f"{args.noise_seeds} seeds)",
        "",
        "Target: >= 0.95 in >= 9 of 10 seeds on each task.",
        "",
        table(noise_header, noisy),
        "",
        "Target met on: " + ", ".join(f"{s} {n} of {len(noisy)}" for s, n in passed.items())
        + ".",
        "",
    ]
    atomic_write(args.out, "\n".join(lines))
    print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
