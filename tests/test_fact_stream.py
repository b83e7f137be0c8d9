"""FactStream: block_facts of scenes stepped forward, the objects that stay put placed once."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from spatial import FactSet, FactStream, Layout, Scene, SceneError, block_facts, facts

BOX = [(-0.5, -0.5), (0.5, -0.5), (0.5, 0.5), (-0.5, 0.5)]
SHAPES = {"ball": 0.4, "box": BOX, "tri": [(0, 0), (1, 0), (0, 0.6)]}
coord = st.floats(-3, 3, allow_nan=False)
scale = st.floats(0.2, 2.5).flatmap(lambda v: st.sampled_from([v, -v]))


def pose(draw, kind):
    sx = draw(scale)
    sy = draw(st.sampled_from([sx, -sx])) if kind == "ball" and draw(st.booleans()) else (
        draw(scale))
    return [draw(coord), draw(coord), draw(st.floats(-4, 4)), sx, sy]


@st.composite
def streams(draw):
    """A layout, a stack of scenes and a few steps of it in which o0 (and o1) move."""
    n = draw(st.integers(2, 6))
    kinds = [draw(st.sampled_from(sorted(SHAPES))) for _ in range(n)]
    lay = Layout([(f"o{i}", t, SHAPES[t], ()) for i, t in enumerate(kinds)])
    movers = draw(st.integers(1, min(2, n)))
    scenes = draw(st.integers(1, 4))
    start = np.array([[v for t in kinds for v in pose(draw, t)] for _ in range(scenes)])
    steps = [start]
    for _ in range(draw(st.integers(1, 4))):
        nxt = steps[-1].copy()
        for i in range(movers):
            for s in range(scenes):
                nxt[s, 5 * i:5 * i + 5] = pose(draw, kinds[i])
        steps.append(nxt)
    return lay, [f"o{i}" for i in range(movers)], steps


def from_scratch(states, lay, focus, k):
    return [facts(Scene.from_state(row, lay), focus, k) for row in states]


@settings(max_examples=80, deadline=None, derandomize=True)
@given(streams(), st.integers(0, 3), st.booleans())
def test_a_stream_gives_the_facts_of_every_step(case, k, with_focus):
    lay, moving, steps = case
    focus = "o0" if with_focus else None
    stream = FactStream(lay, focus, k, moving=moving)
    for states in steps:
        got = stream(states)
        want = block_facts(states, lay, focus, k)
        assert [list(g) for g in got] == [list(w) for w in want]
        assert [g.objects for g in got] == [w.objects for w in want]
        assert got == from_scratch(states, lay, focus, k)
        assert all(np.array_equal(g.rows, w.rows) for g, w in zip(got, want, strict=True))


@pytest.fixture(scope="module")
def physics_room():
    from spatial.physics import generate

    configs = ["box-left/wall-right", "box-right/floor-roll-left", "box-left/ramp-slide-down",
               "box-right/wall-left"]
    data = generate([0], configs=configs, steps=150)
    return np.stack([data.states[data.block == b] for b in data.block_ids]), data.layout


def test_the_room_stepped_forward(physics_room):
    paths, lay = physics_room  # (blocks, steps, d): the ball moves, the rest stays
    for k in (1, 2):
        stream = FactStream(lay, "ball", k, moving=["ball"])
        for t in range(paths.shape[1]):
            got = stream(paths[:, t])
            assert got == block_facts(paths[:, t], lay, "ball", k)
            assert [list(g) for g in got] == [list(w) for w in block_facts(
                paths[:, t], lay, "ball", k)]
        assert stream(paths[:, -1]) == from_scratch(paths[:, -1], lay, "ball", k)


def test_a_stream_starts_again_when_a_fixed_object_moves(physics_room):
    paths, lay = physics_room
    stream = FactStream(lay, "ball", moving=["ball"])
    stream(paths[:, 0])
    shifted = paths[:, 10].copy()
    shifted[:, lay.index("box", "x")] += 0.05
    assert stream(shifted) == block_facts(shifted, lay, "ball")
    assert stream(paths[:2, 10]) == block_facts(paths[:2, 10], lay, "ball")
    # A non-pose property of a fixed object may change: it places nothing.
    assert stream(paths[:2, 11]) == block_facts(paths[:2, 11], lay, "ball")


def test_a_ball_that_turns_into_an_ellipse():
    lay = Layout([("b", "ball", 0.5, ()), ("k", "box", BOX, ())])
    round_ = np.array([[0.0, 0.9, 0, 1, 1, 0, 0, 0, 1, 1], [3.0, 0, 0, 1, 1, 0, 0, 0, 1, 1]])
    stream = FactStream(lay, "b", moving=["b"])
    assert stream(round_) == block_facts(round_, lay, "b")
    squashed = round_.copy()
    squashed[:, 3] = 2.0
    assert stream(squashed) == block_facts(squashed, lay, "b") == from_scratch(squashed, lay,
                                                                                 "b", 1)
    assert "intersect(b,k)" in stream(squashed)[0]


def test_fact_set_rows():
    lay = Layout([("b", "ball", 0.5, ()), ("k", "box", BOX, ())])
    states = np.array([[0.0, 0.9, 0, 1, 1, 0, 0, 0, 1, 1]] * 3)
    for fs in (*block_facts(states, lay, "b"), facts(Scene.from_state(states[0], lay), "b")):
        rows = fs.rows
        assert isinstance(fs, FactSet) and rows.shape == (len(fs), 3) and rows.dtype == np.int64
        assert not rows.flags.writeable
        vocab = fs.predicates()
        names = lay.names
        assert {f"{vocab[p][0]}({','.join(names[i] for i in (a, b)[:vocab[p][1]])})"
                for p, a, b in rows.tolist()} == {str(a) for a in fs}
        with pytest.raises(ValueError):
            rows[0, 0] = 1


def test_bad_streams():
    lay = Layout([("b", "ball", 0.5, ()), ("k", "box", BOX, ())])
    with pytest.raises(SceneError, match="needs a spatial.Layout"):
        FactStream("room", "b", moving=["b"])
    with pytest.raises(SceneError, match="list of object names"):
        FactStream(lay, "b", moving="b")
    with pytest.raises(SceneError, match="unknown focus object 'x'"):
        FactStream(lay, "x", moving=["b"])
    with pytest.raises(SceneError, match="unknown focus object 'q'"):
        FactStream(lay, "b", moving=["q"])
    with pytest.raises(SceneError, match="k"):
        FactStream(lay, "b", -1, moving=["b"])
    with pytest.raises(SceneError, match="contact_eps"):
        FactStream(lay, "b", moving=["b"], contact_eps=-1)
    stream = FactStream(lay, "b", moving=["b"])
    with pytest.raises(SceneError, match=r"\(scenes, 10\) array"):
        stream(np.zeros(10))
    with pytest.raises(SceneError, match="10 columns"):
        stream(np.zeros((2, 9)))
    bad = np.array([[0.0, 0.9, 0, 1, 1, 0, 0, 0, 1, 1]])
    stream(bad)
    bad[0, 1] = np.nan
    with pytest.raises(SceneError, match="not finite"):
        stream(bad)
