"""Bad input, part 4: interrupts and limits. Each test feeds one case and checks the outcome.

Handled here:
- `FOIL(time_limit=S)`: every phase checks the deadline (clause growing, clause pruning,
  theory pruning, the later recursive passes) and returns within 1.2 x S + 1 s with the best
  theory so far and `timed_out_` true; a recursive target's flat pass takes at most half
  of the limit, so the recursive pass still runs; flat clauses cut short that cannot be
  evaluated over the whole domain leave the positives as the recursive pass's lookup
  (`learn --time-limit 20` on bench.limits' dag300 failed with a join-limit error);
- memory: the non-linear closure of a 1,000-node chain (once 4.7 GB) stays under 200 MB;
  a clause's coverage table is cut to its distinct bindings past 1M rows (the same cover);
  a learned clause whose whole model is 16 million rows (`q(A,B,C,D) :- e(A,B),
  e(C,D)` over 4,000 edges took 6 GB, then a MemoryError) is judged top-down from the
  examples past `fixpoint.MODEL_LIMIT` rows; `evaluate(max_rows=N)` is the Datalog
  engine's budget, a DatalogError `row_limit` naming the rule;
- Ctrl-C during `foilkit reproduce`, to the main process or to its whole process group:
  it stops within 2 s, ends its workers, prints one line, exits 130 and leaves no output;
- an interrupt while `reproduce` computes or writes into a folder holding an older run: the
  folder still holds the older run, whole; a finished run replaces it whole.
"""

import importlib.util
import os
import signal
import subprocess
import sys
import time
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest

from foilkit import FOIL, DatalogError, FactBase, FoilkitError, Task, evaluate
from foilkit.facts.bindings import Lit
from foilkit.learning import covering as covering_module
from foilkit.learning import fixpoint
from foilkit.learning import foil as foil_module
from foilkit.learning.theory import Theory

ROOT = Path(__file__).resolve().parents[1]


def dag_task(n: int, p: float, seed: int = 0) -> Task:
    """Reachability in a random DAG: `reach(X,Y)` for every path, closed-world negatives."""
    rng = np.random.default_rng(seed)
    edges = [(f"n{i}", f"n{j}") for i in range(n) for j in range(i + 1, n) if rng.random() < p]
    succ: dict[str, list[str]] = {}
    for a, b in edges:
        succ.setdefault(a, []).append(b)
    pos = set()
    for i in range(n):
        stack, seen = [f"n{i}"], set()
        while stack:
            for y in succ.get(stack.pop(), []):
                if y not in seen:
                    seen.add(y)
                    stack.append(y)
        pos |= {(f"n{i}", y) for y in seen}
    bk = FactBase()
    bk.add_tuples("edge", edges, arity=2)
    return Task(bk, "reach", 2, pos=sorted(pos))


def test_a_tiny_time_limit_returns_in_time_with_timed_out_set():
    task = dag_task(60, 0.08)
    limit = 0.05
    start = time.perf_counter()
    model = FOIL(time_limit=limit).fit(task)
    assert time.perf_counter() - start <= 1.2 * limit + 1
    assert model.timed_out_ and model.seconds_ <= 1.2 * limit + 1


def test_the_deadline_stops_pruning_and_the_later_passes(monkeypatch):
    """Time runs out the moment the first covering pass ends: nothing after it runs."""
    task = dag_task(40, 0.1)
    full = FOIL().fit(task)
    assert not full.timed_out_ and len(full.theory_)
    covers, original = [], covering_module.Covering._cover

    def cover_then_expire(self, *args):
        clauses = original(self, *args)
        covers.append(len(clauses))
        self._deadline = time.perf_counter() - 1
        return clauses

    monkeypatch.setattr(covering_module.Covering, "_cover", cover_then_expire)
    pruned = []
    real_prune = covering_module.prune_theory

    def prune(problem, clauses, grow, out_of_time):
        assert out_of_time()
        pruned.append(len(clauses))
        return real_prune(problem, clauses, grow, out_of_time)

    monkeypatch.setattr(covering_module, "prune_theory", prune)
    model = FOIL().fit(task)
    assert model.timed_out_
    assert len(covers) == 1, "the recursive passes ran after the deadline"
    assert pruned == covers and len(model.theory_) == covers[0]


def test_flat_clauses_too_costly_to_complete_leave_the_positives_to_look_up(monkeypatch):
    """dag300 under `--time-limit 20`: the flat pass stopped with a clause whose head
    variable only a negated literal binds; the Datalog engine refused it, top-down over
    every node pair passed CALL_LIMIT, and `foilkit learn` failed with that error."""
    task = dag_task(40, 0.1)

    def too_costly(*args):
        raise FoilkitError("literal edge/2 would join 3866883 bindings into 5973229 rows")

    monkeypatch.setattr(covering_module, "least_model", too_costly)
    model = FOIL().fit(task)
    assert model.theory_.score(task)["accuracy"] == 1.0


class _TickingClock:
    """A clock that advances 1 ms at every reading: deadlines fall at the same step of
    learning on any machine."""

    def __init__(self) -> None:
        self.now = 0.0

    def perf_counter(self) -> float:
        self.now += 0.001
        return self.now


def test_a_time_limit_leaves_the_recursive_pass_its_share(monkeypatch):
    """Reachability's flat pass adds one clause per path length: given the whole time limit,
    it used it all and `reach(A,B) :- edge(A,C), reach(C,B)` was never tried."""
    task = dag_task(50, 0.1)
    clock = _TickingClock()
    monkeypatch.setattr(foil_module, "time", clock)
    monkeypatch.setattr(covering_module, "time", clock)
    model = FOIL(time_limit=0.04).fit(task)
    assert model.timed_out_
    assert {str(c) for c in model.theory_.clauses} & {
        "reach(A,B) :- edge(A,C), reach(C,B).", "reach(A,B) :- edge(C,B), reach(A,C)."}
    assert model.theory_.score(task)["accuracy"] == 1.0


# -- memory ---------------------------------------------------------------------------


def _pairs_task(n: int) -> Task:
    """q(A,B,C,D) holds for two edges: its clause's whole model is (2n)**2 rows."""
    rng = np.random.default_rng(0)
    edges = [(f"c{a}", f"c{b}") for a, b in rng.integers(0, n, (2 * n, 2))]
    bk = FactBase()
    bk.add_tuples("e", edges, arity=2)
    pos = [(a, b, c, d) for (a, b), (c, d) in zip(edges[:200], edges[200:400], strict=True)]
    return Task(bk, "q", 4, pos=pos)


def test_a_clause_with_a_huge_model_is_learned_in_bounded_memory():
    import tracemalloc

    task = _pairs_task(2000)  # the clause's model: 16 million rows of 4 columns
    tracemalloc.start()
    try:
        model = FOIL().fit(task)
        score = model.theory_.score(task)
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert str(model.theory_) == "q(A,B,C,D) :- e(A,B), e(C,D)."
    assert score["tp"] == 200 and score["fp"] == 0
    assert peak < 400 << 20, f"peak {peak >> 20} MB"


def test_the_non_linear_closure_of_a_1000_node_chain_stays_small():
    """tc(X,Z) :- tc(X,Y), tc(Y,Z): 499,500 answers. At 3438d7e the process peaked at
    4,699 MB (bench/results/limits.md); joins are now cut into pieces of bounded size."""
    import tracemalloc

    text = "".join(f"e({i},{i + 1}).\n" for i in range(999))
    tracemalloc.start()
    try:
        got = evaluate(text + "tc(X,Y) :- e(X,Y).\ntc(X,Z) :- tc(X,Y), tc(Y,Z).\n")
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert got.count("tc", 2) == 499_500
    assert peak < 200 << 20, f"peak {peak >> 20} MB"


@pytest.mark.parametrize("body", [
    [Lit("edge", (0, 2)), Lit("edge", (2, 3)), Lit("edge", (3, 4)), Lit("edge", (4, 1))],
    [Lit("edge", (0, 2)), Lit("edge", (2, 3)), Lit("edge", (3, 1), negated=True),
     Lit("edge", (3, 4)), Lit("edge", (4, 1))],
    [Lit("edge", (0, 2)), Lit("edge", (3, 2)), Lit("edge", (3, 1))],
], ids=["chain", "negation", "fork"])
def test_coverage_cut_to_distinct_bindings_is_the_same(monkeypatch, body):
    """A coverage table over `bindings._DISTINCT_ROWS` rows keeps one row per example and
    value of the variables later literals read (dag300's long edge/2 chains: 2.0 -> 1.1
    GB peak): cut at every step, each example is covered as before."""
    from foilkit.facts import bindings
    from foilkit.learning.problem import build_problem

    task = dag_task(60, 0.1)
    whole = build_problem(task, negatives="auto", max_negatives=2000, recursion=False, seed=0)
    expected = bindings.body_covers(whole.store, whole.examples, body)
    assert 0 < expected.sum() < len(expected)
    monkeypatch.setattr(bindings, "_DISTINCT_ROWS", 0)
    cut = build_problem(task, negatives="auto", max_negatives=2000, recursion=False, seed=0)
    assert bindings.body_covers(cut.store, cut.examples, body).tolist() == expected.tolist()


def test_top_down_past_the_model_limit_gives_the_same_answers(monkeypatch):
    task = dag_task(40, 0.1)
    theory = Theory.from_text("reach(A,B) :- edge(A,B).\nreach(A,B) :- edge(A,C), reach(C,B).\n")
    examples = task.pos + [(b, a) for a, b in task.pos]
    whole = theory.covers(examples, task.background)
    learned = str(FOIL().fit(task).theory_)
    monkeypatch.setattr(fixpoint, "MODEL_LIMIT", 10)
    assert theory.covers(examples, task.background).tolist() == whole.tolist()
    assert str(FOIL().fit(task).theory_) == learned


def test_evaluate_stops_at_its_row_budget_naming_the_rule():
    program = "e(1,2). e(2,3). e(3,4). e(4,5).\np(X,Y) :- e(X,Y).\np(X,Z) :- p(X,Y), e(Y,Z).\n"
    assert evaluate(program, max_rows=10).count("p", 2) == 10
    with pytest.raises(DatalogError, match="p/2 would hold over max_rows=9 rows") as info:
        evaluate(program, max_rows=9)
    assert info.value.code == "row_limit" and "p(X,Z) :- p(X,Y), e(Y,Z)." in str(info.value)


# -- Ctrl-C during reproduce ----------------------------------------------------------


def _children(pid: int) -> list[int]:
    try:
        text = Path(f"/proc/{pid}/task/{pid}/children").read_text()
    except OSError:
        return []
    return [int(x) for x in text.split()]


def _cmdline(pid: int) -> bytes:
    try:
        return Path(f"/proc/{pid}/cmdline").read_bytes()
    except OSError:
        return b""


def _alive(pid: int) -> bool:
    try:
        state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
    except OSError:
        return False
    return state != "Z"


@pytest.mark.skipif(not Path("/proc/self/task").exists(), reason="needs Linux /proc")
@pytest.mark.skipif(
    any(importlib.util.find_spec(m) is None for m in ("shapely", "scipy", "pymunk", "sklearn")),
    reason="foilkit reproduce needs the modal, physics and ml extras",
)
@pytest.mark.parametrize("to_group", [False, True], ids=["main-process", "process-group"])
def test_ctrl_c_during_reproduce_stops_at_once(tmp_path, to_group):
    out = tmp_path / "run"
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    proc = subprocess.Popen(
        [sys.executable, "-m", "foilkit.cli", "reproduce", "--quick", "--jobs", "2", "--quiet",
         "--out", str(out)],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env,
        start_new_session=True,
    )
    try:
        deadline = time.monotonic() + 120
        while len(_children(proc.pid)) < 3 and time.monotonic() < deadline:
            assert proc.poll() is None, proc.communicate()
            time.sleep(0.1)
        workers = [pid for pid in _children(proc.pid) if b"spawn_main" in _cmdline(pid)]
        assert len(workers) == 2, "the workers never started"
        time.sleep(1.5)  # let them take tasks
        sent = time.monotonic()
        if to_group:
            os.killpg(proc.pid, signal.SIGINT)
        else:
            proc.send_signal(signal.SIGINT)
        stdout, stderr = proc.communicate(timeout=30)
        took = time.monotonic() - sent
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
    assert proc.returncode == 130, stderr
    assert took <= 2, f"took {took:.1f} s to stop"
    assert stderr.strip().splitlines() == ["interrupted"] and stdout == ""
    assert not any(_alive(w) for w in workers)
    assert os.listdir(tmp_path) == []


_OLD_RUN = {name: f"old {name}\n" for name in
            ("results.json", "table1.md", "report.md", "fig5.png", "fig6.png")}


def _older_run(folder: Path) -> None:
    folder.mkdir()
    for name, text in _OLD_RUN.items():
        (folder / name).write_text(text)


def _folder(folder: Path) -> dict[str, str]:
    return {p.name: p.read_text() for p in folder.iterdir()}


@pytest.mark.skipif(importlib.util.find_spec("scipy") is None, reason="needs the modal extra")
@pytest.mark.parametrize("when", ["computing", "writing"])
def test_an_interrupted_reproduce_keeps_the_older_run_whole(tmp_path, monkeypatch, capsys, when):
    """Ctrl-C while the run computes, or after it has written fig5.png of the new run: --out
    still holds the older run, file for file, and nothing is left beside it."""
    from foilkit.cli import main
    from modal import experiment, report

    out = tmp_path / "run"
    _older_run(out)

    def interrupted_run(*args, **kwargs):
        if when == "computing":
            raise KeyboardInterrupt
        return SimpleNamespace(seconds=0.0, errors=[])

    def half_write(results, folder, figures=True):
        (Path(folder) / "fig5.png").write_text("new fig5\n")
        raise KeyboardInterrupt

    monkeypatch.setattr(experiment, "run", interrupted_run)
    monkeypatch.setattr(report, "write", half_write)
    assert main(["reproduce", "--quick", "--quiet", "--out", str(out)]) == 130
    assert capsys.readouterr().err == "interrupted\n"
    assert _folder(out) == _OLD_RUN and os.listdir(tmp_path) == ["run"]


@pytest.mark.skipif(importlib.util.find_spec("scipy") is None, reason="needs the modal extra")
def test_a_finished_reproduce_replaces_the_older_run_whole(tmp_path, monkeypatch):
    from foilkit.cli import main
    from modal import experiment, report

    out = tmp_path / "run"
    _older_run(out)
    (out / "fig6.png").unlink()  # the new run writes a file the older one lacked

    def write_all(results, folder, figures=True):
        for name in _OLD_RUN:
            (Path(folder) / name).write_text(f"new {name}\n")
        return [Path(folder) / name for name in _OLD_RUN]

    monkeypatch.setattr(experiment, "run", lambda *a, **k: SimpleNamespace(seconds=0.0, errors=[]))
    monkeypatch.setattr(report, "write", write_all)
    assert main(["reproduce", "--quick", "--quiet", "--out", str(out)]) == 0
    assert _folder(out) == {name: f"new {name}\n" for name in _OLD_RUN}
    assert os.listdir(tmp_path) == ["run"]
