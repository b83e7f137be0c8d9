"""A learned theory: a disjunction of clauses for one target, as Prolog text.

Coverage runs each clause body as joins over binding tables, as the learner
does. A recursive theory is evaluated to its least fixpoint over the example
tuples and the calls they lead to (`foilkit.learning.fixpoint`: only the
target tuples the examples need are ever derived).

    >>> from foilkit.facts.factbase import FactBase
    >>> bk = FactBase()
    >>> bk.add_tuples("edge", [("a", "b"), ("b", "c")])
    >>> theory = Theory.from_text(
    ...     "path(A,B) :- edge(A,B).\\npath(A,B) :- edge(A,C), path(C,B).")
    >>> theory.covers([("a", "c"), ("c", "a")], bk).tolist()
    [True, False]
"""

from __future__ import annotations

import os
import re
from collections.abc import Iterable, Sequence

import numpy as np

from ..errors import FoilkitError, TaskError
from ..facts.bindings import Lit, Store, body_covers
from ..facts.factbase import FactBase
from ..fileio import atomic_write, read_text
from ..language.fastfacts import unquote
from ..language.terms import (
    COMPARISONS,
    Clause,
    Const,
    Var,
    ground_value,
    quote_atom,
)
from .fixpoint import least_model

_FLIP = {"<": ">", ">": "<", "=<": ">=", ">=": "=<", "=": "=", "\\=": "\\="}
_HEADER = re.compile(r"^%[ \t]*(target|interpretations):[ \t]*(\S.*?)[ \t]*$", re.M)




def _compile(clause: Clause, hidden: bool) -> list[Lit]:
    """The clause as a start width (the stored head) and a list of `Lit`s."""
    skip = 1 if hidden else 0
    index: dict[Var, int] = {}
    lits: list[Lit] = []
    for j, arg in enumerate(clause.head.args, start=skip):
        if isinstance(arg, Var) and arg.name != "_":
            if arg in index:
                lits.append(Lit("=", (index[arg], j)))
            else:
                index[arg] = j
        elif ground_value(arg) is not None:
            lits.append(Lit("=", (j,), const=ground_value(arg)))
        elif not isinstance(arg, Var):
            raise FoilkitError(f"clause {clause}: head argument {arg} is not a variable/constant")
    width = len(clause.head.args) + skip
    for literal in clause.body:
        atom = literal.atom
        if atom.pred in COMPARISONS:
            lit, width = _compile_comparison(clause, literal, index, width)
            if lit is not None:
                lits.append(lit)
            continue
        # A constant argument, `succ(0,D)`, is read as `V = 0, succ(V,D)` with V fresh.
        constants = {}
        for pos, arg in enumerate(atom.args):
            value = ground_value(arg)
            if value is not None:
                lits.append(Lit("=", (width,), const=value))
                constants[pos] = width
                width += 1
        local = dict(index)
        args, nxt = ([0] if hidden else []), width
        for pos, arg in enumerate(atom.args):
            if pos in constants:
                args.append(constants[pos])
                continue
            if not isinstance(arg, Var):
                raise FoilkitError(f"clause {clause}: {arg} in {atom} is not a variable")
            if arg.name == "_" or arg not in local:
                if arg.name != "_":
                    local[arg] = nxt
                args.append(nxt)
                nxt += 1
            else:
                args.append(local[arg])
        lits.append(Lit(atom.pred, tuple(args), literal.negated))
        if not literal.negated:
            index, width = local, nxt
    return lits


def _compile_comparison(clause, literal, index, width):
    left, right = literal.atom.args
    op = literal.atom.pred
    for side in (left, right):
        if not isinstance(side, Var) and ground_value(side) is None:
            raise FoilkitError(
                f"clause {clause}: {side} in {literal.atom} is not a variable or a constant; "
                "a theory's comparisons take no arithmetic (define it by a background rule)"
            )
    if isinstance(left, Const) and isinstance(right, Var):
        left, right, op = right, left, _FLIP[op]
    if isinstance(left, Const) and isinstance(right, Const):
        holds = _constant_comparison(op, left.value, right.value)
        if holds != literal.negated:
            return None, width
        return Lit("\\=", (0, 0)), width  # never holds
    if not isinstance(left, Var) or left.name == "_":
        raise FoilkitError(f"clause {clause}: cannot compare {literal.atom}")
    if left not in index:
        if op != "=" or literal.negated:
            raise FoilkitError(f"clause {clause}: {left} is unbound in {literal}")
        if ground_value(right) is not None:
            # `V = c` with V fresh binds V.
            index[left] = width
            return Lit("=", (width,), const=ground_value(right)), width + 1
        left, right = right, left
        if isinstance(left, Var) and left not in index:
            raise FoilkitError(f"clause {clause}: both sides of {literal.atom} are unbound")
    if ground_value(right) is not None:
        return Lit(op, (index[left],), literal.negated, const=ground_value(right)), width
    if right not in index:
        if op != "=" or literal.negated:
            raise FoilkitError(f"clause {clause}: {right} is unbound in {literal}")
        index[right] = width
        return Lit("=", (index[left], width)), width + 1
    return Lit(op, (index[left], index[right]), literal.negated), width


def _constant_comparison(op: str, a, b) -> bool:
    if op == "=":
        return a == b
    if op == "\\=":
        return a != b
    if isinstance(a, str) or isinstance(b, str):
        return False
    return {"<": a < b, "=<": a <= b, ">": a > b, ">=": a >= b}[op]


class Theory:
    """Clauses for `target/arity`, printable, testable and saved as Prolog text."""

    def __init__(
        self,
        clauses: Iterable[Clause],
        target: str,
        arity: int,
        interpretations: bool = False,
    ) -> None:
        from ..datalog.unfold import unfold

        clauses = tuple(clauses)
        self.clauses = tuple(c for c in clauses if c.head.key == (target, arity))
        #: Clauses of other predicates (invented ones), unfolded into the target's.
        self.helpers = tuple(c for c in clauses if c.head.key != (target, arity))
        self.target = target
        self.arity = arity
        self.interpretations = bool(interpretations)
        called = {x.atom.key for c in clauses for x in c.body}
        for clause in self.helpers:
            if clause.head.key not in called:
                raise FoilkitError(
                    f"clause {clause} is not a clause for {target}/{arity}, and no clause "
                    f"calls {clause.head.pred}/{clause.head.arity}"
                )
        flat = unfold(clauses, (target, arity)) if self.helpers else self.clauses
        self._plans = [_compile(c, self.interpretations) for c in flat]
        stored = (target, arity + (1 if self.interpretations else 0))
        self.recursive = any(
            lit.key == stored and not lit.is_comparison for plan in self._plans for lit in plan
        )
        if any(lit.key == stored and lit.negated for plan in self._plans for lit in plan):
            raise FoilkitError(f"theory of {target}/{arity} negates its own target")

    def __str__(self) -> str:
        return "\n".join(map(str, self.clauses + self.helpers))

    def __repr__(self) -> str:
        n = len(self.clauses)
        return f"<Theory {quote_atom(self.target)}/{self.arity}: {n} clause{'s' * (n != 1)}>"

    def __len__(self) -> int:
        return len(self.clauses)

    # -- coverage -------------------------------------------------------------

    def covers(self, examples, background: FactBase | None = None) -> np.ndarray:
        """Which examples the theory proves, as a boolean array.

        Tuples over `background`, or, for interpretations, `(facts, args)`
        pairs each with its own facts.
        """
        if isinstance(examples, str | bytes) or not isinstance(examples, Iterable):
            raise TypeError(
                f"Theory.covers: examples must be a list of tuples of values, not "
                f"{type(examples).__name__}"
            )
        examples = list(examples)
        if background is not None and not isinstance(background, FactBase):
            raise TypeError(
                f"Theory.covers: background must be a FactBase, not {type(background).__name__}"
            )
        if not self.interpretations:
            for example in examples:
                if isinstance(example, str | bytes) or not isinstance(example, Sequence):
                    raise TypeError(
                        f"Theory.covers: an example is a tuple of {self.arity} values, not "
                        f"{example!r}"
                    )
                if len(example) != self.arity:
                    raise TaskError(
                        f"Theory.covers: example {tuple(example)!r} has {len(example)} values; "
                        f"{self.target}/{self.arity} takes {self.arity}"
                    )
        if not examples:
            return np.zeros(0, dtype=bool)
        if self.interpretations:
            from .task import Task

            task = Task.from_interpretations(
                self.target, self.arity, [(facts, args, True) for facts, args in examples]
            )
            background, tuples = task.background, task.pos
        else:
            if background is None:
                raise FoilkitError("covers() needs the background facts the examples refer to")
            tuples = examples
        store = Store(background)
        return self.covers_ids(store, store.intern(tuples, self._stored_arity))

    @property
    def _stored_arity(self) -> int:
        return self.arity + (1 if self.interpretations else 0)

    def covers_ids(self, store: Store, tuples: np.ndarray) -> np.ndarray:
        """`covers` for example tuples already interned in `store`'s symbols (rows of
        ids, the hidden example id first for interpretations)."""
        if not self.recursive:
            out = np.zeros(len(tuples), dtype=bool)
            for plan in self._plans:
                out |= body_covers(store, tuples, plan)
            return out
        external = store.facts.externals
        uses = any(lit.key in external for plan in self._plans for lit in plan)
        if uses and not self.interpretations and getattr(store.facts, "prolog_recursion", True):
            # Recursion through Prolog predicates binds outputs no table holds: Prolog runs it.
            from ..datalog.external import covers_in_prolog

            return covers_in_prolog(
                self.clauses + self.helpers, (self.target, self.arity), store, tuples
            )
        return least_model(self._plans, (self.target, self._stored_arity), store, tuples,
                           goal=True)

    def predict(self, frame, background: FactBase):
        """Which rows of a table of example tuples (pandas, polars, Arrow; one column
        per argument) the theory proves over `background`: a boolean column of the
        frame's kind (a pandas Series on the frame's index, a polars Series, an Arrow
        array)."""
        from ..facts.frames import intern_frame, like

        if self.interpretations:
            raise FoilkitError("predict() takes tuples over one background, not interpretations")
        ids = intern_frame(background.symbols, frame, self.arity, f"examples of {self.target}")
        store = Store(background)
        return like(frame, self.covers_ids(store, ids), self.target)

    def to_sql(
        self,
        dialect: str = "duckdb",
        background: FactBase | None = None,
        rules=None,
        view: str | None = None,
    ) -> str:
        """The theory as one SQL query over the background's tables (`dialect` "duckdb"
        or "sqlite"): every tuple it proves. `background` gives the tables' column
        names and the constants a variable bound by no positive literal ranges
        over; `rules` (a Program, its text or clauses) define background predicates
        that are not tables; `view` makes it `CREATE VIEW view AS ...`. See
        `foilkit.learning.sql`."""
        from .sql import theory_sql

        return theory_sql(self, dialect, background=background, rules=rules, view=view)

    # -- scores and files -----------------------------------------------------

    def score(self, task) -> dict:
        """Accuracy, precision, recall and the confusion counts on `task`'s examples.

        Negatives are the task's own, or closed-world ones when it has none.
        """
        from .task import Task

        if not isinstance(task, Task):
            raise TypeError(f"Theory.score: task must be a foilkit Task, not {type(task).__name__}")
        return confusion(*self.covers_task(task))

    def covers_task(self, task) -> tuple[np.ndarray, np.ndarray]:
        """Which of `task`'s examples the theory proves, and which are positive: two
        boolean arrays over its positives, then its negatives (closed-world ones when
        it has none), one entry per distinct example."""
        from .problem import build_problem
        from .task import Task

        if not isinstance(task, Task):
            raise TypeError(f"Theory.covers_task: task must be a foilkit Task, not "
                            f"{type(task).__name__}")
        if (task.target, task.arity) != (self.target, self.arity):
            raise TaskError(
                f"theory of {self.target}/{self.arity} cannot score task of "
                f"{task.target}/{task.arity}"
            )
        problem = build_problem(task, recursion=False)
        return self.covers_ids(Store(task.background), problem.examples), problem.is_pos

    def to_text(self) -> str:
        """The theory as a loadable file: a comment header, then one clause per line."""
        head = (
            "% foilkit theory\n"
            f"% target: {quote_atom(self.target)}/{self.arity}\n"
            f"% interpretations: {str(self.interpretations).lower()}\n"
        )
        return head + "".join(f"{c}\n" for c in self.clauses + self.helpers)

    def save(self, path: str | os.PathLike) -> None:
        """Write `to_text()` to `path` atomically (foilkit.fileio.atomic_write)."""
        atomic_write(path, self.to_text(), what="theory file")

    @classmethod
    def load(cls, path: str | os.PathLike) -> Theory:
        text = read_text(path, what="theory file")
        return cls.from_text(text, source=os.fspath(path))

    @classmethod
    def from_text(cls, text: str, source: str = "<text>") -> Theory:
        """Parse Prolog clauses; the header (if any) gives target and interpretations."""
        from ..language.parser import parse_program

        header = dict(_HEADER.findall(text))
        clauses = parse_program(text).clauses
        if "target" in header:
            name, _, arity = header["target"].rpartition("/")
            if name.startswith("'") and name.endswith("'") and len(name) > 1:
                try:
                    name = unquote(name)
                except ValueError:
                    name = ""
            if not name or not arity.isdigit():
                raise FoilkitError(f"{source}: bad target line {header['target']!r}")
            target, n = name, int(arity)
        elif clauses:
            target, n = clauses[0].head.key
        else:
            raise FoilkitError(f"{source}: no clauses and no '% target: name/arity' header")
        interp = header.get("interpretations", "false").lower() == "true"
        try:
            return cls(clauses, target, n, interp)
        except FoilkitError as err:
            if source == "<text>":
                raise
            raise FoilkitError(f"{source}: {err}") from None


def confusion(covered: np.ndarray, is_pos: np.ndarray) -> dict:
    """The score dict of predictions `covered` against labels `is_pos`."""
    tp = int((covered & is_pos).sum())
    fp = int((covered & ~is_pos).sum())
    fn = int((~covered & is_pos).sum())
    tn = int((~covered & ~is_pos).sum())
    total = tp + fp + fn + tn
    return {
        "accuracy": (tp + tn) / total if total else 1.0,
        "precision": tp / (tp + fp) if tp + fp else 0.0,
        "recall": tp / (tp + fn) if tp + fn else 0.0,
        "tp": tp,
        "fp": fp,
        "tn": tn,
        "fn": fn,
    }
