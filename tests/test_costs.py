"""The join order chosen by estimated sizes (foilkit/datalog/costs.py)."""

from foilkit.datalog.costs import Stats, order
from foilkit.datalog.safety import flatten
from foilkit.errors import DatalogError
from foilkit.language.parser import parse_program


def rule(text):
    return flatten(parse_program(text).clauses[0], "")


def test_a_small_delta_goes_first_and_a_large_one_after_a_selective_join():
    r = rule("p(V,O) :- l(V,W), pt(W,P), h(P,O).")
    whole = [Stats(5_000, (5_000, 4_000)), Stats(900_000, (20_000, 5_000))]
    assert order(r, [*whole, Stats(50, (40, 50), delta=True)])[0] == 2
    assert order(r, [*whole, Stats(200_000, (5_000, 500), delta=True)]) == [0, 1, 2]


def test_no_cross_product_when_a_connected_order_exists():
    r = rule("p(X,Z) :- a(X,Y), b(Z), c(Y,Z).")
    stats = [Stats(1_000, (1_000, 1_000)), Stats(1_000, (1_000,)), Stats(1_000, (1_000, 1_000))]
    chosen = order(r, stats)
    assert chosen[:2] != [0, 1] and chosen[:2] != [1, 0]


def test_a_constant_makes_an_atom_selective():
    r = rule("q(X,Y,Z) :- r(X,Y), s(Y,Z), t(Z,7).")
    stats = [Stats(400_000, (100_000, 100_000))] * 2 + [Stats(200_000, (100_000, 100))]
    assert order(r, stats)[0] == 2


def test_long_bodies_are_ordered_greedily_and_completely():
    body = ", ".join(f"e{i}(X{i},X{i + 1})" for i in range(8))
    r = rule(f"p(X0,X8) :- {body}.")
    stats = [Stats(100 * (i + 1), (50, 50)) for i in range(8)]
    chosen = order(r, stats)
    assert sorted(chosen) == list(range(8)) and chosen[0] == 0


def test_the_pruned_search_picks_what_costing_every_order_picks():
    import random
    from itertools import permutations

    from foilkit.datalog.costs import _Estimate

    def every_order(r, stats):
        best, best_cost = None, None
        for candidate in permutations(range(len(r.positive))):
            estimate = _Estimate(r, stats)
            for i in candidate:
                estimate.step(i)
            if best_cost is None or estimate.cost < best_cost:
                best, best_cost = list(candidate), estimate.cost
        return best

    rng = random.Random(7)
    checked = 0
    while checked < 150:
        atoms = [f"r{j}({','.join(rng.choice('ABCD') for _ in range(rng.randint(1, 3)))})"
                 for j in range(rng.randint(1, 6))]
        test = ", A \\= B" if rng.random() < 0.3 else ""
        try:
            r = rule(f"h(A) :- {', '.join(atoms)}{test}.")
        except DatalogError:  # an unsafe random rule
            continue
        stats = [Stats(rng.randint(1, 10**6), [rng.randint(1, 10**4) for _ in a.args],
                       delta=rng.random() < 0.3) for a in r.positive]
        assert order(r, stats) == every_order(r, stats)
        checked += 1
