"""End to end: `foilkit reproduce` on a tiny protocol writes every file with the promised schema."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from foilkit.cli import main
from modal import experiment, experiment_tasks, report
from modal.errors import ModalError
from modal.experiment import Settings

FILES = ("table1.md", "fig5.png", "fig6.png", "results.json", "report.md")


@pytest.fixture(scope="module")
def tiny_run(tmp_path_factory):
    """The tiny protocol run once, in two worker processes, and written out."""
    out = tmp_path_factory.mktemp("reproduce")
    results = experiment.run(Settings.tiny(), jobs=2)
    report.write(results, out)
    return out, json.loads((out / "results.json").read_text())


def _check_band(band, n, lo=None, hi=None):
    assert set(band) >= {"median", "p5", "p95"}
    for key in ("median", "p5", "p95"):
        assert len(band[key]) == n
        assert all(math.isfinite(v) for v in band[key])
    for p5, med, p95 in zip(band["p5"], band["median"], band["p95"], strict=True):
        assert p5 <= med <= p95
        if lo is not None:
            assert lo <= p5 and p95 <= hi


def test_every_file_is_written(tiny_run):
    out, _ = tiny_run
    for name in FILES:
        assert (out / name).stat().st_size > 0, name
    for name in ("fig5.png", "fig6.png"):
        assert (out / name).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert not [p for p in out.iterdir() if p.name.startswith(".")], "temporary files left"


def test_results_json_schema(tiny_run):
    _, data = tiny_run
    blocks = list(Settings.tiny().points)
    has_model = data["model_available"]
    assert has_model == (experiment.model_class() is not None)
    for model in ("vx", "vy"):
        fig = data["fig5"][model]
        assert fig["blocks"] == blocks
        _check_band(fig["lwr"], len(blocks), 0.0, math.inf)
        if has_model:
            _check_band(fig["mm"], len(blocks), 0.0, math.inf)
        else:
            assert fig["mm"] is None
    for cond in ("vx_all", "vx_hard", "vy_all"):
        fig = data["fig6"][cond]
        assert fig["blocks"] == blocks
        for clf in ("svm", "nn"):
            _check_band(fig[clf], len(blocks), 0.0, 1.0)
        if has_model:
            _check_band(fig["foil"], len(blocks), 0.0, 1.0)
        else:
            assert fig["foil"] is None
    assert data["seconds"] > 0
    assert data["settings"]["points"] == blocks
    assert data["versions"]["numpy"] == np.__version__
    assert data["seeds"]["train"] == [0] and data["seeds"]["test"] == [100]
    orders = data["seeds"]["orders"]
    assert len(orders) == Settings.tiny().orders
    assert all(sorted(o) == sorted(orders[0]) for o in orders)
    assert data["timing"]["parts"]["lwr predict"]["cpu"] > 0
    budget = data["baselines"]["svm_budget"]
    assert (budget["max_train"], budget["max_iter"]) == (6000, 50_000)
    # Figure 6's SVM per curve point and model, plus the four quadratic and RBF variants.
    assert budget["fits"] >= 2 * len(blocks) + 8
    assert budget["sampled"] == 0 and budget["most_rows"] < 6000


def test_table1_rows(tiny_run):
    out, data = tiny_run
    ideal = [row for row in data["table1"] if row["mode"] is not None]
    assert [(r["model"], r["mode"]) for r in ideal] == [
        ("vx", "flat"), ("vx", "ramp"), ("vx", "vertical"),
        ("vy", "flat"), ("vy", "flying"), ("vy", "ramp"),
    ]
    for row in data["table1"]:
        assert {"model", "ideal", "learned"} <= set(row)
    assert ideal[1]["ideal"] == "0.638·vx − 0.724·vy + 3.92e-4"
    text = (out / "table1.md").read_text()
    for row in ideal:
        assert row["title"] in text
    if data["model_available"]:
        # Free flight and the flat x mode are learned from a single block of flight.
        flat = ideal[0]
        assert flat["orders_found"] == flat["orders_run"] == len(flat["by_order"])
        assert flat["max_error"] < 1e-3


def test_report_has_the_three_results(tiny_run):
    out, data = tiny_run
    text = (out / "report.md").read_text()
    for heading in ("## Table 1", "## Figure 5", "## Figure 6", "## Where the time went"):
        assert heading in text
    assert "8.38e-04" in text or "0.000838" in text
    if not data["model_available"]:
        assert "The modal model is not done" in text


def test_cli_gives_the_same_numbers_in_one_process(tiny_run, tmp_path, monkeypatch, capsys):
    _, data = tiny_run
    monkeypatch.setattr(Settings, "quick", classmethod(lambda cls, seed=0: Settings.tiny(seed)))
    code = main(["reproduce", "--quick", "--out", str(tmp_path), "--jobs", "1"])
    assert code == 0
    assert "wrote" in capsys.readouterr().out
    again = json.loads((tmp_path / "results.json").read_text())
    # Worker processes run BLAS on one thread; rounding may differ in the last bits.
    for fig, part in (("fig5", "vx"), ("fig5", "vy"), ("fig6", "vx_all"), ("fig6", "vx_hard"),
                      ("fig6", "vy_all")):
        for curve, band in data[fig][part].items():
            if isinstance(band, dict):
                np.testing.assert_allclose(again[fig][part][curve]["runs"], band["runs"],
                                           rtol=1e-9, err_msg=f"{fig} {part} {curve}")
    key = [(r["model"], r["mode"], r.get("orders_found")) for r in data["table1"]]
    assert [(r["model"], r["mode"], r.get("orders_found")) for r in again["table1"]] == key


@pytest.mark.parametrize("args", [["--jobs", "0"], ["--jobs", "two"], ["--seed", "-1"]])
def test_cli_rejects_bad_options(args, capsys):
    with pytest.raises(SystemExit) as exc:
        main(["reproduce", *args])
    assert exc.value.code == 2
    assert "must be" in capsys.readouterr().err


def test_cli_reports_an_unwritable_output_folder(tmp_path, monkeypatch, capsys):
    blocker = tmp_path / "file"
    blocker.write_text("not a folder")
    monkeypatch.setattr(experiment, "run", lambda *a, **k: pytest.fail("ran before the check"))
    code = main(["reproduce", "--out", str(blocker / "out"), "--quiet"])
    assert code == 1
    assert "output folder" in capsys.readouterr().err


@pytest.mark.parametrize(
    ("change", "message"),
    [
        ({"points": (8, 4)}, "points must increase"),
        ({"points": (0, 4)}, "positive training-block counts"),
        ({"points": ()}, "positive training-block counts"),
        ({"orders": 0}, "orders must be a positive integer"),
        ({"lwr_k": 0}, "lwr_k must be a positive integer"),
    ],
)
def test_bad_settings_are_refused(change, message):
    settings = experiment.Settings(**{**Settings.tiny().__dict__, **change})
    with pytest.raises(ModalError, match=message):
        experiment.run(settings, jobs=1)


def test_points_beyond_the_protocol_are_refused():
    settings = experiment.Settings(**{**Settings.tiny().__dict__, "points": (4, 9)})
    with pytest.raises(ModalError, match="asks for 9 training blocks but the protocol has 8"):
        experiment.run(settings, jobs=1)


def test_jobs_must_be_positive():
    with pytest.raises(ModalError, match="jobs must be a positive integer"):
        experiment.run(Settings.tiny(), jobs=0)


def test_a_pick_is_right_when_its_mode_fits_as_well_as_the_best():
    candidates = np.array([[0.0, 0.0, 1.0], [1.0, 2.0, 3.0], [1.0, 2.0, 3.0]])
    y = np.array([0.0, 2.0, 2.0])
    picks = np.array([1, 1, -1])
    assert experiment.correct_picks(candidates, y, picks).tolist() == [True, True, False]
    assert not experiment.correct_picks(np.zeros((2, 0)), np.zeros(2), np.zeros(2)).any()


def test_learned_modes_are_matched_to_table1_or_listed_as_irregular():
    ramp = {"coefficients": {"ball.vx": 0.6380, "ball.vy": -0.7240}, "intercept": 3.92e-4,
            "members": 50}
    odd = {"coefficients": {"ball.vx": 0.496, "ball.vy": -1.01}, "intercept": 3.92e-4,
           "members": 41}
    rows = report.match_table1([{"vx": [ramp, odd], "vy": []}], experiment_constants())
    by_mode = {(r["model"], r["mode"]): r for r in rows}
    assert by_mode["vx", "ramp"]["orders_found"] == 1
    assert by_mode["vx", "ramp"]["max_error"] < 1e-3
    assert by_mode["vx", "vertical"]["learned"] is None
    irregular = [r for r in rows if r["mode"] is None]
    assert len(irregular) == 1 and irregular[0]["learned"] is odd


def experiment_constants():
    from spatial.physics import CONSTANTS

    return CONSTANTS


def test_formulas_read_like_table1():
    assert report.formula({"ball.vx": 0.6380, "ball.vy": -0.7240}, 3.92e-4) == (
        "0.638·vx − 0.724·vy + 3.92e-4"
    )
    assert report.formula({"ball.vy": 1.0}, -9.8e-4) == "vy − 9.8e-4"
    assert report.formula({}, 0.0) == "0"
    assert report.formula({"box.x": 2e-5, "ball.vx": -0.81}, 0.0) == "−0.81·vx + 2e-5·box.x"


def test_a_failed_write_keeps_the_previous_file(tmp_path):
    target = tmp_path / "results.json"
    target.write_text("old")
    with pytest.raises(UnicodeEncodeError):
        report.atomic_write(target, "new \ud800")
    assert target.read_text() == "old"
    assert [p.name for p in tmp_path.iterdir()] == ["results.json"]


def test_docstring_examples_run():
    import doctest

    for module in (experiment, report):
        assert doctest.testmod(module).failed == 0


def test_a_finished_run_redraws_from_its_results_file(tiny_run, tmp_path):
    out, data = tiny_run
    paths = report.render(data, tmp_path)
    assert sorted(p.name for p in paths) == sorted(FILES)
    for name in ("report.md", "table1.md", "results.json"):
        assert (tmp_path / name).read_text() == (out / name).read_text()


class _BrokenModel:
    def __init__(self, target, seed=0, **params):
        self.target = target

    def fit(self, data, facts=None):
        raise RuntimeError("boom in fit")


def test_a_failing_model_keeps_the_baselines_and_says_so(tmp_path, monkeypatch, capsys):
    micro = experiment.Settings(**{**Settings.tiny().__dict__, "points": (4,)})
    monkeypatch.setattr(Settings, "quick", classmethod(lambda cls, seed=0: micro))
    for module in (experiment, experiment_tasks):
        monkeypatch.setattr(module, "model_class", lambda: _BrokenModel)
    code = main(["reproduce", "--quick", "--out", str(tmp_path), "--jobs", "1"])
    assert code == 1
    assert "the model failed" in capsys.readouterr().err
    data = json.loads((tmp_path / "results.json").read_text())
    assert not data["model_available"]
    assert any("boom in fit" in e for e in data["errors"])
    assert data["fig5"]["vx"]["mm"] is None and data["fig5"]["vx"]["lwr"] is not None
    assert "The modal model is not done:** it failed" in (tmp_path / "report.md").read_text()


def test_a_model_failing_in_one_order_is_reported_over_the_others(tmp_path, monkeypatch, capsys):
    real = experiment.model_class()
    if real is None:
        pytest.fail("modal.model.ModalModel is missing")
    failures = []

    class Flaky(real):
        def fit(self, data, *args, **kwargs):
            if self.target == "ball.vx" and not failures:
                failures.append(1)
                raise RuntimeError("boom once")
            return super().fit(data, *args, **kwargs)

    micro = experiment.Settings(**{**Settings.tiny().__dict__, "points": (4,)})
    monkeypatch.setattr(Settings, "quick", classmethod(lambda cls, seed=0: micro))
    for module in (experiment, experiment_tasks):
        monkeypatch.setattr(module, "model_class", lambda: Flaky)
    assert main(["reproduce", "--quick", "--out", str(tmp_path), "--jobs", "1"]) == 1
    assert "boom once" in capsys.readouterr().err
    data = json.loads((tmp_path / "results.json").read_text())
    assert data["model_available"]
    assert data["model_orders"] == {"vx": [1], "vy": [0, 1]}
    assert data["fig5"]["vx"]["mm"]["orders"] == 1 and data["fig5"]["vy"]["mm"]["orders"] == 2
    assert data["fig5"]["vx"]["lwr"]["orders"] == 2
    flat = next(r for r in data["table1"] if (r["model"], r["mode"]) == ("vx", "flat"))
    assert flat["orders_run"] == 1 and flat["by_order"][0] is None
    assert "failed in some runs" in (tmp_path / "report.md").read_text()


def test_results_record_the_frozen_protocol(tiny_run):
    from spatial.physics import PROTOCOL_VERSION, fingerprint

    _, data = tiny_run
    seeds = data["seeds"]
    assert seeds["protocol_version"] == PROTOCOL_VERSION
    assert seeds["protocol_hash"] == fingerprint()
    assert seeds["status"] == "development"
    assert seeds["train"] == [0] and seeds["test"] == [100]


def test_heldout_settings_use_the_heldout_seeds():
    from spatial.physics import HELDOUT

    s = Settings.heldout("C")
    assert (s.train_seeds, s.test_seeds) == (HELDOUT["C"].train, HELDOUT["C"].test)
    assert experiment.protocol_record(s)["status"] == "heldout C"
    with pytest.raises(ModalError, match="no held-out seed set 'D'"):
        Settings.heldout("D")
