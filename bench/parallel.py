"""Work side by side: `fit_each`'s learning tasks, and the reproduction's quick protocol, in
one process, on joblib's processes and on a local Dask cluster.

    nice python -m bench.parallel [--jobs 2] [--repeats 3] [--sections fit_each reproduce]
                                  [--out bench/results/parallel.md]

fit_each: every target of the shared data's FOIL 6 files and task directories
(`bench.foil_search.cases`), learned with `FOIL()` through `run_each` (the
mechanism of `fit_each`), each fit also timing its own thread's CPU. Each
setting runs `--repeats` times; the figure is wall-clock seconds (the work of
the other processes is not this process's CPU time), median and range, and
the first run apart, since it starts the workers.

reproduce: `experiment.run(Settings.quick(), jobs, backend)` once per backend
(processes, the default; loky; a local Dask cluster of --jobs workers, started
and ended within the run): wall seconds and the CPU the tasks measured in
their processes (a Dask worker's own threads included). The quick protocol
is on development seeds: only times are reported here, never its accuracies.

Every setting must give the same theories (the same measured results) as
one process: the run stops otherwise.
"""

from __future__ import annotations

import argparse
import dataclasses
import os
import statistics
import sys
import time
from datetime import UTC, datetime
from pathlib import Path

from bench.foil import SHARED_DATA, command_line, machine, table
from bench.foil_search import cases
from foilkit import FOIL
from foilkit.fileio import atomic_write
from foilkit.learning.parallel import run_each


def workload(data: Path) -> list:
    """Every training task of the shared data, one per target."""
    return [task for _, tasks, _ in cases(data) for task in tasks]


class _TimedFit:
    """`fit_each`'s job, also timing the CPU of the thread that fits (picklable)."""

    def __call__(self, task):
        cpu, wall = time.thread_time(), time.perf_counter()
        model = FOIL().fit(task)
        return str(model.theory_), time.perf_counter() - wall, time.thread_time() - cpu


def timed_runs(tasks: list, jobs: int, backend: str, repeats: int):
    """Wall seconds of each run; theories, fit seconds and fit CPU of the last one."""
    walls, fits = [], []
    for _ in range(repeats):
        start = time.perf_counter()
        fits = run_each(_TimedFit(), tasks, jobs, backend)
        walls.append(time.perf_counter() - start)
    theories, seconds, cpu = (list(column) for column in zip(*fits, strict=True))
    return walls, theories, seconds, cpu


def fit_each_section(args: argparse.Namespace) -> list[str]:
    tasks = workload(args.data)
    settings = [("one process (a loop of fit)", 1, "loky"),
                (f"joblib processes, jobs={args.jobs}", args.jobs, "loky"),
                (f"local Dask cluster, {args.jobs} workers", args.jobs, "dask")]
    rows, reference, loop_median, longest = [], None, None, None
    for label, jobs, backend in settings:
        walls, theories, seconds, cpu = timed_runs(tasks, jobs, backend, args.repeats)
        if reference is None:
            reference = theories
            i = max(range(len(tasks)), key=seconds.__getitem__)
            longest = (tasks[i].name or tasks[i].target, seconds[i], sum(seconds), cpu[i])
        elif theories != reference:
            changed = [t.name for t, a, b in zip(tasks, theories, reference, strict=True)
                       if a != b]
            raise SystemExit(f"{label}: other theories than the loop on {', '.join(changed)}")
        median = statistics.median(walls)
        loop_median = loop_median or median
        rows.append([label, f"{walls[0]:.2f}", f"{median:.2f}",
                     f"{min(walls):.2f}-{max(walls):.2f}", f"{loop_median / median:.2f}x",
                     f"{sum(cpu):.2f}", f"{max(cpu):.2f}"])
        print(" | ".join(rows[-1]), flush=True)
    return [
        "## fit_each: learning several targets",
        "",
        f"Workload: {len(tasks)} targets (every target of the shared FOIL 6 files and task "
        f"directories), `FOIL()`; {args.repeats} runs per setting. Wall-clock seconds; the "
        "fits' CPU is each fit's own thread (`time.thread_time`), summed over the targets, "
        "of the last run. Every setting learned the same theories as the loop, in the same "
        "order.",
        "",
        table(["setting", "first run, s", "median, s", "range, s", "speed-up (median)",
               "fits' CPU, s", "longest fit's CPU, s"], rows),
        "",
        f"The longest target ({longest[0]}) took {longest[1]:.2f} s ({longest[3]:.2f} s CPU) "
        f"of the loop's {longest[2]:.2f} s of fitting: no number of workers brings a run "
        "below that.",
        "",
    ]


def _measured(results) -> dict:
    from modal.experiment import Results

    return {f.name: getattr(results, f.name) for f in dataclasses.fields(Results)
            if f.name not in ("timing", "seconds")}


def reproduce_section(args: argparse.Namespace) -> list[str]:
    from modal import experiment

    settings = experiment.Settings.quick()
    rows, reference, first = [], None, None
    for label, backend in (("processes (the default pool)", "processes"),
                           ("joblib processes (loky)", "loky"),
                           (f"local Dask cluster, {args.jobs} workers", "dask")):
        start = time.perf_counter()
        results = experiment.run(settings, jobs=args.jobs, backend=backend)
        wall = time.perf_counter() - start
        measured = _measured(results)
        if reference is None:
            reference, first = measured, wall
        elif measured != reference:
            changed = [k for k in measured if measured[k] != reference[k]]
            raise SystemExit(f"{label}: other results than processes in {', '.join(changed)}")
        tasks_cpu = sum(p["cpu"] for p in results.timing["parts"].values())
        rows.append([label, f"{wall:.1f}", f"{first / wall:.2f}x", f"{tasks_cpu:.1f}",
                     str(results.timing["tasks"])])
        print(" | ".join(rows[-1]), flush=True)
    return [
        "## reproduce: the quick protocol",
        "",
        f"`experiment.run(Settings.quick(), jobs={args.jobs}, backend=...)`, one run per "
        "backend: the pool and the Dask cluster start and end their workers within the run; "
        "loky's workers are joblib's, kept from the fit_each section when it ran first. "
        "Wall-clock seconds "
        "of the whole run (simulating the protocol included); the tasks' CPU is what each "
        "task measured in its process (`time.process_time`, summed), which in a Dask worker "
        "includes the worker's own threads. Every backend gave the same results as the "
        "processes run (everything `Results` holds but its times). Development seeds: times "
        "only.",
        "",
        table(["backend", "wall, s", "speed-up vs processes", "tasks' CPU, s", "tasks"], rows),
        "",
    ]


SECTIONS = {"fit_each": fit_each_section, "reproduce": reproduce_section}


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m bench.parallel",
                                     description=__doc__.split("\n")[0])
    parser.add_argument("--jobs", type=int, default=os.cpu_count() or 2)
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--sections", nargs="+", choices=tuple(SECTIONS),
                        default=list(SECTIONS))
    parser.add_argument("--data", type=Path, default=SHARED_DATA)
    parser.add_argument("--out", type=Path,
                        default=Path(__file__).parent / "results" / "parallel.md")
    argv = sys.argv[1:] if argv is None else argv
    args = parser.parse_args(argv)
    started = datetime.now(UTC).strftime("%Y-%m-%d %H:%M UTC")
    head = machine()
    body = [line for name in args.sections for line in SECTIONS[name](args)]
    command = command_line("bench.parallel", argv)
    lines = [
        "# bench.parallel — work side by side: fit_each and the reproduction",
        "",
        f"Run: `{command}` at {started}.",
        head,
        "",
        *body,
    ]
    atomic_write(args.out, "\n".join(lines))
    print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
