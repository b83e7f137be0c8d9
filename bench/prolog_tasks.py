"""FOIL on every example directory of Popper's repository, Prolog background included.

    python -m bench.prolog_tasks [DIR]     # writes bench/results/prolog_tasks.md

DIR holds Popper's `examples/` (default ~/.cache/foilkit-peers/popper-examples/
examples; see ../shared/reference/peers.md for getting it; the examples are
never copied into this repository). Each directory is read and learned in a
fresh subprocess (memory capped at 6 GB, 300 s wall limit, FOIL's own
`time_limit` 120 s), twice: with foilkit's defaults and with `mdl=False`
(no encoding-length stopping: these tasks have 5-20 examples, too few for
any clause to pay for its bits). Reported: what happened (learned, or the
error that stopped it, first line), training accuracy by `Theory.score`
(the task's own examples), and CPU seconds of the worker process including
its SWI-Prolog child. Popper itself is not run here, so no Popper figures
appear: a comparison counts only when one run measured both.
"""

from __future__ import annotations

import json
import os
import platform
import resource
import subprocess
import sys
import time
from datetime import date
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


def _cell(result: dict) -> tuple[str, str]:
    if result["status"] != "learned":
        return "–", "–"
    return f"{result['accuracy']:.3f}", f"{result['cpu']:.1f}"


def main(argv: list[str]) -> None:
    if argv[:1] == ["--worker"]:
        worker(argv[1], argv[2])
        return
    root = Path(argv[0]) if argv else DEFAULT
    dirs = sorted(p for p in root.iterdir() if p.is_dir())
    rows = []
    for path in dirs:
        default = run(path, {})
        no_mdl = run(path, {"mdl": False})
        rows.append((path.name, default, no_mdl))
        print(f"{path.name:34} {default['status']:8} {_cell(default)} {_cell(no_mdl)} "
              f"{default.get('error', '')[:90]}", flush=True)
    learned = sum(r[1]["status"] == "learned" for r in rows)
    lines = [
        "# FOIL on Popper's example directories (Prolog background included)",
        "",
        f"Written by `python -m bench.prolog_tasks` on {date.today()}, {platform.node()}, "
        f"Python {platform.python_version()}, {os.cpu_count()} cores (shared, loaded); "
        f"SWI-Prolog child processes for the Prolog part of bk.pl. One run per setting. "
        f"{len(rows)} directories: {learned} read and learned, "
        f"{len(rows) - learned} stopped with the error shown.",
        "",
        "Training accuracy is on the task's own examples (Theory.score). CPU is the worker "
        "process plus its swipl child, read + learn + score. Popper was not run in this "
        "bench: no Popper figures.",
        "",
        "| directory | examples +/− | Prolog predicates | default: train acc | CPU s "
        "| mdl=False: train acc | CPU s | note |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for name, default, no_mdl in rows:
        ex = default.get("examples")
        ex_text = f"{ex[0]}/{ex[1]}" if ex else "–"
        prolog = len(default.get("prolog", ()))
        acc, cpu = _cell(default)
        acc2, cpu2 = _cell(no_mdl)
        note = default.get("error", "") or no_mdl.get("error", "")
        if default.get("timed_out"):
            note = "FOIL time limit"
        mark = " (list task)" if name in LIST_TASKS else ""
        note = note.replace("|", "\\|").replace(str(root) + "/", "")
        lines.append(f"| {name}{mark} | {ex_text} | {prolog} | {acc} | {cpu} | {acc2} | {cpu2} "
                     f"| {note} |")
    lines += ["", "## Theories learned on the list tasks (mdl=False)", ""]
    for name, _, no_mdl in rows:
        if name in LIST_TASKS and no_mdl["status"] == "learned":
            correct = "correct on all its examples" if no_mdl["accuracy"] == 1.0 else (
                f"training accuracy {no_mdl['accuracy']:.3f}")
            lines += [f"### {name}: {correct}", "", "```prolog", no_mdl["theory"], "```", ""]
    atomic_write(RESULTS, "\n".join(lines) + "\n")
    print(f"wrote {RESULTS}")


if __name__ == "__main__":
    main(sys.argv[1:])
