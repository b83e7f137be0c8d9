"""A learning task: examples of one target relation over background facts.

Build one in code, from interpretations (each example with its own facts),
from a task directory (`bk.pl`, `exs.pl`, optional `bias.pl`) or from a
FOIL 6 `.d` file::

    >>> from foilkit.facts import FactBase
    >>> bk = FactBase()
    >>> bk.add_tuples("parent", [("ann", "bob"), ("bob", "cid")])
    >>> task = Task(bk, "grandparent", 2, pos=[("ann", "cid")])
    >>> task.n_examples
    1
"""

from __future__ import annotations

import re
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from .errors import FoilkitError, TaskError
from .facts import FactBase, SymbolTable
from .terms import Atom, Clause, Compound, Const, ListTerm, Value, ground_value, value_term

if TYPE_CHECKING:
    from .bias import Bias

Key = tuple[str, int]

# Error messages list this many offending examples, then say how many more.
_SHOWN = 5


def format_example(target: str, values: Sequence[Value]) -> str:
    """An example tuple as the Prolog atom a user would write."""
    return str(Atom(target, tuple(value_term(v) for v in values)))


def listing(items: Sequence[str]) -> str:
    """`a, b, c` with at most a few items and a count of the rest."""
    shown = ", ".join(items[:_SHOWN])
    rest = len(items) - _SHOWN
    return f"{shown} and {rest} more" if rest > 0 else shown


def count(n: int, noun: str) -> str:
    """`1 example`, `2 examples`."""
    return f"{n} {noun}" if n == 1 else f"{n} {noun}s"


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
        self.pos = [_as_values(e, where) for e in self.pos]
        if self.neg is not None:
            self.neg = [_as_values(e, where) for e in self.neg]
        for attr in ("test_pos", "test_neg"):
            if getattr(self, attr) is not None:
                setattr(self, attr, [_as_values(e, where) for e in getattr(self, attr)])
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

            >>> from foilkit.terms import Atom, Const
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
        from .tables import task_from_tables

        return task_from_tables(background, target, label, **kwargs)

    @classmethod
    def from_directory(cls, path: str | Path, target: str | None = None) -> Task:
        """Read a task directory: `bk.pl`, `exs.pl` and an optional `bias.pl`.

        Rules in `bk.pl` are evaluated into the background. Without a bias
        file every background predicate may appear in a body and the target is
        the predicate of the examples; `target` (`name/arity` or `name`) picks
        one when there are several. A directory with `train/` (and `test/`)
        but no `exs.pl` gives the train task, the test split as its `test`.
        """
        return read_task_directory(path, target=target)

    @classmethod
    def from_foil6(cls, path: str | Path) -> list[Task]:
        """One task per target relation of a FOIL 6 `.d` file, in file order.

        Each target sees every other relation of the file as background, and
        carries the file's test cases for it as `test_pos` / `test_neg`.
        """
        from .foil6 import read_foil6

        return read_foil6(path)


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


# -- task directories -----------------------------------------------------------


def parse_target(spec: str | None) -> tuple[str, int | None] | None:
    """`name/arity` or `name` as `(name, arity or None)`."""
    if spec is None:
        return None
    name, sep, arity = spec.rpartition("/")
    if sep and name and arity.isdigit():
        return name, int(arity)
    if "/" in spec or not spec:
        raise TaskError(f"a target is name/arity or name, not {spec!r}")
    return spec, None


def _read_text(path: Path) -> str:
    from .fileio import read_text

    return read_text(path, error=TaskError)


def read_task_directory(path: str | Path, target: str | None = None) -> Task:
    """The task of a directory; `train/` (+ `test/`) when it has no `exs.pl`."""
    root = Path(path)
    if not root.is_dir():
        what = "not a directory" if root.exists() else "no such directory"
        raise TaskError(f"{root}: {what} (a task directory holds bk.pl and exs.pl)")
    if (root / "exs.pl").exists():
        return _read_one(root, target)
    if (root / "train").is_dir():
        task = _read_one(root / "train", target, fallback_bias=root / "bias.pl")
        if (root / "test").is_dir():
            task.test = _read_one(
                root / "test", f"{task.target}/{task.arity}", fallback_bias=root / "bias.pl"
            )
        return task
    raise TaskError(f"{root}: no exs.pl, and no train/ directory with one")


def _read_one(root: Path, target: str | None, fallback_bias: Path | None = None) -> Task:
    from .bias import apply_bias, read_bias

    bias_path = root / "bias.pl"
    if not bias_path.exists() and fallback_bias is not None and fallback_bias.exists():
        bias_path = fallback_bias
    bias = read_bias(bias_path) if bias_path.exists() else None
    warnings: list[str] = []
    background = _read_background(root / "bk.pl", warnings, bias)
    exs = root / "exs.pl"
    examples = _read_examples(exs)
    key = _choose_target(exs, target, bias, examples.found)
    pos, neg = _split_examples(exs, examples, key, warnings)
    kwargs: dict = {}
    if bias is not None:
        kwargs = apply_bias(bias, key, background, root / "bk.pl", warnings)
        if (note := bias.warning()) is not None:
            warnings.append(note)
    return Task(
        background,
        key[0],
        key[1],
        pos=pos,
        neg=neg,
        name=_task_name(root),
        warnings=warnings,
        **kwargs,
    )


def _task_name(root: Path) -> str:
    """The directory's name (`foilkit learn .` names the current one); `name/test` for a split."""
    root = root.resolve()
    return {"train": root.parent.name, "test": f"{root.parent.name}/test"}.get(
        root.name, root.name
    )


def _line_of(text: str, item: object) -> int | str:
    """The line of the first statement of `text` that parses to `item` (for errors)."""
    from .bias import statements
    from .parser import parse_program

    for line, statement in statements(text):
        try:
            if item in parse_program(statement).items:
                return line
        except FoilkitError:
            continue
    return "?"


def _read_background(path: Path, warnings: list[str], bias: Bias | None = None) -> FactBase:
    from .background import read_background

    return read_background(path, warnings, bias)


# One `pos(...)`/`neg(...)` example alone on a line, without quotes or comments:
# the wrapped atom is handed to the parser as a plain fact, so big example files
# take the parser's fast path for facts.
_WRAPPED = re.compile(r"[ \t]*(pos|neg)[ \t]*\((.*\))[ \t]*\)[ \t]*\.[ \t]*")


@dataclass
class _Examples:
    """The examples of `exs.pl`, per predicate: `(positive?, values)` pairs."""

    text: str
    found: dict[Key, list[tuple[bool, tuple]]] = field(default_factory=dict)
    repeated: int = 0

    def add(self, key: Key, positive: bool, values: tuple) -> None:
        self.found.setdefault(key, []).append((positive, values))

    def line(self, label: str, key: Key, values: tuple) -> int | str:
        """The line of `label(key(values)).` in the file (error messages only)."""
        from .bias import statements
        from .parser import parse_program

        wanted = (label == "pos", key[0], values)
        canonical = f"{label}({format_example(key[0], values)})."
        for line, statement in statements(self.text):
            if not statement.startswith(label) or key[0] not in statement:
                continue
            if "".join(statement.split()) == canonical:
                return line
            try:
                items = parse_program(statement).items
            except FoilkitError:
                continue
            if items and _example(items[0]) == wanted:
                return line
        return "?"


def _read_examples(path: Path) -> _Examples:
    from .parser import parse_program

    text = _read_text(path)
    lines = text.split("\n")
    wrapped = {"pos": [""] * len(lines), "neg": [""] * len(lines)}
    rest = list(lines)
    for i, line in enumerate(lines):
        if "'" in line or '"' in line or "%" in line or line.count(").") != 1:
            continue
        m = _WRAPPED.fullmatch(line)
        if m:
            wrapped[m[1]][i] = m[2] + "."
            rest[i] = ""
    examples = _Examples(text)
    symbols = SymbolTable()
    # Every text below keeps the file's line numbers, for the parser's errors.
    for label, chunk_lines in wrapped.items():
        chunk = "\n".join(chunk_lines)
        facts = FactBase(symbols=symbols)
        left = parse_program(chunk, filename=str(path), facts=facts)
        for key in facts.predicates():
            for row in facts.relation(*key).tolist():
                examples.add(key, label == "pos", tuple(symbols.values(row)))
        for item in left.items:
            values = _ground_args(item)
            if values is not None:
                examples.add(item.head.key, label == "pos", values)
                continue
            raise TaskError(
                f"{path}:{_line_of(chunk, item)}: expected pos(atom). or neg(atom). with "
                f"constant arguments, not {label}({str(item)[:-1]})."
            )
        examples.repeated += sum(1 for x in chunk_lines if x) - len(facts) - len(left.items)
    rest_text = "\n".join(rest)
    for item in parse_program(rest_text, filename=str(path)).items:
        example = _example(item)
        if example is None:
            raise TaskError(
                f"{path}:{_line_of(rest_text, item)}: expected pos(atom). or neg(atom). "
                f"with constant arguments, not {item}"
            )
        positive, pred, values = example
        examples.add((pred, len(values)), positive, values)
    return examples


def _example(item: object) -> tuple[bool, str, tuple] | None:
    if not isinstance(item, Clause) or not item.is_fact:
        return None
    head = item.head
    if head.pred not in ("pos", "neg") or len(head.args) != 1:
        return None
    arg = head.args[0]
    if isinstance(arg, Const) and isinstance(arg.value, str):
        return head.pred == "pos", arg.value, ()
    if isinstance(arg, Compound) and arg.functor:
        values = tuple(ground_value(a) for a in arg.args)
        if None not in values:
            return head.pred == "pos", arg.functor, values
    return None


def _ground_args(item: object) -> tuple | None:
    """The argument values of a ground fact (lists and compounds are values), else None."""
    if not isinstance(item, Clause) or not item.is_fact:
        return None
    values = tuple(ground_value(a) for a in item.head.args)
    return None if None in values else values


def format_keys(keys: Iterable[Key]) -> str:
    """`p/1, q/2`, sorted, for messages."""
    return listing([f"{n}/{a}" for n, a in sorted(keys)]) or "none"


def _choose_target(exs: Path, target: str | None, bias: Bias | None, found: dict[Key, list]) -> Key:
    spec = parse_target(target)
    heads = bias.heads if bias is not None else {}
    if spec is not None:
        name, arity = spec
        matches = [k for k in found if k[0] == name and arity in (None, k[1])]
        if len(matches) == 1:
            return matches[0]
        if len(matches) > 1:
            raise TaskError(
                f"{exs}: {name} has examples of several arities ({format_keys(matches)}): "
                "give the target as name/arity"
            )
        shown = name if arity is None else f"{name}/{arity}"
        declared = [k for k in heads if k[0] == name and arity in (None, k[1])]
        if declared:
            line = heads[declared[0]]
            raise TaskError(
                f"{exs}: no examples of the target {shown} (head_pred on {bias.where(line)}); "
                f"it has examples of {format_keys(found)}"
            )
        where = f"{exs} nor declared in {bias.filename}" if bias is not None else str(exs)
        raise TaskError(
            f"target {shown} is neither in {where}; {exs.name} has examples of {format_keys(found)}"
        )
    if not found:
        raise TaskError(f"{exs}: no examples (write pos(atom). and neg(atom). facts)")
    if heads:
        usable = [k for k in heads if k in found]
        if len(usable) == 1:
            return usable[0]
        if len(usable) > 1:
            raise TaskError(
                f"{bias.filename}: several head_pred declarations have examples "
                f"({format_keys(usable)}): choose one with --target"
            )
        (name, arity), line = next(iter(heads.items()))
        others = [k for k in found if k[0] == name]
        if others:
            raise TaskError(
                f"{bias.where(line)}: head_pred({name},{arity}) but {exs} has examples of "
                f"{format_keys(others)}"
            )
        raise TaskError(
            f"{bias.where(line)}: head_pred({name},{arity}) has no examples in {exs} "
            f"(it has {format_keys(found)})"
        )
    if len(found) > 1:
        raise TaskError(
            f"{exs}: examples of several predicates ({format_keys(found)}): "
            "choose one with --target"
        )
    return next(iter(found))


def _split_examples(
    exs: Path, examples: _Examples, key: Key, warnings: list[str]
) -> tuple[list[tuple], list[tuple] | None]:
    pos: dict[tuple, None] = {}
    neg: dict[tuple, None] = {}
    repeated = examples.repeated
    for positive, values in examples.found[key]:
        table = pos if positive else neg
        repeated += values in table
        table[values] = None
    if repeated:
        warnings.append(f"{exs}: ignored {count(repeated, 'repeated example')}")
    if not pos:
        raise TaskError(f"{exs}: no positive examples of {key[0]}/{key[1]}")
    both = [v for v in pos if v in neg]
    if both:
        shown = listing(
            [
                f"{format_example(key[0], v)} (lines {examples.line('pos', key, v)} and "
                f"{examples.line('neg', key, v)})"
                for v in both[:_SHOWN]
            ]
        )
        if len(both) > _SHOWN:
            shown += f" and {len(both) - _SHOWN} more"
        raise TaskError(f"{exs}: {count(len(both), 'example')} both positive and negative: {shown}")
    return list(pos), (list(neg) if neg else None)


def read_tasks(path: str | Path, target: str | None = None) -> list[Task]:
    """The tasks at `path`: a task directory gives one, a FOIL 6 `.d` file one per target.

    `target` (`name/arity` or `name`) keeps only that target.
    """
    path = Path(path)
    if path.is_dir():
        return [read_task_directory(path, target=target)]
    if not path.exists():
        raise TaskError(f"{path}: no such file or directory")
    if path.suffix != ".d":
        raise TaskError(f"{path}: expected a task directory or a FOIL 6 .d file")
    from .foil6 import read_foil6

    tasks = read_foil6(path)
    spec = parse_target(target)
    if spec is None:
        return tasks
    name, arity = spec
    chosen = [t for t in tasks if t.target == name and arity in (None, t.arity)]
    if not chosen:
        shown = name if arity is None else f"{name}/{arity}"
        raise TaskError(
            f"{path}: {shown} is not a target relation; the targets are "
            f"{format_keys(t.key for t in tasks)}"
        )
    return chosen
