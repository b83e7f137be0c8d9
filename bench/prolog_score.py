"""One scorer for every system's program, independent of all of them.

SWI-Prolog (`swipl`, Debian's `swi-prolog-nox`) loads the task's background
facts and the program (its predicates tabled, so left recursion ends) and
answers each example under a time limit; an example that times out or raises
counts as not covered, and is counted. Without SWI-Prolog, foilkit's own
evaluator stands in, and `Score.scorer` says so.
"""

from __future__ import annotations

import shutil
import subprocess
import tempfile
from dataclasses import dataclass
from pathlib import Path

from foilkit.language.terms import Atom, Clause, Const, Literal, quote_atom
from foilkit.learning.task import Task

SWIPL = shutil.which("swipl")
#: CPU seconds one example may take; the whole scoring run gets `TOTAL_LIMIT` wall seconds.
EXAMPLE_LIMIT = 2.0
TOTAL_LIMIT = 1200.0
#: The closed world of a task without negatives is scored whole up to this many tuples.
CLOSED_WORLD_LIMIT = 1_000_000


@dataclass
class Score:
    tp: int
    fp: int
    fn: int
    tn: int
    timeouts: int = 0
    errors: int = 0
    scorer: str = "swipl"
    failure: str | None = None

    @property
    def accuracy(self) -> float | None:
        total = self.tp + self.fp + self.fn + self.tn
        return None if self.failure or not total else (self.tp + self.tn) / total


def examples_of(task: Task) -> tuple[list[tuple], list[bool]]:
    """The examples a task is scored on: its own negatives, or else the closed world
    of its target's types (all of it up to `CLOSED_WORLD_LIMIT` tuples, then a seeded
    sample of that size)."""
    if task.neg is not None:
        return [*task.pos, *task.neg], [True] * len(task.pos) + [False] * len(task.neg)
    from foilkit.learning.problem import build_problem

    problem = build_problem(task, negatives="closed_world", max_negatives=CLOSED_WORLD_LIMIT,
                            recursion=False)
    values = problem.store.symbols.values
    examples = [tuple(values(row)) for row in problem.examples.tolist()]
    return examples, problem.is_pos.tolist()


def test_examples_of(task: Task) -> tuple[Task, list[tuple], list[bool]] | None:
    """The held-out split (its own background) or the test cases of a task."""
    if task.test is not None:
        return (task.test, *examples_of(task.test))
    if task.test_pos or task.test_neg:
        pos, neg = task.test_pos or [], task.test_neg or []
        return task, [*pos, *neg], [True] * len(pos) + [False] * len(neg)
    return None


def score(clauses: list[Clause], task: Task, examples: list[tuple], labels: list[bool],
          bk_file: Path | None = None) -> Score:
    """How `clauses` (over `task`'s background) classify `examples`.

    With `bk_file` (a task directory's bk.pl whose predicates are Prolog
    programs, not facts) SWI-Prolog consults that file as it is instead.
    """
    if not clauses:
        covered = [False] * len(examples)
        return _tally(covered, labels, 0, 0, "swipl" if SWIPL else "foilkit")
    if SWIPL is None:
        return _score_foilkit(clauses, task, examples, labels)
    return _score_swipl(clauses, task, examples, labels, bk_file)


def _tally(covered, labels, timeouts: int, errors: int, scorer: str) -> Score:
    tp = sum(c and y for c, y in zip(covered, labels, strict=True))
    fp = sum(c and not y for c, y in zip(covered, labels, strict=True))
    fn = sum(not c and y for c, y in zip(covered, labels, strict=True))
    tn = len(labels) - tp - fp - fn
    return Score(tp, fp, fn, tn, timeouts, errors, scorer)


def _score_foilkit(clauses, task, examples, labels) -> Score:
    from foilkit.errors import FoilkitError
    from foilkit.learning.theory import Theory

    try:
        theory = Theory(clauses, task.target, task.arity)
        covered = theory.covers(examples, task.background).tolist()
    except FoilkitError as err:
        return Score(0, 0, 0, 0, scorer="foilkit", failure=f"foilkit evaluator: {err}")
    return _tally(covered, labels, 0, 0, "foilkit (no swipl)")


_MAIN = """\
prove(G, R) :-
    catch(call_with_time_limit({limit}, (call(G) -> R = 1 ; R = 0)), E,
          (E == time_limit_exceeded -> R = t ; R = e)).
main :- forall(ex(G), (prove(G, R), write(R))), nl, halt.
:- initialization(main, main).
"""


def _term(value) -> object:
    """An example's value as a term: numbers and atoms as constants; ground lists and
    compounds (values of Prolog background knowledge) are terms already."""
    return Const(value) if isinstance(value, str | int | float) else value


def _own(name: str) -> str:
    """Every predicate of the task gets a prefix, so none clashes with a built-in
    (`sort/2`, `append/3`, `member/2`)."""
    return f"t_{name}"


def _renamed(atom: Atom) -> Atom:
    return atom if atom.is_comparison else Atom(_own(atom.pred), atom.args)


def _renamed_clause(clause: Clause) -> Clause:
    body = tuple(Literal(_renamed(lit.atom), lit.negated) for lit in clause.body)
    return Clause(_renamed(clause.head), body)


def program_text(clauses: list[Clause], task: Task, examples: list[tuple],
                 bk_file: Path | None = None) -> str:
    """The Prolog file that answers every example: one character each on stdout."""
    if bk_file is not None:
        return _consulting_text(clauses, task, examples, bk_file)
    heads = {c.head.key for c in clauses}
    called = {
        lit.atom.key for c in clauses for lit in c.body if not lit.atom.is_comparison
    } | set(task.background.predicates())
    lines = [
        ":- style_check(-singleton).",
        ":- style_check(-discontiguous).",
        ":- use_module(library(time)).",
    ]
    lines += [f":- dynamic({quote_atom(_own(name))}/{arity})." for name, arity in
              sorted(called - heads)]
    lines += [f":- table({quote_atom(_own(name))}/{arity})." for name, arity in sorted(heads)]
    lines += [f"{_renamed(atom)}." for atom in task.background]
    lines += [str(_renamed_clause(c)) for c in clauses]
    lines += [
        f"ex({_renamed(Atom(task.target, tuple(map(_term, e))))})." for e in examples
    ]
    lines.append(_MAIN.format(limit=EXAMPLE_LIMIT))
    return "\n".join(lines) + "\n"


def _consulting_text(clauses, task, examples, bk_file: Path) -> str:
    """The same over a bk.pl written for SWI-Prolog, under its own names."""
    heads = {c.head.key for c in clauses}
    lines = [
        ":- style_check(-singleton).",
        ":- style_check(-discontiguous).",
        ":- use_module(library(time)).",
        f":- consult({Const(str(bk_file))}).",
    ]
    lines += [f":- table({quote_atom(name)}/{arity})." for name, arity in sorted(heads)]
    lines += [str(c) for c in clauses]
    lines += [f"ex({Atom(task.target, tuple(map(_term, e)))})." for e in examples]
    lines.append(_MAIN.format(limit=EXAMPLE_LIMIT))
    return "\n".join(lines) + "\n"


def _score_swipl(clauses, task, examples, labels, bk_file=None) -> Score:
    with tempfile.TemporaryDirectory(prefix="foilkit-score-") as tmp:
        path = Path(tmp) / "score.pl"
        path.write_text(program_text(clauses, task, examples, bk_file), encoding="utf-8")
        try:
            done = subprocess.run([SWIPL, "-q", str(path)], capture_output=True, text=True,
                                  timeout=TOTAL_LIMIT)
        except subprocess.TimeoutExpired:
            return Score(0, 0, 0, 0, failure=f"scorer over {TOTAL_LIMIT:.0f} s")
    answers = done.stdout.strip().splitlines()[-1] if done.stdout.strip() else ""
    if len(answers) != len(examples):
        detail = (done.stderr.strip().splitlines() or ["no output"])[-1]
        return Score(0, 0, 0, 0, failure=f"swipl: {detail[:120]}")
    covered = [a == "1" for a in answers]
    return _tally(covered, labels, answers.count("t"), answers.count("e"), "swipl")
