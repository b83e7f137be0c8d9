"""Learning several targets side by side (foilkit.learning.parallel, `foilkit learn --jobs`): the
same theories as one at a time, on every backend; bad choices named."""

from __future__ import annotations

import importlib.util

import pytest

from foilkit import FOIL, ParallelError, fit_each
from foilkit.cli import main
from foilkit.learning.parallel import run_each
from foilkit.learning.task import read_tasks
from tests.shared_data import DATA, require

HINTON = DATA / "foil6" / "hinton.d"  # 12 targets


def _square(x: int) -> int:
    return x * x


def _fail_on_three(x: int) -> int:
    if x == 3:
        raise ValueError("three")
    return x


@pytest.fixture(scope="module")
def hinton():
    tasks = read_tasks(require(HINTON))
    return tasks, [str(FOIL().fit(task).theory_) for task in tasks]


def test_one_job_is_a_plain_loop():
    assert run_each(_square, range(5)) == [0, 1, 4, 9, 16]
    assert run_each(_square, []) == []


@pytest.mark.skipif(importlib.util.find_spec("joblib") is None, reason="extra 'parallel'")
def test_processes_keep_the_order_and_raise_the_jobs_error():
    assert run_each(_square, range(7), jobs=2) == [x * x for x in range(7)]
    with pytest.raises(ValueError, match="three"):
        run_each(_fail_on_three, range(5), jobs=2)


@pytest.mark.skipif(importlib.util.find_spec("joblib") is None, reason="extra 'parallel'")
def test_fit_each_on_processes_learns_what_a_loop_learns(hinton):
    tasks, expected = hinton
    estimator = FOIL()
    models = fit_each(estimator, tasks, jobs=2)
    assert [str(m.theory_) for m in models] == expected
    assert not hasattr(estimator, "theory_")  # each job fits a copy


def test_a_local_dask_cluster_learns_the_same_theories(hinton):
    pytest.importorskip("distributed", reason="extra 'dask'")
    tasks, expected = hinton
    models = fit_each(FOIL(), tasks, jobs=2, backend="dask")
    assert [str(m.theory_) for m in models] == expected


def test_a_running_dask_client_is_used(hinton):
    distributed = pytest.importorskip("distributed", reason="extra 'dask'")
    tasks, expected = hinton
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=None) as cluster, \
            distributed.Client(cluster) as client:
        models = fit_each(FOIL(), tasks[:4], jobs=2, backend="dask")
        assert [str(m.theory_) for m in models] == expected[:4]
        assert distributed.Client.current() is client


@pytest.mark.parametrize("kwargs, message", [
    ({"backend": "spark"}, "unknown backend 'spark'"),
    ({"jobs": 0}, "jobs must be a positive integer, not 0"),
    ({"jobs": 2.5}, "jobs must be a positive integer, not 2.5"),
])
def test_bad_choices_are_named(kwargs, message):
    with pytest.raises(ParallelError, match=message):
        run_each(_square, range(3), **kwargs)


@pytest.mark.parametrize("backend, extra", [("loky", "parallel"), ("dask", "dask"),
                                            ("ray", "ray")])
def test_a_backend_not_installed_names_its_extra(monkeypatch, backend, extra):
    monkeypatch.setattr(importlib.util, "find_spec", lambda name: None)
    with pytest.raises(ParallelError, match=rf"pip install 'foilkit\[{extra}\]'"):
        run_each(_square, range(3), jobs=2, backend=backend)


@pytest.mark.skipif(importlib.util.find_spec("joblib") is None, reason="extra 'parallel'")
def test_cli_jobs_prints_the_theories_of_one_job(capsys):
    path = str(require(HINTON))
    assert main(["learn", path, "--quiet"]) == 0
    one = capsys.readouterr().out
    assert main(["learn", path, "--quiet", "--jobs", "2"]) == 0
    assert capsys.readouterr().out == one
    assert one.count(":-") >= 12


def test_cli_bad_jobs_is_a_usage_error(capsys):
    with pytest.raises(SystemExit) as exit:
        main(["learn", "--example", "grandparent", "--jobs", "0"])
    assert exit.value.code == 2
    assert "--jobs: must be a positive integer, not '0'" in capsys.readouterr().err


def test_cli_missing_backend_is_one_line(monkeypatch, capsys):
    monkeypatch.setattr(importlib.util, "find_spec", lambda name: None)
    assert main(["learn", str(require(HINTON)), "--quiet", "--jobs", "2", "--backend", "ray"]) == 1
    err = capsys.readouterr().err
    assert err.startswith("foilkit learn: the ray backend needs joblib, ray")
    assert "Traceback" not in err
