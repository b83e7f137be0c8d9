"""`foilkit reproduce`: rerun the paper's experiments and write tables, figures and numbers.

    foilkit reproduce --out results/            # the paper's protocol (under 30 min, 2 cores)
    foilkit reproduce --quick --out /tmp/quick   # a reduced protocol: ~65 s CPU, 2-4 min on 2 cores
    foilkit reproduce --jobs 1 --seed 3
    foilkit reproduce --quick --backend dask     # on the running Dask client, or a local cluster

Writes table1.md, fig5.png, fig6.png, results.json and report.md into a new
folder beside --out, then swaps it in, so --out holds one complete run (the
old one until the new one is done). Ctrl-C ends the workers at once and
leaves --out as it was.
"""

from __future__ import annotations

import argparse
import os
import shutil
import sys
import tempfile
from pathlib import Path

from foilkit.commands import positive_int
from modal.task_pool import BACKENDS


def _seed(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        value = -1
    if value < 0:
        raise argparse.ArgumentTypeError(f"must be an integer >= 0, not {text!r}")
    return value


def register_reproduce(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser(
        "reproduce",
        help="rerun the paper's experiments: Table 1, Figures 5 and 6",
        description="Simulate the paper's protocol on the pymunk room (120 training and 120 "
        "test blocks, 5 presentation orders), learn the modal model and the baselines "
        "(LWR, SVM, 1-NN) at increasing numbers of training blocks, and write table1.md, "
        "fig5.png, fig6.png, results.json and report.md.",
    )
    parser.add_argument("--out", default="reproduce", metavar="DIR",
                        help="folder for the results (default: ./reproduce)")
    parser.add_argument("--quick", action="store_true",
                        help="a reduced protocol to check the pipeline, not the paper's "
                        "numbers: 40 training and 40 test blocks (one seed each), 5 orders, "
                        "curves up to 40 blocks; about 65 s of CPU, 2 to 4 minutes wall on "
                        "2 cores (measured: 63 s CPU, 111 s wall)")
    parser.add_argument("--jobs", type=positive_int, default=None, metavar="N",
                        help="processes running orders and baselines side by side "
                        "(default: all cores)")
    parser.add_argument("--backend", choices=BACKENDS, default="processes",
                        help="where --jobs run: processes = a pool of processes on this "
                        "machine (default); loky, dask, ray = joblib's backends, as in "
                        "`foilkit learn --backend` (dask: the running Dask client or a local "
                        "cluster of --jobs workers, extra 'dask'; ray: extra 'ray'). The same "
                        "results on every backend")
    parser.add_argument("--seed", type=_seed, default=0, metavar="S",
                        help="seed of the presentation orders and the learners (default 0); "
                        "the simulation seeds are the protocol's own")
    parser.add_argument("--quiet", action="store_true", help="no progress bars or summary")
    parser.set_defaults(func=run_reproduce)


# What a folder may hold to be replaced by a new run: the files of an earlier one.
_RUN_FILES = {"results.json", "table1.md", "report.md", "fig5.png", "fig6.png"}


def _staging(out: Path) -> Path:
    """A new folder beside --out for the run; --out is checked to be replaceable first."""
    from modal import ModalError, report

    if out.exists() and not out.is_dir():
        raise ModalError(f"--out {out}: it is a file, not a folder")
    if out.is_dir():
        other = sorted(p.name for p in out.iterdir() if p.name not in _RUN_FILES)
        if other:
            raise ModalError(
                f"--out {out}: the folder holds files that are not an earlier run's "
                f"({', '.join(other[:3])}{' ...' if len(other) > 3 else ''}); give a new or "
                "empty folder, or an earlier reproduce folder"
            )
    parent = report.prepare_folder(out.resolve().parent)
    return Path(tempfile.mkdtemp(dir=parent, prefix=f".{out.name}.", suffix=".run"))


def _swap_in(staged: Path, out: Path) -> None:
    """Replace --out by the finished run: it holds one complete run, old or new."""
    old = None
    if out.exists():
        old = staged.with_suffix(".old")
        os.replace(out, old)
    os.replace(staged, out)
    if old is not None:
        shutil.rmtree(old, ignore_errors=True)


def run_reproduce(args: argparse.Namespace) -> int:
    from modal import experiment, report

    out = Path(args.out)
    settings = (experiment.Settings.quick if args.quick else experiment.Settings.full)(args.seed)
    staged = _staging(out)
    try:
        progress = not args.quiet and sys.stderr.isatty()
        if not args.quiet and experiment.model_class() is None:
            print("foilkit reproduce: modal.model.ModalModel is not available; running the "
                  "baselines only", file=sys.stderr)
        results = experiment.run(settings, jobs=args.jobs, progress=progress,
                                 backend=args.backend)
        names = [p.name for p in report.write(results, staged)]
        _swap_in(staged, out)
    finally:
        shutil.rmtree(staged, ignore_errors=True)
    paths = [out / name for name in names]
    if not args.quiet:
        print(f"wrote {', '.join(str(p) for p in paths)} in {results.seconds:.0f} s")
    for error in results.errors:
        print(f"foilkit reproduce: the model failed, its results are missing: {error}",
              file=sys.stderr)
    return 1 if results.errors else 0


def register_rollout(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser(
        "rollout",
        help="roll a saved modal.Dynamics forward from a block's start, against the simulator",
        description="Load a modal.Dynamics file, start it from the first state of a block of "
        "the physics room, predict STEPS steps (spatial facts recomputed from every predicted "
        "state), simulate the same block as long in pymunk, and write both trajectories to "
        "an .npz file (optionally a plot of the two paths).",
    )
    parser.add_argument("model", metavar="MODEL", help="a file written by Dynamics.save")
    parser.add_argument("--start", required=True, metavar="BLOCK",
                        help="CONFIG:SEED (a configuration name and a seed, e.g. "
                        "box-left/floor-bounce-left:201), or a block id of --data")
    parser.add_argument("--data", metavar="FILE",
                        help="a dataset from `foilkit world`, whose block --start names")
    parser.add_argument("--steps", type=positive_int, default=1000, metavar="N",
                        help="steps to predict (default 1000)")
    parser.add_argument("--out", required=True, metavar="FILE",
                        help="the .npz to write: predicted, simulated, labels, error")
    parser.add_argument("--plot", metavar="PNG", help="also draw the paths and their distance")
    parser.add_argument("--quiet", action="store_true", help="no summary line")
    parser.set_defaults(func=run_rollout)


def run_rollout(args: argparse.Namespace) -> int:
    import time

    import numpy as np

    from modal.dynamics import Dynamics
    from modal.trajectory_file import save_trajectory

    dynamics = Dynamics.load(args.model)
    config, seed, constants = _block_of(args.start, args.data)
    from spatial.physics import run_block

    block = run_block(config, seed, args.steps, constants)
    simulated = np.vstack([block.states, block.next_states[-1:]])
    start = time.process_time()
    predicted = dynamics.rollout(simulated[0], args.steps)
    seconds = time.process_time() - start
    lay = dynamics.layout_
    obj = dynamics.targets_[0].split(".")[0]
    x, y = lay.index(obj, "x"), lay.index(obj, "y")
    error = np.hypot(predicted[:, x] - simulated[:, x], predicted[:, y] - simulated[:, y])
    name = f"{config}:{seed}"
    save_trajectory(args.out, predicted, simulated, lay, error,
                    {"model": args.model, "start": name, "steps": args.steps, "object": obj})
    if args.plot:
        from modal.figures import rollout_paths

        rollout_paths(predicted, simulated, lay, args.plot, obj,
                      f"{name}: {args.steps} steps predicted by {args.model}")
    if not args.quiet:
        off = np.flatnonzero(error >= 1e-6)
        exact = (f"exact (< 1 µm) all {args.steps} steps" if not off.size
                 else f"exact (< 1 µm) for {off[0] - 1} steps")
        marks = ", ".join(f"{error[n] * 1e3:.4g} mm at step {n}"
                          for n in sorted({min(100, args.steps), args.steps}))
        rate = args.steps / seconds if seconds > 0 else float("inf")
        print(f"rolled {name} forward {args.steps} steps ({rate:,.0f} steps/s CPU): {obj} "
              f"position error {marks}; {exact}")
    return 0


def _block_of(start: str, data: str | None):
    """(configuration name, seed, room constants) of `--start`."""
    import numpy as np

    from modal.errors import ModalError
    from spatial.physics import CONSTANTS, Dataset, config_index

    if data is not None:
        try:
            block = int(start)
        except ValueError:
            raise ModalError(f"--start with --data takes a block id of {data}, not {start!r}"
                             ) from None
        ds = Dataset.load(data)
        rows = np.flatnonzero(ds.block == block)
        if not len(rows):
            ids = ds.block_ids
            raise ModalError(f"{data} has no block {block} (blocks {int(ids.min())}.."
                             f"{int(ids.max())})")
        return ds.config_names[int(ds.config[rows[0]])], int(ds.seed[rows[0]]), ds.constants
    config, sep, seed = start.rpartition(":")
    if not sep or not config:
        raise ModalError(f"--start must be CONFIG:SEED (e.g. box-left/floor-bounce-left:201) "
                         f"or a block id with --data, not {start!r}")
    try:
        value = int(seed)
    except ValueError:
        value = -1
    if value < 0:
        raise ModalError(f"--start {start!r}: the seed must be an integer >= 0, not {seed!r}")
    config_index(config)
    return config, value, CONSTANTS
