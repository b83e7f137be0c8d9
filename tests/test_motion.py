"""Contacts that part (spatial.motion): a touching pair moving apart is not in contact."""

from __future__ import annotations

import numpy as np
import pytest

from spatial import FactStream, Scene, SceneObject, block_factbase, block_facts, facts
from spatial.motion import PARTING_SPEED, velocities, velocity_columns

BOX = [(-0.5, -0.5), (0.5, -0.5), (0.5, 0.5), (-0.5, 0.5)]
FAST = 100 * PARTING_SPEED


def box_room(vx: float, vy: float, ball_x: float = 0.0, ball_y: float = 0.0) -> Scene:
    """A ball of radius 0.5 at (ball_x, ball_y) in a 3 x 3 box of four walls, all touching
    it where it stands at a wall."""
    return Scene([
        SceneObject("b", "ball", 0.5, ball_x, ball_y, props={"vx": vx, "vy": vy}),
        SceneObject("floor", "floor", BOX, 0, -2, sx=4),
        SceneObject("ceiling", "ceiling", BOX, 0, 2, sx=4),
        SceneObject("left", "wall", BOX, -2, 0, sy=4),
        SceneObject("right", "wall", BOX, 2, 0, sy=4),
    ])


@pytest.mark.parametrize(("where", "surface", "away"), [
    ((0.0, -1.0), "floor", (0.0, FAST)),
    ((0.0, 1.0), "ceiling", (0.0, -FAST)),
    ((-1.0, 0.0), "left", (FAST, 0.0)),
    ((1.0, 0.0), "right", (-FAST, 0.0)),
])
def test_a_pair_moving_apart_is_not_in_contact(where, surface, away):
    towards = (-away[0], -away[1])
    parted = facts(box_room(*away, *where), "b")
    pressed = facts(box_room(*towards, *where), "b")
    resting = facts(box_room(0.0, 0.0, *where), "b")
    for fs in (pressed, resting):
        assert f"intersect(b,{surface})" in fs and f"intersect({surface},b)" in fs
    assert f"intersect(b,{surface})" not in parted and f"intersect({surface},b)" not in parted
    assert not any(a.pred == "on_top" and surface in str(a) for a in parted)
    # The surface is still the nearest object: its directional facts stay.
    assert surface in parted.objects
    assert {str(a) for a in parted if a.pred != "intersect" and a.pred != "on_top"} == {
        str(a) for a in resting if a.pred != "intersect" and a.pred != "on_top"}


def test_slow_parting_and_sliding_keep_the_contact():
    slow = facts(box_room(0.0, 0.5 * PARTING_SPEED, 0.0, -1.0), "b")
    assert "on_top(b,floor)" in slow
    sliding = facts(box_room(FAST, 0.0, 0.0, -1.0), "b")  # along the floor
    assert "on_top(b,floor)" in sliding


def test_a_pair_on_a_slope_has_no_side():
    ramp = SceneObject("r", "ramp", [(0, 0), (2, 0), (0, 1)], 0, 0)
    # The ball touches the slope; the boxes overlap on both axes.
    ball = SceneObject("b", "ball", 0.25, 0.8 + 0.25 * 0.4472, 0.6 + 0.25 * 0.8944 + 1e-12,
                       props={"vx": FAST, "vy": FAST})
    fs = facts(Scene([ball, ramp]), "b")
    assert "intersect(b,r)" in fs and "north_of(b,r)" not in fs


def test_relative_velocity_decides():
    ball = SceneObject("b", "ball", 0.5, 0, 0.5, props={"vx": 0.0, "vy": FAST})
    lift = SceneObject("l", "box", [(-1, -1), (1, -1), (1, 0), (-1, 0)], 0, 0,
                       props={"vx": 0.0, "vy": FAST})
    assert "on_top(b,l)" in facts(Scene([ball, lift]), "b")
    still = lift.replace(props={"vx": 0.0, "vy": 0.0})
    assert "on_top(b,l)" not in facts(Scene([ball, still]), "b")


def test_without_velocities_every_geometric_contact_stays():
    scene = Scene([SceneObject("b", "ball", 0.5, 0, 0.5, props={"spin": 3.0}),
                   SceneObject("f", "floor", [(-1, -1), (1, -1), (1, 0), (-1, 0)], 0, 0)])
    assert velocity_columns(scene.layout) is None
    assert velocities(scene.to_state()[None], scene.layout) is None
    assert "on_top(b,f)" in facts(scene, "b")


def test_the_block_paths_agree_with_the_scene_path():
    rng = np.random.default_rng(0)
    base = box_room(0.0, 0.0, 0.0, -1.0)
    lay = base.layout
    states = np.tile(base.to_state(), (40, 1))
    # Balls at each wall, moving every way, some slower than the parting speed.
    spots = [(0.0, -1.0), (0.0, 1.0), (-1.0, 0.0), (1.0, 0.0), (0.0, 0.0)]
    states[:, lay.index("b", "x")], states[:, lay.index("b", "y")] = np.array(
        [spots[i % 5] for i in range(40)]).T
    speed = rng.choice([FAST, 0.3 * PARTING_SPEED, 0.0], size=(40, 2)) * rng.choice(
        [-1, 1], size=(40, 2))
    speed[0], speed[5] = (0.0, FAST), (0.0, -FAST)  # at the floor: rising, falling
    states[:, lay.index("b", "vx")], states[:, lay.index("b", "vy")] = speed.T
    one = [facts(Scene.from_state(s, lay), "b") for s in states]
    assert block_facts(states, lay, "b") == one
    stream = FactStream(lay, "b", moving=["b"])
    assert stream(states) == one and stream(states[:2]) == one[:2]
    assert block_facts(states[:2], lay, "b") == one[:2]
    assert "intersect(b,floor)" not in one[0] and "intersect(b,floor)" in one[5]
    base_facts = block_factbase(states, lay, "b")
    for step in (0, 5):
        assert base_facts.contains_tuple("intersect", (step, "b", "floor")) == (
            "intersect(b,floor)" in one[step])
