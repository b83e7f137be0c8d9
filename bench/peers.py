"""foilkit side by side with FOIL 6.4 (and Popper), every program scored by one scorer.

    nice python -m bench.peers [--popper DIR] [--popper-examples DIR] [--only NAME ...]

One run learns every task of the shared data (`ilp/*` with its test split,
`popper/*`, `foil6/*.d`) and the 100x generated ancestor and path tasks
(`bench.foil_tasks`) with each system, as a child process measured whole
(Python start included: user + system CPU seconds and peak RSS from wait4;
every child capped at 6 GB of address space and `--timeout` wall seconds).
FOIL 6 learns the same data written as a `.d` file (`foilkit.learning.foil6_writer.write_foil6`;
the FOIL 6 sample files as they are); it runs with its defaults, and with
`-m 300000` when it stops at its tuple limit (the table says so). Every
printed program is read back (FOIL 6's `not(p(A,_1))`, `A<>B`, `A<=0.5`
translated) and scored by `bench.prolog_score` (SWI-Prolog) on the same
examples: the task's negatives, or the closed world of its types. A target
is "met" only when this run measured both sides.

FOIL 6 is built from `foil6.sh` in the cache (`~/.cache/foilkit-peers`,
never in the repository) unless `--foil6` or `--foil6-src` names one.
"""

from __future__ import annotations

import argparse
import os
import platform
import re
import statistics
import sys
import tempfile
from dataclasses import dataclass, field
from datetime import UTC, datetime
from pathlib import Path

import numpy as np

from bench import foil_tasks
from bench.development import DEVELOPMENT_TASKS, marked
from bench.foil import command_line
from bench.peer_systems import (
    CACHE,
    Run,
    Untranslatable,
    find_foil6,
    foil6_clauses,
    foil6_definitions,
    run,
    run_foil6,
)
from bench.prolog_score import SWIPL, Score, examples_of, score, test_examples_of
from foilkit.errors import FoilkitError
from foilkit.fileio import atomic_write
from foilkit.language.parser import parse_program
from foilkit.learning.foil6_writer import write_foil6
from foilkit.learning.task import Task, read_tasks

ROOT = Path(__file__).resolve().parents[1]
DATA = ROOT.parent / "shared" / "data"
SMALL = 1000  # examples: the "small file" CPU target applies up to here
MEMORY_MB = 500
SCALE = 100


@dataclass
class Case:
    """One task file or directory and the targets it holds."""

    name: str
    group: str
    learn_path: Path  # what foilkit learns from
    d_file: Path | None  # what FOIL 6 learns from (None: it cannot be written)
    tasks: list[Task]  # the targets, with background and examples, for scoring
    tests: list[Task] | None = None  # held-out tasks for generated data
    note: str = ""


@dataclass
class Outcome:
    """One system on one case: cost, and the scores of its program."""

    run: Run | None = None
    train: Score | None = None
    test: Score | None = None
    problem: str | None = None
    options: list[str] = field(default_factory=list)


def _examples(case: Case) -> int:
    return sum(len(examples_of(t)[0]) for t in case.tasks)


def shared_cases(data: Path, work: Path) -> list[Case]:
    cases = []
    for folder in sorted((data / "ilp").iterdir()):
        task = read_tasks(folder)[0]
        d_file = work / f"ilp-{folder.name}.d"
        write_foil6(task, d_file)
        cases.append(Case(folder.name, "ilp", folder / "train", d_file, [task]))
    for folder in sorted(p for p in (data / "popper").iterdir() if p.is_dir()):
        task = read_tasks(folder)[0]
        d_file = work / f"popper-{folder.name}.d"
        write_foil6(task, d_file)
        cases.append(Case(folder.name, "popper", folder, d_file, [task]))
    for path in sorted((data / "foil6").glob("*.d")):
        cases.append(Case(path.stem, "foil6", path, path, read_tasks(path)))
    return cases


def scale_cases(work: Path, scale: int) -> list[Case]:
    cases = []
    for name in ("ancestor", "path"):
        make = foil_tasks.GENERATORS[name]
        train, test = make(scale, 0), make(scale, 1)
        d_file = work / f"{name}-x{scale}.d"
        write_foil6(train, d_file)
        # Both systems learn the written file; scoring reads it back, as they do.
        (written,) = read_tasks(d_file)
        cases.append(Case(f"{name} x{scale}", "scale", d_file, d_file, [written], [test]))
    return cases


def popper_example_cases(folder: Path, work: Path) -> tuple[list[Case], list[tuple[str, str]]]:
    """The tasks of Popper's examples/ that foilkit reads, and why the others are not read."""
    cases, unread = [], []
    for sub in sorted(p for p in folder.iterdir() if p.is_dir()):
        try:
            tasks = read_tasks(sub)
        except FoilkitError as err:
            unread.append((sub.name, str(err).splitlines()[0][:160]))
            continue
        d_file, note = work / f"popper-examples-{sub.name}.d", ""
        try:
            write_foil6(tasks[0], d_file)
        except FoilkitError as err:
            d_file, note = None, f"no FOIL 6 file: {err}"
        cases.append(Case(sub.name, "popper-examples", sub, d_file, tasks, note=note))
    return cases, unread


# -- running the systems ----------------------------------------------------------


def _programs(text: str) -> dict[tuple[str, int], list]:
    out: dict[tuple[str, int], list] = {}
    for clause in parse_program(text).clauses:
        out.setdefault(clause.head.key, []).append(clause)
    return out


def _bk_file(case: Case, task: Task) -> Path | None:
    """bk.pl itself, for a task whose background has predicates defined in Prolog."""
    if task.background.externals and case.learn_path.is_dir():
        return case.learn_path / "bk.pl"
    return None


def _score_all(case: Case, outcome: Outcome, programs: dict) -> None:
    totals = {"train": [], "test": []}
    targets = {t.key for t in case.tasks}
    # Clauses of predicates that are no target are the program's own (Popper's inv1).
    helpers = [c for key, cs in programs.items() if key not in targets for c in cs]
    for i, task in enumerate(case.tasks):
        clauses = programs.get(task.key, []) + (helpers if task.key in programs else [])
        bk_file = _bk_file(case, task)
        totals["train"].append(score(clauses, task, *examples_of(task), bk_file=bk_file))
        held = test_examples_of(task)
        if case.tests:
            held = (case.tests[i], *examples_of(case.tests[i]))
        if held is not None:
            totals["test"].append(score(clauses, *held))
    outcome.train = _pooled(totals["train"])
    outcome.test = _pooled(totals["test"]) if totals["test"] else None


def _pooled(scores: list[Score]) -> Score:
    failures = [s.failure for s in scores if s.failure]
    return Score(
        sum(s.tp for s in scores), sum(s.fp for s in scores), sum(s.fn for s in scores),
        sum(s.tn for s in scores), sum(s.timeouts for s in scores),
        sum(s.errors for s in scores), scores[0].scorer, failures[0] if failures else None,
    )


def foilkit_env(bytecode: bool = True) -> dict:
    """The environment of a foilkit child: this checkout first; with `bytecode`, its
    compiled modules cached (in the peers' cache folder) as an installed package has
    them, else compiled at every start."""
    env = {k: v for k, v in os.environ.items() if k != "PYTHONDONTWRITEBYTECODE"}
    env["PYTHONPATH"] = str(ROOT)
    if bytecode:
        env["PYTHONPYCACHEPREFIX"] = str(CACHE / "pycache")
    else:
        env["PYTHONDONTWRITEBYTECODE"] = "1"
    return env


def warm_up() -> None:
    """Fill the bytecode cache (every module `foilkit learn` loads) before measuring."""
    task = DATA / "ilp" / "path" / "train"
    run([sys.executable, "-m", "foilkit.cli", "learn", "--quiet", str(task)], timeout=120,
        env=foilkit_env(), cwd=ROOT)


def run_foilkit(case: Case, timeout: float) -> Outcome:
    cmd = [sys.executable, "-m", "foilkit.cli", "learn", "--quiet", str(case.learn_path)]
    result = run(cmd, timeout=timeout, env=foilkit_env(), cwd=ROOT)
    outcome = Outcome(result)
    if result.failure:
        outcome.problem = result.failure
        return outcome
    try:
        programs = _programs(result.stdout)
    except FoilkitError as err:
        outcome.problem = f"unreadable output: {err}"
        return outcome
    _score_all(case, outcome, programs)
    return outcome


def run_foil6_case(case: Case, binary: Path, timeout: float) -> Outcome:
    if case.d_file is None:
        return Outcome(problem=case.note or "no .d file")
    result, options = run_foil6(binary, case.d_file, timeout)
    outcome = Outcome(result, options=options)
    if result.failure:
        outcome.problem = result.failure
        return outcome
    definitions = foil6_definitions(result.stdout)
    if not definitions:
        last = (result.stdout.strip().splitlines() or ["no output"])[-1]
        outcome.problem = f"no definitions: {last[:100]}"
        return outcome
    programs = {}
    try:
        for task in case.tasks:
            programs[task.key] = foil6_clauses(definitions.get(task.target, []), task)
    except Untranslatable as err:
        outcome.problem = str(err)[:160]
        return outcome
    _score_all(case, outcome, programs)
    return outcome


def popper_python() -> str:
    """Popper's interpreter: the cache's virtual environment when there is one."""
    venv = CACHE / "popper-venv" / "bin" / "python"
    return str(venv) if venv.exists() else sys.executable


_STARS = re.compile(r"^\*{10} SOLUTION \*{10}$", re.M)
_ELAPSED = re.compile(r"^\s*\d+(\.\d+)?s ", re.M)  # Popper's log lines start "11.3s "


def popper_program(output: str) -> str | None:
    """The rules of Popper's last printed solution, or None."""
    output = _ELAPSED.sub("", output)
    marks = list(_STARS.finditer(output))
    if not marks:
        return None
    rules = []
    for line in output[marks[-1].end():].splitlines()[1:]:
        if line.startswith("*"):
            break
        if line.startswith(("Precision:", "tp:")):
            continue
        rules.append(line.strip())
    return "\n".join(r for r in rules if r)


def run_popper_case(case: Case, popper: Path, timeout: float) -> Outcome:
    if case.group not in ("popper", "popper-examples"):
        return Outcome(problem="not a Popper task")
    cmd = [popper_python(), str(popper / "popper.py"), str(case.learn_path),
           "--timeout", str(int(timeout))]
    result = run(cmd, timeout=timeout + 120, cwd=popper, env=_popper_env())
    outcome = Outcome(result)
    if result.failure:
        outcome.problem = result.failure
        return outcome
    text = popper_program(result.stdout + "\n" + result.stderr)
    if text is None:
        outcome.problem = "no solution"
        return outcome
    try:
        programs = _programs(text)
    except FoilkitError as err:
        outcome.problem = f"unreadable program: {err}"[:160]
        return outcome
    _score_all(case, outcome, programs)
    return outcome


def _popper_env() -> dict:
    """SWI-Prolog >= 9.1 unpacked into the cache (see ../shared/reference/peers.md)."""
    env = dict(os.environ)
    swi = CACHE / "swipl"
    if swi.is_dir():
        env["SWI_HOME_DIR"] = str(swi / "usr" / "lib" / "swi-prolog")
        env["PATH"] = f"{swi / 'usr' / 'bin'}:{env.get('PATH', '')}"
        libs = swi / "usr" / "lib" / "x86_64-linux-gnu"
        env["LD_LIBRARY_PATH"] = f"{libs}:{env.get('LD_LIBRARY_PATH', '')}"
    return env


# -- the report -------------------------------------------------------------------


def _acc(s: Score | None) -> str:
    if s is None:
        return "–"
    if s.failure:
        return f"({s.failure})"
    extra = f" ({s.timeouts} t/o)" if s.timeouts else ""
    return f"{s.accuracy:.4f}{extra}"


def _cost(o: Outcome) -> str:
    if o.run is None:
        return "–"
    if o.run.timed_out:
        # The killed child's own usage is lost with it: only the wall time is known.
        return f"> {o.run.wall:.0f} s wall"
    return f"{o.run.cpu:.2f} s, {o.run.rss_mb:.0f} MB"


def _cell(o: Outcome | None) -> tuple[str, str, str]:
    if o is None:
        return "–", "–", "–"
    if o.problem and o.train is None:
        cost = _cost(o) if o.run else "–"
        return f"**{o.problem}**", "–", cost
    opts = f" (`{' '.join(o.options)}`)" if o.options else ""
    return _acc(o.train), _acc(o.test), _cost(o) + opts


def _verdict(ok: bool | None) -> str:
    return "not measured" if ok is None else ("met" if ok else "**missed**")


def _better_or_equal(a: Score | None, b: Score | None) -> bool | None:
    if a is None or b is None or a.accuracy is None or b.accuracy is None:
        return None
    return a.accuracy >= b.accuracy - 1e-12


def checks(case: Case, n: int, ours: Outcome, foil6: Outcome, popper: Outcome | None) -> dict:
    """Each target of the issue for this case: True, False, or None (not measured)."""
    out: dict[str, bool | None] = {}
    measured = ours.run is not None and not ours.problem
    f6_measured = foil6.run is not None and not foil6.problem
    out["acc >= FOIL 6"] = _better_or_equal(ours.train, foil6.train) if f6_measured else None
    if case.group == "scale":
        out["ahead of FOIL 6"] = (
            ours.run.cpu < foil6.run.cpu and bool(out["acc >= FOIL 6"])
            if measured and f6_measured else None
        )
    elif n <= SMALL:
        out["CPU <= 3x FOIL 6 + 0.3 s"] = (
            ours.run.cpu <= 3 * foil6.run.cpu + 0.3 if measured and f6_measured else None
        )
    out["memory <= 500 MB"] = (
        ours.run.rss_mb <= MEMORY_MB if ours.run is not None and not ours.run.timed_out else None
    )
    if popper is not None and case.group in ("popper", "popper-examples"):
        p_measured = popper.run is not None and not popper.problem
        out[">= Popper at <= 1/10 CPU"] = (
            bool(_better_or_equal(ours.train, popper.train)) and ours.run.cpu <= popper.run.cpu / 10
            if measured and p_measured else None
        )
    return out


def row(case: Case, n: int, ours: Outcome, foil6: Outcome, popper: Outcome | None,
        verdicts: dict, with_popper: bool) -> list[str]:
    cells = [f"{case.group}/{marked(case.name)}", str(n), *_cell(ours), *_cell(foil6)]
    if with_popper:
        cells += list(_cell(popper))
    cells.append("; ".join(f"{k}: {_verdict(v)}" for k, v in verdicts.items()))
    return cells


def table(header: list[str], rows: list[list[str]]) -> str:
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(r) + " |" for r in rows]
    return "\n".join(lines)


def summary(results: list[tuple[Case, dict]]) -> list[str]:
    """One line per target: where it is met, missed or not measured, on the tasks not
    tuned on (`bench.development`); the development tasks are named apart."""
    lines = []
    names = sorted({k for _, v in results for k in v})
    tuned = sorted({f"{c.group}/{c.name}" for c, _ in results if c.name in DEVELOPMENT_TASKS})
    for name in names:
        judged = [(c, v[name]) for c, v in results
                  if name in v and c.name not in DEVELOPMENT_TASKS]
        met = [c for c, ok in judged if ok is True]
        missed = [f"{c.group}/{c.name}" for c, ok in judged if ok is False]
        unmeasured = [f"{c.group}/{c.name}" for c, ok in judged if ok is None]
        text = f"- **{name}**: met on {len(met)} of {len(judged)}"
        if missed:
            text += f"; missed on {', '.join(missed)}"
        if unmeasured:
            text += f"; not measured on {', '.join(unmeasured)}"
        lines.append(text)
    if tuned:
        lines.append(f"- Not counted above, as developed and tuned on: {', '.join(tuned)}")
    return lines


# -- start-up ---------------------------------------------------------------------


STARTUP_TASK = DATA / "ilp" / "grandparent" / "train"


def startup_rows(repeats: int) -> list[list[str]]:
    """Whole-process CPU of the steps of `foilkit learn` on a ~100-example task, with
    bytecode cached (as installed) and compiled at every start."""
    py = sys.executable
    steps = [
        ("`python -c pass`", [py, "-c", "pass"]),
        ("`python -c 'import numpy'`", [py, "-c", "import numpy"]),
        ("`python -c 'import foilkit'`", [py, "-c", "import foilkit"]),
        ("`foilkit learn --help`", [py, "-m", "foilkit.cli", "learn", "--help"]),
        (f"`foilkit learn {STARTUP_TASK.relative_to(DATA)}` (40+/80- examples)",
         [py, "-m", "foilkit.cli", "learn", "--quiet", str(STARTUP_TASK)]),
    ]
    rows = []
    for label, cmd in steps:
        cells = [label]
        for bytecode in (True, False):
            env = foilkit_env(bytecode)
            cpus = [run(cmd, timeout=60, env=env, cwd=ROOT).cpu for _ in range(repeats)]
            cells += [f"{statistics.median(cpus):.3f}", f"{min(cpus):.3f}–{max(cpus):.3f}"]
        rows.append(cells)
    return rows


# -- main ---------------------------------------------------------------------------


def machine() -> str:
    load = os.getloadavg()
    with open("/proc/meminfo") as fh:
        mem = int(fh.readline().split()[1]) / 1024 / 1024
    return (
        f"Machine: {os.cpu_count()} cores, {mem:.0f} GiB, Python {platform.python_version()}, "
        f"numpy {np.__version__}; load average {load[0]:.1f} / {load[1]:.1f} / {load[2]:.1f} "
        "at the start (shared machine: CPU seconds are the figure to read)."
    )


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m bench.peers",
                                     description=__doc__.split("\n")[0])
    parser.add_argument("--data", type=Path, default=DATA)
    parser.add_argument("--foil6", help="a built FOIL 6.4 binary")
    parser.add_argument("--foil6-src", help="a folder of FOIL 6.4's unpacked sources")
    parser.add_argument("--popper", type=Path, help="a built Popper checkout (popper.py)")
    parser.add_argument("--popper-examples", type=Path,
                        help="Popper's examples/ folder: an extra held-out task set")
    parser.add_argument("--timeout", type=float, default=300.0,
                        help="wall seconds per system per task")
    parser.add_argument("--examples-timeout", type=float, default=60.0,
                        help="the same for the --popper-examples tasks")
    parser.add_argument("--scale", type=int, default=SCALE)
    parser.add_argument("--only", nargs="*", help="only the cases of these names")
    parser.add_argument("--startup-repeats", type=int, default=9,
                        help="runs per start-up step (0: no start-up section)")
    parser.add_argument("--no-shared", action="store_true",
                        help="only the --popper-examples tasks")
    parser.add_argument("--out", type=Path, default=ROOT / "bench" / "results" / "peers.md")
    args = parser.parse_args(argv)
    started = datetime.now(UTC).strftime("%Y-%m-%d %H:%M UTC")
    head = machine()
    binary = find_foil6(args.foil6, args.foil6_src)
    warm_up()
    with tempfile.TemporaryDirectory(prefix="foilkit-peers-") as tmp:
        work = Path(tmp)
        cases = [] if args.no_shared else (
            shared_cases(args.data, work) + (scale_cases(work, args.scale) if args.scale else [])
        )
        extra, unread = ([], [])
        if args.popper_examples:
            extra, unread = popper_example_cases(args.popper_examples, work)
        n_read = len(extra)
        if args.only:
            cases = [c for c in cases if c.name in args.only]
            extra = [c for c in extra if c.name in args.only]
        sections = []
        for title, group, timeout in (("Shared tasks and 100x generated tasks", cases,
                                       args.timeout),
                                      ("Popper's examples/ (held out: never tuned on)", extra,
                                       args.examples_timeout)):
            if not group:
                continue
            rows, results = [], []
            for case in group:
                n = _examples(case)
                print(f"{case.group}/{case.name} ({n} examples)", file=sys.stderr, flush=True)
                ours = run_foilkit(case, timeout)
                theirs = run_foil6_case(case, binary, timeout)
                popper = (run_popper_case(case, args.popper, args.timeout)
                          if args.popper and case.group == "popper" else None)
                verdicts = checks(case, n, ours, theirs, popper)
                rows.append(row(case, n, ours, theirs, popper, verdicts, bool(args.popper)))
                results.append((case, verdicts))
                print("  " + " | ".join(rows[-1][2:]), file=sys.stderr, flush=True)
            header = ["task", "examples", "foilkit train", "foilkit test", "foilkit CPU, RSS",
                      "FOIL 6 train", "FOIL 6 test", "FOIL 6 CPU, RSS"]
            if args.popper:
                header += ["Popper train", "Popper test", "Popper CPU, RSS"]
            header.append("targets")
            sections += [f"## {title}", "", table(header, rows), "", "Targets:", "",
                         *summary(results), ""]
        if unread:
            sections += [
                f"foilkit reads {n_read} of {n_read + len(unread)} task folders of "
                "Popper's examples/; not read:", "",
                *[f"- `{name}`: {why}" for name, why in unread], "",
            ]
    startup = startup_rows(args.startup_repeats) if args.startup_repeats else []
    scorer = (f"SWI-Prolog (`{SWIPL}`), each example under a {2.0:g} s limit"
              if SWIPL else "**foilkit's own evaluator: SWI-Prolog (`swipl`) is not installed**")
    command = command_line("bench.peers", argv)
    parts = [
        "# bench.peers — foilkit, FOIL 6.4 and Popper side by side",
        "",
        f"Run: `{command}` at {started}, foilkit at {_revision()}.",
        *([f"**A partial run**: only {', '.join(args.only)} (`--only`)."] if args.only else []),
        head,
        f"Scorer: {scorer}; every program is scored on the same examples.",
        "FOIL 6.4: built from `foil6.sh` of github.com/rainoftime/SpeedyFOIL in "
        f"`{CACHE}` (`{binary}`), run as `foil -v0 < FILE.d`.",
        "Popper: " + (f"`{args.popper}`, `--timeout {int(args.timeout)}`." if args.popper
                      else "not run (no `--popper DIR`): its columns and target are not "
                      "measured."),
        "",
        "Each cell: accuracy by the scorer (train; test on the held-out split or the "
        "file's test cases), then CPU seconds (user + system, whole process, Python start "
        "included) and peak RSS. A `.d` file with several targets is one process and "
        "its accuracies are pooled over its targets' examples. Tuples with a missing "
        "value `?` (crx) are left out of every system's score (foilkit's reader drops "
        "them; FOIL 6 learns from the file as it is).",
        "",
        *sections,
        *(startup_section(startup, args.startup_repeats) if startup else []),
    ]
    text = "\n".join(parts)
    print(text)
    if args.out:
        args.out.parent.mkdir(parents=True, exist_ok=True)
        atomic_write(args.out, text)
    return 0


def startup_section(startup: list[list[str]], repeats: int) -> list[str]:
    return [
        f"## Start-up: `foilkit learn`, CPU seconds of the whole process "
        f"(median and range of {repeats} runs)",
        "",
        "With the bytecode cached, as a pip-installed package has it (the foilkit runs "
        "above are measured so, after one warm-up run), and compiled at every start (this "
        "machine sets `PYTHONDONTWRITEBYTECODE=1`).",
        "",
        table(["step", "cached: median", "range", "compiled: median", "range"], startup),
        "",
        "Target: `foilkit learn` on a ~100-example task in < 0.4 s CPU, whole process: "
        f"{_verdict(float(startup[-1][1]) < 0.4)} with cached bytecode, "
        f"{_verdict(float(startup[-1][3]) < 0.4)} compiling it.",
        "",
    ]


def _revision() -> str:
    import subprocess

    done = subprocess.run(["git", "-C", str(ROOT), "rev-parse", "--short", "HEAD"],
                          capture_output=True, text=True)
    dirty = subprocess.run(["git", "-C", str(ROOT), "status", "--porcelain", "--", "foilkit"],
                           capture_output=True, text=True).stdout.strip()
    return f"`{done.stdout.strip() or '?'}`" + (" (with uncommitted changes)" if dirty else "")


if __name__ == "__main__":
    raise SystemExit(main())
