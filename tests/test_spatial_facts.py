"""The nearest-object restriction, fact sets, and the vectorised block path."""

import math

import networkx as nx
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from foilkit import Atom, Const, FactBase, SymbolTable, Task, Theory
from spatial import (
    PREDICATES,
    FactSet,
    Layout,
    Predicate,
    Scene,
    SceneError,
    SceneObject,
    block_factbase,
    block_facts,
    facts,
    neighbours,
)

BOX = [(-0.5, -0.5), (0.5, -0.5), (0.5, 0.5), (-0.5, 0.5)]


def room(ball_x=5.0, ball_y=0.5, far=True, vx=1.0):
    """A ball above a long floor, a wall on the left, a box on the right."""
    objs = [
        SceneObject("b", "ball", 0.5, ball_x, ball_y, props={"vx": vx, "vy": 0.0}),
        SceneObject("f", "floor", BOX, 5, -0.5, sx=10),
        SceneObject("w", "wall", BOX, -0.5, 5, sy=10),
        SceneObject("k", "box", BOX, 8, 0.5),
    ]
    if far:
        objs.append(SceneObject("z", "star", [(0, 0), (1, 0), (0.5, 1)], 40, 40))
    return Scene(objs)


def strs(fs):
    return {str(a) for a in fs}


def test_fact_sets_iterate_as_atoms_and_read_as_text():
    fs = facts(room(), "b")
    atoms = list(fs)
    assert all(isinstance(a, Atom) for a in atoms) and len(atoms) == len(fs)
    assert Atom("intersect", (Const("b"), Const("f"))) in fs
    assert "ball(b)" in fs and "intersect(b,f)" in strs(fs)
    assert "intersect(b,k)" not in fs
    assert str(fs).splitlines() == sorted(f"{a}." for a in strs(fs))
    assert fs.focus == "b" and fs.objects == ("b", "f")
    assert fs.tuples("intersect") == [("b", "f"), ("f", "b")]
    assert fs.tuples("floor") == [("f",)]


def test_touching_objects_are_the_neighbourhood():
    fs = facts(room(), "b")
    assert strs(fs) == {
        "ball(b)", "floor(f)", "intersect(b,f)", "intersect(f,b)", "on_top(b,f)",
        "north_of(b,f)", "south_of(f,b)", "x_overlap(b,f)", "x_overlap(f,b)",
    }


def test_a_far_object_gives_no_facts():
    fs = facts(room(), "b")
    assert not any("z" in str(a) or "k" in str(a) or "w" in str(a) for a in fs)


def test_without_contact_the_nearest_object_is_kept():
    scene = room(ball_y=0.6)  # 0.1 above the floor, 2.5 from the box
    fs = facts(scene, "b")
    assert fs.objects == ("b", "f")
    assert "north_of(b,f)" in fs and "intersect(b,f)" not in fs
    fs2 = facts(scene, "b", k=2)
    assert fs2.objects == ("b", "f", "k")
    assert "west_of(b,k)" in fs2 and "west_of(f,k)" not in fs2  # f, k are both neighbours
    assert "x_overlap(f,k)" in fs2 and "intersect(f,k)" in fs2
    assert facts(scene, "b", k=0).objects == ("b",)
    assert set(facts(scene, "b", k=99).objects) == set(scene.names)


def test_every_contact_counts_and_neighbours_relate_to_each_other():
    # In the corner the ball touches floor and wall (rolling into it: a ball rolling
    # away parts from the wall, spatial.motion); floor and wall touch too.
    fs = facts(room(ball_x=0.5, vx=-1.0), "b", k=1)
    assert fs.objects == ("b", "f", "w")
    assert {"intersect(b,f)", "intersect(b,w)", "intersect(w,f)", "on_top(w,f)",
            "wall(w)", "floor(f)"} <= strs(fs)
    assert neighbours(room(ball_x=0.5), "b") == ("f", "w")


def test_ties_are_broken_in_scene_order():
    a = SceneObject("a", "box", BOX, -2, 0)
    c = SceneObject("c", "box", BOX, 2, 0)
    m = SceneObject("m", "ball", 0.5, 0, 0)
    assert facts(Scene([m, c, a]), "m").objects == ("m", "c")
    assert facts(Scene([m, a, c]), "m").objects == ("m", "a")


def test_all_pairs_without_focus():
    scene = room()
    fs = facts(scene)
    n = len(scene)
    assert fs.focus is None and fs.objects == scene.names
    # Every ordered pair gets exactly one of west/east/x_overlap.
    for a in scene.names:
        for b in scene.names:
            if a != b:
                got = [p for p in ("west_of", "east_of", "x_overlap") if f"{p}({a},{b})" in fs]
                assert len(got) == 1, (a, b, got)
    assert len(fs.tuples("star")) == 1
    assert sum(1 for _ in fs.tuples("y_overlap")) <= n * (n - 1)


def test_graph_carries_distance_and_contact():
    scene = room()
    g = scene.graph
    assert set(g.nodes) == set(scene.names) and g.nodes["b"]["type"] == "ball"
    assert g.number_of_edges() == len(scene) * (len(scene) - 1) // 2
    assert g.edges["b", "f"]["contact"] and g.edges["b", "f"]["distance"] == 0.0
    assert not g.edges["b", "k"]["contact"]
    assert g.edges["b", "k"]["distance"] == pytest.approx(2.0)
    assert scene.distance("k", "b") == pytest.approx(2.0)
    with pytest.raises(nx.NetworkXError):
        g.add_edge("b", "q")  # the graph is the scene's: frozen
    # The graph and the facts agree on contact.
    fs = facts(scene)
    for u, v, data in g.edges(data=True):
        assert data["contact"] == (f"intersect({u},{v})" in fs)


def test_scene_geometry_helpers():
    scene = room()
    assert scene.bounds("f") == (0.0, -1.0, 10.0, 0.0)
    assert scene.size == 42.0  # x and y both span -1 .. 41
    assert scene.eps == pytest.approx(1e-9 * scene.size)
    assert scene.geometry("b").area == pytest.approx(math.pi * 0.25, rel=1e-2)
    assert scene.geometry("f").area == pytest.approx(10.0)


def test_fact_sets_feed_foil_tasks_and_fact_bases():
    scenes = [room(ball_y=0.5), room(ball_y=0.9)]
    examples = [(facts(s, "b"), ["b"], i == 0) for i, s in enumerate(scenes)]
    task = Task.from_interpretations("bounce", 1, examples)
    assert task.pos == [(0, "b")] and task.neg == [(1, "b")]
    assert task.background.contains_tuple("intersect", (0, "b", "f"))
    assert not task.background.contains_tuple("intersect", (1, "b", "f"))
    fb = facts(scenes[0], "b").to_factbase()
    assert isinstance(fb, FactBase)
    assert {str(a) for a in fb} == strs(facts(scenes[0], "b"))
    assert ("west_of", 2) in facts(scenes[1], "b").to_factbase().predicates()  # declared, empty


def test_fact_set_equality_ignores_order():
    s1 = Scene([SceneObject("a", "box", BOX, 0, 0), SceneObject("c", "box", BOX, 3, 0)])
    s2 = Scene(list(s1)[::-1])
    assert facts(s1) == facts(s2) and hash(facts(s1)) == hash(facts(s2))
    assert facts(s1) != facts(Scene([s1["a"], s1["c"].replace(x=0.5)]))


def test_custom_predicate_table():
    def touching_and_left(p):
        """intersect(A, B) and A's max x <= B's min x + margin."""
        return p.contact & p.before_x

    table = (*PREDICATES, Predicate("pushes", touching_and_left))
    scene = Scene([SceneObject("a", "box", BOX, 0, 0), SceneObject("c", "box", BOX, 1, 0)])
    assert "pushes(a,c)" in facts(scene, predicates=table)
    assert "pushes(c,a)" not in facts(scene, predicates=table)
    three = np.tile(scene.to_state(), (3, 1))  # more steps than the scene path takes
    assert "pushes(a,c)" in block_facts(three, scene.layout, predicates=table)[0]
    with pytest.raises(SceneError, match="repeat"):
        facts(scene, predicates=(*PREDICATES, PREDICATES[0]))


def test_bad_focus_and_k():
    scene = room()
    with pytest.raises(SceneError, match="unknown focus object 'q' \\(objects: b, f, w, k, z\\)"):
        facts(scene, "q")
    with pytest.raises(SceneError, match="unknown focus"):
        block_facts(scene.to_state()[None], scene.layout, "q")
    for k in (-1, 1.5, True):
        with pytest.raises(SceneError, match="k .* must be an int >= 0"):
            facts(scene, "b", k=k)
    with pytest.raises(SceneError, match="takes a spatial.Scene"):
        facts([1, 2], "b")


def test_empty_and_lonely_scenes():
    assert len(facts(Scene([]))) == 0
    alone = Scene([SceneObject("b", "ball", 1, 0, 0)])
    assert strs(facts(alone, "b", k=3)) == {"ball(b)"}
    lay = Layout([])
    assert [len(f) for f in block_facts(np.zeros((3, 0)), lay)] == [0, 0, 0]
    lay = alone.layout
    for steps in (1, 3):
        block = block_facts(np.tile(alone.to_state(), (steps, 1)), lay, "b")
        assert [strs(f) for f in block] == [{"ball(b)"}] * steps


@pytest.mark.parametrize("eps", [-1.0, float("nan"), float("inf"), "tiny", True])
def test_bad_contact_eps(eps):
    scene = room()
    with pytest.raises(SceneError, match="contact_eps must be a finite number >= 0"):
        Scene(list(scene), contact_eps=eps)
    with pytest.raises(SceneError, match="contact_eps must be a finite number >= 0"):
        block_facts(scene.to_state()[None], scene.layout, "b", contact_eps=eps)


def test_block_facts_bad_states():
    scene = room()
    lay = scene.layout
    states = np.tile(scene.to_state(), (5, 1))
    with pytest.raises(SceneError, match="has 26 values per step but the layout has 27"):
        block_facts(states[:, :-1], lay, "b")
    bad = states.copy()
    bad[3, lay.index("b", "vx")] = np.inf
    with pytest.raises(SceneError, match="'b' property 'vx' at step 3"):
        block_facts(bad, lay, "b")
    with pytest.raises(SceneError, match="'b' property 'vx' at step 1"):
        block_facts(bad[2:4], lay, "b")  # two steps: what the scene path takes
    with pytest.raises(SceneError, match=r"\(steps, 27\) array"):
        block_facts(states[0], lay, "b")
    assert block_facts(states[:0], lay, "b") == []


def test_block_facts_match_scene_facts_in_the_room():
    scene = room(far=False)
    lay = scene.layout
    # The ball falls onto the floor and rolls into the box.
    steps = 120
    s = np.tile(scene.to_state(), (steps, 1))
    s[:, lay.index("b", "x")] = np.linspace(5.0, 7.2, steps)
    s[:, lay.index("b", "y")] = np.maximum(np.linspace(2.0, 0.0, steps), 0.5)
    for focus, k in (("b", 1), ("b", 2), ("k", 1), (None, 1)):
        block = block_facts(s, lay, focus, k)
        single = [facts(Scene.from_state(row, lay), focus, k) for row in s]
        assert block == single
        assert [b.objects for b in block] == [x.objects for x in single]
        assert [list(b) for b in block] == [list(x) for x in single]


def test_block_facts_with_a_moving_ellipse():
    lay = Layout([("e", "blob", 0.5, ()), ("k", "box", BOX, ())])
    s = np.array([[0, 0, 0, 2, 1, 1.5, 0, 0, 1, 1], [0, 0, 0.3, 2, 1, 1.5, 0, 0, 1, 1],
                  [0, 0, 0.6, 2, 1, 1.5, 0, 0, 1, 1]], float)
    block = block_facts(s, lay, "e")
    assert block == [facts(Scene.from_state(row, lay), "e") for row in s]
    assert "intersect(e,k)" in block[0]


def test_a_circle_is_round_at_the_steps_where_its_scales_agree():
    # Tangent to a 1:2 slope between the vertices of any inscribed polygon:
    # touching when round, not when it is (very nearly) an ellipse.
    lay = Layout([("b", "ball", 0.1, ()), ("r", "ramp", [(0, 0), (2, 0), (0, 1)], ())])
    centre = np.array([0.8, 0.6]) + 0.1 * np.array([1.0, 2.0]) / math.sqrt(5)
    row = [*centre, 0, 1, 1, 0, 0, 0, 1, 1]
    squashed = [*centre, 0, 1, 1 + 1e-9, 0, 0, 0, 1, 1]
    states = np.array([row, squashed, row], float)
    block = block_facts(states, lay, "b")
    assert block == [facts(Scene.from_state(s, lay), "b") for s in states]
    assert ["intersect(b,r)" in f for f in block] == [True, False, True]


coord = st.floats(-3, 3, allow_nan=False)
scale = st.floats(0.2, 2.5).flatmap(lambda v: st.sampled_from([v, -v]))
kind = st.sampled_from(["ball", "box", "tri"])
SHAPES = {"ball": 0.4, "box": BOX, "tri": [(0, 0), (1, 0), (0, 0.6)]}


@st.composite
def blocks(draw):
    n = draw(st.integers(2, 6))
    kinds = [draw(kind) for _ in range(n)]
    lay = Layout([(f"o{i}", t, SHAPES[t], ()) for i, t in enumerate(kinds)])
    steps = draw(st.integers(3, 5))  # more steps than block_facts gives the scene path
    rows = []
    for _ in range(steps):
        row = []
        for t in kinds:
            sx = draw(scale)
            sy = draw(st.sampled_from([sx, -sx])) if t == "ball" and draw(st.booleans()) else (
                draw(scale))
            row += [draw(coord), draw(coord), draw(st.floats(-4, 4)), sx, sy]
        rows.append(row)
    return lay, np.array(rows)


@settings(max_examples=60, deadline=None, derandomize=True)
@given(blocks(), st.integers(0, 3), st.booleans())
def test_block_path_agrees_with_scene_path(block, k, with_focus):
    lay, states = block
    focus = "o0" if with_focus else None
    got = block_facts(states, lay, focus, k)
    want = [facts(Scene.from_state(row, lay), focus, k) for row in states]
    assert got == want
    assert all(isinstance(x, FactSet) for x in got)


@settings(max_examples=60, deadline=None, derandomize=True)
@given(blocks(), st.integers(0, 4))
def test_pruned_neighbours_match_measuring_everything(block, k):
    lay, states = block
    scene = Scene.from_state(states[0], lay)
    others = [n for n in scene.names if n != "o0"]
    dist = {n: scene.distance("o0", n) for n in others}
    touching = [n for n in others if dist[n] <= scene.eps]
    nearest = sorted(others, key=lambda n: (dist[n], scene.position(n)))[:k]
    want = touching or sorted(nearest, key=scene.position)
    assert neighbours(scene, "o0", k) == tuple(want)
    block = block_facts(np.repeat(states[:1], 3, axis=0), lay, "o0", k)
    assert block[0].objects == ("o0", *want)


def test_facts_do_not_depend_on_where_the_room_is():
    # The paper places the whole room at random; far from the origin the
    # rounding of coordinates grows, and the facts must not change.
    here = room(ball_y=0.6)
    there = Scene([o.replace(x=o.x + 1e5, y=o.y - 3e4) for o in here])
    for k in (1, 2, 3):
        assert facts(there, "b", k) == facts(here, "b", k)
        block = block_facts(np.tile(there.to_state(), (3, 1)), there.layout, "b", k)
        assert block[0] == facts(here, "b", k)
    assert facts(there) == facts(here)


# -- block_factbase: interpretations written straight into one FactBase ---------


def interpretations(states, lay, focus="b", k=1, **kwargs):
    """The background `Task.from_interpretations` builds from `block_facts`."""
    examples = [(f, [], True) for f in block_facts(states, lay, focus, k, **kwargs)]
    return Task.from_interpretations("t", 0, examples).background


def assert_same_base(got, want):
    assert got.predicates() == want.predicates()
    assert got.symbols.values(range(len(got.symbols))) == (
        want.symbols.values(range(len(want.symbols))))
    for key in want.predicates():
        assert np.array_equal(got.relation(*key), want.relation(*key)), key


@pytest.fixture(scope="module")
def physics_room():
    from spatial.physics import generate

    return generate([0], configs=["box-left/wall-right", "box-right/floor-roll-left"], steps=60)


@pytest.mark.parametrize(("focus", "k"), [("ball", 1), ("ball", 2), ("box", 1), (None, 1)])
@pytest.mark.parametrize("steps", [1, 2, 3, 120])
def test_block_factbase_is_the_interpretations_background(physics_room, focus, k, steps):
    states, lay = physics_room.states[:steps], physics_room.layout
    assert_same_base(block_factbase(states, lay, focus, k), interpretations(states, lay, focus, k))


def test_block_factbase_layout_of_rows():
    scene = room(ball_y=0.6)
    states = np.tile(scene.to_state(), (4, 1))
    states[2, scene.layout.index("b", "y")] = 0.5  # the ball lands at step 2
    fb = block_factbase(states, scene.layout, "b", first_id=10)
    assert fb.contains_tuple("ball", (10, "b")) and fb.contains_tuple("floor", (13, "f"))
    assert fb.contains_tuple("north_of", (11, "b", "f"))
    assert fb.contains_tuple("intersect", (12, "b", "f"))
    assert not fb.contains_tuple("intersect", (11, "b", "f"))
    assert ("intersect", 3) in fb.predicates() and ("ball", 2) in fb.predicates()
    # The example ids are ints, as Task.from_interpretations makes them.
    assert fb.symbols.lookup(10) is not None and fb.symbols.lookup("10") is None


def test_block_factbase_keeps_the_nearest_object_restriction():
    scene = room()
    states = np.tile(scene.to_state(), (3, 1))
    fb = block_factbase(states, scene.layout, "b")
    # Only the floor touches the ball: the wall, box and far star are never named.
    for name in ("w", "k", "z"):
        assert fb.symbols.lookup(name) is None
    assert fb.predicates() == sorted(
        [("ball", 2), ("floor", 2)] + [(p, 3) for p in (
            "intersect", "north_of", "on_top", "south_of", "x_overlap")])
    assert_same_base(fb, interpretations(states, scene.layout, "b"))
    assert_same_base(block_factbase(states, scene.layout, "b", k=3),
                     interpretations(states, scene.layout, "b", k=3))


def test_block_factbase_with_a_shared_symbol_table(physics_room):
    states, lay = physics_room.states, physics_room.layout
    half = len(states) // 2
    symbols = SymbolTable()
    first = block_factbase(states[:half], lay, "ball", symbols=symbols)
    second = block_factbase(states[half:], lay, "ball", symbols=symbols, first_id=half)
    assert first.symbols is symbols and second.symbols is symbols
    merged = FactBase(symbols=symbols)
    for part in (first, second):
        for key in part.predicates():
            merged.add_rows(key, part.relation(*key))
    assert_same_base(merged, interpretations(states, lay, "ball"))


def test_block_factbase_feeds_tasks_and_theories(physics_room):
    states, lay = physics_room.states, physics_room.layout
    fb = block_factbase(states, lay, "ball")
    sets = block_facts(states, lay, "ball")
    label = ["on_top(ball,floor)" in f for f in sets]
    assert any(label) and not all(label)
    pos = [(i, "ball") for i, y in enumerate(label) if y]
    neg = [(i, "ball") for i, y in enumerate(label) if not y]
    task = Task(fb, "rests", 1, pos=pos, neg=neg, interpretations=True)
    theory = Theory.from_text("% interpretations: true\nrests(A) :- on_top(A,B), floor(B).")
    assert theory.score(task)["accuracy"] == 1.0
    covered = theory.covers([(f, ["ball"]) for f in sets])
    assert covered.tolist() == label


def test_block_factbase_custom_tables_and_empty_blocks():
    scene = room()
    lay = scene.layout
    states = np.tile(scene.to_state(), (3, 1))
    types_only = block_factbase(states, lay, None, predicates=())
    assert types_only.predicates() == [(t, 2) for t in sorted(set(lay.types))]
    assert len(types_only) == 3 * len(lay)
    empty = block_factbase(states[:0], lay, "b")
    assert empty.predicates() == [] and len(empty.symbols) == 0
    eps = block_factbase(states, lay, "b", contact_eps=0.2)
    assert_same_base(eps, interpretations(states, lay, "b", contact_eps=0.2))
    assert eps.contains_tuple("intersect", (0, "b", "w")) is False
    assert len(block_factbase(np.zeros((4, 0)), Layout([]))) == 0


@settings(max_examples=40, deadline=None, derandomize=True)
@given(blocks(), st.integers(0, 3), st.booleans())
def test_block_factbase_agrees_with_the_atoms(block, k, with_focus):
    lay, states = block
    focus = "o0" if with_focus else None
    assert_same_base(block_factbase(states, lay, focus, k), interpretations(states, lay, focus, k))


def test_block_factbase_bad_input():
    scene = room()
    lay = scene.layout
    states = np.tile(scene.to_state(), (5, 1))
    with pytest.raises(SceneError, match="needs a spatial.Layout"):
        block_factbase(states, "layout")
    with pytest.raises(SceneError, match=r"\(steps, 27\) array"):
        block_factbase(states[0], lay, "b")
    with pytest.raises(SceneError, match="has 26 values per step but the layout has 27"):
        block_factbase(states[:, :-1], lay, "b")
    bad = states.copy()
    bad[3, lay.index("k", "y")] = np.nan
    with pytest.raises(SceneError, match="'k' property 'y' at step 3"):
        block_factbase(bad, lay, "b")
    with pytest.raises(SceneError, match="'k' property 'y' at step 0"):
        block_factbase(bad[3:4], lay, "b")
    with pytest.raises(SceneError, match="unknown focus object 'q'"):
        block_factbase(states, lay, "q")
    with pytest.raises(SceneError, match="k .* must be an int >= 0"):
        block_factbase(states, lay, "b", k=-1)
    with pytest.raises(SceneError, match="contact_eps must be a finite number >= 0"):
        block_factbase(states, lay, "b", contact_eps=-1)
    with pytest.raises(SceneError, match="predicates must be spatial.Predicate entries"):
        block_factbase(states, lay, "b", predicates=["intersect"])
    with pytest.raises(SceneError, match="symbols must be a foilkit.SymbolTable, not dict"):
        block_factbase(states, lay, "b", symbols={})
    for first_id in (-1, 1.5, True, "0"):
        with pytest.raises(SceneError, match="first_id .* must be an int >= 0"):
            block_factbase(states, lay, "b", first_id=first_id)
