"""One clause as a SQL SELECT: its positive literals joined in FROM, shared variables
and constants as WHERE equalities, comparisons as WHERE conditions, negated literals
as `NOT EXISTS` subqueries (`foilkit.learning.sql` writes the whole theory)."""

from __future__ import annotations

from typing import TYPE_CHECKING

from ..errors import FoilkitError
from ..language.terms import Clause, Const, Literal, Var

if TYPE_CHECKING:
    from .sql import Writer

Key = tuple[str, int]
OPS = {"=": "=", "\\=": "<>", "<": "<", "=<": "<=", ">": ">", ">=": ">="}


class SQLError(FoilkitError):
    """A theory (or background rule) that cannot be written as SQL."""


def literal(value: str | int | float) -> str:
    """A constant as a SQL literal."""
    if isinstance(value, str):
        return "'" + value.replace("'", "''") + "'"
    return repr(value)


class ClauseSelect:
    """The translation of one clause: FROM items, variable sources, WHERE conditions."""

    def __init__(self, writer: Writer, clause: Clause, key: Key) -> None:
        self.writer = writer
        self.clause = clause
        self.key = key
        self.froms: list[str] = []
        self.where: list[str] = []
        self.source: dict[Var, str] = {}
        self.parent: dict[Var, Var] = {}
        self.constant: dict[Var, list[str]] = {}

    def find(self, v: Var) -> Var:
        while self.parent.get(v, v) != v:
            v = self.parent[v]
        return v

    def fail(self, why: str) -> SQLError:
        return SQLError(f"clause {self.clause}: {why}")

    def sql(self) -> str:
        clause, schema = self.clause, self.writer.schema
        positives = [lit for lit in clause.body if not lit.negated and not lit.atom.is_comparison]
        # Variables made equal by `X = Y` share one source; `X = c` fixes one to a constant.
        equalities = [lit.atom.args for lit in clause.body
                      if not lit.negated and lit.atom.pred == "="]
        for left, right in equalities:
            if isinstance(left, Var) and isinstance(right, Var):
                a, b = self.find(left), self.find(right)
                if a != b:
                    self.parent[b] = a
        # After every union, so a constant lands on its variable's final source.
        for left, right in equalities:
            if isinstance(right, Var) and isinstance(left, Const):
                left, right = right, left
            if isinstance(left, Var) and isinstance(right, Const):
                self.constant.setdefault(self.find(left), []).append(literal(right.value))
        for n, lit in enumerate(positives):
            alias = f"t{n}"
            self.froms.append(f"{self.writer.relation(lit.atom.key)} AS {alias}")
            cols = schema.cols(lit.atom.key)
            for arg, col in zip(lit.atom.args, cols, strict=True):
                self._bind(arg, f"{alias}.{col}")
        head_vars = [a for a in clause.head.args if isinstance(a, Var)]
        for v in (*head_vars, *self._comparison_vars()):
            root = self.find(v)
            if root in self.source or v.name == "_":
                continue
            if root in self.constant:
                self.source[root] = self.constant[root][0]
            elif v in head_vars:
                self.source[root] = self._domain_source(v, len(self.froms))
            else:
                raise self.fail(f"{v} is bound by no literal")
        for root, values in self.constant.items():
            expr = self.source.get(root)
            for value in values:
                if expr is not None and expr != value:
                    self.where.append(f"{expr} = {value}")
        for lit in clause.body:
            if lit.atom.is_comparison:
                self._comparison(lit)
            elif lit.negated:
                self._negation(lit)
        columns = schema.cols(self.key)
        picks = []
        for arg, col in zip(clause.head.args, columns, strict=True):
            if isinstance(arg, Var):
                expr = self.source.get(self.find(arg))
                if expr is None:
                    raise self.fail(f"head variable {arg} is bound by no literal")
            elif isinstance(arg, Const):
                expr = literal(arg.value)
            else:
                raise self.fail(f"head argument {arg} is not a variable or constant")
            picks.append(f"{expr} AS {col}")
        text = f"SELECT DISTINCT {', '.join(picks)}" if picks else "SELECT DISTINCT 1 AS one"
        if self.froms:
            text += "\nFROM " + ", ".join(self.froms)
        if self.where:
            text += "\nWHERE " + "\n  AND ".join(self.where)
        return text

    def _bind(self, arg, expr: str) -> None:
        if isinstance(arg, Const):
            self.where.append(f"{expr} = {literal(arg.value)}")
        elif isinstance(arg, Var):
            if arg.name == "_":
                return
            root = self.find(arg)
            if root in self.source:
                self.where.append(f"{expr} = {self.source[root]}")
            else:
                self.source[root] = expr
        else:
            raise self.fail(f"{arg} is not a variable or constant")

    def _comparison_vars(self) -> list[Var]:
        return [
            a
            for lit in self.clause.body
            if lit.atom.is_comparison
            for a in lit.atom.args
            if isinstance(a, Var)
        ]

    def _domain_source(self, v: Var, n: int) -> str:
        """A FROM item over the constants of `v`'s type, for a variable nothing binds."""
        writer = self.writer
        if writer.schema.background is None:
            raise self.fail(
                f"{v} is bound by no positive literal; to_sql needs background= to know "
                "the constants it ranges over"
            )
        types = writer.schema.types()
        found = None
        for lit in self.clause.body:
            if lit.atom.is_comparison or lit.atom.key not in types:
                continue
            for arg, tname in zip(lit.atom.args, types[lit.atom.key], strict=True):
                if isinstance(arg, Var) and self.find(arg) == self.find(v):
                    found = tname
        if found is None:
            raise self.fail(f"{v} occurs in no stored relation, so its constants are unknown")
        alias = f"d{n}"
        self.froms.append(f"{writer.domain(found)} AS {alias}")
        return f"{alias}.v"

    def _term(self, arg) -> str:
        if isinstance(arg, Const):
            return literal(arg.value)
        if isinstance(arg, Var) and self.find(arg) in self.source:
            return self.source[self.find(arg)]
        raise self.fail(f"{arg} is unbound in a comparison")

    def _comparison(self, lit: Literal) -> None:
        atom = lit.atom
        left, right = atom.args
        if atom.pred == "=" and not lit.negated:
            if isinstance(left, Var) and isinstance(right, Var):
                a, b = self._term(left), self._term(right)
                if a != b:
                    self.where.append(f"{a} = {b}")
            return
        text = f"{self._term(left)} {OPS[atom.pred]} {self._term(right)}"
        self.where.append(f"NOT ({text})" if lit.negated else text)

    def _negation(self, lit: Literal) -> None:
        atom = lit.atom
        schema = self.writer.schema
        name = self.writer.relation(atom.key)
        alias = f"n{len(self.where)}"
        inner: list[str] = []
        local: dict[Var, str] = {}
        for arg, col in zip(atom.args, schema.cols(atom.key), strict=True):
            expr = f"{alias}.{col}"
            if isinstance(arg, Const):
                inner.append(f"{expr} = {literal(arg.value)}")
            elif isinstance(arg, Var) and arg.name != "_":
                root = self.find(arg)
                if root in self.source:
                    inner.append(f"{expr} = {self.source[root]}")
                elif arg in local:
                    inner.append(f"{expr} = {local[arg]}")
                else:
                    local[arg] = expr
        where = f" WHERE {' AND '.join(inner)}" if inner else ""
        self.where.append(f"NOT EXISTS (SELECT 1 FROM {name} AS {alias}{where})")
