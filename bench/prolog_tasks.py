"""FOIL on every example directory of Popper's repository, Prolog background included,
and (with --popper) Popper itself on the same directories, in one run.

    nice python -m bench.prolog_tasks [--popper POPPER] [--popper-timeout S]
        [--only NAME ...] [--out FILE] [DIR]

DIR holds Popper's `examples/` (default: POPPER/examples with --popper, else
~/.cache/foilkit-peers/popper-examples/examples; see ../shared/reference/peers.md
for getting and building Popper; neither is ever copied into this repository).
Each directory is read and learned by foilkit in a fresh subprocess (memory
capped at 6 GB, 300 s wall limit, FOIL's own `time_limit` 120 s), twice: with
foilkit's defaults (`mdl="auto"`: encoding-length stopping, unless the learned
theory compresses nothing and the fit without it explains every example; the
list tasks have 4-20 examples, too few for any clause to pay for its bits) and
with `mdl=False`. The list tasks are the development tasks of that rule. With
--popper, `popper.py DIR --timeout S` runs next (bench.peers' driver: its own
interpreter in ~/.cache/foilkit-peers/popper-venv, SWI-Prolog >= 9.1 from
~/.cache/foilkit-peers/swipl). Every program, foilkit's and Popper's, is scored
by one scorer, `bench.prolog_score` (SWI-Prolog, bk.pl consulted when it holds
Prolog), on the task's own examples (the closed world of the target's types
where exs.pl has no negatives). CPU seconds: foilkit's worker process plus its
swipl child (read + learn + score); Popper's whole process (wait4). A run with
--only prints its report, and writes it only where --out says (never over the
full run's bench/results/prolog_tasks.md).
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import resource
import subprocess
import sys
import time
from datetime import UTC, datetime
from pathlib import Path

from foilkit.fileio import atomic_write

ROOT = Path(__file__).resolve().parents[1]
RESULTS = ROOT / "bench" / "results" / "prolog_tasks.md"
DEFAULT = Path.home() / ".cache" / "foilkit-peers" / "popper-examples" / "examples"
LIST_TASKS = [
    "synthesis-dropk", "synthesis-droplast", "synthesis-length", "synthesis-reverse",
    "synthesis-sorted", "synthesis-filter", "synthesis-finddupl", "synthesis-contains",
    "synthesis-alleven", "synthesis-next",
]
MEMORY = 6 * 1024**3
WALL = 300
SETTINGS = {"default": {}, "mdl=False": {"mdl": False}}


def worker(path: str, settings: str) -> None:
    """Run in the subprocess: read, learn, score; print one JSON line."""
    import warnings

    warnings.simplefilter("ignore")
    start = time.process_time()
    out: dict = {"path": path}
    try:
        from foilkit import FOIL, Task

        task = Task.from_directory(path)
        out["examples"] = [len(task.pos), len(task.neg or ())]
        out["prolog"] = sorted(f"{n}/{a}" for n, a in task.background.externals)
        model = FOIL(time_limit=120, **json.loads(settings)).fit(task)
        score = model.theory_.score(task)
        out.update(status="learned", accuracy=score["accuracy"], clauses=len(model.theory_),
                   theory=str(model.theory_), timed_out=bool(model.timed_out_))
        engines = {id(r.engine): r.engine for r in task.background.externals.values()}
        for engine in engines.values():
            engine.close()
    except Exception as err:  # noqa: BLE001 - the bench reports what stopped each task
        out.update(status="error", error=f"{type(err).__name__}: {str(err).splitlines()[0]}")
    children = resource.getrusage(resource.RUSAGE_CHILDREN)
    out["cpu"] = time.process_time() - start + children.ru_utime + children.ru_stime
    print(json.dumps(out))


def _limit() -> None:
    resource.setrlimit(resource.RLIMIT_AS, (MEMORY, MEMORY))


def run(path: Path, settings: dict) -> dict:
    cmd = [sys.executable, "-m", "bench.prolog_tasks", "--worker", str(path), json.dumps(settings)]
    try:
        proc = subprocess.run(cmd, capture_output=True, text=True, timeout=WALL, cwd=ROOT,
                              preexec_fn=_limit, env={**os.environ, "PYTHONPATH": str(ROOT)})
    except subprocess.TimeoutExpired:
        return {"status": "error", "error": f"over {WALL} s wall", "cpu": float("nan")}
    lines = [x for x in proc.stdout.splitlines() if x.startswith("{")]
    if not lines:
        tail = (proc.stderr.strip().splitlines() or ["no output"])[-1]
        return {"status": "error", "error": f"worker died: {tail[:120]}", "cpu": float("nan")}
    return json.loads(lines[-1])


# -- one scorer for both systems ---------------------------------------------------


def _case(path: Path):
    """bench.peers' Case for a directory (its tasks read once, in this process), or the
    error that stops foilkit reading it."""
    from bench.peers import Case
    from foilkit.errors import FoilkitError
    from foilkit.learning.task import read_tasks

    try:
        return Case(path.name, "popper-examples", path, None, read_tasks(path)), None
    except FoilkitError as err:
        return None, f"{type(err).__name__}: {str(err).splitlines()[0]}"


def _close(case) -> None:
    """Stop the swipl children that reading the case's bk.pl started."""
    for task in case.tasks:
        engines = {id(r.engine): r.engine for r in task.background.externals.values()}
        for engine in engines.values():
            engine.close()


def _scored(case, result: dict) -> None:
    """`result["scored"]`: the one scorer's training accuracy of foilkit's theory."""
    from bench.peers import Outcome, _programs, _score_all

    if case is None or result["status"] != "learned":
        return
    outcome = Outcome()
    _score_all(case, outcome, _programs(result["theory"]))
    result["scored"] = outcome.train.accuracy
    result["score_failure"] = outcome.train.failure


def run_popper(case, popper: Path, timeout: float) -> dict:
    from bench.peers import run_popper_case

    outcome = run_popper_case(case, popper, timeout)
    out = {"cpu": outcome.run.cpu if outcome.run else float("nan"),
           "wall": outcome.run.wall if outcome.run else float("nan"),
           "timed_out": bool(outcome.run and outcome.run.wall >= timeout)}
    if outcome.train is None or outcome.train.accuracy is None:
        failure = outcome.problem or (outcome.train.failure if outcome.train else "no score")
        out.update(status="error", error=failure)
    else:
        out.update(status="learned", scored=outcome.train.accuracy)
    return out


# -- the report --------------------------------------------------------------------


def _acc(result: dict | None) -> str:
    if result is None or result["status"] != "learned":
        return "–"
    if result.get("scored") is None:
        return f"({result.get('score_failure') or 'not scored'})"
    return f"{result['scored']:.3f}"


def _cpu(result: dict | None) -> str:
    if result is None or result["status"] != "learned":
        return "–"
    return f"{result['cpu']:.1f}"


def _note(name: str, results: dict, popper: dict | None, timeout: float) -> str:
    notes = []
    for label, result in results.items():
        if result["status"] != "learned":
            notes.append(f"{label}: {result['error']}")
        elif result.get("timed_out"):
            notes.append(f"{label}: FOIL time limit")
        elif result.get("scored") is not None and abs(result["scored"] - result["accuracy"]) > 1e-9:
            notes.append(f"{label}: Theory.score says {result['accuracy']:.3f}")
    if popper is not None:
        if popper["status"] != "learned":
            notes.append(f"Popper: {popper['error']}")
        elif popper["timed_out"]:
            notes.append(f"Popper: best at its {timeout:.0f} s timeout")
    text = "; ".join(dict.fromkeys(notes))
    return text.replace("|", "\\|")


def _solved(result: dict | None) -> bool:
    return bool(result and result["status"] == "learned" and result.get("scored") == 1.0)


def report(rows: list, root: Path, popper: Path | None, timeout: float, command: str) -> str:
    learned = sum(r[1]["default"]["status"] == "learned" for r in rows)
    names = [r[0] for r in rows]
    solved = {label: [n for n, res, _ in rows if _solved(res[label])] for label in SETTINGS}
    lines = [
        "# FOIL on Popper's example directories (Prolog background included)"
        + (", beside Popper" if popper else ""),
        "",
        f"Written by `{command}` on {datetime.now(UTC):%Y-%m-%d %H:%M} UTC, {platform.node()}, "
        f"Python {platform.python_version()}, {os.cpu_count()} cores (shared, loaded); "
        "SWI-Prolog child processes for the Prolog part of bk.pl. One run per setting. "
        f"{len(rows)} directories: {learned} read and learned by foilkit, "
        f"{len(rows) - learned} stopped with the error shown.",
        "",
        "Training accuracy is on the task's own examples (the closed world of the target's "
        "types where exs.pl has no negatives), by one scorer for every program "
        "(`bench.prolog_score`, SWI-Prolog); a note gives foilkit's own `Theory.score` "
        "where it differs. CPU s: foilkit's worker process plus its swipl child, read + "
        "learn + score; Popper's whole process, from wait4.",
        "",
        "Development tasks: the list tasks (marked) are the ones foilkit's default "
        "`mdl=\"auto\"` rule was developed on; the other directories were not tuned on.",
        "",
    ]
    if popper:
        popper_solved = [n for n, _, p in rows if _solved(p)]
        lines += [
            f"Popper: `popper.py DIR --timeout {timeout:.0f}` (Popper's checkout "
            f"{popper.name}; Python packages in ~/.cache/foilkit-peers/popper-venv, "
            "SWI-Prolog 9.2 for janus_swi). Its last printed program is scored; one that "
            "ran to its timeout is its best so far.",
            "",
        ]
    else:
        popper_solved = []
        lines += ["Popper was not run (no `--popper`): no Popper figures.", ""]
    lines += [
        "Correct on every training example (scored 1.000): "
        + ", ".join(f"foilkit {label} {len(v)} of {len(names)}" for label, v in solved.items())
        + (f", Popper {len(popper_solved)} of {len(names)}" if popper else "") + ".",
        "",
    ]
    header = ("| directory | examples +/− | Prolog predicates | default: train acc | CPU s "
              "| mdl=False: train acc | CPU s |")
    rule = "|---|---|---|---|---|---|---|"
    if popper:
        header += " Popper: train acc | CPU s |"
        rule += "---|---|"
    lines += [header + " note |", rule + "---|"]
    for name, results, popper_result in rows:
        default = results["default"]
        ex = default.get("examples")
        ex_text = f"{ex[0]}/{ex[1]}" if ex else "–"
        cells = [f"{name}{' (list task)' if name in LIST_TASKS else ''}", ex_text,
                 str(len(default.get("prolog", ())))]
        for result in results.values():
            cells += [_acc(result), _cpu(result)]
        if popper:
            cells += [_acc(popper_result), _cpu(popper_result)]
        note = _note(name, results, popper_result, timeout).replace(str(root) + "/", "")
        lines.append("| " + " | ".join(cells) + f" | {note} |")
    lines += ["", "## Theories learned on the list tasks", ""]
    for name, results, _ in rows:
        if name not in LIST_TASKS:
            continue
        for label, result in results.items():
            if result["status"] != "learned":
                continue
            lines += [f"### {name}, {label}: training accuracy {_acc(result)}", "", "```prolog",
                      result["theory"] or "% (no clause)", "```", ""]
    return "\n".join(lines) + "\n"


def main(argv: list[str]) -> None:
    if argv[:1] == ["--worker"]:
        worker(argv[1], argv[2])
        return
    parser = argparse.ArgumentParser(prog="python -m bench.prolog_tasks")
    parser.add_argument("examples", nargs="?", type=Path, help="Popper's examples/ folder")
    parser.add_argument("--popper", type=Path, help="a built Popper checkout (popper.py)")
    parser.add_argument("--popper-timeout", type=float, default=60.0,
                        help="Popper's own --timeout, seconds (default 60)")
    parser.add_argument("--only", nargs="*", help="only these directories")
    parser.add_argument("--out", type=Path,
                        help="with --only: write the report here (repository-relative)")
    args = parser.parse_args(argv)
    root = args.examples or (args.popper / "examples" if args.popper else DEFAULT)
    dirs = sorted(p for p in root.iterdir()
                  if p.is_dir() and (not args.only or p.name in args.only))
    rows = []
    for path in dirs:
        case, read_error = _case(path)
        results = {label: run(path, settings) for label, settings in SETTINGS.items()}
        for result in results.values():
            _scored(case, result)
        popper = None
        if args.popper:
            popper = (run_popper(case, args.popper, args.popper_timeout) if case else
                      {"status": "error", "error": f"not scored: {read_error}"})
        if case is not None:
            _close(case)
        rows.append((path.name, results, popper))
        print(f"{path.name:34} " + " ".join(f"{_acc(r)} {_cpu(r)}" for r in results.values())
              + (f" | Popper {_acc(popper)} {_cpu(popper)}" if popper else "")
              + f" {results['default'].get('error', '')[:90]}", flush=True)
    command = "nice python -m bench.prolog_tasks" + (
        f" --popper ~/.cache/foilkit-peers/{args.popper.name} --popper-timeout "
        f"{args.popper_timeout:.0f}" if args.popper else "")
    if args.only:
        command += " --only " + " ".join(args.only)
        if args.out:
            command += f" --out {args.out}"
    text = report(rows, root, args.popper, args.popper_timeout, command)
    if args.only:
        print(text)
        if args.out:
            atomic_write(ROOT / args.out, text)
            print(f"wrote {args.out}")
        return
    atomic_write(RESULTS, text)
    print(f"wrote {RESULTS}")


if __name__ == "__main__":
    main(sys.argv[1:])
