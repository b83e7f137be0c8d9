"""Body predicates that nothing defines, for the warning SWI-Prolog gives as "Unknown procedure".

Under the closed world such a predicate is simply empty, which is right for a relation
that happens to have no facts and wrong for a misspelt name; the commands warn (`foilkit
datalog`, `learn` for the rules of bk.pl, `test` for a theory's body) and go on.

    >>> from foilkit import parse_program
    >>> prog = parse_program("p(X) :- q(X), \\\\+ r(X).\\nq(a).")
    >>> [(key, str(clause)) for key, clause in undefined(prog.clauses, {("q", 1)})]
    [(('r', 1), 'p(X) :- q(X), \\\\+ r(X).')]
"""

from __future__ import annotations

import re
from collections.abc import Iterable

from ..language.terms import Clause, Directive

Key = tuple[str, int]

_DYNAMIC = re.compile(r"(?:dynamic|discontiguous|multifile|table)\s+(.*)\Z", re.S)
_INDICATOR = re.compile(r"\s*([^\W\d_A-Z]\w*|'(?:[^'\\]|\\.)*')\s*/\s*([0-9]+)\s*(?:,|\Z)")


def undefined(clauses: Iterable[Clause], defined: set[Key]) -> list[tuple[Key, Clause]]:
    """Each predicate a clause body calls that no clause head or `defined` key defines,
    with the first clause that calls it, in order of first call (comparisons aside)."""
    clauses = list(clauses)
    known = set(defined) | {c.head.key for c in clauses}
    found: dict[Key, Clause] = {}
    for clause in clauses:
        for literal in clause.body:
            key = literal.atom.key
            if not literal.atom.is_comparison and key not in known and key not in found:
                found[key] = clause
    return list(found.items())


def declared(directives: Iterable[Directive]) -> set[Key]:
    """Predicates declared by `:- dynamic p/1, q/2.` and its kin (defined, though empty)."""
    from ..language.fastfacts import unquote

    keys: set[Key] = set()
    for directive in directives:
        m = _DYNAMIC.match(directive.text or "")
        if m is None:
            continue
        for name, arity in _INDICATOR.findall(m.group(1)):
            keys.add((unquote(name) if name.startswith("'") else name, int(arity)))
    return keys


def message(key: Key, clause: Clause, where: str) -> str:
    """`where: unknown procedure p/2 (...)`, the one-line warning."""
    return (
        f"{where}: unknown procedure {key[0]}/{key[1]}: no facts or rules define it, so it is "
        f"empty (called in {clause})"
    )
