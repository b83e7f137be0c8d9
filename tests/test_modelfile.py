"""The ModalModel JSON file: identical predictions after loading, atomic saves, damaged files."""

from __future__ import annotations

import json
import os

import numpy as np
import pytest

import modal.modelfile as modelfile
from foilkit import Atom, Const
from modal import ModalError, ModalModel


def atom(pred: str, *args: str) -> Atom:
    return Atom(pred, tuple(Const(a) for a in args))


AIR = [atom("ball", "ball"), atom("floor", "floor")]
TOUCH = [*AIR, atom("intersect", "ball", "floor")]


def bouncing(n=500, seed=2):
    rng = np.random.default_rng(seed)
    X = np.column_stack([rng.uniform(0, 1, n), rng.uniform(-1, 1, n)])
    touching = rng.uniform(size=n) < 0.3
    hit = touching & (rng.uniform(size=n) < 0.7)
    X[hit, 1] = -rng.uniform(0.05, 1, int(hit.sum()))
    X[touching & ~hit, 1] = rng.uniform(0.05, 0.3, int((touching & ~hit).sum()))
    y = np.where(hit, -0.8 * X[:, 1], X[:, 1] - 0.1)
    facts = [TOUCH if t else AIR for t in touching]
    return X, y, facts


@pytest.fixture(scope="module")
def fitted():
    X, y, facts = bouncing()
    model = ModalModel("ball.v").fit(X, y, facts=facts, feature_names=["ball.y", "ball.v"])
    return model, X, facts


def test_loaded_model_predicts_prints_and_explains_the_same(fitted, tmp_path):
    model, X, facts = fitted
    path = tmp_path / "model.json"
    model.save(path)
    loaded = ModalModel.load(path)
    assert np.array_equal(loaded.predict(X, facts=facts), model.predict(X, facts=facts))
    assert np.array_equal(loaded.predict_mode(X, facts=facts), model.predict_mode(X, facts=facts))
    assert str(loaded) == str(model)
    assert loaded.explain(X[0], facts=facts[:1]) == model.explain(X[0], facts=facts[:1])
    assert loaded.get_params() == model.get_params()
    doc = json.loads(path.read_text())
    assert doc["format"] == "modal.ModalModel/1"
    assert any("intersect" in c for p in doc["classifier"]["pairs"] for c in p["clauses"])


def test_physics_model_keeps_its_layout(tmp_path):
    from spatial import physics

    ds = physics.generate([1], configs=["box-left/ramp-bounce-*", "box-left/fly-*"], steps=50)
    model = ModalModel("ball.vy", min_mode_size=20).fit(ds)
    model.save(tmp_path / "vy.json")
    loaded = ModalModel.load(tmp_path / "vy.json")
    assert loaded.layout_ == ds.layout
    assert np.array_equal(loaded.predict(ds), model.predict(ds))


def test_a_loaded_model_learns_on_as_the_saved_one(fitted, tmp_path):
    model, X, facts = fitted
    model.save(tmp_path / "m.json")
    loaded = ModalModel.load(tmp_path / "m.json")
    X0, y0, f0 = bouncing()
    online = ModalModel("ball.v").fit(X0, y0, facts=f0, feature_names=["ball.y", "ball.v"])
    X1, y1, f1 = bouncing(200, seed=3)
    for m in (loaded, online):
        m.partial_fit(X1, y1, facts=f1)
    assert loaded.n_examples_ == 700
    assert str(loaded) == str(online)
    assert np.array_equal(loaded.predict(X, facts=facts), online.predict(X, facts=facts))
    # A loaded model that has not learned yet keeps its training rows when saved again.
    ModalModel.load(tmp_path / "m.json").save(tmp_path / "again.json")
    again = ModalModel.load(tmp_path / "again.json").partial_fit(X1, y1, facts=f1)
    assert str(again) == str(online)


def test_a_model_saved_without_its_training_rows_does_not_learn_further(fitted, tmp_path):
    model, X, facts = fitted
    model.save(tmp_path / "m.json", save_training=False)
    assert json.loads((tmp_path / "m.json").read_text())["training"] is None
    loaded = ModalModel.load(tmp_path / "m.json")
    with pytest.raises(ModalError, match="saved without its training examples"):
        loaded.partial_fit(X, X[:, 1], facts=facts)


def test_training_rows_that_do_not_give_the_modes(fitted, tmp_path):
    model, X, facts = fitted
    path = tmp_path / "m.json"
    model.save(path)
    doc = json.loads(path.read_text())
    y = modelfile._unpack(doc["training"]["y"], "<f8") + 1.0
    doc["training"]["y"] = modelfile._pack(y)
    path.write_text(json.dumps(doc))
    with pytest.raises(ModalError, match="do not give the saved modes"):
        ModalModel.load(path).partial_fit(X, X[:, 1], facts=facts)


def test_failed_save_keeps_the_previous_file(fitted, tmp_path, monkeypatch):
    model, X, facts = fitted
    path = tmp_path / "model.json"
    model.save(path)
    before = path.read_bytes()

    def broken_replace(src, dst):
        raise OSError("disk full")

    monkeypatch.setattr(modelfile.os, "replace", broken_replace)
    with pytest.raises(ModalError, match="cannot write model file .*model.json: disk full"):
        model.save(path)
    monkeypatch.undo()
    assert path.read_bytes() == before
    assert os.listdir(tmp_path) == ["model.json"]


def test_serialisation_failing_midway_keeps_the_previous_file(fitted, tmp_path, monkeypatch):
    model, X, facts = fitted
    path = tmp_path / "model.json"
    model.save(path)
    before = path.read_bytes()
    original = modelfile.json.dumps
    calls = []

    def dumps(doc, **kw):
        calls.append(1)
        doc["classifier"]["pairs"][0]["stats"]["bad"] = object()  # not JSON
        return original(doc, **kw)

    monkeypatch.setattr(modelfile.json, "dumps", dumps)
    with pytest.raises(TypeError):
        model.save(path)
    monkeypatch.undo()
    assert calls and path.read_bytes() == before
    assert ModalModel.load(path).get_params() == model.get_params()


def test_a_write_interrupted_after_the_first_bytes_leaves_no_partial_file(fitted, tmp_path,
                                                                          monkeypatch):
    model, X, facts = fitted
    path = tmp_path / "model.json"
    model.save(path)
    before = path.read_bytes()

    def fsync(fd):
        raise OSError("I/O error")

    monkeypatch.setattr(modelfile.os, "fsync", fsync)
    with pytest.raises(ModalError, match="I/O error"):
        model.save(path)
    monkeypatch.undo()
    assert path.read_bytes() == before and os.listdir(tmp_path) == ["model.json"]


def test_saving_an_unfitted_model(tmp_path):
    with pytest.raises(ModalError, match="not fitted"):
        ModalModel("ball.v").save(tmp_path / "m.json")


def test_save_into_a_missing_directory(fitted, tmp_path):
    model, _, _ = fitted
    with pytest.raises(ModalError, match="cannot write model file"):
        model.save(tmp_path / "nowhere" / "m.json")


def _damage(path, change):
    doc = json.loads(path.read_text())
    change(doc)
    path.write_text(json.dumps(doc))


@pytest.mark.parametrize(
    ("change", "message"),
    [
        (lambda d: d.update(format="modal.ModalModel/9"), "format 'modal.ModalModel/9'"),
        (lambda d: d.pop("modes"), "KeyError: 'modes'"),
        (lambda d: d["modes"][0].update(coef=[1.0]), "coefficients"),
        (lambda d: d.update(target_column=17), "column 17"),
        (lambda d: d["params"].update(target="nothing"), "object.property"),
        (lambda d: d["classifier"]["pairs"][0].update(clauses=["mode(A) :- ("]),
         "not a saved mode classifier"),
        (lambda d: d["classifier"]["pairs"][0]["ldas"][0].update(coef="x"), "FisherLDA"),
        (lambda d: d["classifier"].update(n_features_in=5), "LDA has the wrong number"),
        (lambda d: d["training"].update(fact_rows="AAAAAA=="), "facts do not match"),
        (lambda d: d["training"].update(X="%%"), "damaged model file"),
        (lambda d: d["training"].update(columns=[99]), "column 99"),
    ],
)
def test_damaged_model_file_is_a_modal_error(fitted, tmp_path, change, message):
    model, _, _ = fitted
    path = tmp_path / "model.json"
    model.save(path)
    _damage(path, change)
    with pytest.raises(ModalError, match=message) as info:
        ModalModel.load(path)
    assert str(path) in str(info.value)


def test_truncated_foreign_and_missing_files(fitted, tmp_path):
    model, _, _ = fitted
    path = tmp_path / "model.json"
    model.save(path)
    text = path.read_text()
    path.write_text(text[: len(text) // 2])
    with pytest.raises(ModalError, match="not a complete model file"):
        ModalModel.load(path)
    path.write_bytes(b"\xff\xfe\x00binary")
    with pytest.raises(ModalError, match="not a text file"):
        ModalModel.load(path)
    path.write_text("[1, 2]")
    with pytest.raises(ModalError, match="a JSON object is expected"):
        ModalModel.load(path)
    with pytest.raises(ModalError, match="No such file"):
        ModalModel.load(tmp_path / "absent.json")
