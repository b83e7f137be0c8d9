"""Which SWI-Prolog bridge: calls per second for a batch of 10,000 bound inputs.

    python -m bench.prolog_bridge      # writes bench/results/prolog_bridge.md

Compared on one machine in one run: foilkit's bridge (a persistent `swipl`
child process, foilkit/datalog/prolog.py) and pyswip (SWI-Prolog embedded through
ctypes), once a query per input and once all inputs in one `findall`. janus-swi
is not measured: it needs SWI-Prolog 9.1 or later, and Debian 12 ships 9.0.4.
Workloads: `succ(I, O)` for I in 0..9999, and `tail(L, T)` for lists of
0..49 integers (10,000 inputs). CPU is the Python process plus, for the child
process, the child's own CPU (from /proc); each figure is the median of 3.
"""

from __future__ import annotations

import os
import platform
import statistics
import time
from datetime import date
from pathlib import Path

from foilkit.fileio import atomic_write

ROOT = Path(__file__).resolve().parents[1]
RESULTS = ROOT / "bench" / "results" / "prolog_bridge.md"
N = 10_000
REPEATS = 3
BK = "tail([_|T],T).\n"


def _inputs(kind: str):
    from foilkit.language.terms import Const, ListTerm

    if kind == "succ":
        return [(i,) for i in range(N)]
    return [(ListTerm(tuple(Const(j) for j in range(i % 50))),) for i in range(N)]


def _child_cpu(pid: int) -> float:
    fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")


def run_child(kind: str) -> tuple[float, float, int]:
    from foilkit.datalog.prolog import Prolog

    rows = _inputs(kind)
    with Prolog() as engine:
        engine.load_text(BK)
        pid = engine._proc.pid
        cpu0, child0, t0 = time.process_time(), _child_cpu(pid), time.perf_counter()
        answers = engine.call(kind, 2, (0,), rows)
        wall = time.perf_counter() - t0
        cpu = time.process_time() - cpu0 + _child_cpu(pid) - child0
    return wall, cpu, sum(map(len, answers))


_PYSWIP = None


def _pyswip():
    global _PYSWIP
    if _PYSWIP is None:
        from pyswip import Prolog as PySwip

        _PYSWIP = PySwip()
        _PYSWIP.assertz("tail([_|T],T)")
    return _PYSWIP


def _text(row) -> str:
    from foilkit.datalog.prolog import value_text

    return value_text(row[0])


def run_pyswip(kind: str, batched: bool) -> tuple[float, float, int]:
    engine = _pyswip()
    texts = [_text(row) for row in _inputs(kind)]
    cpu0, t0 = time.process_time(), time.perf_counter()
    if batched:
        goal = f"findall(I-O, (member(I, [{','.join(texts)}]), {kind}(I, O)), R)"
        (result,) = list(engine.query(goal))
        found = len(result["R"])
    else:
        found = 0
        for text in texts:
            found += len(list(engine.query(f"{kind}({text}, O)")))
    return time.perf_counter() - t0, time.process_time() - cpu0, found


def main() -> None:
    rows = []
    for kind in ("succ", "tail"):
        bridges = [("foilkit child process", lambda k=kind: run_child(k))]
        try:
            _pyswip()
        except Exception as err:  # noqa: BLE001 - report what could not be measured
            print(f"pyswip unavailable: {err}")
        else:
            bridges += [
                ("pyswip, a query per input", lambda k=kind: run_pyswip(k, False)),
                ("pyswip, one findall", lambda k=kind: run_pyswip(k, True)),
            ]
        for name, fn in bridges:
            runs = [fn() for _ in range(REPEATS)]
            wall = statistics.median(r[0] for r in runs)
            cpu = statistics.median(r[1] for r in runs)
            answers = runs[0][2]
            rows.append((kind, name, wall, cpu, N / cpu, answers))
            print(f"{kind:5} {name:28} wall {wall:.3f} s  cpu {cpu:.3f} s  "
                  f"{N / cpu:,.0f} calls/CPU-s  answers {answers}")
    lines = [
        "# Prolog bridge: 10,000 bound inputs in one batch",
        "",
        f"Written by `python -m bench.prolog_bridge` on {date.today()}, {platform.node()}, "
        f"Python {platform.python_version()}, {os.cpu_count()} cores (shared, loaded). "
        "Median of 3; CPU includes the swipl child's own CPU for the child-process bridge.",
        "",
        "| workload | bridge | wall s | CPU s | calls per CPU s | answers |",
        "|---|---|---|---|---|---|",
    ]
    lines += [f"| {k} | {n} | {w:.3f} | {c:.3f} | {r:,.0f} | {a} |" for k, n, w, c, r, a in rows]
    atomic_write(RESULTS, "\n".join(lines) + "\n")
    print(f"wrote {RESULTS}")


if __name__ == "__main__":
    main()
