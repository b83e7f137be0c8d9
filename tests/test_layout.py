import json
import math

import numpy as np
import pytest
import shapely

from foilkit import FoilkitError
from spatial import POSE, Layout, ObjectSpec, SceneError, Shape

SQUARE = [(0, 0), (1, 0), (1, 1), (0, 1)]


def room_layout():
    return Layout([
        ObjectSpec("ball", "ball", 0.03, ("vx", "vy")),
        ObjectSpec("floor", "floor", SQUARE),
        ObjectSpec("ramp", "ramp", [(0, 0), (0.4, 0), (0, 0.2)]),
    ])


def test_scene_error_is_a_foilkit_error():
    assert issubclass(SceneError, FoilkitError)


def test_columns_follow_the_paper_order():
    lay = room_layout()
    assert lay.size == 7 + 5 + 5
    assert lay.columns[:7] == tuple(("ball", p) for p in (*POSE, "vx", "vy"))
    assert lay.index("ball", "vx") == 5
    assert lay.index("floor", "x") == 7
    assert lay.index("ramp", "sy") == 16
    assert lay.slice("floor") == slice(7, 12)
    assert lay.labels[5] == "ball.vx"
    assert lay.pose_columns().tolist()[1] == [7, 8, 9, 10, 11]
    assert lay.names == ("ball", "floor", "ramp")
    assert lay["ramp"].type == "ramp"


def test_unknown_object_or_property_is_named():
    lay = room_layout()
    with pytest.raises(SceneError, match="no object 'wall'"):
        lay.index("wall", "x")
    with pytest.raises(SceneError, match="'floor' has no property 'vx'"):
        lay.index("floor", "vx")


def test_duplicate_names_and_properties():
    with pytest.raises(SceneError, match="duplicate object name 'a'"):
        Layout([("a", "ball", 1.0), ("a", "box", SQUARE)])
    with pytest.raises(SceneError, match="'vx' given twice"):
        ObjectSpec("a", "ball", 1.0, ("vx", "vx"))
    with pytest.raises(SceneError, match="'x' given twice"):
        ObjectSpec("a", "ball", 1.0, ("x",))


def test_dict_and_json_round_trip_exactly():
    lay = Layout([("b", "ball", 0.1 + 0.2, ("vx",)), ("r", "ramp", [(0, 0), (1 / 3, 0), (0, 0.7)])])
    again = Layout.from_dict(json.loads(json.dumps(lay.to_dict())))
    assert again == lay and hash(again) == hash(lay)
    assert again["b"].shape.radius == 0.1 + 0.2
    assert Layout.from_json(np.array(lay.to_json())) == lay


def test_from_dict_rejects_garbage():
    with pytest.raises(SceneError, match="'objects'"):
        Layout.from_dict({"nothing": 1})
    with pytest.raises(SceneError, match="unknown shape"):
        Layout.from_dict({"objects": [{"name": "a", "type": "t", "shape": {"kind": "blob"}}]})
    with pytest.raises(SceneError, match="not a layout"):
        Layout.from_json("{oops")


def test_check_states_length_and_finiteness():
    lay = room_layout()
    ok = np.zeros(lay.size)
    ok[lay.pose_columns()[:, 3:]] = 1.0
    assert lay.check_states(ok).shape == (1, lay.size)
    with pytest.raises(SceneError, match="16 values per step but the layout has 17"):
        lay.check_states(ok[:-1])
    bad = np.tile(ok, (3, 1))
    bad[2, lay.index("ball", "vy")] = np.nan
    with pytest.raises(SceneError, match="'ball' property 'vy' at step 2"):
        lay.check_states(bad)
    bad = ok.copy()
    bad[lay.index("ramp", "y")] = -np.inf
    with pytest.raises(SceneError, match="'ramp' property 'y'"):
        lay.check_states(bad)
    bad = ok.copy()
    bad[lay.index("floor", "sy")] = 0
    with pytest.raises(SceneError, match="scale 'sy' of object 'floor'"):
        lay.check_states(bad)


def test_shape_forms():
    assert Shape.coerce(2).radius == 2.0 and Shape.coerce(2).is_circle
    square = Shape.coerce(shapely.Polygon(SQUARE))
    assert square.area == pytest.approx(1.0)
    clockwise = Shape.coerce(SQUARE[::-1])
    assert clockwise == square  # stored counter-clockwise whichever way it came
    closed = Shape.coerce([*SQUARE, SQUARE[0]])
    assert len(closed.vertices) == 4
    assert Shape.circle(1).area == pytest.approx(math.pi)


def test_non_convex_is_an_error_and_hull_is_explicit():
    notch = [(0, 0), (2, 0), (2, 2), (1, 0.5), (0, 2)]
    with pytest.raises(SceneError, match="object 'k'.*not convex.*Shape.hull"):
        ObjectSpec("k", "box", notch)
    hull = Shape.hull(notch)
    assert hull.area == pytest.approx(4.0)
    bowtie = [(0, 0), (1, 1), (1, 0), (0, 1)]
    with pytest.raises(SceneError, match="not convex"):
        Shape.polygon(bowtie)
    with pytest.raises(SceneError, match="holes"):
        Shape.coerce(shapely.Polygon([(0, 0), (4, 0), (4, 4), (0, 4)],
                                     [[(1, 1), (2, 1), (2, 2)]]))


@pytest.mark.parametrize(
    ("value", "message"),
    [
        ([(0, 0), (1, 1)], "at least 3 vertices"),
        ([(0, 0), (1, 1), (2, 2)], "zero area"),
        ([(0, 0), (1, 0), (1, 0)], "zero area"),
        ([(0, 0), (1, 0), (0, float("nan"))], "finite"),
        (0.0, "radius > 0"),
        (-1.0, "radius > 0"),
        (float("inf"), "radius > 0"),
        ("circle", "not a radius"),
        (shapely.Point(0, 0), "Point is not a convex polygon"),
        ([(0, 0, 0), (1, 0, 0), (0, 1, 0)], r"\(x, y\) pairs"),
    ],
)
def test_degenerate_shapes(value, message):
    with pytest.raises(SceneError, match=message):
        ObjectSpec("s", "thing", value)


def test_empty_names_are_rejected():
    with pytest.raises(SceneError, match="object name"):
        ObjectSpec("", "ball", 1.0)
    with pytest.raises(SceneError, match="type of object 'b'"):
        ObjectSpec("b", "", 1.0)
