"""Reader for `bias.pl`: the language bias of a task directory.

Understood declarations (the names modern ILP systems use):

- `head_pred(name, arity).` and `body_pred(name, arity).`
- `type(name, (t1, t2)).`, with `(t,)` or `t` for one argument;
- `direction(name, (in, out)).`
- `max_vars(N).`, `max_body(N).`, `max_clauses(N).`
- `enable_recursion.`

Anything else that is well formed — other facts and rules, directives, and
solver constraints `:- ...` (even in another system's syntax, such as
Popper's `#count`) — is skipped, and `Bias.warning()` names all of it in one
line. A statement that is not clause syntax and not a constraint (a
declaration missing its `).`) is a ParseError at its line.

    >>> bias = parse_bias("head_pred(f,1).\\nbody_pred(has_car,2).\\nallow_singletons.\\n")
    >>> bias.heads, bias.body
    ({('f', 1): 1}, {('has_car', 2): 2})
    >>> bias.warning()
    "bias.pl: ignored what foilkit does not use: line 3 'allow_singletons.'"
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field
from pathlib import Path

from ..errors import ParseError, TaskError
from ..facts.factbase import FactBase
from ..language.statements import neck, statements
from ..language.terms import Atom, Clause, Compound, Const, Term
from ..messages import count, format_keys, listing

Key = tuple[str, int]

_LIMITS = ("max_vars", "max_body", "max_clauses")
_TRAILING_COMMA = re.compile(r",\s*\)\s*\)(?=\s*\.\Z)")
# `type(p,(a,b)).` and `direction(p,(in,out)).` as most files write them, read without
# the grammar (importing lark costs more than learning a small task).
_NAME = r"[a-z][a-zA-Z0-9_]*"
_TUPLE_DECLARATION = re.compile(
    rf"\s*(type|direction)\s*\(\s*({_NAME})\s*,\s*\(\s*({_NAME}(?:\s*,\s*{_NAME})*)\s*\)\s*\)"
    r"\s*\.\s*\Z"
)
# Statements longer than this are cut in warnings.
_SHOWN_CHARS = 60


@dataclass
class Bias:
    """Declarations of one `bias.pl`; each maps what it declares to its line."""

    filename: str = "bias.pl"
    heads: dict[Key, int] = field(default_factory=dict)
    body: dict[Key, int] = field(default_factory=dict)
    types: dict[str, tuple[tuple[str, ...], int]] = field(default_factory=dict)
    directions: dict[str, tuple[tuple[str, ...], int]] = field(default_factory=dict)
    max_vars: int | None = None
    max_body: int | None = None
    max_clauses: int | None = None
    recursion: bool = False
    ignored: list[tuple[int, str]] = field(default_factory=list)

    def where(self, line: int) -> str:
        return f"{self.filename}:{line}"

    def warning(self) -> str | None:
        """One line naming every statement that was ignored, or None."""
        if not self.ignored:
            return None
        shown = listing([f"line {n} {_shorten(text)!r}" for n, text in self.ignored])
        return f"{self.filename}: ignored what foilkit does not use: {shown}"


def _shorten(text: str) -> str:
    text = " ".join(text.split())
    return text if len(text) <= _SHOWN_CHARS else text[: _SHOWN_CHARS - 3] + "..."


def read_bias(path: str | Path) -> Bias:
    """Read a `bias.pl` file (errors and warnings name it)."""
    from .prolog_file import read_prolog_file

    path = Path(path)
    return parse_bias(read_prolog_file(path), filename=str(path))


def parse_bias(text: str, filename: str = "bias.pl") -> Bias:
    """The declarations of bias text; a malformed declaration is a `TaskError`."""
    from ..language.parser import parse_program

    bias = Bias(filename=filename)
    for line, statement in statements(text):
        # The solver's tuples may end with a comma: Popper's `type(p,(ex,agent,)).`
        statement = _TRAILING_COMMA.sub("))", statement)
        if neck(statement) >= 0:
            # A constraint or a rule is the solver's, read by the grammar or not.
            bias.ignored.append((line, statement))
            continue
        declared = _tuple_declaration(statement)
        if declared is not None:
            _declare(bias, declared, line)
            continue
        try:
            items = parse_program(statement).items
        except ParseError:
            # Parsed again in place, so the error points into the file.
            parse_program("\n" * (line - 1) + statement, filename=filename)
            raise
        for item in items:
            if not (isinstance(item, Clause) and item.is_fact and _declare(bias, item, line)):
                bias.ignored.append((line, statement))
    return bias


def _tuple_declaration(statement: str) -> Clause | None:
    """The fact a `type` or `direction` statement of plain names holds, as the grammar
    reads it, or None for any other statement."""
    m = _TUPLE_DECLARATION.match(statement)
    if m is None:
        return None
    names = tuple(Const(v.strip()) for v in m[3].split(","))
    values = names[0] if len(names) == 1 else Compound("", names)
    return Clause(Atom(m[1], (Const(m[2]), values)))


def _declare(bias: Bias, clause: Clause, line: int) -> bool:
    """Record one declaration; False when it is not one foilkit understands."""
    head = clause.head
    name, args = head.pred, head.args
    where = bias.where(line)
    if (name, len(args)) == ("enable_recursion", 0):
        bias.recursion = True
    elif name in ("head_pred", "body_pred") and len(args) == 2:
        pred, arity = _name(args[0]), args[1]
        if pred is None or not _is_int(arity) or arity.value < 0:
            raise TaskError(f"{where}: {name} takes a predicate name and an arity, not {head}")
        table = bias.heads if name == "head_pred" else bias.body
        table.setdefault((pred, arity.value), line)
    elif name in ("type", "direction") and len(args) == 2:
        pred, values = _name(args[0]), _tuple(args[1])
        if pred is None or values is None:
            raise TaskError(
                f"{where}: {name} takes a predicate name and a tuple such as (a,b), not {head}"
            )
        if name == "direction":
            bad = [v for v in values if v not in ("in", "out")]
            if bad:
                raise TaskError(f"{where}: directions are in or out, not {', '.join(bad)}")
        table = bias.types if name == "type" else bias.directions
        if pred in table and table[pred][0] != values:
            first = table[pred][1]
            raise TaskError(f"{where}: second {name} for {pred}, unlike line {first}")
        table[pred] = (values, line)
    elif name in _LIMITS and len(args) == 1:
        if not _is_int(args[0]) or args[0].value < 1:
            raise TaskError(f"{where}: {name} takes a positive integer, not {head}")
        setattr(bias, name, args[0].value)
    else:
        return False
    return True


def _is_int(term: Term) -> bool:
    return isinstance(term, Const) and isinstance(term.value, int)


def _name(term: Term) -> str | None:
    return term.value if isinstance(term, Const) and isinstance(term.value, str) else None


def _tuple(term: Term) -> tuple[str, ...] | None:
    if isinstance(term, Const):
        return None if _name(term) is None else (term.value,)
    if isinstance(term, Compound) and term.functor == "":
        names = tuple(_name(a) for a in term.args)
        return None if None in names else names
    return None


def apply_bias(bias: Bias, key: Key, background: FactBase, bk: Path, warnings: list[str]) -> dict:
    """Task fields from the bias, checked against the background and the target."""
    data: dict[str, set[int]] = {}
    for name, arity in background.predicates():
        data.setdefault(name, set()).add(arity)
    declared: dict[str, set[int]] = {}
    for name, arity in [*bias.heads, *bias.body]:
        declared.setdefault(name, set()).add(arity)
    body = []
    for (name, arity), line in bias.body.items():
        if (name, arity) == key:
            continue
        if arity not in data.get(name, ()):
            if name in data:
                raise TaskError(
                    f"{bias.where(line)}: body_pred({name},{arity}) but {bk} has "
                    f"{format_keys((name, a) for a in data[name])}"
                )
            warnings.append(
                f"{bias.where(line)}: body_pred({name},{arity}) has no facts in {bk}; "
                "it is always false"
            )
            background.declare(name, arity)
        body.append((name, arity))

    def keyed(table: dict[str, tuple[tuple[str, ...], int]], what: str) -> dict:
        out = {}
        for name, (values, line) in table.items():
            arity = len(values)
            shown = f"{what}({name},({','.join(values)}{',' if arity == 1 else ''}))"
            known = {key[1]} if name == key[0] else declared.get(name) or data.get(name, set())
            if known and arity not in known:
                source = (
                    "the examples"
                    if name == key[0]
                    else (bias.filename if name in declared else str(bk))
                )
                raise TaskError(
                    f"{bias.where(line)}: {shown} has {count(arity, 'argument')} but "
                    f"{source} {'have' if name == key[0] else 'has'} "
                    f"{format_keys((name, a) for a in known)}"
                )
            out[(name, arity)] = values
        return out

    types = keyed(bias.types, "type")
    directions = keyed(bias.directions, "direction")
    _warn_mixed_types(bias, types, background, warnings)
    return {
        "body_preds": body if bias.body else None,
        "types": types or None,
        "directions": directions or None,
        "max_vars": bias.max_vars,
        "max_body": bias.max_body,
        "max_clauses": bias.max_clauses,
        "recursion": bias.recursion,
    }


def _warn_mixed_types(bias: Bias, types: dict[Key, tuple[str, ...]], background: FactBase,
                      warnings: list[str]) -> None:
    """A type holding numbers in one argument and atoms in another is Prolog as usual
    (Popper's iggp and alzheimer tasks have such types), but its values can only be
    compared for equality: no threshold literal is tried on it. Warned once per type."""
    kinds = background.types()
    seen: dict[str, tuple[str, str]] = {}
    warned: set[str] = set()
    for key, names in types.items():
        if key not in kinds or not len(background.relation(*key)):
            continue
        for position, (type_name, kind) in enumerate(zip(names, kinds[key], strict=True)):
            place = f"argument {position + 1} of {key[0]}/{key[1]}"
            if type_name not in seen:
                seen[type_name] = (kind, place)
            elif seen[type_name][0] != kind and type_name not in warned:
                warned.add(type_name)
                other_kind, other_place = seen[type_name]
                line = bias.types[key[0]][1]
                warnings.append(
                    f"{bias.where(line)}: type {type_name} holds {kind}s in {place} but "
                    f"{other_kind}s in {other_place}: its values are compared by equality "
                    "only (no threshold literals)"
                )
