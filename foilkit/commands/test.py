"""`foilkit test THEORY.pl PATH`: score a saved theory on a task's examples.

PATH is a task directory (its `exs.pl`; for a `train/`+`test/` directory the
test split) or a FOIL 6 `.d` file (the test cases of the theory's target).
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np

from ..errors import TaskError
from ..learning.task import Task, read_task_directory, read_tasks


def test_score(theory, task: Task) -> dict | None:
    """The theory's score on the held-out examples of `task`, or None if it has none.

    A task directory's test split has its own background; a FOIL 6 file's test
    cases are labelled tuples over the training background.
    """
    if task.test is not None:
        return theory.score(task.test)
    if task.test_pos is None and task.test_neg is None:
        return None
    from ..learning.theory import confusion

    pos, neg = task.test_pos or [], task.test_neg or []
    covered = theory.covers(pos + neg, task.background)
    is_pos = np.arange(len(pos) + len(neg)) < len(pos)
    return confusion(covered, is_pos)


def format_score(score: dict) -> str:
    """`accuracy 0.950, precision 1.000, recall 0.900 (tp 9, fp 0, tn 10, fn 1)`."""
    return (
        f"accuracy {score['accuracy']:.3f}, precision {score['precision']:.3f}, "
        f"recall {score['recall']:.3f} (tp {score['tp']}, fp {score['fp']}, "
        f"tn {score['tn']}, fn {score['fn']})"
    )


def register(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser(
        "test",
        help="score a saved theory on a task",
        description="Score a saved theory (Prolog clauses, e.g. from `foilkit learn --save`) on "
        "the examples of a task directory (the test/ split when it has one) or on the test "
        "cases of a FOIL 6 .d file.",
    )
    parser.add_argument("theory", metavar="THEORY.pl", help="the theory file")
    parser.add_argument("path", metavar="PATH", help="task directory or FOIL 6 .d file")
    parser.add_argument("--json", action="store_true", help="print the score as one JSON object")
    parser.set_defaults(func=run)


def _warn_undefined(theory, task: Task, where: str) -> None:
    """One warning per body predicate the task's background does not have."""
    from ..datalog.undefined import message, undefined

    extra = 1 if theory.interpretations else 0
    stored = [*task.background.predicates(), *task.background.externals]
    known = {(name, arity - extra) for name, arity in stored}
    known.add((task.target, task.arity))
    for key, clause in undefined(theory.clauses + theory.helpers, known):
        print(f"foilkit test: warning: {message(key, clause, where)}", file=sys.stderr)


def run(args: argparse.Namespace) -> int:
    from ..learning.theory import Theory

    theory = Theory.load(args.theory)
    target = f"{theory.target}/{theory.arity}"
    path = Path(args.path)
    if path.is_dir():
        held_out = not (path / "exs.pl").exists() and (path / "test").is_dir()
        split = path / "test" if held_out else path
        task = read_task_directory(split, target=target)
        _warn_undefined(theory, task, args.theory)
        score = theory.score(task)
    else:
        (task,) = read_tasks(path, target=target)
        _warn_undefined(theory, task, args.theory)
        score = test_score(theory, task)
        if score is None:
            raise TaskError(f"{path}: no test cases for {target}")
    if args.json:
        print(json.dumps(score))
    else:
        print(f"{target}: {format_score(score)}")
    return 0
