"""The reproduction on joblib's backends (`experiment.run(backend=...)`, `foilkit reproduce
--backend`): a small protocol gives exactly the results of one process on a local Dask
cluster of two workers and on Ray (loky runs the same code as these, through
`foilkit.learning.parallel.run_each`); bad choices are named in one line."""

from __future__ import annotations

import dataclasses
import importlib.util
import sys

import pytest

from foilkit.cli import main
from modal import experiment, experiment_context
from modal.errors import ModalError
from modal.experiment import Results, Settings

# One order and one curve point of the tiny protocol: every kind of task, in seconds.
SMALL = dataclasses.replace(Settings.tiny(), orders=1, points=(8,), steps=80, name="small")


def _measured(results: Results) -> dict:
    """Everything a run measured but its times."""
    return {f.name: getattr(results, f.name) for f in dataclasses.fields(Results)
            if f.name not in ("timing", "seconds")}


def _has_context() -> bool:
    return experiment_context.worker_context() is not None


@pytest.fixture(scope="module")
def one_process():
    results = experiment.run(SMALL, jobs=1)
    assert not results.errors and results.model_available
    return _measured(results)


def test_a_local_dask_cluster_of_two_workers_gives_the_same_results(one_process):
    distributed = pytest.importorskip("distributed", reason="extra 'dask'")
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=None) as cluster, \
            distributed.Client(cluster) as client:
        results = experiment.run(SMALL, jobs=2, backend="dask")
        # The cluster's workers ran the tasks (they hold the run's context), not this process.
        assert any(client.run(_has_context).values())
    assert _measured(results) == one_process
    assert results.timing["backend"] == "dask"


def test_ray_gives_the_same_results(one_process):
    pytest.importorskip("ray", reason="extra 'ray'")
    import ray

    ray.init(num_cpus=2, include_dashboard=False, log_to_driver=False)
    try:
        results = experiment.run(SMALL, jobs=2, backend="ray")
    finally:
        ray.shutdown()
    assert _measured(results) == one_process


def test_an_unknown_backend_is_refused_before_any_work(monkeypatch):
    monkeypatch.setattr(experiment, "build_context", lambda *a: pytest.fail("simulated"))
    with pytest.raises(ModalError, match="unknown backend 'spark': choose one of processes, "
                                         "loky, dask, ray"):
        experiment.run(SMALL, jobs=2, backend="spark")


def test_cli_backend_choices(capsys):
    with pytest.raises(SystemExit) as exit:
        main(["reproduce", "--backend", "spark"])
    assert exit.value.code == 2
    assert "invalid choice: 'spark'" in capsys.readouterr().err


def test_cli_missing_dask_is_one_line(monkeypatch, tmp_path, capsys):
    monkeypatch.setattr(Settings, "quick", classmethod(lambda cls, seed=0: SMALL))
    monkeypatch.setattr(importlib.util, "find_spec", lambda name: None)
    monkeypatch.setitem(sys.modules, "distributed", None)  # no cluster is started either
    code = main(["reproduce", "--quick", "--quiet", "--jobs", "2", "--backend", "dask",
                 "--out", str(tmp_path / "run")])
    assert code == 1
    err = capsys.readouterr().err
    assert err.startswith("foilkit reproduce: the dask backend needs joblib, distributed")
    assert "pip install 'foilkit[dask]'" in err and "Traceback" not in err
    assert not (tmp_path / "run").exists()
