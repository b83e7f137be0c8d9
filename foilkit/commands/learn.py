"""`foilkit learn PATH`: learn rules from a task directory or a FOIL 6 file.

The theory goes to stdout as Prolog clauses (parseable by `parse_program`);
a summary line per target goes to stderr. With `--json`, stdout is one JSON
object instead: `theory` (the text), `train` (the score dict), `test` (when
the task has a test split or test cases), `seconds` and `timed_out` (whether
`--time-limit` cut learning short); a `.d` file with several targets gives
`theory`, `seconds` and one such object per target in `targets`.
"""

from __future__ import annotations

import argparse
import contextlib
import copy
import json
import sys
from collections.abc import Iterator
from pathlib import Path
from typing import TYPE_CHECKING

from ..errors import TaskError
from . import positive_int

if TYPE_CHECKING:
    from ..learning.task import Task


def register(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser(
        "learn",
        help="learn rules from a task directory or a FOIL 6 .d file",
        description="Learn Horn clauses for the target of a task directory (bk.pl, exs.pl, "
        "optional bias.pl; or train/ and test/ holding them) or for each target of a FOIL 6 "
        ".d file, print them as Prolog, and report accuracy on stderr.",
    )
    parser.add_argument("path", nargs="?", metavar="PATH", help="task directory or .d file")
    parser.add_argument(
        "--example", metavar="NAME", help="a shipped example instead of PATH (foilkit examples)"
    )
    parser.add_argument("--target", metavar="NAME/ARITY", help="the predicate to learn")
    parser.add_argument(
        "--db", metavar="FILE",
        help="learn from a DuckDB or SQLite file instead of PATH: each table is a relation, "
        "--target names the table of examples",
    )
    parser.add_argument(
        "--label", metavar="COLUMN",
        help="with --db: the target table's boolean column telling positives from negatives "
        "(without it every row is positive, negatives come from the closed world)",
    )
    parser.add_argument("--json", action="store_true", help="print one JSON object")
    parser.add_argument(
        "--time-limit", type=float, metavar="S", help="stop after S seconds with the best so far"
    )
    parser.add_argument("--seed", type=int, default=0, help="seed of negative sampling")
    parser.add_argument(
        "--search", choices=("auto", "greedy", "beam"), default="auto",
        help="clause search: greedy (FOIL 6's), beam, or auto (greedy, and the beam where "
             "the greedy clause still covers negatives; default)",
    )
    parser.add_argument("--save", metavar="FILE", help="also save the theory to FILE")
    parser.add_argument(
        "--force", action="store_true", help="let --save replace an existing file"
    )
    parser.add_argument(
        "--jobs", type=positive_int, default=1, metavar="N",
        help="learn the targets of a multi-target .d file N at a time (default 1)",
    )
    parser.add_argument(
        "--backend", choices=("loky", "dask", "ray"), default="loky",
        help="where --jobs run: loky = processes on this machine (default, extra "
        "'parallel'), dask = the running Dask client or a local cluster (extra 'dask'), "
        "ray = Ray (extra 'ray')",
    )
    parser.add_argument("--quiet", action="store_true", help="no progress bar, no warnings")
    parser.add_argument(
        "-v", "--verbose", action="count", default=0,
        help="report each clause on stderr; -vv also each literal with its gain",
    )
    parser.set_defaults(func=run)


@contextlib.contextmanager
def task_source(args: argparse.Namespace) -> Iterator[Path]:
    """The path named by PATH or `--example`, valid while the context lasts."""
    if (args.path is None) == (args.example is None):
        raise TaskError("give a task PATH or --example NAME (one of them)")
    if args.path is not None:
        yield Path(args.path)
        return
    from .examples import find_example

    example = find_example(args.example)
    if example.kind == "datalog":
        raise TaskError(
            f"{example.name} is a Datalog program, not a task: run "
            f'foilkit datalog "$(foilkit examples {example.name})"'
        )
    with example.path() as path:
        yield path


def _database_task(args: argparse.Namespace) -> Task:
    from ..formats.tables import open_database
    from ..learning.task import Task

    if args.path is not None or args.example is not None:
        raise TaskError("give a task PATH, --example NAME or --db FILE (one of them)")
    if args.target is None:
        raise TaskError(f"{args.db}: --db needs --target TABLE, the table of examples")
    return Task.from_tables(open_database(args.db), args.target, label=args.label)


def _summary(task: Task, score: dict, test: dict | None, model) -> str:
    n_pos, n_neg = score["tp"] + score["fn"], score["fp"] + score["tn"]
    negatives = f"{n_neg} negative" + (" (closed world)" if task.neg is None else "")
    line = (
        f"{task.name}: {task.target}/{task.arity}, {n_pos} positive and {negatives} examples, "
        f"{len(model.theory_)} clause{'s' if len(model.theory_) != 1 else ''}, "
        f"training accuracy {score['accuracy']:.3f}"
    )
    if test is not None:
        line += f", test accuracy {test['accuracy']:.3f}"
    line += f", {model.seconds_:.2f} s"
    return line + (" (stopped at the time limit)" if model.timed_out_ else "")


def input_files(path: Path) -> list[Path]:
    """The files a task at `path` is read from (a .d file, or a directory's .pl files),
    including those of its layout that are not there (yet)."""
    if not path.is_dir():
        return [path]
    folders = [path] + [path / sub for sub in ("train", "test") if (path / sub).is_dir()]
    return [f / name for f in folders for name in ("bk.pl", "exs.pl", "bias.pl")]


def check_save(save: str, inputs: list[Path], force: bool) -> None:
    """Refuse a --save that would overwrite the task's own files, or any file without --force."""
    target = Path(save)
    if target.is_dir():
        raise TaskError(f"--save {save}: it is a directory; give a file name")
    for source in inputs:
        if source.exists() and target.exists() and target.samefile(source):
            raise TaskError(
                f"--save {save}: that is an input file of the task ({source}); "
                "choose another file"
            )
        if target.resolve() == source.resolve():
            # Not there yet, but the task's layout reads it: the saved theory would become
            # part of the task (or break it) the next time it is learned.
            raise TaskError(
                f"--save {save}: the task reads a file of that name ({source}), so the "
                "theory would become part of it; choose another file"
            )
    if target.exists() and not force:
        raise TaskError(f"--save {save}: the file exists; add --force to replace it")


def run(args: argparse.Namespace) -> int:
    # Imported here, so that `foilkit learn --help` never loads numpy.
    from ..fileio import atomic_write
    from ..learning.foil import FOIL
    from ..learning.parallel import fit_each
    from ..learning.task import read_tasks
    from .test import test_score

    if args.db is not None:
        path, tasks = Path(args.db), [_database_task(args)]
        if args.save:
            check_save(args.save, [path], args.force)
    elif args.label is not None:
        raise TaskError("--label names a column of the --db target table; give --db FILE")
    else:
        with task_source(args) as path:
            if args.save:
                check_save(args.save, input_files(path), args.force)
            tasks = read_tasks(path, target=args.target)
    if args.save and len(tasks) > 1:
        raise TaskError(f"{path} has {len(tasks)} targets; --save needs one (use --target)")
    parallel = args.jobs > 1 or args.backend != "loky"
    progress = not args.quiet and not args.json and sys.stderr.isatty() and not parallel
    if not args.quiet:
        for warning in (w for task in tasks for w in task.warnings):
            print(f"warning: {warning}", file=sys.stderr)
    estimator = FOIL(
        time_limit=args.time_limit, seed=args.seed, search=args.search, progress=progress,
        verbose=args.verbose,
    )
    # One target at a time prints each theory as soon as it is learned; side by side,
    # all of them come when the last job ends.
    models = (fit_each(estimator, tasks, args.jobs, args.backend) if parallel
              else (copy.deepcopy(estimator).fit(task) for task in tasks))
    results = []
    for task, model in zip(tasks, models, strict=True):
        theory = model.theory_
        train = theory.score(task)
        test = test_score(theory, task)
        text = str(theory) if len(theory) else f"% no clauses for {task.target}/{task.arity}"
        if not args.json:
            print(text, flush=True)
        if not args.quiet:
            print(_summary(task, train, test, model), file=sys.stderr)
        result = {
            "task": task.name,
            "target": f"{task.target}/{task.arity}",
            "theory": text,
            "train": train,
            "seconds": model.seconds_,
            "timed_out": model.timed_out_,
        }
        if test is not None:
            result["test"] = test
        results.append(result)
    if args.json:
        if len(results) == 1:
            print(json.dumps(results[0]))
        else:
            print(
                json.dumps(
                    {
                        "theory": "\n".join(r["theory"] for r in results),
                        "seconds": sum(r["seconds"] for r in results),
                        "targets": results,
                    }
                )
            )
    if args.save:
        # After the theory is printed, so a failed save loses nothing learned.
        atomic_write(args.save, theory.to_text(), error=TaskError, what="theory")
    return 0
