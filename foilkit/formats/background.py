"""Reading `bk.pl`: the Datalog part for foilkit's engine, the rest for SWI-Prolog.

Ground facts (their arguments may be lists or compound terms: values, see
`terms.ground_value`) and rules the Datalog engine accepts are evaluated by
foilkit. A predicate with any clause outside that language — `is`
arithmetic, CLP(FD), the cut, if-then-else, list patterns such as
`tail([_|T],T)`, unsafe rules such as `geq(A,B) :- A >= B`, calls of Prolog's
built-in or library predicates — is handed whole to SWI-Prolog together with
the directives (`:- use_module(library(clpfd)).`) and every Datalog
predicate it calls, and becomes an external relation of the fact base
(foilkit/datalog/external.py). So do body predicates of the bias that `bk.pl` does
not define but Prolog does (`last/2`). Without such predicates no Prolog is
started and directives are ignored with a warning, as before.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from pathlib import Path

from ..errors import DatalogError, ParseError, TaskError
from ..facts.factbase import FactBase
from ..language.statements import line_of, neck, statements
from ..language.terms import COMPARISONS, Clause, Directive, Program, ground_value
from ..messages import count, listing
from .prolog_file import read_prolog_file

Key = tuple[str, int]
# Datalog errors of rules that are Datalog but unsafe: without Prolog they stay errors.
_UNSAFE = ("unbound_variable", "safety_violations")


@dataclass
class _Item:
    """One statement of bk.pl: parsed (`item`) or raw Prolog text (`item` None)."""

    line: int | None
    item: Clause | Directive | None
    text: str
    key: Key | None = None
    reason: str = ""
    order: int = 0
    error: DatalogError | None = None


def read_background(path: Path, warnings: list[str], bias=None) -> FactBase:
    """The fact base of `bk.pl`; Prolog-only predicates become external relations."""
    from ..language.parser import parse_program

    text = read_prolog_file(path)
    facts = FactBase()
    try:
        program = parse_program(text, filename=str(path), facts=facts)
        items = [_Item(None, item, "") for item in program.items]
    except ParseError:
        facts = FactBase()
        items = _statements(text, path, facts)
    datalog: list[_Item] = []
    prolog: list[_Item] = []
    directives: list[_Item] = []
    for order, it in enumerate(items):
        it.order = order
        if isinstance(it.item, Directive) or (it.item is None and it.key is None):
            directives.append(it)
        elif it.item is None:
            prolog.append(it)
        elif it.item.is_fact and _add_ground(facts, it.item):
            continue
        else:
            it.key = it.item.head.key
            it.error = _refused(it.item, str(path))
            if it.error is None:
                datalog.append(it)
            else:
                it.reason = str(it.error)
                prolog.append(it)
    engine = None
    if prolog:
        engine = _engine(path, text, prolog)
        _move_to_prolog(datalog, prolog, facts, engine)
    if not prolog and directives:
        shown = [
            f"line {it.line or _line(text, it.item)} {(it.text or str(it.item)).strip()!r}"
            for it in directives
        ]
        warnings.append(f"{path}: ignored {count(len(shown), 'directive')}: {listing(shown)}")
    if engine is not None:
        _load_prolog(engine, path, directives, prolog, datalog, facts, warnings)
        _attach(engine, facts, prolog, bias)
    rules = [it.item for it in datalog]
    if not prolog:
        from ..datalog.undefined import declared, message, undefined

        known = set(facts.predicates()) | declared(
            it.item for it in directives if isinstance(it.item, Directive)
        )
        for key, clause in undefined(rules, known):
            warnings.append(message(key, clause, f"{path}:{_line(text, clause)}"))
    if rules:
        from ..datalog.engine import evaluate

        facts = evaluate(Program(tuple(rules)), facts, filename=str(path))
    return facts


def _line(text: str, item) -> int | str:
    return line_of(text, item)


def _add_ground(facts: FactBase, clause: Clause) -> bool:
    """Store a ground fact whose arguments are values; False if it is not ground."""
    values = [ground_value(a) for a in clause.head.args]
    if any(v is None for v in values):
        return False
    facts.add_tuples(clause.head.pred, [tuple(values)], arity=clause.head.arity)
    return True


def _refused(clause: Clause, where: str) -> DatalogError | None:
    """Why the Datalog engine cannot evaluate `clause`, or None when it can."""
    from ..datalog.safety import flatten

    try:
        flatten(clause, where)
    except DatalogError as err:
        return err
    return None


# ---------------------------------------------------------------- statements --


def _statements(text: str, path: Path, facts: FactBase) -> list[_Item]:
    """Every statement of a file the grammar cannot read whole, one at a time."""
    from ..language.parser import parse_atom, parse_program

    out = []
    for line, statement in statements(text):
        try:
            program = parse_program(statement, filename=str(path), facts=facts)
        except ParseError as err:
            at = neck(statement)
            if at == 0:
                out.append(_Item(line, None, statement))
                continue
            head = statement if at < 0 else statement[:at]
            try:
                atom = parse_atom(head.strip().rstrip("."))
            except ParseError:
                # Re-read where it stands in the file, for the line and column of the error.
                try:
                    parse_program("\n" * (line - 1) + statement, filename=str(path))
                except ParseError as placed:
                    raise placed from None
                raise err from None
            out.append(_Item(line, None, statement, atom.key, err.message))
            continue
        out.extend(_Item(line, item, "") for item in program.items)
    return out


# -------------------------------------------------------------- Prolog side --


def _engine(path: Path, text: str, prolog: list[_Item]):
    from ..datalog.prolog import Prolog, PrologError

    try:
        return Prolog()
    except PrologError as err:
        first = min(prolog, key=lambda it: it.order)
        if first.error is not None and first.error.code in _UNSAFE:
            raise DatalogError(
                f"{first.error}; as Prolog it would need SWI-Prolog: {err}", code=first.error.code
            ) from None
        shown = (first.text or str(first.item)).strip().splitlines()[0][:60]
        line = first.line or _line(text, first.item)
        reason = first.reason.splitlines()[0].removeprefix(f"{path}: ")
        raise TaskError(
            f"{path}:{line}: {first.key[0]}/{first.key[1]} is Prolog that foilkit's Datalog "
            f"engine cannot run ({reason}): {shown!r}; {err}"
        ) from None


def _body_keys(it: _Item) -> set[Key]:
    if it.item is None:
        return set()
    return {lit.atom.key for lit in it.item.body if lit.atom.pred not in COMPARISONS}


def _move_to_prolog(datalog: list[_Item], prolog: list[_Item], facts: FactBase, engine) -> None:
    """Hand Prolog every Datalog rule of a Prolog predicate, or calling one, or calling a
    predicate that only Prolog defines (`succ/2`), until nothing moves."""
    defined = {k for k in facts.predicates()} | {it.key for it in datalog}
    asked: dict[Key, bool] = {}
    while True:
        keys = {it.key for it in prolog}
        unknown = sorted({k for it in datalog for k in _body_keys(it)} - defined - set(asked))
        asked.update(zip(unknown, engine.defined(unknown), strict=True))
        keys |= {k for k, yes in asked.items() if yes}
        moving = [it for it in datalog if it.key in keys or _body_keys(it) & keys]
        if not moving:
            return
        for it in moving:
            datalog.remove(it)
            it.reason = it.reason or "it calls a predicate that Prolog runs"
            prolog.append(it)


def _called_names(prolog: list[_Item]) -> set[str]:
    """Names a Prolog clause may call: its body's predicates, or any name in raw text."""
    names: set[str] = set()
    for it in prolog:
        if it.item is None:
            names |= set(re.findall(r"[a-z][a-zA-Z0-9_]*", it.text))
        else:
            names |= {k[0] for k in _body_keys(it)}
    return names


def _load_prolog(engine, path, directives, prolog, datalog, facts, warnings) -> None:
    """Consult the directives, the Prolog clauses and the Datalog predicates they call."""
    own = {it.key for it in prolog}
    parts = [it.text or str(it.item) for it in directives]
    for key in sorted(own):
        # Ground facts of a Prolog predicate go with its clauses, and only there.
        parts += [f"{atom}." for atom in facts.atoms(*key)]
        facts.put_unique_rows(key, facts.relation(*key)[:0])
    parts += [it.text or str(it.item) for it in sorted(prolog, key=lambda it: it.order)]
    needed: set[Key] = set()
    names = _called_names(prolog)
    while True:
        more = {
            k
            for k in [*facts.predicates(), *(it.key for it in datalog)]
            if k[0] in names and k not in own and k not in needed
        }
        if not more:
            break
        needed |= more
        names |= _called_names([it for it in datalog if it.key in more])
    for key in sorted(needed):
        parts += [f"{atom}." for atom in facts.atoms(*key)]
        parts += [str(it.item) for it in datalog if it.key == key]
    messages = engine.load_text("\n".join(parts) + "\n", name=str(path))
    messages = [m for m in messages if not m.startswith("Singleton")]
    if messages:

        warnings.append(f"{path}: SWI-Prolog, loading the Prolog part: {listing(messages)}")


def _attach(engine, facts: FactBase, prolog: list[_Item], bias) -> None:
    """Make every Prolog predicate (and bias body predicate only Prolog defines) external."""
    from ..datalog.external import ExternalRelation

    keys = {it.key for it in prolog}
    if bias is not None:
        missing = sorted(k for k in bias.body if k not in keys and k not in facts.predicates())
        keys |= {k for k, yes in zip(missing, engine.defined(missing), strict=True) if yes}
    directions = {}
    if bias is not None:
        directions = {name: values for name, (values, _) in bias.directions.items()}
    for name, arity in sorted(keys):
        pattern = directions.get(name)
        inputs = None
        if pattern is not None and len(pattern) == arity:
            inputs = tuple(i for i, d in enumerate(pattern) if d == "in")
        facts.externals[(name, arity)] = ExternalRelation(
            engine, name, arity, facts.symbols, inputs
        )
        facts.declare(name, arity)

