"""A theory as SQL: one query (or view) over the background's tables.

Each clause becomes a SELECT: its positive literals are joined in FROM,
shared variables and constants are WHERE equalities, comparisons and
thresholds WHERE conditions, negated literals `NOT EXISTS` subqueries. The
clauses are a UNION. A recursive theory, and every Datalog background rule
the theory needs, is a common table expression (`WITH RECURSIVE` where one
calls itself).

    >>> from foilkit.learning.theory import Theory
    >>> theory = Theory.from_text("grandparent(A,B) :- parent(A,C), parent(C,B).")
    >>> print(theory.to_sql())
    SELECT DISTINCT t0.arg0 AS arg0, t1.arg1 AS arg1
    FROM parent AS t0, parent AS t1
    WHERE t1.arg0 = t0.arg1

Tables are named after their predicates and their columns come from the
background (the tables' own names, when it was read from tables) or are
`arg0, arg1, ...`. A head variable that no positive literal binds (from
`\\+ windy(A)` alone, say) ranges over the constants of its type in the
background's tables, so the view holds the tuples of those constants the
theory proves. What SQL cannot say is refused with a FoilkitError: a clause
that calls the target twice (recursive CTEs see only the last round's rows),
mutually recursive background rules, a theory over interpretations.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from typing import TYPE_CHECKING

import numpy as np

from ..facts.frames import default_columns
from ..formats.tables import quote_identifier
from ..language.terms import Clause, Program
from .sql_select import ClauseSelect, SQLError

if TYPE_CHECKING:
    from ..facts.factbase import FactBase
    from .theory import Theory

Key = tuple[str, int]
DIALECTS = ("duckdb", "sqlite")


class _Schema:
    """Where each relation lives: a table (stored) or a CTE (derived), and its columns."""

    def __init__(self, background: FactBase | None, derived: Iterable[Key]) -> None:
        self.background = background
        self.columns: dict[Key, list[str]] = {}
        self.names: dict[Key, str] = {}
        self.derived = set(derived)
        stored = set(background.predicates()) if background is not None else set()
        self.stored = stored - self.derived
        self._types: dict[Key, tuple[str, ...]] | None = None

    def name(self, key: Key) -> str:
        if key not in self.names:
            base = key[0]
            if key in self.derived and (key in self.stored_names() or base.startswith("foilkit_")):
                base = f"{base}_derived"
            self.names[key] = quote_identifier(base)
        return self.names[key]

    def stored_names(self) -> set[Key]:
        return set(self.background.predicates()) if self.background is not None else set()

    def cols(self, key: Key) -> list[str]:
        if key not in self.columns:
            named = self.background.columns.get(key) if self.background is not None else None
            self.columns[key] = [quote_identifier(c) for c in named or default_columns(key[1])]
        return self.columns[key]

    def types(self) -> dict[Key, tuple[str, ...]]:
        """A type name per stored argument position, as the learner infers them."""
        if self._types is None:
            from .problem import infer_types

            fb = self.background
            columns = {}
            for key in sorted(self.stored):
                rows = fb.relation(*key)
                columns[key] = [rows[:, i] for i in range(key[1])]
            declared = {k: t for k, t in fb.argument_types.items() if k in columns}
            self._types = infer_types(columns, declared)
        return self._types


class Writer:
    """SQL text for one theory: the CTEs it needs, then the query."""

    def __init__(self, dialect: str, schema: _Schema, rules: Sequence[Clause]) -> None:
        self.dialect = dialect
        self.schema = schema
        self.rules: dict[Key, list[Clause]] = {}
        for rule in rules:
            self.rules.setdefault(rule.head.key, []).append(rule)
        self.ctes: list[tuple[str, str]] = []
        self.done: set[Key] = set()
        self.recursive = False
        self.active: list[Key] = []
        self.domains: dict[str, str] = {}

    # -- relations -------------------------------------------------------------

    def relation(self, key: Key) -> str:
        """The SQL name of `key`, writing the CTE of a derived relation first."""
        if key in self.schema.derived and key not in self.done:
            if key in self.active:
                if key != self.active[-1]:
                    cycle = " -> ".join(
                        f"{n}/{a}" for n, a in (*self.active[self.active.index(key) :], key)
                    )
                    raise SQLError(f"mutually recursive rules ({cycle}) have no SQL form")
            else:
                self.define(key, self.rules.get(key, []))
        elif key not in self.schema.derived and key not in self.schema.stored:
            if self.schema.background is not None:
                raise SQLError(
                    f"{key[0]}/{key[1]} is neither a table of the background nor defined by "
                    "a rule: pass the rules that define it"
                )
        return self.schema.name(key)

    def define(self, key: Key, clauses: Sequence[Clause]) -> None:
        """Write the CTE of `key` from its clauses (and its stored rows, if any)."""
        self.active.append(key)
        for clause in clauses:
            for lit in clause.body:
                if not lit.atom.is_comparison and lit.atom.key != key:
                    self.relation(lit.atom.key)
        base, recursive = [], []
        for clause in clauses:
            calls = sum(
                1 for lit in clause.body if lit.atom.key == key and not lit.atom.is_comparison
            )
            if calls > 1:
                raise SQLError(
                    f"{clause}: calls {key[0]}/{key[1]} {calls} times; a recursive query "
                    "sees only the last round's rows, so only one call per clause has a SQL form"
                )
            if any(lit.negated and lit.atom.key == key for lit in clause.body):
                raise SQLError(f"{clause}: negates its own head")
            (recursive if calls else base).append(self.select(clause, key))
        if key in self.schema.stored_names():
            cols = ", ".join(self.schema.cols(key))
            base.insert(0, f"SELECT {cols} FROM {quote_identifier(key[0])}")
        if not base:
            cols = ", ".join(f"NULL AS {c}" for c in self.schema.cols(key))
            base.append(f"SELECT {cols} WHERE 1 = 0")
        if recursive:
            self.recursive = True
            if self.dialect == "duckdb":
                # DuckDB takes one anchor and one recursive part around the top UNION.
                body = (
                    f"SELECT * FROM (\n{_union(base)}\n)\nUNION\n"
                    f"SELECT * FROM (\n{_union(recursive)}\n)"
                )
            else:
                body = _union(base + recursive)
        else:
            body = _union(base)
        header = f"{self.schema.name(key)}({', '.join(self.schema.cols(key))})"
        self.ctes.append((header, body))
        self.done.add(key)
        self.active.pop()

    def domain(self, type_name: str) -> str:
        """A CTE of the constants of one type in the stored tables."""
        if type_name not in self.domains:
            types = self.schema.types()
            parts = [
                f"SELECT {self.schema.cols(key)[i]} AS v FROM {quote_identifier(key[0])}"
                for key, names in sorted(types.items())
                for i, name in enumerate(names)
                if name == type_name
            ]
            name = quote_identifier(f"foilkit_domain_{len(self.domains)}")
            self.ctes.insert(0, (f"{name}(v)", _union(parts)))
            self.domains[type_name] = name
        return self.domains[type_name]

    # -- clauses ---------------------------------------------------------------

    def select(self, clause: Clause, key: Key) -> str:
        """One clause as a SELECT of its head's columns."""
        return ClauseSelect(self, clause, key).sql()


def _union(selects: Sequence[str]) -> str:
    return "\nUNION\n".join(selects)


def theory_sql(
    theory: Theory,
    dialect: str = "duckdb",
    background: FactBase | None = None,
    rules: Program | str | Iterable[Clause] | None = None,
    view: str | None = None,
) -> str:
    """The SQL of `theory.to_sql` (see there)."""
    if dialect not in DIALECTS:
        raise SQLError(f"unknown SQL dialect {dialect!r}: use 'duckdb' or 'sqlite'")
    if theory.interpretations:
        raise SQLError(
            "a theory over interpretations has a hidden example argument in every relation; "
            "it has no SQL form over the visible tables"
        )
    if isinstance(rules, str):
        from ..language.parser import parse_program

        rules = parse_program(rules)
    if isinstance(rules, Program):
        rules = rules.clauses
    rules = [r for r in rules or () if not r.is_fact]
    key = (theory.target, theory.arity)
    derived = {r.head.key for r in rules} | {key}
    schema = _Schema(background, derived)
    writer = Writer(dialect, schema, [*rules, *theory.clauses])
    if not theory.clauses:
        cols = ", ".join(f"NULL AS {c}" for c in schema.cols(key))
        query = f"SELECT {cols} WHERE 1 = 0"
    elif not theory.recursive:
        query = _union([writer.select(c, key) for c in _theory_clauses(writer, theory)])
    else:
        writer.relation(key)
        query = f"SELECT * FROM {schema.name(key)}"
    if writer.ctes:
        head = "WITH RECURSIVE" if writer.recursive else "WITH"
        ctes = ",\n".join(f"{h} AS (\n{_indent(b)}\n)" for h, b in writer.ctes)
        query = f"{head} {ctes}\n{query}"
    if view is not None:
        query = f"CREATE VIEW {quote_identifier(view)} AS\n{query}"
    return query


def _theory_clauses(writer: Writer, theory: Theory) -> tuple[Clause, ...]:
    # The CTEs of the background rules come before the query that reads them.
    for clause in theory.clauses:
        for lit in clause.body:
            if not lit.atom.is_comparison:
                writer.relation(lit.atom.key)
    return theory.clauses


def _indent(text: str) -> str:
    return "\n".join(f"  {line}" for line in text.splitlines())


def rows_of(result: Iterable[Sequence], arity: int) -> list[tuple]:
    """Rows a database returned as foilkit example tuples (numpy scalars unwrapped)."""
    out = []
    for row in result:
        values = tuple(v.item() if isinstance(v, np.generic) else v for v in row)
        if len(values) != arity:
            raise SQLError(f"a row of {len(values)} values for {arity} columns")
        out.append(values)
    return out
