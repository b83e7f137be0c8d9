"""Dynamics: several targets' models stepped together, rollouts, files and bad input."""

from __future__ import annotations

import json

import numpy as np
import pytest

from modal import Dynamics, ModalError, NotFittedError
from spatial import Layout, Scene
from spatial.physics import generate

CONFIGS = ["box-left/floor-bounce-left", "box-left/floor-bounce-right", "box-left/wall-right",
           "box-left/ramp-slide-down", "box-left/ramp-bounce-left", "box-right/wall-left",
           "box-right/floor-roll-left", "box-right/floor-bounce-right"]


@pytest.fixture(scope="module")
def room():
    train = generate([0, 1], configs=CONFIGS)
    test = generate([100], configs=CONFIGS, steps=300)
    return Dynamics().fit(train), train, test


def starts_and_truth(test):
    ids = test.block_ids
    starts = np.stack([test.states[test.block == b][0] for b in ids])
    truth = np.stack([np.vstack([test.states[test.block == b],
                                 test.next_states[test.block == b][-1:]]) for b in ids])
    return starts, truth


def test_positions_are_learned_as_one_mode_each(room):
    dyn = room[0]
    assert list(dyn.models_) == ["ball.vx", "ball.vy", "ball.x", "ball.y"]
    x, y = dyn.models_["ball.x"], dyn.models_["ball.y"]
    assert len(x.modes_) == 1 and len(y.modes_) == 1
    assert x.equation(0, tol=1e-12) == "x' = x + 0.0001*vx'"
    assert y.equation(0, tol=1e-12) == "y' = y + 0.0001*vy'"
    text = str(dyn)
    assert text.startswith("Dynamics of ball.vx, ball.vy, ball.x, ball.y")
    for target in dyn.models_:
        assert f"ModalModel of {target}'" in text
    assert "against mode" in text and "always" in text


def test_rollout_shapes_and_start(room):
    dyn, _, test = room
    starts, _ = starts_and_truth(test)
    one = dyn.rollout(starts[0], 5)
    assert one.shape == (6, starts.shape[1])
    assert np.array_equal(one[0], starts[0])
    many = dyn.rollout(starts, 5)
    assert many.shape == (len(starts), 6, starts.shape[1])
    assert np.array_equal(many[0], one)
    assert np.array_equal(dyn.step(starts[0]), one[1])
    assert np.array_equal(dyn.step(starts), many[:, 1])
    assert dyn.rollout(starts[0], 0).shape == (1, starts.shape[1])
    carried = [c for c in range(starts.shape[1]) if c not in dyn.target_columns_]
    assert len(carried) == starts.shape[1] - 4
    assert np.array_equal(many[:, :, carried], np.repeat(starts[:, None, carried], 6, axis=1))


def test_one_step_agrees_with_each_model_on_the_recorded_states(room):
    """The rollout's cached clause coverage decides as the models' own predict does."""
    dyn, _, test = room
    S = test.states[::7]
    nxt = dyn.step(S)
    lay = test.layout
    vx = dyn.models_["ball.vx"].predict(S, layout=lay)
    assert np.array_equal(nxt[:, lay.index("ball", "vx")], vx)
    facts = dyn._facts(None, S, None)["ball"]
    vy = dyn.models_["ball.vy"].predict(np.column_stack([S, vx]), facts=facts)
    assert np.array_equal(nxt[:, lay.index("ball", "vy")], vy)


def test_rollout_follows_the_simulator(room):
    dyn, _, test = room
    starts, truth = starts_and_truth(test)
    path = dyn.rollout(starts, 100)
    lay = test.layout
    cols = [lay.index("ball", "x"), lay.index("ball", "y")]
    err = np.abs(path[:, :, cols] - truth[:, :101, cols]).max(axis=(1, 2))
    # Most test blocks are followed to rounding for 100 steps (mistakes are whole modes).
    assert (err < 1e-9).sum() >= len(starts) - 2


def test_rollout_is_the_models_stepped_on_facts_from_scratch(room, monkeypatch):
    """The rollout's fact sets at every step are those of each predicted scene made
    from scratch, and its path is each model's own predict on them, bit for bit."""
    import spatial

    dyn, _, test = room
    starts, _ = starts_and_truth(test)
    lay = test.layout
    seen = []
    call = spatial.FactStream.__call__

    def record(self, states):
        got = call(self, states)
        seen.append((states.copy(), got))
        return got

    monkeypatch.setattr(spatial.FactStream, "__call__", record)
    path = dyn.rollout(starts, 60)
    monkeypatch.undo()
    assert len(seen) == 60
    for t, (states, got) in enumerate(seen):
        assert np.array_equal(states, path[:, t])
        scratch = [spatial.facts(Scene.from_state(row, lay), "ball") for row in states]
        assert got == scratch
        assert [list(g) for g in got] == [list(s) for s in scratch]
    S = starts
    for t in range(60):
        facts = [spatial.facts(Scene.from_state(row, lay), "ball") for row in S]
        Z, nxt = S, S.copy()
        for col, model in zip(dyn.target_columns_, dyn.models_.values(), strict=True):
            value = model.predict(Z, facts=facts)
            Z = np.column_stack([Z, value])
            nxt[:, col] = value
        S = nxt
        assert np.array_equal(S, path[:, t + 1]), t


def test_a_scene_and_another_object_order(room):
    dyn, _, test = room
    start = test.states[0]
    expected = dyn.rollout(start, 20)
    scene = Scene.from_state(start, test.layout)
    assert np.array_equal(dyn.rollout(scene, 20), expected)
    turned = Layout(list(reversed(test.layout.objects)))
    perm = [test.layout.index(o, p) for o, p in turned.columns]
    path = dyn.rollout(start[perm], 20, layout=turned)
    assert np.array_equal(path, expected[:, perm])


def test_save_and_load_roll_out_the_same(room, tmp_path):
    dyn, _, test = room
    path = tmp_path / "room.json"
    dyn.save(path)
    again = Dynamics.load(path)
    assert str(again) == str(dyn)
    starts, _ = starts_and_truth(test)
    assert np.array_equal(again.rollout(starts, 50), dyn.rollout(starts, 50))
    assert json.loads(path.read_text())["format"] == "modal.Dynamics/1"


def test_a_failed_save_keeps_the_old_file(room, tmp_path, monkeypatch):
    dyn = room[0]
    path = tmp_path / "room.json"
    path.write_text("old")

    def broken(*args):
        raise OSError("disk full")

    monkeypatch.setattr("os.replace", broken)
    with pytest.raises(ModalError, match="cannot write dynamics file .*room.json: disk full"):
        dyn.save(path)
    assert path.read_text() == "old"
    assert [p.name for p in tmp_path.iterdir()] == ["room.json"]


def test_damaged_files(room, tmp_path):
    dyn = room[0]
    with pytest.raises(ModalError, match="missing.json: cannot read dynamics file: No such file"):
        Dynamics.load(tmp_path / "missing.json")
    with pytest.raises(ModalError, match="no such directory"):
        dyn.save(tmp_path / "nowhere" / "room.json")
    good = tmp_path / "good.json"
    dyn.save(good)
    text = good.read_text()
    cut = tmp_path / "cut.json"
    cut.write_text(text[: len(text) // 2])
    with pytest.raises(ModalError, match="not a complete dynamics file"):
        Dynamics.load(cut)
    other = tmp_path / "other.json"
    other.write_text(json.dumps({"format": "modal.ModalModel/1"}))
    with pytest.raises(ModalError, match="not a dynamics file"):
        Dynamics.load(other)
    doc = json.loads(text)
    doc["models"] = doc["models"][:2]
    short = tmp_path / "short.json"
    short.write_text(json.dumps(doc))
    with pytest.raises(ModalError, match="damaged dynamics file"):
        Dynamics.load(short)
    doc = json.loads(text)
    doc["models"][2], doc["models"][3] = doc["models"][3], doc["models"][2]
    swapped = tmp_path / "swapped.json"
    swapped.write_text(json.dumps(doc))
    with pytest.raises(ModalError, match="model of ball.x"):
        Dynamics.load(swapped)
    binary = tmp_path / "binary.json"
    binary.write_bytes(b"\xff\xfe\x00")
    with pytest.raises(ModalError, match="binary.json: not a text file"):
        Dynamics.load(binary)


def test_bad_targets_and_parameters(room):
    train = room[1]
    with pytest.raises(ModalError, match="not a column"):
        Dynamics(["ball.vz"]).fit(train)
    with pytest.raises(ModalError, match="given twice"):
        Dynamics(["ball.vx", "ball.vx"]).fit(train)
    with pytest.raises(ModalError, match="object.property"):
        Dynamics(["vx"]).fit(train)
    with pytest.raises(ModalError, match="non-empty list"):
        Dynamics("ball.vx").fit(train)
    with pytest.raises(ModalError, match="not a target"):
        Dynamics(["ball.vx"], target_params={"ball.vy": {}}).fit(train)
    with pytest.raises(ModalError, match="model parameters of ball.vx"):
        Dynamics(["ball.vx"], model_params={"colour": 3}).fit(train)


def test_bad_rollouts(room):
    dyn, train, test = room
    with pytest.raises(NotFittedError):
        Dynamics().rollout(test.states[0], 3)
    with pytest.raises(ModalError, match="int >= 0"):
        dyn.rollout(test.states[0], -1)
    with pytest.raises(ModalError, match="int >= 0"):
        dyn.rollout(test.states[0], 2.5)
    with pytest.raises(ModalError, match="37 columns"):
        dyn.rollout(test.states[0][:30], 3)
    with pytest.raises(ModalError, match="bad start state"):
        dyn.rollout(np.full(37, np.nan), 3)
    with pytest.raises(ModalError, match="one vector or a"):
        dyn.rollout(np.zeros((2, 2, 37)), 3)
    other = Layout([("ball", "ball", 1.0, ("vx", "vy"))])
    with pytest.raises(ModalError, match="does not describe"):
        dyn.rollout(np.zeros(7), 3, layout=other)
    with pytest.raises(ModalError, match="layout must be"):
        dyn.rollout(test.states[0], 3, layout="room")


def test_arrays_and_online_updates(room):
    dyn, train, _ = room
    lay = train.layout
    with pytest.raises(ModalError, match="layout="):
        Dynamics().fit(train.states, train.next_states)
    with pytest.raises(ModalError, match="must both be"):
        Dynamics().fit(train.states, train.next_states[:5], layout=lay)
    first = train.blocks(train.block_ids[:8])
    rest = train.blocks(train.block_ids[8:])
    online = Dynamics().fit(first.states, first.next_states, layout=lay).partial_fit(rest)
    assert online.models_["ball.x"].n_examples_ == len(train)
    assert str(online.models_["ball.x"]) == str(dyn.models_["ball.x"])


# -- the rollout command ----------------------------------------------------------------


def rollout_command(*argv: str) -> int:
    """`foilkit rollout ...` through its register/run functions (the installed entry
    points may predate the command)."""
    import argparse

    from modal.cli import register_rollout

    parser = argparse.ArgumentParser(prog="foilkit")
    register_rollout(parser.add_subparsers(dest="command"))
    args = parser.parse_args(["rollout", *argv])
    return args.func(args)


def test_rollout_command_writes_both_paths(room, tmp_path, capsys):
    dyn = room[0]
    dyn.save(tmp_path / "room.json")
    out, png = tmp_path / "traj.npz", tmp_path / "traj.png"
    code = rollout_command(str(tmp_path / "room.json"), "--start", "box-left/wall-right:100",
                           "--steps", "60", "--out", str(out), "--plot", str(png))
    assert code == 0
    shown = capsys.readouterr().out
    assert shown.startswith("rolled box-left/wall-right:100 forward 60 steps")
    assert "mm at step 60" in shown
    with np.load(out) as data:
        predicted, simulated = data["predicted"], data["simulated"]
        assert predicted.shape == simulated.shape == (61, 37)
        assert np.array_equal(predicted, dyn.rollout(simulated[0], 60))
        assert list(data["labels"][:2]) == ["ball.x", "ball.y"]
        assert json.loads(data["meta"].item())["start"] == "box-left/wall-right:100"
    test = room[2]
    rows = np.flatnonzero(test.config == test.config_names.index("box-left/wall-right"))
    assert np.array_equal(simulated[:60], test.states[rows][:60])
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["room.json", "traj.npz", "traj.png"]


def test_rollout_command_takes_a_block_of_a_dataset(room, tmp_path, capsys):
    dyn, _, test = room
    dyn.save(tmp_path / "room.json")
    test.save(tmp_path / "test.npz")
    out = tmp_path / "traj.npz"
    assert rollout_command(str(tmp_path / "room.json"), "--start", "3", "--data",
                           str(tmp_path / "test.npz"), "--steps", "40", "--out", str(out),
                           "--quiet") == 0
    assert capsys.readouterr().out == ""
    with np.load(out) as data:
        assert np.array_equal(data["simulated"][:40], test.states[test.block == 3][:40])


def test_rollout_command_bad_input(room, tmp_path):
    from spatial.physics import PhysicsError

    dyn = room[0]
    model = str(tmp_path / "room.json")
    dyn.save(model)
    out = str(tmp_path / "t.npz")
    with pytest.raises(ModalError, match="CONFIG:SEED"):
        rollout_command(model, "--start", "box-left/wall-right", "--out", out)
    with pytest.raises(ModalError, match="seed must be an integer"):
        rollout_command(model, "--start", "box-left/wall-right:x", "--out", out)
    with pytest.raises(PhysicsError, match="unknown configuration"):
        rollout_command(model, "--start", "box-left/wal-right:3", "--out", out)
    with pytest.raises(ModalError, match="No such file"):
        rollout_command(str(tmp_path / "none.json"), "--start", "box-left/wall-right:3",
                        "--out", out)
    room[2].save(tmp_path / "test.npz")
    with pytest.raises(ModalError, match="has no block 99"):
        rollout_command(model, "--start", "99", "--data", str(tmp_path / "test.npz"),
                        "--out", out)
    with pytest.raises(ModalError, match="takes a block id"):
        rollout_command(model, "--start", "box-left/wall-right:3", "--data",
                        str(tmp_path / "test.npz"), "--out", out)
    with pytest.raises(SystemExit):
        rollout_command(model, "--start", "box-left/wall-right:3", "--steps", "0", "--out", out)


def test_a_loaded_dynamics_learns_on(room, tmp_path):
    _, train, _ = room
    first = train.blocks(train.block_ids[:10])
    rest = train.blocks(train.block_ids[10:])
    saved = Dynamics().fit(first)
    saved.save(tmp_path / "room.json")
    loaded = Dynamics.load(tmp_path / "room.json").partial_fit(rest)
    saved.partial_fit(rest)
    assert str(loaded) == str(saved)
    start = train.states[:3]
    assert np.array_equal(loaded.rollout(start, 30), saved.rollout(start, 30))
