import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from spatial import Layout, Scene, SceneError, SceneObject

BOX = [(-0.5, -0.5), (0.5, -0.5), (0.5, 0.5), (-0.5, 0.5)]


def two_objects():
    return Scene([
        SceneObject("b", "ball", 0.5, x=0, y=1, props={"vx": 2.0, "vy": -1.0}),
        SceneObject("k", "box", BOX, x=3, y=0, rotation=0.3, sx=2, sy=0.5),
    ])


def test_scene_reads_back_its_objects():
    scene = two_objects()
    assert len(scene) == 2 and scene.names == ("b", "k") and "k" in scene
    assert scene["b"].props["vx"] == 2.0
    assert scene["k"].rotation == 0.3
    with pytest.raises(SceneError, match="no object 'z' in the scene"):
        scene["z"]


def test_to_state_is_in_layout_order():
    scene = two_objects()
    state = scene.to_state()
    assert state.tolist() == [0, 1, 0, 1, 1, 2, -1, 3, 0, 0.3, 2, 0.5]
    lay = scene.layout
    assert state[lay.index("k", "sx")] == 2
    swapped = Layout([lay["k"], lay["b"]])
    assert scene.to_state(swapped)[:5].tolist() == [3, 0, 0.3, 2, 0.5]
    assert Scene.from_state(scene.to_state(swapped), swapped)["b"] == scene["b"]


def test_from_state_inverts_to_state():
    scene = two_objects()
    again = Scene.from_state(scene.to_state(), scene.layout)
    assert again == scene and again.layout == scene.layout
    assert again["k"].shape == scene["k"].shape


def test_to_state_refuses_a_layout_that_does_not_match():
    scene = two_objects()
    lay = Layout([("b", "ball", 0.5, ("vx", "vy"))])
    with pytest.raises(SceneError, match="'k' are not in the layout"):
        scene.to_state(lay)
    lay = Layout([("b", "ball", 0.7, ("vx", "vy")), scene.layout["k"]])
    with pytest.raises(SceneError, match="'b' does not match the layout"):
        scene.to_state(lay)
    lay = Layout([*scene.layout, ("w", "wall", BOX)])
    with pytest.raises(SceneError, match="'w' is not in the scene"):
        scene.to_state(lay)


def test_from_state_bad_vectors():
    scene = two_objects()
    state = scene.to_state()
    with pytest.raises(SceneError, match="11 values per step but the layout has 12"):
        Scene.from_state(state[:-1], scene.layout)
    bad = state.copy()
    bad[scene.layout.index("k", "rotation")] = np.nan
    with pytest.raises(SceneError, match="'k' property 'rotation'"):
        Scene.from_state(bad, scene.layout)
    with pytest.raises(SceneError, match="one state vector"):
        Scene.from_state(np.tile(state, (2, 1)), scene.layout)


def test_duplicate_names_in_a_scene():
    with pytest.raises(SceneError, match="duplicate object name 'b' \\(objects 0 and 1\\)"):
        Scene([SceneObject("b", "ball", 1, 0, 0), SceneObject("b", "box", BOX, 2, 0)])


def test_bad_object_values_name_the_property():
    with pytest.raises(SceneError, match="'b' property 'vx' is nan"):
        SceneObject("b", "ball", 1, 0, 0, props={"vx": float("nan")})
    with pytest.raises(SceneError, match="'b' property 'y' is inf"):
        SceneObject("b", "ball", 1, 0, float("inf"))
    with pytest.raises(SceneError, match="'b': scale 'sx' is 0"):
        SceneObject("b", "ball", 1, 0, 0, sx=0)
    with pytest.raises(SceneError, match="'x' is a pose property"):
        SceneObject("b", "ball", 1, 0, 0, props={"x": 1.0})
    with pytest.raises(SceneError, match="not a number"):
        SceneObject("b", "ball", 1, "left", 0)


def test_objects_are_immutable_values():
    obj = SceneObject("b", "ball", 1, 0, 0, props={"vx": 1.0})
    with pytest.raises(AttributeError):
        obj.x = 3
    with pytest.raises(TypeError):
        obj.props["vx"] = 2.0
    moved = obj.replace(x=2.0)
    assert moved.x == 2.0 and obj.x == 0.0 and moved != obj
    assert hash(obj.replace()) == hash(obj)


LAYOUT = Layout([
    ("ball", "ball", 0.03, ("vx", "vy")),
    ("ramp", "ramp", [(0, 0), (0.4, 0), (0, 0.2)], ()),
    ("box", "box", BOX, ("spin",)),
])
finite = st.floats(allow_nan=False, allow_infinity=False, width=64)


@settings(derandomize=True)
@given(arrays(np.float64, LAYOUT.size, elements=finite))
def test_round_trip_property(state):
    scales = LAYOUT.pose_columns()[:, 3:].ravel()
    state[scales[state[scales] == 0]] = 1.0
    again = Scene.from_state(state, LAYOUT).to_state(LAYOUT)
    assert again.dtype == np.float64
    assert np.array_equal(again, state)
    assert np.array_equal(np.signbit(again), np.signbit(state))


def test_scenes_layouts_and_objects_pickle():
    import pickle

    scene = Scene(list(two_objects()), contact_eps=1e-6)
    assert scene.graph.number_of_edges() == 1  # a filled cache must not get in the way
    again = pickle.loads(pickle.dumps(scene))
    assert again == scene and again.contact_eps == 1e-6
    assert again["b"].props == {"vx": 2.0, "vy": -1.0}
    assert pickle.loads(pickle.dumps(scene.layout)) == scene.layout


# -- placed geometry: distances and bounds -------------------------------------

SHAPES = {"ball": 0.4, "box": BOX, "tri": [(0, 0), (1, 0), (0, 0.6)]}
scales = st.floats(0.2, 2.5).flatmap(lambda v: st.sampled_from([v, -v]))
places = st.floats(-3, 3, allow_nan=False)


@st.composite
def placed_pairs(draw):
    """Two objects of any kind, pose and scale; rotations are often exactly 0."""
    values = []
    kinds = [draw(st.sampled_from(sorted(SHAPES))) for _ in range(2)]
    for kind in kinds:
        sx = draw(scales)
        sy = -sx if kind == "ball" and draw(st.booleans()) else draw(scales)
        rotation = draw(st.sampled_from([0.0, draw(st.floats(-4, 4))]))
        values.append((draw(places), draw(places), rotation, sx, sy))
    lay = Layout([(f"o{i}", kind, SHAPES[kind], ()) for i, kind in enumerate(kinds)])
    return lay, np.array([v for obj in values for v in obj])


@settings(max_examples=150, deadline=None, derandomize=True)
@given(placed_pairs())
def test_distances_match_shapely(pair):
    import shapely

    from spatial.placement import Placement

    lay, state = pair
    scene = Scene.from_state(state, lay)
    a, b = scene.geometry("o0"), scene.geometry("o1")
    d = scene.distance("o0", "o1")
    assert d == scene.distance("o1", "o0")
    placed = scene.placed
    if placed.radius[0] > 0 or placed.radius[1] > 0:
        # Measured without shapely: compare with shapely on the exact centres.
        centre = [shapely.Point(*placed._ref[i]) for i in (0, 1)]
        r = placed.radius
        other = [a if r[0] == 0 else centre[0], b if r[1] == 0 else centre[1]]
        want = max(shapely.distance(*other) - r[0] - r[1], 0.0)
        assert d == pytest.approx(want, rel=1e-12, abs=1e-12)
    else:
        assert d == shapely.distance(a, b)
    for name, geom in (("o0", a), ("o1", b)):
        assert scene.bounds(name) == pytest.approx(geom.bounds, abs=1e-12)
    # The block path gives the same numbers, bit for bit.
    block = Placement(np.tile(state, (3, 1)), lay)
    t, i, j = np.zeros(2, int), np.array([0, 1]), np.array([1, 0])
    assert block.distance(t, i, j).tolist() == [d, d]
    for o in (0, 1):
        assert tuple(float(p[0, o]) for p in block.bounds) == placed.bounds[o]


def test_point_polygon_distance_inside_on_and_outside():
    from spatial.polygons import point_polygon, points_polygons

    xs, ys = [0.0, 2.0, 2.0, 0.0], [0.0, 0.0, 1.0, 1.0]
    cases = [((1.0, 0.5), 0.0), ((2.0, 0.5), 0.0), ((2.0, 1.0), 0.0), ((3.0, 0.5), 1.0),
             ((3.0, 2.0), 2 ** 0.5), ((-1.0, -1.0), 2 ** 0.5), ((1.0, -0.25), 0.25)]
    for (px, py), want in cases:
        got = set()
        # Counter-clockwise, clockwise, and padded with a repeated vertex (as blocks are).
        for ring in ((xs, ys), (xs[::-1], ys[::-1]), (xs + xs[-1:], ys + ys[-1:])):
            got.add(point_polygon((px, py), ring))
            got.update(points_polygons(np.array([px]), np.array([py]), np.array([ring[0]]),
                                        np.array([ring[1]])).tolist())
        assert len(got) == 1 and got.pop() == pytest.approx(want, abs=1e-15)
