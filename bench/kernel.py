"""Before/after benchmark of the relational kernel: two source trees measured in one run.

    python -m bench.kernel --before ../s7-kernel-base [--after .] [--rounds 3]
                           [--only qs44 andersen] [--out bench/results/kernel.md]
    python -m bench.kernel --before ../s7-kernel-base --instructions --only hinton

Issue 17's guard rail is "no FOIL or Datalog workload slower by more than 10%,
CPU medians measured in one run". Changes to the kernel (binding tables,
indexes, row codec) are timed here against a checkout of main: every round
runs every workload once on each tree, in a fresh process, the two trees in
alternating order, so that the load of the shared machine falls on both
alike. A child's figure is the CPU seconds (`process_time`) of the work alone:
`FOIL().fit` for FOIL tasks, `evaluate` for Datalog workloads (reading and
generating the input excluded). Each child also prints what it computed (the
learned theories, or the answer count), and the report says whether the two
trees agree.

FOIL workloads: the shared path and ancestor tasks, the generated 10x and
100x path tasks, FOIL 6's ncm, hinton and qs44 files (qs44 is a development
task: timed only, no accuracy is reported). Datalog workloads: some of
`bench.datalog_workloads`.

On a loaded machine CPU seconds swing by a third from round to round.
`--instructions` counts instead the instructions the work executes, under
valgrind's callgrind (about 50 times slower, so one round, and `--only` the
workloads in doubt): a child is run twice per tree, once doing the work and
once stopping just before it, and the difference is the work's count, the same
from run to run within a fraction of a percent whatever the load. It reports in
bench/results/kernel_instructions.md. Counts do not see memory stalls: they
show a change in the work done, not every change in its time.
"""

from __future__ import annotations

import argparse
import hashlib
import json
import os
import statistics
import subprocess
import sys
import time
from datetime import UTC, datetime
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
SHARED_DATA = ROOT.parent / "shared" / "data"
RESULTS = ROOT / "bench" / "results" / "kernel.md"
INSTRUCTIONS = ROOT / "bench" / "results" / "kernel_instructions.md"
VALGRIND = ("valgrind", "--tool=callgrind", "--callgrind-out-file=/dev/null")

FOIL_WORKLOADS = ("ilp-path", "ilp-ancestor", "path10x", "path100x", "ncm", "hinton", "qs44")
DATALOG_WORKLOADS = ("chain5k", "rand10k", "sg2k", "andersen", "join3", "triangles",
                     "nonlinear500", "unreachable")
#: Children run more than once inside one process where one fit is too short to time.
INNER = {"ilp-path": 10, "ilp-ancestor": 10, "path10x": 3}


def _foil_tasks(name: str, data: Path) -> list:
    from bench.foil_tasks import GENERATORS
    from foilkit import Task

    if name.startswith("ilp-"):
        return [Task.from_directory(data / "ilp" / name[4:] / "train")]
    if name.startswith("path"):
        return [GENERATORS["path"](int(name[4:-1]), 0)]
    return list(Task.from_foil6(data / "foil6" / f"{name}.d"))


def child_foil(name: str, data: Path, setup_only: bool = False) -> dict:
    from foilkit import FOIL

    tasks = _foil_tasks(name, data)
    if setup_only:
        return {"cpu": 0.0, "check": "setup"}
    cpus, theories = [], []
    for _ in range(INNER.get(name, 1)):
        total = 0.0
        theories = []
        for task in tasks:
            start = time.process_time()
            model = FOIL().fit(task)
            total += time.process_time() - start
            theories.append(str(model.theory_))
        cpus.append(total)
    digest = hashlib.sha1("\n%\n".join(theories).encode()).hexdigest()[:12]
    return {"cpu": statistics.median(cpus), "check": digest}


def child_datalog(name: str, setup_only: bool = False) -> dict:
    import foilkit
    from bench.datalog_workloads import WORKLOADS

    w = WORKLOADS[name]
    facts = foilkit.FactBase()
    for rel, rows in w.facts().items():
        facts.add_rows((rel, rows.shape[1]), facts.symbols.intern_array(rows))
    program = foilkit.parse_program(w.rules)
    if setup_only:
        return {"cpu": 0.0, "check": "setup"}
    start = time.process_time()
    result = foilkit.evaluate(program, facts)
    cpu = time.process_time() - start
    return {"cpu": cpu, "check": str(result.count(w.output, w.arity))}


def run_child(tree: Path, name: str, data: Path, setup_only: bool = False,
              count: bool = False) -> dict:
    """One workload on one tree, in a fresh process that imports foilkit from `tree`;
    with `count`, under callgrind, its instructions under "instructions"."""
    env = dict(os.environ, PYTHONPATH=str(tree), OPENBLAS_NUM_THREADS="1")
    # The interpreter itself, not a launcher script: valgrind follows no exec.
    command = [os.path.realpath(sys.executable), str(Path(__file__).resolve()), "--child",
               name, "--data", str(data)] + (["--setup-only"] if setup_only else [])
    if count:
        command = [*VALGRIND, *command]
        # Set and dict orders then repeat from run to run, and so do the counts.
        env["PYTHONHASHSEED"] = "0"
    done = subprocess.run(command, env=env, capture_output=True, text=True, check=False)
    if done.returncode:
        return {"cpu": float("nan"), "check": f"failed: {done.stderr.strip()[-200:]}"}
    got = json.loads(done.stdout.strip().splitlines()[-1])
    if count:
        got["instructions"] = _collected(done.stderr)
    return got


def _collected(stderr: str) -> int:
    """The instruction count callgrind prints at exit ("Collected : N")."""
    for line in stderr.splitlines():
        if "Collected :" in line:
            return int(line.split(":")[-1])
    raise RuntimeError(f"no callgrind count in: {stderr.strip()[-300:]}")


def count_instructions(trees: dict[str, Path], names: list[str], data: Path) -> dict:
    """{workload: {side: instructions of the work alone, side + " check": result}}."""
    out: dict = {}
    for name in names:
        out[name] = {}
        for side, tree in trees.items():
            full = run_child(tree, name, data, count=True)
            setup = run_child(tree, name, data, setup_only=True, count=True)
            out[name][side] = full["instructions"] - setup["instructions"]
            out[name][side + " check"] = full["check"]
            print(f"{name} {side}: {out[name][side]:,} instructions", file=sys.stderr)
    return out


def instructions_report(results: dict, command: str, started: str,
                        commits: dict[str, str]) -> str:
    lines = [
        "# bench.kernel --instructions — the work's instruction counts, before and after",
        "",
        f"Run: `{command}`, {started}. Machine: {os.cpu_count()} cores (`nproc`), 24 GiB, "
        f"Python {sys.version.split()[0]}, valgrind's callgrind. Each count is the "
        "instructions of a child that does the work less those of one that stops just "
        "before it (imports, reading and generating the input): the work alone. Counts do "
        "not depend on the machine's load; they do not see memory stalls either.",
        "",
        f"Before: {commits['before']}. After: {commits['after']}.",
        "",
        "| workload | before (instructions) | after (instructions) | after / before | "
        "same result |",
        "|---|---|---|---|---|",
    ]
    for name, got in results.items():
        same = got["before check"] == got["after check"]
        shown = name + (" (dev.)" if name == "qs44" else "")
        lines.append(f"| {shown} | {got['before']:,} | {got['after']:,} | "
                     f"{got['after'] / got['before']:.3f} | {'yes' if same else '**no**'} |")
    return "\n".join(lines) + "\n"


def measure(trees: dict[str, Path], names: list[str], rounds: int, data: Path) -> dict:
    """{workload: {side: [cpu per round], side + " check": set of results}}."""
    out: dict = {name: {side: [] for side in trees} for name in names}
    for r in range(rounds):
        sides = list(trees) if r % 2 == 0 else list(trees)[::-1]
        for name in names:
            for side in sides:
                got = run_child(trees[side], name, data)
                out[name][side].append(got["cpu"])
                out[name].setdefault(side + " check", set()).add(got["check"])
                print(f"round {r + 1} {name} {side}: {got['cpu']:.3f} s", file=sys.stderr)
    return out


def report(results: dict, command: str, started: str, commits: dict[str, str]) -> str:
    load = os.getloadavg()
    lines = [
        "# bench.kernel — the relational kernel, before and after, one run",
        "",
        f"Run: `{command}`, {started}. Machine: {os.cpu_count()} cores (`nproc`), 24 GiB, "
        f"Python {sys.version.split()[0]}; load average {load[0]:.1f} / {load[1]:.1f} / "
        f"{load[2]:.1f} at the end (shared machine: CPU seconds, `process_time` of the work "
        "alone, one fresh process per workload, tree and round, the trees in alternating order).",
        "",
        f"Before: {commits['before']}. After: {commits['after']}.",
        "",
        "| workload | before CPU s (median) | after CPU s (median) | after / before | "
        "median of the rounds' after / before | rounds | same result |",
        "|---|---|---|---|---|---|---|",
    ]
    for name, got in results.items():
        before, after = statistics.median(got["before"]), statistics.median(got["after"])
        # A round runs both trees back to back: its ratio sees one moment's load.
        paired = statistics.median(a / b for a, b in zip(got["after"], got["before"], strict=True))
        same = got["before check"] == got["after check"] and len(got["before check"]) == 1
        shown = name + (" (dev.)" if name == "qs44" else "")
        lines.append(f"| {shown} | {before:.3f} | {after:.3f} | {after / before:.2f} | "
                     f"{paired:.2f} | {len(got['before'])} | {'yes' if same else '**no**'} |")
    return "\n".join(lines) + "\n"


def _commit(tree: Path) -> str:
    done = subprocess.run(["git", "-C", str(tree), "log", "-1", "--format=%h %s"],
                          capture_output=True, text=True, check=False)
    dirty = subprocess.run(["git", "-C", str(tree), "status", "--porcelain",
                            "--untracked-files=no", "foilkit"],
                           capture_output=True, text=True, check=False).stdout.strip()
    return done.stdout.strip()[:72] + (" (with uncommitted changes)" if dirty else "")


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m bench.kernel",
                                     description=__doc__.split("\n")[0])
    parser.add_argument("--before", type=Path, help="source tree to compare against")
    parser.add_argument("--after", type=Path, default=ROOT)
    parser.add_argument("--rounds", type=int, default=3)
    parser.add_argument("--only", nargs="+", choices=FOIL_WORKLOADS + DATALOG_WORKLOADS)
    parser.add_argument("--data", type=Path, default=SHARED_DATA)
    parser.add_argument("--out", type=Path, default=RESULTS)
    parser.add_argument("--instructions", action="store_true",
                        help="count the work's instructions under callgrind, one round")
    parser.add_argument("--child", help=argparse.SUPPRESS)
    parser.add_argument("--setup-only", action="store_true", help=argparse.SUPPRESS)
    args = parser.parse_args(argv)
    if args.child:
        # Run as a script, this file's folder leads sys.path: drop it, so that foilkit and
        # the bench helpers come from the tree under test (PYTHONPATH), then this checkout.
        sys.path.pop(0)
        sys.path.append(str(ROOT))
        got = (child_foil(args.child, args.data, args.setup_only)
               if args.child in FOIL_WORKLOADS else child_datalog(args.child, args.setup_only))
        print(json.dumps(got))
        return 0
    if args.before is None:
        parser.error("--before is required")
    started = datetime.now(UTC).strftime("%Y-%m-%d %H:%M UTC")
    names = args.only or list(FOIL_WORKLOADS + DATALOG_WORKLOADS)
    trees = {"before": args.before.resolve(), "after": args.after.resolve()}
    shown = ["python -m bench.kernel", "--before", os.path.relpath(trees["before"], ROOT)]
    shown += ["--instructions"] if args.instructions else ["--rounds", str(args.rounds)]
    if trees["after"] != ROOT:
        shown += ["--after", os.path.relpath(trees["after"], ROOT)]
    shown += ["--only", *args.only] if args.only else []
    commits = {side: _commit(tree) for side, tree in trees.items()}
    from foilkit.fileio import atomic_write

    if args.instructions:
        counts = count_instructions(trees, names, args.data)
        text = instructions_report(counts, " ".join(shown), started, commits)
        print(text)
        atomic_write(INSTRUCTIONS if args.out == RESULTS else args.out, text)
        return 0
    results = measure(trees, names, args.rounds, args.data)
    text = report(results, " ".join(shown), started, commits)
    print(text)
    if args.only is None:
        atomic_write(args.out, text)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
