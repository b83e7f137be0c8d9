"""`foilkit world`: generate the ball, box and ramp room's transitions to one .npz file.

    foilkit world --seeds 0,1,2 --out train.npz
    foilkit world --seeds 100-102 --out test.npz --configs 'box-left/*'
    foilkit world --list
    foilkit world --summary train.npz

After writing, it prints one line per Table 1 mode family: how many steps of
the data follow that formula.
"""

from __future__ import annotations

import argparse
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from .physics import Dataset


def _seeds(text: str) -> list[int]:
    """`0,1,2` or `0-2` (ranges inclusive), or a mix: `0-2,7`."""
    seeds: list[int] = []
    try:
        for part in text.split(","):
            lo, _, hi = part.strip().partition("-")
            seeds.extend(range(int(lo), int(hi or lo) + 1))
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"seeds must be integers like 0,1,2 or 0-2, not {text!r}"
        ) from None
    return seeds


def register_world(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser(
        "world",
        help="simulate the paper's ball, box and ramp room and save the transitions",
        description="Run one 200-step block of the pymunk room per seed and configuration, "
        "write all transitions to one .npz file (spatial.physics.Dataset) and print how "
        "many steps follow each mode of the paper's Table 1.",
    )
    parser.add_argument(
        "--seeds", type=_seeds, metavar="LIST", help="seeds, e.g. 0,1,2 or 0-2 (required)"
    )
    parser.add_argument("--out", metavar="FILE", help="the .npz file to write (required)")
    parser.add_argument(
        "--configs",
        metavar="NAMES",
        help="comma-separated configuration names or glob patterns (default: all 40)",
    )
    parser.add_argument("--steps", type=int, default=200, help="steps per block (default 200)")
    parser.add_argument("--list", action="store_true", help="list the configurations and exit")
    parser.add_argument(
        "--summary", metavar="FILE", help="print the mode summary of an existing .npz and exit"
    )
    parser.add_argument("--quiet", action="store_true", help="no progress bar")
    parser.set_defaults(func=run_world)


def run_world(args: argparse.Namespace) -> int:
    from .physics import CONFIGS, PhysicsError, generate
    from .physics import Dataset as _Dataset

    if args.list:
        width = max(len(c.name) for c in CONFIGS)
        for c in CONFIGS:
            print(f"{c.name:<{width}}  {c.description}")
        return 0
    if args.summary:
        dataset = _Dataset.load(args.summary)
        _report(args.summary, dataset)
        return 0
    if args.seeds is None or args.out is None:
        raise PhysicsError("give --seeds and --out (or --list to see the configurations)")
    from foilkit.fileio import check_writable

    # Before the simulation, so a bad --out fails at once.
    check_writable(args.out, error=PhysicsError, what="dataset")
    configs = [c.strip() for c in args.configs.split(",")] if args.configs else None
    dataset = generate(args.seeds, configs, args.steps, progress=not args.quiet)
    dataset.save(args.out)
    _report(f"wrote {args.out}", dataset)
    return 0


def _report(title: str, dataset: Dataset) -> None:
    from .physics import classify, summary

    blocks, configs = len(dataset.block_ids), len(set(dataset.config.tolist()))
    seeds = ",".join(map(str, sorted(set(dataset.seed.tolist()))))
    print(
        f"{title}: {blocks} block{'s' * (blocks != 1)}, {len(dataset)} steps, "
        f"{configs} configuration{'s' * (configs != 1)}, seeds {seeds}"
    )
    for line in summary(classify(dataset), dataset.constants):
        print(line)
