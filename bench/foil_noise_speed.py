"""Noisy recursive 10x tasks: how long FOIL takes, and where the slowest run spends it.

    python -m bench.foil_noise_speed [--seeds 5] [--out bench/results/foil_noise_speed.md]

The 10x generated ancestor and path tasks (bench.foil_tasks), 5% of the
training labels flipped (bench.foil.flip_labels); CPU seconds of
`FOIL().fit`, test accuracy on a clean test task of the same generator, and a
cProfile of the slowest run (functions by cumulative time).
"""

from __future__ import annotations

import argparse
import cProfile
import io
import pstats
import time
from datetime import UTC, datetime
from pathlib import Path

from bench.foil import flip_labels, machine
from bench.foil_tasks import ancestor, path
from foilkit import FOIL
from foilkit.fileio import atomic_write

TASKS = {"ancestor": ancestor, "path": path}
# A test task comes from a seed no training task uses.
TEST_SEED = 1000


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m bench.foil_noise_speed",
                                     description=__doc__.split("\n")[0])
    parser.add_argument("--seeds", type=int, default=5)
    parser.add_argument("--out", type=Path,
                        default=Path(__file__).parent / "results" / "foil_noise_speed.md")
    args = parser.parse_args(argv)
    started = datetime.now(UTC).strftime("%Y-%m-%d %H:%M UTC")
    lines = [
        "# Noisy recursive 10x tasks: FOIL's CPU time",
        "",
        f"Written by `python -m bench.foil_noise_speed --seeds {args.seeds}` on {started}.",
        machine(),
        "",
        "| task | seed | CPU s | clauses | test accuracy |",
        "|---|---|---|---|---|",
    ]
    slowest = (0.0, None, None)
    for name, make in TASKS.items():
        test = make(scale=10, seed=TEST_SEED)
        for seed in range(args.seeds):
            train = flip_labels(make(scale=10, seed=seed), 0.05, seed)
            start = time.process_time()
            theory = FOIL().fit(train).theory_
            cpu = time.process_time() - start
            lines.append(f"| {name} | {seed} | {cpu:.2f} | {len(theory)} | "
                         f"{theory.score(test)['accuracy']:.3f} |")
            if cpu > slowest[0]:
                slowest = (cpu, name, train)
    cpu, name, train = slowest
    profile = cProfile.Profile()
    profile.runcall(FOIL().fit, train)
    text = io.StringIO()
    pstats.Stats(profile, stream=text).sort_stats("cumulative").print_stats(15)
    lines += ["", f"## Profile of the slowest run ({name}, {cpu:.2f} s CPU)", "", "```text",
              *[line for line in text.getvalue().splitlines() if line.strip()][:30], "```", ""]
    atomic_write(args.out, "\n".join(lines))
    print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
