"""Issue 14's limits, met as a user meets them: `foilkit learn --time-limit` on a large
recursive task, the memory of a non-linear closure, and the learner's memory on tasks
whose tuple sets or models once grew without bound.

    nice python -m bench.limits [--limits 20 100] [--before 3438d7e]

Every figure is one fresh `python` process under a 6 GB address-space limit (RLIMIT_AS,
as `ulimit -v 6000000`): wall seconds, CPU seconds (user + system) and peak RSS from
`wait4`. `--before REV` runs the memory cases again on a checkout of REV (a temporary
`git worktree`, removed afterwards), for the figures before the fixes. The tasks are
generated here from fixed seeds:

- dag300: reachability in a random DAG of 300 nodes (edge probability 0.035, seed 0):
  19,873 positives, closed-world negatives; the issue's `--time-limit` case.
- nonlinear N: `tc(X,Z) :- tc(X,Y), tc(Y,Z).` over an N-node chain, beside the linear
  closure of the same answers.
- pairs4k: `q(A,B,C,D)` for 200 pairs of 4,000 random edges; the clause FOIL finds,
  `q(A,B,C,D) :- e(A,B), e(C,D).`, has a 16-million-row model.
- sudoku10: a FOIL 6 file standing in for the issue's `sudoku_3x3.d` (not in FOIL 6.4's
  distribution, nor anywhere here): `ok(P,R,C,D)`, digit D may go in empty cell (R,C)
  of puzzle P, over 10 seeded 9x9 puzzles (45% of cells given) with `given/4` and the
  cells' `peer/4` relation (same row, column or box; 1,620 tuples): 7,290 examples of
  arity 4 over 9-value types, the kind of task whose tuple sets outgrow memory.
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import subprocess
import sys
import tempfile
import time
from datetime import UTC, datetime
from pathlib import Path

import numpy as np

from bench.foil import command_line, machine, table
from foilkit.fileio import atomic_write

ROOT = Path(__file__).resolve().parents[1]
DATA = ROOT / "bench" / "_data" / "limits"
RESULTS = ROOT / "bench" / "results" / "limits.md"
MEMORY = 6_000_000 * 1024  # bytes: `ulimit -v 6000000`

NONLINEAR = "tc(X,Y) :- edge(X,Y).\ntc(X,Z) :- tc(X,Y), tc(Y,Z).\n"
LINEAR = "tc(X,Y) :- edge(X,Y).\ntc(X,Z) :- edge(X,Y), tc(Y,Z).\n"

# A child for the closures that runs on the foilkit of its working directory (this tree
# or an older checkout): the chain as text, evaluated, the answers counted.
CLOSURE_CHILD = """
import sys, time, foilkit
n, rules = int(sys.argv[1]), sys.argv[2]
text = "".join(f"edge({i},{i + 1}).\\n" for i in range(n - 1)) + rules
start = time.process_time()
got = foilkit.evaluate(text)
count = got.count("tc", 2) if hasattr(got, "count") else sum(1 for _ in got.atoms("tc", 2))
print(count, time.process_time() - start)
"""


def _cap_memory() -> None:
    import resource

    resource.setrlimit(resource.RLIMIT_AS, (MEMORY, MEMORY))


def run(cmd: list[str], cwd: Path, timeout: float) -> dict:
    """Run `cmd` in `cwd` on the foilkit there: wall and CPU seconds, peak RSS (MB) and
    exit code of the process (from `wait4`), its output."""
    env = {**os.environ, "PYTHONPATH": str(cwd), "OPENBLAS_NUM_THREADS": "1"}
    with tempfile.TemporaryFile("w+") as out, tempfile.TemporaryFile("w+") as err:
        start = time.perf_counter()
        proc = subprocess.Popen(cmd, cwd=cwd, env=env, stdout=out, stderr=err,
                                preexec_fn=_cap_memory)
        timed_out = False
        while True:
            pid, status, usage = os.wait4(proc.pid, os.WNOHANG)
            if pid:
                break
            if time.perf_counter() - start > timeout:
                proc.kill()
                timed_out = True
            time.sleep(0.01)
        wall = time.perf_counter() - start
        out.seek(0)
        err.seek(0)
        text, errors = out.read(), err.read().strip().splitlines()
    result = {"wall": wall, "cpu": usage.ru_utime + usage.ru_stime,
              "mb": usage.ru_maxrss / 1024, "code": os.waitstatus_to_exitcode(status),
              "out": text, "err": errors[-1:]}
    if timed_out:
        result["timeout"] = timeout
    return result


# -- the tasks ---------------------------------------------------------------------------


def dag_task(folder: Path, n: int = 300, p: float = 0.035, seed: int = 0) -> int:
    """Write the reachability task of a random DAG; the number of positives."""
    rng = np.random.default_rng(seed)
    edges = [(i, j) for i in range(n) for j in range(i + 1, n) if rng.random() < p]
    succ: dict[int, list[int]] = {}
    for a, b in edges:
        succ.setdefault(a, []).append(b)
    pos = []
    for i in range(n):
        stack, seen = [i], set()
        while stack:
            for y in succ.get(stack.pop(), []):
                if y not in seen:
                    seen.add(y)
                    stack.append(y)
        pos += [(i, y) for y in sorted(seen)]
    folder.mkdir(parents=True, exist_ok=True)
    (folder / "bk.pl").write_text("".join(f"edge(n{a},n{b}).\n" for a, b in edges))
    (folder / "exs.pl").write_text("".join(f"pos(reach(n{a},n{b})).\n" for a, b in pos))
    return len(pos)


def pairs_task(folder: Path, n: int = 2000, seed: int = 0) -> None:
    rng = np.random.default_rng(seed)
    edges = [(int(a), int(b)) for a, b in rng.integers(0, n, (2 * n, 2))]
    folder.mkdir(parents=True, exist_ok=True)
    (folder / "bk.pl").write_text("".join(f"e(c{a},c{b}).\n" for a, b in edges))
    (folder / "exs.pl").write_text("".join(
        f"pos(q(c{a},c{b},c{c},c{d})).\n"
        for (a, b), (c, d) in zip(edges[:200], edges[200:400], strict=True)))


def _solution(rng: np.random.Generator) -> np.ndarray:
    """A valid 9x9 grid: the shifted pattern, rows and columns permuted within bands."""
    base = np.array([[(3 * (r % 3) + r // 3 + c) % 9 for c in range(9)] for r in range(9)])
    digits = rng.permutation(9) + 1
    rows = [b * 3 + i for b in rng.permutation(3) for i in rng.permutation(3)]
    cols = [b * 3 + i for b in rng.permutation(3) for i in rng.permutation(3)]
    return digits[base[np.ix_(rows, cols)]]


def sudoku_file(path: Path, puzzles: int = 10, seed: int = 0) -> int:
    """Write the sudoku stand-in as a FOIL 6 file; the number of examples."""
    rng = np.random.default_rng(seed)
    cells = range(1, 10)

    def box(r: int, c: int) -> tuple[int, int]:
        return (r - 1) // 3, (c - 1) // 3

    def peers(r: int, c: int) -> list[tuple[int, int]]:
        return [(r2, c2) for r2 in cells for c2 in cells if (r2, c2) != (r, c)
                and (r2 == r or c2 == c or box(r2, c2) == box(r, c))]

    peer = [(r, c, r2, c2) for r in cells for c in cells for r2, c2 in peers(r, c)]
    given, pos, neg = [], [], []
    for p in range(puzzles):
        grid, keep = _solution(rng), rng.random((9, 9)) < 0.45
        shown = {(r, c): int(grid[r - 1, c - 1]) for r in cells for c in cells
                 if keep[r - 1, c - 1]}
        given += [(f"p{p}", r, c, d) for (r, c), d in shown.items()]
        for r in cells:
            for c in cells:
                taken = {shown.get(cell) for cell in peers(r, c)}
                for d in cells:
                    free = (r, c) not in shown and d not in taken
                    (pos if free else neg).append((f"p{p}", r, c, d))
    lines = ["P: " + ", ".join(f"p{p}" for p in range(puzzles)) + ".",
             "N: " + ", ".join(map(str, cells)) + ".", "", "*given(P,N,N,N) ####"]
    lines += [",".join(map(str, t)) for t in given] + [".", "*peer(N,N,N,N) ##--"]
    lines += [",".join(map(str, t)) for t in peer] + [".", "ok(P,N,N,N)"]
    lines += [",".join(map(str, t)) for t in pos] + [";"]
    lines += [",".join(map(str, t)) for t in neg] + ["."]
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text("\n".join(lines) + "\n")
    return len(pos) + len(neg)


# -- the measurements -------------------------------------------------------------------


def learn(path: Path, cwd: Path, timeout: float, *options: str) -> dict:
    got = run([sys.executable, "-m", "foilkit.cli", "learn", str(path), "--json", "--quiet",
               *options], cwd, timeout)
    if got["code"] == 0:
        answer = json.loads(got["out"])
        got.update(fit=answer["seconds"], timed_out=answer.get("timed_out"),
                   clauses=len([c for c in answer["theory"].splitlines()
                                if c and not c.startswith("%")]),
                   accuracy=answer["train"]["accuracy"])
    return got


def closure(n: int, rules: str, cwd: Path, timeout: float) -> dict:
    got = run([sys.executable, "-c", CLOSURE_CHILD, str(n), rules], cwd, timeout)
    if got["code"] == 0:
        count, seconds = got["out"].split()
        got.update(answers=int(count), eval=float(seconds))
    return got


def _outcome(got: dict) -> str:
    if "timeout" in got:
        return f"stopped at the {got['timeout']:.0f} s wall timeout"
    if got["code"] != 0:
        return "failed: " + (got["err"][0] if got["err"] else f"exit {got['code']}")
    return "done"


def time_limits(limits: list[float]) -> tuple[list, int]:
    folder = DATA / "dag300"
    n_pos = dag_task(folder)
    rows = []
    for limit in limits:
        bound = 1.2 * limit + 1
        got = learn(folder, ROOT, 3 * limit + 120, "--time-limit", str(limit))
        if got["code"] != 0 or "timeout" in got:
            rows.append([f"{limit:g}", f"{bound:g}", _outcome(got), "", "", "", "", "", "no"])
            continue
        # Within the bound, cut short (timed_out) or done before the limit.
        met = got["fit"] <= bound
        rows.append([f"{limit:g}", f"{bound:g}", f"{got['fit']:.1f}", f"{got['wall']:.1f}",
                     f"{got['cpu']:.1f}", got["timed_out"], got["clauses"],
                     f"{got['accuracy']:.4f}",
                     ("yes" if met else "no") + ("" if got["wall"] <= bound else
                                                 " (whole process over)")])
        print(" | ".join(map(str, rows[-1])), flush=True)
    return rows, n_pos


def memory_cases(cwd: Path, label: str) -> list:
    rows = []
    for n, rules, name in ((500, NONLINEAR, "non-linear"), (1000, NONLINEAR, "non-linear"),
                           (1000, LINEAR, "linear")):
        got = closure(n, rules, cwd, 300)
        answers = f"{got['answers']:,}" if "answers" in got else ""
        rows.append([label, f"{name} closure, {n:,}-node chain", answers, _outcome(got),
                     f"{got['wall']:.1f}", f"{got['cpu']:.1f}", f"{got['mb']:.0f}"])
        print(" | ".join(rows[-1]), flush=True)
    pairs = DATA / "pairs4k"
    pairs_task(pairs)
    sudoku = DATA / "sudoku10.d"
    n_examples = sudoku_file(sudoku)
    for path, name, options in ((pairs, "pairs4k, `learn`", ()),
                                (sudoku, f"sudoku10.d ({n_examples:,} examples), "
                                 "`learn --time-limit 120`", ("--time-limit", "120"))):
        got = learn(path, cwd, 400, *options)
        what = _outcome(got)
        if got["code"] == 0:
            plural = "" if got["clauses"] == 1 else "s"
            what += f": {got['clauses']} clause{plural}, training accuracy {got['accuracy']:.4f}"
            what += ", timed out" if got["timed_out"] else ""
        rows.append([label, name, "", what, f"{got['wall']:.1f}", f"{got['cpu']:.1f}",
                     f"{got['mb']:.0f}"])
        print(" | ".join(rows[-1]), flush=True)
    return rows


def checkout(rev: str) -> Path:
    folder = Path(tempfile.mkdtemp(prefix="foilkit-before-"))
    subprocess.run(["git", "worktree", "add", "--detach", str(folder), rev], cwd=ROOT,
                   check=True, capture_output=True)
    return folder


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m bench.limits",
                                     description=__doc__.split("\n")[0])
    parser.add_argument("--limits", type=float, nargs="+", default=[20.0, 100.0])
    parser.add_argument("--before", metavar="REV", help="also measure memory at REV")
    parser.add_argument("--out", type=Path, default=RESULTS)
    argv = sys.argv[1:] if argv is None else argv
    args = parser.parse_args(argv)
    started = datetime.now(UTC).strftime("%Y-%m-%d %H:%M UTC")
    head = machine()
    commit = subprocess.run(["git", "rev-parse", "--short", "HEAD"], cwd=ROOT,
                            capture_output=True, text=True).stdout.strip()
    memory = memory_cases(ROOT, f"{commit} (this tree)")
    if args.before:
        old = checkout(args.before)
        try:
            memory += memory_cases(old, args.before)
        finally:
            subprocess.run(["git", "worktree", "remove", "--force", str(old)], cwd=ROOT,
                           capture_output=True)
            shutil.rmtree(old, ignore_errors=True)
    limits, n_pos = time_limits(args.limits)
    command = command_line("bench.limits", argv)
    lines = [
        "# bench.limits — time and memory limits (issue 14)",
        "",
        f"Run: `{command}` at {started}, on {commit}.",
        head,
        "",
        "Each row is one `python` process under a 6 GB address-space limit (`ulimit -v "
        "6000000`); CPU seconds are user + system of that process, MB its peak RSS (the "
        "tasks and how they are made: the docstring of bench/limits.py).",
        "",
        "## `foilkit learn --time-limit S` on dag300",
        "",
        f"{n_pos:,} positives, closed-world negatives. The bound is the issue's 1.2 × S + 1 "
        "s; \"fit s\" is what the JSON reports (`FOIL.fit`, the time limit's clock), "
        "\"wall s\" the whole process (start-up, reading the task, scoring the theory on "
        "every example after learning); `timed_out` is false where learning ended before S.",
        "",
        table(["S", "bound s", "fit s", "wall s", "CPU s", "timed_out", "clauses",
               "training accuracy", "met"], limits),
        "",
        "## Memory",
        "",
        table(["foilkit at", "case", "answers", "outcome", "wall s", "CPU s", "peak MB"],
              memory),
        "",
    ]
    atomic_write(args.out, "\n".join(lines))
    print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
