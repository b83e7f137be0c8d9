"""The physics room: exact Table 1 modes, coverage, determinism, configurations, bad input."""

import subprocess
import sys

import numpy as np
import pytest

from foilkit import FoilkitError
from spatial import SceneError
from spatial.physics import (
    CONFIGS,
    CONSTANTS,
    LAYOUT,
    MODES,
    PhysicsError,
    classify,
    generate,
    mode_counts,
    protocol,
    ramp_normal,
    run_block,
    select_configs,
    table1,
)
from spatial.physics.modes import summary

VX, VY = LAYOUT.index("ball", "vx"), LAYOUT.index("ball", "vy")
G = CONSTANTS.gravity * CONSTANTS.dt
K = CONSTANTS.restitution


@pytest.fixture(scope="module")
def train():
    """The protocol's 120 training blocks (about a second)."""
    return generate([0, 1, 2])


def touching(ds, *names):
    """Rows where the ball touches exactly the named objects."""
    want = np.zeros(len(LAYOUT), dtype=bool)
    want[[LAYOUT.position(n) for n in names]] = True
    return (ds.contacts == want).all(axis=1)


def velocities(ds):
    return ds.states[:, [VX, VY]], ds.next_states[:, [VX, VY]]


def test_free_flight_is_exact(train):
    v, w = velocities(train)
    free = touching(train)
    assert free.sum() > 10_000
    np.testing.assert_allclose(w[free, 0], v[free, 0], rtol=0, atol=1e-12)
    np.testing.assert_allclose(w[free, 1], v[free, 1] - 9.8e-4, rtol=0, atol=1e-12)


def test_wall_bounces_keep_081_of_vx(train):
    v, w = velocities(train)
    left = train.contacts[:, LAYOUT.position("left_wall")] & (v[:, 0] < 0)
    right = train.contacts[:, LAYOUT.position("right_wall")] & (v[:, 0] > 0)
    bounce = left | right
    assert left.sum() >= 10 and right.sum() >= 10
    np.testing.assert_allclose(w[bounce, 0], -0.81 * v[bounce, 0], rtol=0, atol=1e-9)


def test_box_side_bounces_keep_081_of_vx(train):
    v, w = velocities(train)
    box = LAYOUT.slice("box")
    centre, half = train.states[:, box.start], train.states[:, box.start + 3] / 2
    x = train.states[:, LAYOUT.index("ball", "x")]
    beside = ((x < centre - half) & (v[:, 0] > 0)) | ((x > centre + half) & (v[:, 0] < 0))
    side = train.contacts[:, LAYOUT.position("box")] & beside
    assert side.sum() >= 20
    np.testing.assert_allclose(w[side, 0], -0.81 * v[side, 0], rtol=0, atol=1e-9)


@pytest.mark.parametrize("surface", ["floor", "ceiling"])
def test_flat_bounces_and_rolling_keep_081_of_vy(train, surface):
    v, w = velocities(train)
    toward = v[:, 1] <= 0 if surface == "floor" else v[:, 1] > 0
    rows = touching(train, surface) & toward
    assert rows.sum() >= (1000 if surface == "floor" else 5)
    np.testing.assert_allclose(w[rows, 1], -0.81 * v[rows, 1], rtol=0, atol=1e-9)
    np.testing.assert_allclose(w[rows, 0], v[rows, 0], rtol=0, atol=1e-12)


def test_corner_hits_bounce_both_components(train):
    v, w = velocities(train)
    rows = (touching(train, "floor", "right_wall") | touching(train, "ceiling", "right_wall"))
    rows &= v[:, 0] > 0
    rows &= np.where(train.contacts[:, LAYOUT.position("floor")], v[:, 1] < 0, v[:, 1] > 0)
    assert rows.sum() >= 6
    np.testing.assert_allclose(w[rows], -0.81 * v[rows], rtol=0, atol=1e-9)


def test_ramp_steps_follow_the_reflection_of_its_actual_slope(train):
    v, w = velocities(train)
    rows = np.flatnonzero(touching(train, "ramp"))
    assert len(rows) > 1000
    # The slope's normal from the placed polygon the scene layer builds: the
    # hypotenuse is the edge whose outward normal points up and to the right.
    normals = {}
    for block in np.unique(train.block[rows]):
        i = int(rows[train.block[rows] == block][0])
        ramp = train.scene(i)["ramp"]
        base, height = ramp.sx, ramp.sy
        n = np.array([height, base]) / np.hypot(base, height)
        normals[int(block)] = n
    n = np.array([normals[int(b)] for b in train.block[rows]])
    vn = np.einsum("ij,ij->i", v[rows], n)
    pressing = vn <= 1e-9  # sliding or approaching; leaving the slope is free flight
    assert pressing.sum() > 1000
    gravity = np.array([0.0, -G])
    expected = (
        v[rows] - (1 + K) * vn[:, None] * n
        + gravity - (n @ gravity)[:, None] * n
    )
    np.testing.assert_allclose(w[rows][pressing], expected[pressing], rtol=0, atol=1e-9)
    np.testing.assert_allclose(normals[int(train.block[rows[0]])], [1 / 5**0.5, 2 / 5**0.5],
                               atol=1e-15)


HOPPING = ("floor-bounce", "box-top-bounce", "ramp-bounce")


def bounces(ds):
    """Real bounce steps (normal speed above 1 mm/s) per surface: flat ones and the ramp's."""
    v = ds.states[:, [VX, VY]]
    flat = (classify(ds).vy == MODES["vy"].index("flat")) & (np.abs(v[:, 1]) > 1e-3)
    on = {name: ds.contacts[:, LAYOUT.position(name)] for name in ("floor", "box", "ceiling")}
    vn = np.einsum("ij,ij->i", v, ramp_normal(ds.states))
    return {
        "floor": flat & on["floor"] & (v[:, 1] < 0),
        "box top": flat & on["box"] & (v[:, 1] < 0),
        "ceiling": flat & on["ceiling"] & (v[:, 1] > 0),
        "ramp": ds.contacts[:, LAYOUT.position("ramp")] & (vn < -1e-3),
    }


def test_training_and_test_blocks_hold_enough_bounces_to_learn_from(train):
    # The learner needs 40 examples to make a mode; rolling (vy = 0) cannot fix
    # the flat mode's slope and sliding cannot tell the ramp's full reflection
    # from its along-the-slope form, so bounces must be plentiful in both splits.
    for ds in (train, generate([100, 101, 102])):
        found = {name: int(rows.sum()) for name, rows in bounces(ds).items()}
        assert found["floor"] + found["box top"] + found["ceiling"] >= 90, found
        assert found["box top"] >= 20 and found["ceiling"] >= 6, found
        assert found["ramp"] >= 60, found


def test_every_hopping_block_bounces_at_least_three_times(train):
    found = bounces(train)
    flat = found["floor"] | found["box top"]
    for c, config in enumerate(CONFIGS):
        floor_corner = config.event == "corner" and config.direction.startswith("down-")
        if config.event not in HOPPING and not floor_corner:
            continue
        rows = found["ramp"] if config.event == "ramp-bounce" else flat
        for seed in (0, 1, 2):
            n = int(rows[(train.config == c) & (train.seed == seed)].sum())
            assert n >= 3, (config.name, seed, n)


def test_almost_every_step_fits_a_table1_mode(train):
    labels = classify(train)
    assert labels.unmatched.mean() < 0.005


def test_every_table1_mode_has_at_least_100_training_steps(train):
    counts = mode_counts(classify(train))
    for model, names in MODES.items():
        for name in names:
            assert counts[model][name] >= 100, (model, name, counts[model][name])


def test_table1_numbers_are_the_papers():
    got = {(m.model, m.name): (m.weights, m.constant) for m in table1()}
    np.testing.assert_allclose(got["vx", "ramp"][0], [0.638, -0.724], atol=1e-12)
    np.testing.assert_allclose(got["vy", "ramp"][0], [-0.724, -0.448], atol=1e-12)
    assert got["vx", "ramp"][1] == pytest.approx(3.92e-4, abs=1e-15)
    assert got["vy", "ramp"][1] == pytest.approx(-1.96e-4, abs=1e-15)
    assert got["vx", "vertical"][0] == pytest.approx((-0.81, 0.0), abs=1e-15)
    assert got["vy", "flying"][1] == pytest.approx(-9.8e-4)
    assert [str(m) for m in table1()][1] == "vx ramp: vx' = 0.638·vx − 0.724·vy + 3.92e-4"


def test_classify_labels_a_hand_made_step():
    state = np.zeros((2, LAYOUT.size))
    state[:, LAYOUT.slice("ramp")] = [0, 0, 0, 0.4, 0.2]
    state[:, [VX, VY]] = [[0.1, 0.2], [0.0, -0.1]]
    nxt = state.copy()
    nxt[0, [VX, VY]] = [0.1, 0.2 - 9.8e-4]  # flying
    nxt[1, [VX, VY]] = [0.0, 0.081]  # bounce on the floor; vx = 0 fits flat first
    labels = classify(state, nxt)
    assert labels.names("vx").tolist() == ["flat", "flat"]
    assert labels.names("vy").tolist() == ["flying", "flat"]
    nxt[0, VY] = 0.5
    assert classify(state, nxt).names("vy")[0] == "none"
    with pytest.raises(PhysicsError, match="takes a Dataset"):
        classify(state)


def test_summary_has_one_line_per_mode_family(train):
    lines = summary(classify(train))
    assert len(lines) == 8
    assert any(line.startswith("vx  vertical") for line in lines)


def test_same_seed_same_data_other_seed_other_data():
    names = ["box-right/ramp-bounce-left", "box-left/rattle-air-to-box"]
    a, b = generate([7], names), generate([7], names)
    assert a == b
    for field in ("states", "next_states", "contacts"):
        assert getattr(a, field).tobytes() == getattr(b, field).tobytes()
    c = generate([8], names)
    assert not np.array_equal(a.states, c.states)


def test_a_block_does_not_depend_on_its_neighbours(train):
    name = CONFIGS[5].name
    alone = generate([1], [name])
    block = train.blocks([40 + 5])
    assert np.array_equal(alone.states, block.states)
    assert np.array_equal(run_block(name, 1).states, block.states)


def test_room_is_offset_and_jittered(train):
    floor_y = train.states[:, LAYOUT.index("floor", "y")]
    per_block = np.array([floor_y[train.block == b][0] for b in train.block_ids])
    assert len(np.unique(per_block)) == len(per_block)
    assert np.ptp(per_block) > 1.0
    radius = train.states[:, LAYOUT.index("ball", "sx")]
    assert 0.02 <= radius.min() and radius.max() <= 0.05 and np.ptp(radius) > 0.01


def test_static_objects_do_not_move_within_a_block(train):
    static = slice(LAYOUT.slice("ball").stop, LAYOUT.size)
    for b in train.block_ids[:10]:
        rows = train.states[train.block == b, static]
        assert (rows == rows[0]).all()
    assert np.array_equal(train.states[1:200], train.next_states[0:199])


def test_forty_distinct_configurations_cover_every_event():
    names = [c.name for c in CONFIGS]
    assert len(names) == 40 == len(set(names))
    events = {c.event for c in CONFIGS}
    assert {"ramp-slide", "ramp-bounce", "floor-roll", "floor-bounce", "box-top-bounce",
            "box-top-roll", "box-side", "wall", "ceiling", "corner", "fly", "rattle-floor",
            "rattle-air"} <= events
    assert {c.box_side for c in CONFIGS} == {"left", "right"}


def test_configurations_follow_their_plans(train):
    # One block of each: what the ball touches first is what the name says.
    first_touch = {}
    for c in range(len(CONFIGS)):
        rows = train.contacts[(train.config == c) & (train.seed == 0)]
        touched = np.flatnonzero(rows.any(axis=0))
        first_touch[CONFIGS[c].name] = {LAYOUT.names[j] for j in touched}
    assert first_touch["box-right/fly-up-right"] == set()
    assert first_touch["box-left/corner-up-right"] == {"ceiling", "right_wall"}
    assert first_touch["box-right/wall-left"] == {"left_wall"}
    assert first_touch["box-left/rattle-floor-to-wall"] == {"floor", "box", "left_wall"}
    assert first_touch["box-right/box-side-roll-right"] == {"floor", "box"}
    assert first_touch["box-right/corner-down-right"] == {"floor", "right_wall"}


def test_layout_types_tell_surfaces_apart():
    types = {spec.name: spec.type for spec in LAYOUT}
    assert types == {"ball": "ball", "box": "box", "ramp": "ramp", "floor": "floor",
                     "ceiling": "ceiling", "left_wall": "wall", "right_wall": "wall"}
    assert LAYOUT.index("ball", "vx") == 5


def test_config_selection_by_pattern():
    assert len(select_configs("box-left/*")) == 20
    assert select_configs(["box-right/wall-left", CONFIGS[0]]) == [16, 0]


@pytest.mark.parametrize(
    "kwargs, message",
    [
        ({"seeds": [0], "configs": ["box-right/nowhere"]}, "unknown configuration"),
        ({"seeds": [0], "configs": ["box-right/ramp-slide-dwn"]}, "did you mean"),
        ({"seeds": [0], "configs": ["attic/*"]}, "no configuration matches"),
        ({"seeds": [0], "steps": -5}, "steps must be a positive integer"),
        ({"seeds": [0], "steps": 0}, "steps must be a positive integer"),
        ({"seeds": [0], "steps": 2.5}, "steps must be a positive integer"),
        ({"seeds": [-1]}, "non-negative"),
        ({"seeds": [1, 1]}, "given twice"),
        ({"seeds": []}, "no seeds"),
    ],
)
def test_bad_generate_arguments(kwargs, message):
    with pytest.raises(PhysicsError, match=message) as info:
        generate(**kwargs)
    assert isinstance(info.value, SceneError) and isinstance(info.value, FoilkitError)


def test_protocol_orders_and_seeds():
    p = protocol([0], [1], orders=3, configs=["box-left/floor-*"], steps=5)
    assert len(p.train.block_ids) == 4 and len(p.test.block_ids) == 4
    assert set(p.test.seed.tolist()) == {1}
    for order in p.orders:
        assert sorted(order.tolist()) == p.train.block_ids.tolist()
    data = p.ordered(2)
    assert data.block_ids.tolist() == p.orders[2].tolist()
    with pytest.raises(PhysicsError, match="both the training and the test"):
        protocol([0, 1], [1], configs=["box-left/floor-*"], steps=5)
    with pytest.raises(PhysicsError, match="repetition 3"):
        p.ordered(3)


def test_importing_the_package_does_not_import_pymunk():
    code = (
        "import sys, spatial, spatial.physics; "
        "ds = spatial.physics.Dataset; spatial.physics.table1(); "
        "assert 'pymunk' not in sys.modules, 'pymunk imported'"
    )
    subprocess.run([sys.executable, "-c", code], check=True)


def test_world_command_writes_a_dataset_and_prints_the_modes(tmp_path, capsys):
    from foilkit.cli import main
    from spatial.physics import Dataset

    out = tmp_path / "w.npz"
    assert main(["world", "--seeds", "0-1", "--configs", "box-left/wall-*", "--out", str(out),
                 "--quiet"]) == 0
    printed = capsys.readouterr().out
    assert "2 blocks, 400 steps" in printed
    assert "vx  vertical" in printed and "vy  flying" in printed
    assert len(Dataset.load(out)) == 400
    assert main(["world", "--seeds", "0", "--configs", "nowhere", "--out", str(out)]) == 1
    assert "unknown configuration 'nowhere'" in capsys.readouterr().err
    assert main(["world", "--seeds", "0"]) == 1
    capsys.readouterr()
    assert main(["world", "--summary", str(out)]) == 0
    assert capsys.readouterr().out.startswith(f"{out}: 2 blocks, 400 steps")
    assert main(["world", "--summary", str(tmp_path / "absent.npz")]) == 1
    assert "no such file" in capsys.readouterr().err


def test_friction_breaks_the_linear_modes():
    # The classifier is not vacuous: with friction the ball spins and the
    # ramp steps fit no Table 1 formula.
    from dataclasses import replace

    rough = generate([0], ["box-right/ramp-slide-*"], steps=50,
                     constants=replace(CONSTANTS, friction=0.5))
    assert rough.constants.friction == 0.5
    assert classify(rough).unmatched.mean() > 0.5


def test_engine_contacts_are_the_scene_contacts(train):
    # pymunk and the scene layer see one room: the ball touches an object in
    # the engine exactly when the scene graph says they are in contact.
    rng = np.random.default_rng(0)
    bounces = np.flatnonzero(classify(train).vx == MODES["vx"].index("vertical"))
    rows = np.concatenate([rng.choice(len(train), 300, replace=False), bounces[:60]])
    others = LAYOUT.names[1:]
    for i in rows:
        graph = train.scene(int(i)).graph
        scene_contacts = [graph["ball"][name]["contact"] for name in others]
        assert scene_contacts == train.contacts[i, 1:].tolist(), (i, train.config_name(int(i)))


FROZEN = "cb865a4ec3636ea05620e530bb4c40667e3ab5710db33cda887921c50065c8fe"


def test_the_protocol_is_frozen():
    # Held-out results hold only for the room they were measured on: a change to the
    # generator must bump PROTOCOL_VERSION, and the held-out sets be measured again.
    from spatial.physics import fingerprint

    assert fingerprint() == FROZEN, (
        "the room's generator changed: bump PROTOCOL_VERSION, re-run the held-out protocol "
        "(python -m bench.reproduce) and update FROZEN"
    )


def test_heldout_sets_are_disjoint_and_unseen():
    from spatial import physics
    from spatial.physics import DEVELOPMENT_SEEDS, HELDOUT, seed_status
    from spatial.physics.seeds import SEEN_BELOW

    assert callable(physics.protocol)  # not shadowed by the submodule of that name

    seen = {s for a, b in DEVELOPMENT_SEEDS.values() for s in (*a, *b)}
    heldout = [s for h in HELDOUT.values() for s in (*h.train, *h.test)]
    assert len(heldout) == len(set(heldout)) == 18
    assert not seen & set(heldout)
    assert min(heldout) >= SEEN_BELOW > max(seen)
    assert seed_status(HELDOUT["B"].test) == "heldout B"
    assert seed_status((0, 1, 2)) == "development"
