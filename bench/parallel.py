"""Several learning tasks side by side: `fit_each` with one process, with joblib's
processes and with a local Dask cluster, on the same tasks.

    nice python -m bench.parallel [--jobs 2] [--repeats 3] [--out bench/results/parallel.md]

The workload is every target of the shared data's FOIL 6 files and task
directories (`bench.foil_search.cases`), learned with `FOIL()`. Each setting
runs `--repeats` times; the figure is wall-clock seconds (the work of the
other processes is not this process's CPU time), median and range, and the
first run apart, since it starts the workers. Every setting must give the
same theories as the loop, in the same order: the run stops otherwise.
"""

from __future__ import annotations

import argparse
import os
import statistics
import time
from datetime import UTC, datetime
from pathlib import Path

from bench.foil import SHARED_DATA, machine, table
from bench.foil_search import cases
from foilkit import FOIL, fit_each
from foilkit.fileio import atomic_write


def workload(data: Path) -> list:
    """Every training task of the shared data, one per target."""
    return [task for _, tasks, _ in cases(data) for task in tasks]


def timed_runs(tasks: list, jobs: int, backend: str, repeats: int):
    """Wall seconds of each run, and the theories and fit seconds of the last one."""
    walls, models = [], []
    for _ in range(repeats):
        start = time.perf_counter()
        models = fit_each(FOIL(), tasks, jobs=jobs, backend=backend)
        walls.append(time.perf_counter() - start)
    return walls, [str(m.theory_) for m in models], [m.seconds_ for m in models]


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m bench.parallel",
                                     description=__doc__.split("\n")[0])
    parser.add_argument("--jobs", type=int, default=os.cpu_count() or 2)
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--data", type=Path, default=SHARED_DATA)
    parser.add_argument("--out", type=Path,
                        default=Path(__file__).parent / "results" / "parallel.md")
    args = parser.parse_args(argv)
    started = datetime.now(UTC).strftime("%Y-%m-%d %H:%M UTC")
    head = machine()
    tasks = workload(args.data)
    settings = [("one process (a loop of fit)", 1, "loky"),
                (f"joblib processes, jobs={args.jobs}", args.jobs, "loky"),
                (f"local Dask cluster, {args.jobs} workers", args.jobs, "dask")]
    rows, reference, loop_median, longest = [], None, None, None
    for label, jobs, backend in settings:
        walls, theories, seconds = timed_runs(tasks, jobs, backend, args.repeats)
        if reference is None:
            reference = theories
            i = max(range(len(tasks)), key=seconds.__getitem__)
            longest = (tasks[i].name or tasks[i].target, seconds[i], sum(seconds))
        elif theories != reference:
            changed = [t.name for t, a, b in zip(tasks, theories, reference, strict=True)
                       if a != b]
            raise SystemExit(f"{label}: other theories than the loop on {', '.join(changed)}")
        median = statistics.median(walls)
        loop_median = loop_median or median
        rows.append([label, f"{walls[0]:.2f}", f"{median:.2f}",
                     f"{min(walls):.2f}-{max(walls):.2f}", f"{loop_median / median:.2f}x"])
        print(" | ".join(rows[-1]), flush=True)
    command = "nice python -m bench.parallel" + (" " + " ".join(argv) if argv else "")
    lines = [
        "# bench.parallel — learning several targets side by side",
        "",
        f"Run: `{command}` at {started}.",
        head,
        "",
        f"Workload: {len(tasks)} targets (every target of the shared FOIL 6 files and task "
        f"directories), `FOIL()`; {args.repeats} runs per setting. Wall-clock seconds; every "
        "setting learned the same theories as the loop, in the same order.",
        "",
        table(["setting", "first run, s", "median, s", "range, s", "speed-up (median)"], rows),
        "",
        f"The longest target ({longest[0]}) took {longest[1]:.2f} s of the loop's "
        f"{longest[2]:.2f} s of fitting: no number of workers brings a run below that.",
        "",
    ]
    atomic_write(args.out, "\n".join(lines))
    print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
