"""Reader for FOIL 6 `.d` files: types, relations, test cases.

A `.d` file has three parts, in this order:

- types, one declaration each, ending with `.`: `X: 1, 2, 3.` A `*` before
  the name means ordered (constants listed from smallest), `#` unordered; a
  `*` before a constant makes it a theory constant, allowed in clauses;
  `T: continuous.` declares a numeric type;
- relations: a header `name(T1,...,Tn)` with optional keys `#-/-#` (one
  string per allowed mode, `#` bound, `-` free), then one tuple per line,
  optionally `;` and the negative tuples, then `.`. A `*` before the name
  makes it background only; every other relation is a target;
- after a blank line, optional test cases: a relation name, then tuples
  `a,b: +` or `a,b: -`, then `.`.

`\\` escapes a delimiter inside a constant (`,` `.` `(` `)` `;` `:`).

`foilkit.learning.foil6_writer` (`format_foil6` / `write_foil6`) turns any task (a
task directory's, say) into such a file, for FOIL 6.4 itself to learn from:
types declared or inferred as the learner infers them, the other relations as background, the
negatives the task gives (none, when it has none: FOIL 6 then takes the
closed world over the types, as foilkit does) and its test cases.

    >>> from foilkit.learning.task import Task
    >>> tasks = parse_foil6('''X: a, b, c.
    ...
    ... p(X)
    ... a
    ... b
    ... .
    ... *q(X,X) #-
    ... a,b
    ... .
    ... ''', make=Task)
    >>> [(t.target, t.pos, t.neg, t.directions) for t in tasks]
    [('p', [('a',), ('b',)], None, {('q', 2): ('in', 'out')})]
"""

from __future__ import annotations

import re
from collections.abc import Callable
from pathlib import Path
from typing import TYPE_CHECKING, TypeVar

from ..errors import TaskError
from ..facts.factbase import FactBase
from ..facts.symbols import SymbolTable
from ..messages import count, format_example, listing
from .foil6_syntax import (
    FLOAT,
    HEADER,
    MISSING,
    RelationDecl,
    TypeDecl,
    constant,
    split_unescaped,
    uncommented,
    unescape,
)

if TYPE_CHECKING:
    from ..learning.task import Task

Key = tuple[str, int]
T = TypeVar("T")

def read_foil6(path: str | Path, *, make: Callable[..., T]) -> list[T]:
    """The tasks of a `.d` file, built by `make` (the Task class; `Task.from_foil6`
    passes it): one per target relation, in file order."""
    from ..fileio import read_text

    path = Path(path)
    return parse_foil6(read_text(path, error=TaskError), filename=str(path), make=make)


class _Reader:
    def __init__(self, text: str, filename: str, make: Callable[..., object]) -> None:
        self.filename = filename
        self.make = make
        # `|` starts a comment, as in FOIL 6 (`\\|` is a bar in a name); a line that is
        # only a comment is not there at all. `numbers` keeps the file's line numbers.
        self.lines, self.numbers = [], []
        for number, line in enumerate(text.splitlines(), 1):
            if not line.lstrip().startswith("|"):
                self.lines.append(uncommented(line))
                self.numbers.append(number)
        self.types: dict[str, TypeDecl] = {}
        self.relations: dict[str, RelationDecl] = {}
        self.warnings: list[str] = []
        self.missing: list[int] = []

    def number(self, line: int) -> int:
        """The file's line number of `line` (1-based among the lines kept)."""
        return self.numbers[line - 1] if 0 < line <= len(self.numbers) else line

    def error(self, line: int, message: str) -> TaskError:
        return TaskError(f"{self.filename}:{self.number(line)}: {message}")

    def read(self) -> list[Task]:
        n = len(self.lines)
        i = 0
        blank_seen = False
        while i < n:
            text = self.lines[i].strip()
            if not text:
                blank_seen = bool(self.relations)
                i += 1
                continue
            header = HEADER.match(text)
            if header and ":" not in text.split("(")[0]:
                i = self._relation(i, header)
            elif not self.relations and ":" in text:
                i = self._type(i)
            elif self.relations and blank_seen and "(" not in text:
                i = self._tests(i)
            else:
                raise self.error(
                    i + 1,
                    f"expected a type `T: a, b.`, a relation header `name(T1,T2)` "
                    f"or a test relation name, not {text!r}",
                )
        if self.missing:
            lines = listing([str(n) for n in self.missing])
            self.warnings.append(
                f"{self.filename}: ignored {count(len(self.missing), 'tuple')} with a missing "
                f"value '?' (line {lines})"
            )
        return self._tasks()

    # -- types ----------------------------------------------------------------

    def _type(self, i: int) -> int:
        start = i
        parts = []
        while True:
            if i >= len(self.lines):
                raise self.error(start + 1, "type declaration does not end with '.'")
            line = self.lines[i].rstrip()
            parts.append(line)
            i += 1
            if line.endswith(".") and not line.endswith("\\."):
                break
            if not line.strip():
                raise self.error(start + 1, "type declaration does not end with '.'")
        text = " ".join(parts).strip()[:-1]
        name, sep, body = text.partition(":")
        name = name.strip()
        if not sep or not name:
            raise self.error(start + 1, f"a type is `Name: a, b, c.`, not {text!r}")
        kind = TypeDecl(name.lstrip("*#"), start + 1, ordered=name.startswith("*"))
        if kind.name in self.types:
            raise self.error(
                start + 1,
                f"type {kind.name} declared twice "
                f"(first on line {self.number(self.types[kind.name].line)})",
            )
        if body.strip() == "continuous":
            kind.continuous = True
        else:
            for raw in split_unescaped(body, ","):
                raw = raw.strip()
                theory = raw.startswith("*")
                token = unescape(raw[1:] if theory else raw).strip()
                if not token:
                    raise self.error(start + 1, f"empty constant in type {kind.name}")
                value = constant(token)
                kind.constants.append(value)
                kind.members.add(value)
                if theory:
                    kind.theory.append(value)
        self.types[kind.name] = kind
        return i

    # -- relations ------------------------------------------------------------

    def _relation(self, i: int, header: re.Match) -> int:
        line = i + 1
        star, name, types_text, keys = header.groups()
        types = tuple(t.strip() for t in types_text.split(","))
        for t in types:
            if t not in self.types:
                known = ", ".join(self.types) or "none"
                raise self.error(line, f"relation {name}: unknown type {t!r} (declared: {known})")
        if name in self.relations:
            raise self.error(
                line,
                f"relation {name} defined twice "
                f"(first on line {self.number(self.relations[name].line)})",
            )
        modes = []
        for key in keys.split("/") if keys else ():
            if len(key) != len(types) or set(key) - {"#", "-"}:
                raise self.error(
                    line,
                    f"relation {name}: key {key!r} must have one '#' (bound) or '-' (free) "
                    f"for each of its {len(types)} arguments",
                )
            modes.append(tuple("in" if c == "#" else "out" for c in key))
        rel = RelationDecl(name, types, line, bool(star), modes)
        i += 1
        negative = False
        while True:
            if i >= len(self.lines):
                break  # FOIL 6 takes the end of the file for the '.' line
            if not self.lines[i].strip():
                raise self.error(line, f"relation {name} does not end with a '.' line")
            text = self.lines[i].strip()
            i += 1
            # A line that starts with '.' or ';' is one (FOIL 6 ignores the rest of it).
            if text.startswith("."):
                break
            if text.startswith(";"):
                if negative:
                    raise self.error(i, f"relation {name}: second ';'")
                negative = True
                rel.neg = []
                continue
            values = self._tuple(text, rel, i)
            if values is None:
                continue
            (rel.neg if negative else rel.pos).append(values)
            (rel.neg_lines if negative else rel.pos_lines).append(self.number(i))
        self.relations[name] = rel
        return i

    def _tuple(self, text: str, rel: RelationDecl, line: int) -> tuple | None:
        raw = split_unescaped(text, ",")
        if len(raw) != len(rel.types):
            raise self.error(
                line,
                f"{rel.name}({','.join(rel.types)}) needs {count(len(rel.types), 'value')}, "
                f"got {len(raw)}: {text!r}",
            )
        values = []
        for token, type_name in zip(raw, rel.types, strict=True):
            token = unescape(token.strip())
            if token == MISSING:
                self.missing.append(self.number(line))
                return None
            kind = self.types[type_name]
            if kind.continuous:
                if not FLOAT.match(token):
                    raise self.error(
                        line, f"{token!r} is not a number (type {type_name} is continuous)"
                    )
                values.append(float(token))
                continue
            value = constant(token)
            if value not in kind.members:
                raise self.error(line, f"{token!r} is not a constant of type {type_name}")
            values.append(value)
        return tuple(values)

    # -- test cases -----------------------------------------------------------

    def _tests(self, i: int) -> int:
        line = i + 1
        name = self.lines[i].strip()
        rel = self.relations.get(name)
        if rel is None:
            raise self.error(line, f"test cases for {name!r}, which is not a relation above")
        i += 1
        while True:
            if i >= len(self.lines):
                return i  # the end of the file ends the last test relation
            if not self.lines[i].strip():
                raise self.error(line, f"test cases of {name} do not end with a '.' line")
            text = self.lines[i].strip()
            i += 1
            if text.startswith("."):
                return i
            parts = split_unescaped(text, ":")
            # FOIL 6 reads the first character after the ':' and ignores the rest.
            label = parts[-1].strip()[:1] if len(parts) > 1 else ""
            if label not in ("+", "-"):
                raise self.error(i, f"a test case is `a,b: +` or `a,b: -`, not {text!r}")
            values = self._tuple(":".join(parts[:-1]), rel, i)
            if values is not None:
                (rel.test_pos if label == "+" else rel.test_neg).append(values)

    # -- tasks ----------------------------------------------------------------

    def _tasks(self) -> list[Task]:
        if not self.relations:
            raise TaskError(f"{self.filename}: no relations")
        targets = [r for r in self.relations.values() if not r.background]
        if not targets:
            raise TaskError(
                f"{self.filename}: every relation is marked background ('*'); nothing to learn"
            )
        symbols = SymbolTable()
        full = FactBase(symbols=symbols)
        for rel in self.relations.values():
            full.declare(*rel.key)
            full.add_tuples(rel.name, rel.pos, arity=len(rel.types))
        types = {rel.key: rel.types for rel in self.relations.values()}
        directions, modes = {}, {}
        for rel in self.relations.values():
            if rel.modes:
                directions[rel.key] = tuple(
                    "in" if all(m[a] == "in" for m in rel.modes) else "out"
                    for a in range(len(rel.types))
                )
                modes[rel.key] = list(rel.modes)
        constants = {t.name: list(t.theory) for t in self.types.values() if t.theory}
        domains = {t.name: list(t.constants) for t in self.types.values() if not t.continuous}
        stem = Path(self.filename).stem
        tasks = []
        for rel in targets:
            self._check_examples(rel)
            has_tests = bool(rel.test_pos or rel.test_neg)
            background = FactBase(symbols=symbols)
            for key in full.predicates():
                if key != rel.key:
                    background.add_rows(key, full.relation(*key))
            tasks.append(
                self.make(
                    background,
                    rel.name,
                    len(rel.types),
                    pos=_unique(rel.pos),
                    neg=None if rel.neg is None else _unique(rel.neg),
                    types=dict(types),
                    directions=dict(directions) or None,
                    constants=constants or None,
                    continuous=frozenset(t.name for t in self.types.values() if t.continuous),
                    name=f"{stem}/{rel.name}",
                    warnings=list(self.warnings),
                    test_pos=list(rel.test_pos) if has_tests else None,
                    test_neg=list(rel.test_neg) if has_tests else None,
                    modes=dict(modes) or None,
                    domains=domains or None,
                    ordered=frozenset(t.name for t in self.types.values() if t.ordered),
                )
            )
        return tasks

    def _check_examples(self, rel: RelationDecl) -> None:
        if not rel.pos:
            raise self.error(rel.line, f"relation {rel.name} has no positive tuples to learn from")
        if rel.neg:
            first = dict(zip(rel.pos, rel.pos_lines, strict=True))
            both = [
                (t, first[t], n) for t, n in zip(rel.neg, rel.neg_lines, strict=True) if t in first
            ]
            if both:
                both.sort(key=lambda item: item[1])
                shown = listing(
                    [f"{format_example(rel.name, t)} (lines {p} and {n})" for t, p, n in both]
                )
                raise self.error(
                    rel.line,
                    f"relation {rel.name}: {count(len(both), 'tuple')} both positive and "
                    f"negative: {shown}",
                )


def _unique(examples: list[tuple]) -> list[tuple]:
    return list(dict.fromkeys(examples))


def parse_foil6(text: str, filename: str = "<text>", *, make: Callable[..., T]) -> list[T]:
    """The tasks of `.d` text, built by `make` (the Task class); `filename` names it
    in error messages."""
    return _Reader(text, filename, make).read()
