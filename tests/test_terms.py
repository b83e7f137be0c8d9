"""Round trip: `parse(str(x)) == x` for every kind of object in foilkit.language.terms."""

from __future__ import annotations

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from foilkit import FactBase
from foilkit.language.parser import parse_atom, parse_clause, parse_program, parse_term
from foilkit.language.terms import (
    COMPARISONS,
    Atom,
    Clause,
    Compound,
    Const,
    Directive,
    ListTerm,
    Literal,
    Program,
    Var,
)

settings.register_profile(
    "foilkit", deadline=None, suppress_health_check=[HealthCheck.too_slow], max_examples=60
)
settings.load_profile("foilkit")

var_names = st.from_regex(r"[A-Z_][a-zA-Z0-9_]{0,6}", fullmatch=True)
bare_names = st.from_regex(r"[a-z][a-zA-Z0-9_]{0,6}", fullmatch=True)
# Any text at all: spaces, quotes, backslashes, newlines, control and non-ASCII characters.
odd_names = st.text(max_size=8)
names = st.one_of(bare_names, odd_names, st.sampled_from(["not", "[]", "\\+", "=", "'", "%"]))
pred_names = names.filter(lambda n: n != "" and n not in COMPARISONS)

floats = st.floats(allow_nan=False, allow_infinity=False)
constants = st.builds(
    Const,
    st.one_of(
        names,
        st.integers(),
        st.integers(min_value=-(2**70), max_value=2**70),
        floats,
        st.sampled_from([-1.5e-20, 2.0e5, 1e16, 5e-324, -0.0, 1e300]),
    ),
)
variables = st.builds(Var, var_names)


def _compound_terms(children):
    args = st.lists(children, max_size=3).map(tuple)
    nonempty = st.lists(children, min_size=1, max_size=3).map(tuple)
    return st.one_of(
        st.builds(Compound, names, args),  # functor "" is a tuple
        st.builds(Compound, st.sampled_from(["+", "-", "*", "/"]), st.tuples(children, children)),
        st.builds(ListTerm, args),
        st.builds(ListTerm, nonempty, st.one_of(variables, st.builds(ListTerm, args))),
    )


terms = st.recursive(st.one_of(variables, constants), _compound_terms, max_leaves=8)
plain_atoms = st.builds(Atom, pred_names, st.lists(terms, max_size=3).map(tuple))
comparisons = st.builds(
    lambda op, left, right: Atom(op, (left, right)),
    st.sampled_from(sorted(COMPARISONS)),
    terms,
    terms,
)
atoms = st.one_of(plain_atoms, comparisons)
literals = st.builds(Literal, atoms, st.booleans())
clauses = st.builds(Clause, plain_atoms, st.lists(literals, max_size=4).map(tuple))
directives = st.builds(Directive, st.lists(literals, min_size=1, max_size=3).map(tuple))
programs = st.builds(Program, st.lists(st.one_of(clauses, directives), max_size=6).map(tuple))

ground_args = st.lists(constants, max_size=3).map(tuple)
ground_facts = st.builds(lambda p, args: Clause(Atom(p, args)), pred_names, ground_args)


def same(parsed, original) -> None:
    # repr as well as ==: Const(1) == Const(1.0) in Python, but they are different terms.
    assert parsed == original
    assert repr(parsed) == repr(original)
    assert str(parsed) == str(original)


@given(terms)
def test_term_round_trip(term):
    same(parse_term(str(term)), term)


@given(atoms)
def test_atom_round_trip(atom):
    same(parse_atom(str(atom)), atom)


@given(literals)
def test_literal_round_trip(literal):
    same(parse_clause(f"p :- {literal}.").body[0], literal)


@given(clauses)
def test_clause_round_trip(clause):
    same(parse_clause(str(clause)), clause)


@given(directives)
def test_directive_round_trip(directive):
    same(parse_program(str(directive)).items[0], directive)


@given(programs)
def test_program_round_trip(program):
    same(parse_program(str(program)), program)


@given(st.lists(ground_facts, min_size=1, max_size=8))
def test_fact_lines_fast_path_equals_grammar(facts):
    from foilkit.language import parser

    text = "".join(f"{fact}\n" for fact in facts)
    reader = parser._Reader(text, None, "prolog")
    by_grammar = tuple(obj for _, obj in reader.items(lambda block, uniform: False))
    same(parse_program(text).items, by_grammar)


@settings(max_examples=30)
@given(st.lists(ground_facts, min_size=1, max_size=8), st.lists(clauses, max_size=3))
def test_facts_into_fact_base(facts, others):
    text = "".join(f"{item}\n" for item in [*facts, *others])
    fb = FactBase()
    rest = parse_program(text, facts=fb)
    for fact in facts:
        assert fb.contains(fact.head)
    stored = [c for c in others if c.is_fact and all(isinstance(a, Const) for a in c.head.args)]
    assert list(rest.items) == [c for c in others if c not in stored]
    for fact in stored:
        assert fb.contains(fact.head)


def test_verbatim_directive_round_trip():
    directive = Directive((), text="dynamic foo/1, bar/2")
    same(parse_program(str(directive)).items[0], directive)


def test_not_prints_quoted():
    clause = Clause(Atom("p"), (Literal(Atom("not", (Const("a"),))), Literal(Atom("not"))))
    assert str(clause) == "p :- 'not'(a), 'not'."
    same(parse_clause(str(clause)), clause)


def test_integer_and_float_constants_differ():
    assert Const(1) != Const(1.0)
    assert len({Const(1), Const(1.0)}) == 2
    assert Const(2.5) == Const(2.5)
