"""Check a Datalog rule and bring it to the flat form the planner works on.

Flat form: every atom argument is a variable or a constant. An arithmetic
argument `p(X+1)` becomes a fresh variable `V` with the test `V = X+1`;
each anonymous `_` becomes a fresh variable of its own.

Safety (range restriction): a variable is *bound* when it occurs in a positive
body atom, or is assigned by `V = expression` from bound variables. Then

- every head variable must be bound (`unbound_variable`), and `_` may not
  appear in a head (`safety_violations`);
- both sides of every comparison must be bound (`unbound_variable`);
- a variable that occurs only inside one negated atom is read as "there
  exists": `\\+ parent(X, _)` and `\\+ parent(X, Y)` (Y nowhere else) both mean
  X has no child. A variable unbound but shared by several negated atoms or a
  comparison is refused (`unbound_variable`).

Lists and compound terms that are not arithmetic cannot be evaluated
(`unsupported_term`).
"""

from __future__ import annotations

from ..errors import DatalogError
from ..language.terms import Atom, Clause, Compound, Const, ListTerm, Term, Var, term_vars
from .arith import is_arithmetic

Key = tuple[str, int]


class FlatAtom:
    """A predicate key and arguments that are variables or constants."""

    __slots__ = ("key", "args")

    def __init__(self, key: Key, args: tuple[Var | Const, ...]) -> None:
        self.key = key
        self.args = args


class Test:
    """A comparison `left op right`, possibly negated; sides may be arithmetic."""

    __slots__ = ("op", "left", "right", "negated")

    def __init__(self, op: str, left: Term, right: Term, negated: bool = False) -> None:
        self.op = op
        self.left = left
        self.right = right
        self.negated = negated

    @property
    def vars(self) -> set[Var]:
        return set(term_vars(self.left)) | set(term_vars(self.right))


class FlatRule:
    """A checked rule in flat form; `where` locates it for error messages."""

    def __init__(self, clause: Clause, where: str, head: FlatAtom) -> None:
        self.clause = clause
        self.where = where
        self.head = head
        self.positive: list[FlatAtom] = []
        self.negative: list[FlatAtom] = []
        self.tests: list[Test] = []
        #: Per negated atom, its variables that are existentially quantified inside it.
        self.local: list[frozenset[Var]] = []


def rule_error(message: str, code: str, clause: Clause, where: str) -> DatalogError:
    """A DatalogError naming the rule: `where: message` and the rule's text."""
    prefix = f"{where}: " if where else ""
    err = DatalogError(f"{prefix}{message}\n    in: {clause}", code=code, rule=clause)
    err.detail = message  # without location, for callers that know the rule's line
    return err


class _Flattener:
    def __init__(self, clause: Clause, where: str) -> None:
        self.clause = clause
        self.where = where
        self.taken = {v.name for v in clause.vars}
        self.counter = 0
        self.tests: list[Test] = []

    def error(self, message: str, code: str) -> DatalogError:
        return rule_error(message, code, self.clause, self.where)

    def fresh(self) -> Var:
        while True:
            self.counter += 1
            name = f"_V{self.counter}"
            if name not in self.taken:
                self.taken.add(name)
                return Var(name)

    def check_term(self, term: Term, where: str) -> Term:
        """`term` if it is a constant, variable or arithmetic over them."""
        if isinstance(term, Var | Const):
            return term
        if isinstance(term, ListTerm):
            raise self.error(
                f"lists such as {term} cannot be evaluated {where}", "unsupported_term"
            )
        if isinstance(term, Compound) and is_arithmetic(term.functor, len(term.args)):
            for arg in term.args:
                self.check_term(arg, where)
            return term
        raise self.error(
            f"the compound term {term} cannot be evaluated {where} "
            "(only arithmetic + - * / // mod rem min max abs ** are)",
            "unsupported_term",
        )

    def atom_args(self, atom: Atom, in_head: bool) -> tuple[Var | Const, ...]:
        out: list[Var | Const] = []
        for arg in atom.args:
            if isinstance(arg, Var) and arg.name == "_":
                if in_head:
                    raise self.error(
                        f"the anonymous variable _ appears in the head {atom}; "
                        "a derived fact needs a value for every argument",
                        "safety_violations",
                    )
                out.append(self.fresh())
                continue
            term = self.check_term(arg, f"in {atom}")
            if isinstance(term, Compound):
                var = self.fresh()
                self.tests.append(Test("=", var, term))
                out.append(var)
            else:
                out.append(term)
        return tuple(out)

    def side(self, term: Term, literal: object) -> Term:
        if isinstance(term, Var) and term.name == "_":
            raise self.error(
                f"the anonymous variable _ is never bound in {literal}", "unbound_variable"
            )
        return self.check_term(term, f"in {literal}")


def flatten(clause: Clause, where: str = "") -> FlatRule:
    """The flat, checked form of a rule; raises DatalogError naming the rule."""
    flat = _Flattener(clause, where)
    if clause.head.is_comparison:
        raise flat.error(f"a comparison cannot be a rule head: {clause.head}", "unsupported_term")
    head = FlatAtom(clause.head.key, flat.atom_args(clause.head, in_head=True))
    rule = FlatRule(clause, where, head)
    for lit in clause.body:
        atom = lit.atom
        if atom.is_comparison:
            left, right = (flat.side(t, lit) for t in atom.args)
            flat.tests.append(Test(atom.pred, left, right, lit.negated))
            continue
        target = rule.negative if lit.negated else rule.positive
        target.append(FlatAtom(atom.key, flat.atom_args(atom, in_head=False)))
    rule.tests = flat.tests
    _check_safety(rule, flat)
    return rule


def _check_safety(rule: FlatRule, flat: _Flattener) -> None:
    bound = {v for atom in rule.positive for v in atom.args if isinstance(v, Var)}
    changed = True
    while changed:
        changed = False
        for test in rule.tests:
            if test.op != "=" or test.negated:
                continue
            for var, other in ((test.left, test.right), (test.right, test.left)):
                if isinstance(var, Var) and var not in bound and set(term_vars(other)) <= bound:
                    bound.add(var)
                    changed = True

    def names(vs) -> str:
        return ", ".join(sorted(v.name for v in vs))

    missing = [v for v in rule.head.args if isinstance(v, Var) and v not in bound]
    if missing:
        raise flat.error(
            f"head variable {names(set(missing))} of {rule.clause.head} does not occur in a "
            "positive body literal (the rule is not range-restricted)",
            "unbound_variable",
        )
    for test in rule.tests:
        unbound = test.vars - bound
        if unbound:
            raise flat.error(
                f"comparison on unbound variable {names(unbound)}: {_show(test)} needs both "
                "sides bound by positive body literals",
                "unbound_variable",
            )
    occurrences: dict[Var, int] = {}
    for atom in rule.negative:
        for v in set(a for a in atom.args if isinstance(a, Var)):
            occurrences[v] = occurrences.get(v, 0) + 1
    for atom in rule.negative:
        free = {a for a in atom.args if isinstance(a, Var) and a not in bound}
        shared = {v for v in free if occurrences[v] > 1}
        if shared:
            raise flat.error(
                f"variable {names(shared)} occurs only under negation, in more than one "
                "negated literal; bind it in a positive literal",
                "unbound_variable",
            )
        rule.local.append(frozenset(free))


def _show(test: Test) -> str:
    text = f"{test.left} {test.op} {test.right}"
    return f"\\+ ({text})" if test.negated else text
