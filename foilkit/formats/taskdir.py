"""Reading a task directory (`bk.pl`, `exs.pl`, optional `bias.pl`, or `train/` and
`test/` splits) and the files `foilkit learn` takes: directories and FOIL 6 `.d` files.

The readers build their tasks with `make`, the Task class (`Task.from_directory`
passes it), so that this module sits below the data model it fills.
"""

from __future__ import annotations

import re
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, TypeVar

import numpy as np

from ..errors import FoilkitError, TaskError
from ..facts.factbase import FactBase
from ..facts.symbols import SymbolTable
from ..language.fastfacts import DIALECTS, FastPathMiss, load_block
from ..language.parser import parse_program
from ..language.statements import line_of, statements
from ..language.terms import Clause, Compound, Const, ground_value
from ..messages import SHOWN, count, format_example, format_keys, listing
from .background import read_background
from .bias import apply_bias, read_bias
from .foil6 import read_foil6
from .prolog_file import read_prolog_file

if TYPE_CHECKING:
    from .bias import Bias

Key = tuple[str, int]
T = TypeVar("T")
Make = Callable[..., T]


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


def read_task_directory(path: str | Path, target: str | None = None, *, make: Make[T]) -> T:
    """The task of a directory, built by `make` (the Task class); `train/` (+ `test/`)
    when it has no `exs.pl`."""
    root = Path(path)
    if not root.is_dir():
        what = "not a directory" if root.exists() else "no such directory"
        raise TaskError(f"{root}: {what} (a task directory holds bk.pl and exs.pl)")
    if (root / "exs.pl").exists():
        return _read_one(root, target, make)
    if (root / "train").is_dir():
        task = _read_one(root / "train", target, make, fallback_bias=root / "bias.pl")
        if (root / "test").is_dir():
            task.test = _read_one(
                root / "test", f"{task.target}/{task.arity}", make, fallback_bias=root / "bias.pl"
            )
        return task
    raise TaskError(f"{root}: no exs.pl, and no train/ directory with one")


def _read_one(root: Path, target: str | None, make: Make[T],
              fallback_bias: Path | None = None) -> T:
    bias_path = root / "bias.pl"
    if not bias_path.exists() and fallback_bias is not None and fallback_bias.exists():
        bias_path = fallback_bias
    bias = read_bias(bias_path) if bias_path.exists() else None
    warnings: list[str] = []
    background = read_background(root / "bk.pl", warnings, bias)
    exs = root / "exs.pl"
    examples = _read_examples(exs)
    key = _choose_target(exs, target, bias, examples.found)
    pos, neg = _split_examples(exs, examples, key, warnings)
    kwargs: dict = {}
    if bias is not None:
        kwargs = apply_bias(bias, key, background, root / "bk.pl", warnings)
        if (note := bias.warning()) is not None:
            warnings.append(note)
    return make(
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

    def add_all(self, key: Key, positive: bool, rows: list[tuple]) -> None:
        self.found.setdefault(key, []).extend(zip([positive] * len(rows), rows, strict=True))

    def add_facts(self, facts: FactBase, positive: bool) -> None:
        """Every fact of `facts` as an example, its ids decoded to values."""
        by_id = facts.symbols.values_by_id
        for key in facts.predicates():
            ids = facts.relation(*key)
            columns = [list(map(by_id.__getitem__, c)) for c in ids.T.tolist()]
            self.add_all(key, positive,
                         list(zip(*columns, strict=True)) if columns else [()] * len(ids))

    def line(self, label: str, key: Key, values: tuple) -> int | str:
        """The line of `label(key(values)).` in the file (error messages only)."""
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
    text = read_prolog_file(path)
    tight = _tight_examples(text)
    if tight is not None:
        return tight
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
        examples.add_facts(facts, label == "pos")
        for item in left.items:
            values = _ground_args(item)
            if values is not None:
                examples.add(item.head.key, label == "pos", values)
                continue
            raise TaskError(
                f"{path}:{line_of(chunk, item)}: expected pos(atom). or neg(atom). with "
                f"constant arguments, not {label}({str(item)[:-1]})."
            )
        examples.repeated += sum(1 for x in chunk_lines if x) - len(facts) - len(left.items)
    rest_text = "\n".join(rest)
    for item in parse_program(rest_text, filename=str(path)).items:
        example = _example(item)
        if example is None:
            raise TaskError(
                f"{path}:{line_of(rest_text, item)}: expected pos(atom). or neg(atom). "
                f"with constant arguments, not {item}"
            )
        positive, pred, values = example
        examples.add((pred, len(values)), positive, values)
    return examples


def _tight_examples(text: str) -> _Examples | None:
    """The examples when every line is `pos(f(...)).` or `neg(f(...)).` with plain
    constants and nothing else (the shape of generated example files), else None.

    The wrappers are cut from the bytes of all lines at once and the atoms within
    read as two blocks of plain facts; a file of another shape, or one that holds
    anything the fast path of facts declines, is read line by line instead.
    """
    if not text.isascii() or "'" in text or '"' in text or "%" in text:
        return None
    raw = text.encode() if text.endswith("\n") else (text + "\n").encode()
    buf = np.frombuffer(raw, dtype=np.uint8)
    ends = np.flatnonzero(buf == ord("\n"))
    starts = np.empty_like(ends)
    starts[0], starts[1:] = 0, ends[:-1] + 1
    # The shortest example line is `pos(a()).`, after which `(` and the wrapper's `)).`.
    if not len(ends) or int((ends - starts).min()) < len("pos(a()))."):
        return None
    heads = [buf[starts + j] for j in range(4)]
    is_pos = (heads[0] == ord("p")) & (heads[1] == ord("o")) & (heads[2] == ord("s"))
    is_neg = (heads[0] == ord("n")) & (heads[1] == ord("e")) & (heads[2] == ord("g"))
    tails = (buf[ends - 1] == ord(".")) & (buf[ends - 2] == ord(")")) & (buf[ends - 3] == ord(")"))
    if not ((is_pos | is_neg) & (heads[3] == ord("(")) & tails).all():
        return None
    keep = np.ones(len(buf), dtype=bool)
    for j in range(4):
        keep[starts + j] = False
    keep[ends - 2] = False
    positive = np.repeat(is_pos, ends - starts + 1)
    examples = _Examples(text)
    symbols = SymbolTable()
    for label_positive, is_label, lines in ((True, is_pos, positive), (False, is_neg, ~positive)):
        block = buf[keep & lines].tobytes().decode()
        facts = FactBase(symbols=symbols)
        try:
            if block and not load_block(block, DIALECTS["prolog"], facts, uniform=True):
                return None
        except FastPathMiss:
            return None
        examples.add_facts(facts, label_positive)
        examples.repeated += int(np.count_nonzero(is_label)) - len(facts)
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
                for v in both[:SHOWN]
            ]
        )
        if len(both) > SHOWN:
            shown += f" and {len(both) - SHOWN} more"
        raise TaskError(f"{exs}: {count(len(both), 'example')} both positive and negative: {shown}")
    return list(pos), (list(neg) if neg else None)


def read_tasks(path: str | Path, target: str | None = None, *, make: Make[T]) -> list[T]:
    """The tasks at `path`: a task directory gives one, a FOIL 6 `.d` file one per target.

    `target` (`name/arity` or `name`) keeps only that target.
    """
    path = Path(path)
    if path.is_dir():
        return [read_task_directory(path, target=target, make=make)]
    if not path.exists():
        raise TaskError(f"{path}: no such file or directory")
    if path.suffix != ".d":
        raise TaskError(f"{path}: expected a task directory or a FOIL 6 .d file")
    tasks = read_foil6(path, make=make)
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
