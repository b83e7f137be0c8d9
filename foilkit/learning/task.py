"""A learning task: examples of one target relation over background facts.

Build one in code, from interpretations (each example with its own facts),
from a task directory (`bk.pl`, `exs.pl`, optional `bias.pl`) or from a
FOIL 6 `.d` file::

    >>> from foilkit.facts.factbase import FactBase
    >>> bk = FactBase()
    >>> bk.add_tuples("parent", [("ann", "bob"), ("bob", "cid")])
    >>> task = Task(bk, "grandparent", 2, pos=[("ann", "cid")])
    >>> task.n_examples
    1
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field
from itertools import chain
from pathlib import Path

import numpy as np

from ..errors import TaskError
from ..facts.factbase import FactBase
from ..facts.symbols import SymbolTable
from ..language.terms import Atom, Compound, Const, ListTerm, Value, ground_value
from ..messages import count, format_example, listing

Key = tuple[str, int]
_PLAIN_VALUES = frozenset({str, int, float})

def _as_values(example: Iterable[object], where: str) -> tuple[Value, ...]:
    if isinstance(example, str | bytes):
        raise TaskError(
            f"{where}: an example is a tuple of values, not the string {example!r} "
            f"(write ({example!r},) for one value)"
        )
    if not isinstance(example, Iterable):
        raise TaskError(f"{where}: an example is a tuple of values, not {example!r}")
    values = []
    for given in example:
        v = ground_value(given) if isinstance(given, Const | Compound | ListTerm) else given
        if v is None or isinstance(v, bool) or not isinstance(v, Value):
            raise TaskError(
                f"{where}: example values are str, int or float (or ground terms), not {given!r}"
            )
        values.append(v)
    return tuple(values)


def _all_values(examples: Iterable[object], where: str) -> list[tuple[Value, ...]]:
    """`_as_values` of each example; tuples of strings, ints and floats (the common
    case, no bools) are checked in two passes of C."""
    examples = list(examples)
    if set(map(type, examples)) <= {tuple} and set(
            map(type, chain.from_iterable(examples))) <= _PLAIN_VALUES:
        return examples
    return [_as_values(e, where) for e in examples]


@dataclass
class Task:
    """One learning problem: examples of a target relation over background facts.

    `pos`/`neg` hold tuples of Python values; `neg=None` asks the learner for
    closed-world negatives. With `interpretations=True` every background
    relation and every example carries a hidden first column, the example's
    id; `arity` and the keys of `types`, `directions` and `body_preds` keep the
    visible arity. `warnings` lists, one line each, what a reader ignored.
    """

    background: FactBase
    target: str
    arity: int
    pos: list[tuple]
    neg: list[tuple] | None = None
    body_preds: list[Key] | None = None
    types: dict[Key, tuple[str, ...]] | None = None
    directions: dict[Key, tuple[str, ...]] | None = None
    max_vars: int | None = None
    max_body: int | None = None
    max_clauses: int | None = None
    recursion: bool = True
    interpretations: bool = False
    constants: dict[str, list] | None = None
    continuous: frozenset[str] = frozenset()
    name: str = ""
    warnings: list[str] = field(default_factory=list)
    test_pos: list[tuple] | None = None
    test_neg: list[tuple] | None = None
    # Beyond the shared contract, filled by the readers where the format says more:
    # every in/out pattern when a relation allows several (FOIL 6 keys `#--/-##`;
    # `directions` then holds what all of them require), the declared constants
    # of each type (FOIL 6 type lines: the closed world of a typed argument), the
    # type names declared ordered (FOIL 6 `*T:`, in the order of `domains`), and
    # the held-out split of a task directory (its own background).
    modes: dict[Key, list[tuple[str, ...]]] | None = None
    domains: dict[str, list] | None = None
    ordered: frozenset[str] = frozenset()
    test: Task | None = None

    def __post_init__(self) -> None:
        where = self.name or f"{self.target}/{self.arity}"
        if not isinstance(self.background, FactBase):
            raise TaskError(f"{where}: background must be a FactBase, not {self.background!r}")
        if not isinstance(self.arity, int) or isinstance(self.arity, bool) or self.arity < 0:
            raise TaskError(f"{where}: arity must be a non-negative int, not {self.arity!r}")
        self.pos = _all_values(self.pos, where)
        if self.neg is not None:
            self.neg = _all_values(self.neg, where)
        for attr in ("test_pos", "test_neg"):
            if getattr(self, attr) is not None:
                setattr(self, attr, _all_values(getattr(self, attr), where))
        self.continuous = frozenset(self.continuous)
        self.ordered = frozenset(self.ordered)
        if not self.pos:
            raise TaskError(f"{where}: no positive examples of {self.target}/{self.arity}")
        width = self.arity + (1 if self.interpretations else 0)
        labels = {
            "pos": "positive",
            "neg": "negative",
            "test_pos": "positive test",
            "test_neg": "negative test",
        }
        for attr, label in labels.items():
            wrong = [e for e in getattr(self, attr) or () if len(e) != width]
            if wrong:
                shown = listing([format_example(self.target, e) for e in wrong])
                raise TaskError(
                    f"{where}: {count(len(wrong), label + ' example')} of {self.target} "
                    f"without {count(width, 'argument')}: {shown}"
                )
        self._check_declarations(where)
        if self.neg:
            both = sorted(set(self.pos) & set(self.neg), key=repr)
            if both:
                shown = listing([format_example(self.target, e) for e in both])
                raise TaskError(
                    f"{where}: {count(len(both), 'example')} both positive and negative: {shown}"
                )

    def _check_declarations(self, where: str) -> None:
        for attr in ("types", "directions", "modes"):
            for key, value in (getattr(self, attr) or {}).items():
                patterns = value if attr == "modes" else [value]
                for pattern in patterns:
                    if len(pattern) != key[1]:
                        raise TaskError(
                            f"{where}: {attr} of {key[0]}/{key[1]} give "
                            f"{count(len(pattern), 'argument')}: {tuple(pattern)}"
                        )
                    if attr != "types" and set(pattern) - {"in", "out"}:
                        raise TaskError(
                            f"{where}: {attr} of {key[0]}/{key[1]} are 'in' or 'out', not "
                            f"{tuple(pattern)}"
                        )
        for key in self.body_preds or ():
            if not (len(key) == 2 and isinstance(key[0], str) and isinstance(key[1], int)):
                raise TaskError(f"{where}: body_preds holds (name, arity) pairs, not {key!r}")

    @property
    def key(self) -> Key:
        """The target as a `(name, arity)` pair (visible arity)."""
        return (self.target, self.arity)

    @property
    def n_examples(self) -> int:
        """Given examples: positives plus explicit negatives."""
        return len(self.pos) + len(self.neg or ())

    @classmethod
    def from_interpretations(
        cls,
        target: str,
        arity: int,
        examples: Iterable[tuple[Iterable[Atom] | FactBase, Sequence[object], bool]],
        **kwargs: object,
    ) -> Task:
        """A task whose examples each carry their own facts (one scene each).

        `examples` yields `(facts, args, label)`. Example `i` gets id `i`; every
        fact `p(a,b)` of it is stored as `p(i,a,b)` in one shared background,
        and its example tuple is `(i, *args)`.

            >>> from foilkit.language.terms import Atom, Const
            >>> red = Atom("red", (Const("b1"),))
            >>> scenes = [([red], ["b1"], True), ([], ["b1"], False)]
            >>> t = Task.from_interpretations("hit", 1, scenes)
            >>> t.pos, t.neg, t.background.predicates()
            ([(0, 'b1')], [(1, 'b1')], [('red', 2)])
        """
        symbols = SymbolTable()
        background = FactBase(symbols=symbols)
        pos: list[tuple] = []
        neg: list[tuple] = []
        where = kwargs.get("name") or f"{target}/{arity}"
        for i, (facts, args, label) in enumerate(examples):
            if not _is_label(label):
                raise TaskError(
                    f"{where}: example {i} has the label {label!r}; a label is True/False "
                    "or 1/0"
                )
            eid = symbols.intern(i)
            if isinstance(facts, FactBase):
                _add_scene_base(background, facts, eid)
            else:
                _add_scene_atoms(background, facts, i, f"{where}: example {i}")
            values = (i, *_as_values(args, f"{where}: example {i}"))
            (pos if label else neg).append(values)
        kwargs.setdefault("neg", neg)
        return cls(background, target, arity, pos, interpretations=True, **kwargs)

    @classmethod
    def from_tables(
        cls,
        background: object,
        target: object,
        label: str | None = None,
        **kwargs: object,
    ) -> Task:
        """A task from tables: `background` is a DuckDB or SQLite connection, a dict of
        tables (data frames, Arrow tables, DuckDB relations) by relation name, or a
        FactBase; `target` names the table of example tuples (or is one, with
        `predicate=NAME`). Its `label` column (booleans) tells positives from
        negatives; without one every row is positive and negatives come from the
        closed world. `types={table: column types}` declares argument types,
        `nulls="drop"` leaves out rows with NULLs; other keywords go to `Task`.
        """
        from ..formats.tables import task_from_tables

        return task_from_tables(background, target, label, make=cls, **kwargs)

    @classmethod
    def from_directory(cls, path: str | Path, target: str | None = None) -> Task:
        """Read a task directory: `bk.pl`, `exs.pl` and an optional `bias.pl`.

        Rules in `bk.pl` are evaluated into the background. Without a bias
        file every background predicate may appear in a body and the target is
        the predicate of the examples; `target` (`name/arity` or `name`) picks
        one when there are several. A directory with `train/` (and `test/`)
        but no `exs.pl` gives the train task, the test split as its `test`.
        """
        from ..formats.taskdir import read_task_directory

        return read_task_directory(path, target=target, make=cls)

    @classmethod
    def from_foil6(cls, path: str | Path) -> list[Task]:
        """One task per target relation of a FOIL 6 `.d` file, in file order.

        Each target sees every other relation of the file as background, and
        carries the file's test cases for it as `test_pos` / `test_neg`.
        """
        from ..formats.foil6 import read_foil6

        return read_foil6(path, make=cls)


def _is_label(label: object) -> bool:
    """Only booleans and the integers 0 and 1 are labels ("no" or NaN would read as true)."""
    if isinstance(label, bool | np.bool_):
        return True
    return isinstance(label, int | np.integer) and label in (0, 1)


def _add_scene_base(background: FactBase, facts: FactBase, eid: int) -> None:
    # Re-intern the scene's symbol table once, then move whole arrays.
    mapping = background.symbols.intern_many(facts.symbols.values(range(len(facts.symbols))))
    for name, arity in facts.predicates():
        rows = facts.relation(name, arity)
        out = np.empty((len(rows), arity + 1), dtype=np.int64)
        out[:, 0] = eid
        if len(rows):
            out[:, 1:] = mapping[rows]
        background.add_rows((name, arity + 1), out)


def _add_scene_atoms(background: FactBase, facts: Iterable[Atom], i: int, where: str) -> None:
    groups: dict[Key, list[tuple]] = {}
    for atom in facts:
        if not isinstance(atom, Atom):
            raise TaskError(f"{where}: facts must be Atoms or a FactBase, not {atom!r}")
        values = []
        for arg in atom.args:
            if not isinstance(arg, Const):
                raise TaskError(f"{where}: fact {atom} is not ground")
            values.append(arg.value)
        groups.setdefault(atom.key, []).append((i, *values))
    for (name, arity), tuples in groups.items():
        background.add_tuples(name, tuples, arity=arity + 1)


def read_task_directory(path: str | Path, target: str | None = None) -> Task:
    """`Task.from_directory(path, target)`."""
    return Task.from_directory(path, target)


def parse_foil6(text: str, filename: str = "<text>") -> list[Task]:
    """The tasks of FOIL 6 `.d` text, one per target relation (`foilkit.formats.foil6`);
    `filename` names it in error messages."""
    from ..formats.foil6 import parse_foil6 as parse

    return parse(text, filename, make=Task)


def read_tasks(path: str | Path, target: str | None = None) -> list[Task]:
    """The tasks at `path`: a task directory gives one, a FOIL 6 `.d` file one per target
    (`foilkit.formats.taskdir.read_tasks`); `target` (`name/arity` or `name`) keeps only that
    one."""
    from ..formats.taskdir import read_tasks as read

    return read(path, target, make=Task)
