"""Datalog benchmark: foilkit's API and CLI side by side with DuckDB and Soufflé.

    python -m bench.datalog                           # everything, writes bench/results/datalog.md
    python -m bench.datalog --only chain1k join3      # some workloads, printed only
    python -m bench.datalog --souffle PATH/souffle    # Soufflé not on PATH

The workloads and their seeded generators are in bench/datalog_workloads.py.
Every measurement is one fresh process per engine and workload, one run
(the machine is shared: CPU seconds, not wall, are the figure to read), with
the process's CPU seconds (user + system) and peak resident memory from
`wait4`. Engines and what each process does:

- foilkit API: `read_facts_files` reads the tab-separated facts Soufflé reads
  (the load1m workload instead reads the Prolog text with `read_facts`), the
  rules are parsed from text, `evaluate`, `FactBase.count`. It also reports the
  CPU seconds of `evaluate` alone (in-process), so imports do not hide the engine.
  (Until 2026-12-25 14:30 UTC numpy read the CSV files here, in bench code.)
- foilkit CLI: `python -m foilkit.cli datalog RULES.pl --facts REL.facts ...
  --query 'out(...)'`, the facts from the same files as the API, its answers
  written to a file; "CLI, text" is the same on one Prolog file of facts and
  rules (PROGRAM.pl). The target compares the first with the API.
- DuckDB (`SET threads=1`): `read_csv` into tables, then a recursive CTE, or
  for the non-linear closure and points-to (which one CTE cannot say) a
  semi-naive loop of SQL statements; in-process seconds of the query part.
- Soufflé interpreted (`souffle -j1`) and compiled (`souffle -o`, then the
  binary with `-j1`; the C++ compile is timed apart and not counted), on
  tab-separated facts; only when a `souffle` binary is on PATH or given.

Answer counts must agree across engines (the report says where they do not).
Also measured: FactBase memory for 1,000,000 binary facts, and the two
conformance files kept out of the per-commit tests (LUBM, hmmer).
"""

from __future__ import annotations

# A child process imports only what it measures (plus this module): the harness's
# own modules (argparse, subprocess, platform, datetime) load in the parent.
import json
import os
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
DATA = ROOT / "bench" / "_data" / "datalog"
RESULTS = ROOT / "bench" / "results" / "datalog.md"
TIMEOUT = 60.0


def _workloads():
    from bench.datalog_workloads import WORKLOADS

    return WORKLOADS


#: Workloads whose facts every foilkit engine reads from Prolog text.
TEXT_FACTS = frozenset({"load1m"})


def data_dir(name: str) -> Path:
    """The workload's files, generated once: REL.csv, REL.facts (tab-separated)
    and REL.pl per input relation, program.pl (facts and rules, for the CLI),
    rules.pl (the rules alone) and program.dl (Soufflé)."""
    folder = DATA / name
    if (folder / "program.pl").exists():
        if not (folder / "rules.pl").exists():
            (folder / "rules.pl").write_text(_workloads()[name].rules)
        return folder
    import numpy as np

    from foilkit.fileio import atomic_write

    w = _workloads()[name]
    folder.mkdir(parents=True, exist_ok=True)
    facts = w.facts()
    for rel, rows in facts.items():
        header = ",".join(f"c{i}" for i in range(rows.shape[1]))
        np.savetxt(folder / f"{rel}.csv", rows, fmt="%d", delimiter=",", header=header, comments="")
        np.savetxt(folder / f"{rel}.facts", rows, fmt="%d", delimiter="\t")
        np.savetxt(folder / f"{rel}.pl", rows, fmt=f"{rel}({','.join(['%d'] * rows.shape[1])}).")
    (folder / "program.dl").write_text(w.souffle())
    (folder / "rules.pl").write_text(w.rules)

    def program(out) -> None:
        for rel, rows in facts.items():
            np.savetxt(out, rows, fmt=f"{rel}({','.join(['%d'] * rows.shape[1])}).")
        out.write(w.rules.encode("utf-8"))

    # program.pl comes last and whole: its presence marks a complete folder.
    atomic_write(folder / "program.pl", program, what="workload program")
    return folder


# -- children: one engine, one workload, a fresh process ---------------------------------


def child_foilkit(name: str) -> dict:
    import foilkit

    w = _workloads()[name]
    clock = time.process_time
    t0 = clock()
    folder = data_dir(name)
    if name in TEXT_FACTS:
        facts = foilkit.read_facts(folder / "edge.pl")
    else:
        facts = foilkit.read_facts_files([folder / f"{rel}.facts" for rel in w.inputs])
    t1 = clock()
    program = foilkit.parse_program(w.rules)
    result = foilkit.evaluate(program, facts)
    count = result.count(w.output, w.arity)
    return {"count": count, "load": t1 - t0, "eval": clock() - t1}


def child_duckdb(name: str) -> dict:
    import duckdb

    from bench.datalog_workloads import SQL_LOOPS

    w = _workloads()[name]
    folder = data_dir(name)
    clock = time.process_time
    t0 = clock()
    con = duckdb.connect()
    con.execute("SET threads=1")
    for rel, arity in w.inputs.items():
        columns = ", ".join(f"'c{i}': 'INTEGER'" for i in range(arity))
        con.execute(
            f"CREATE TABLE {rel} AS SELECT * FROM read_csv('{folder / rel}.csv', "
            f"header=true, columns={{{columns}}})"
        )
    t1 = clock()
    if w.sql in SQL_LOOPS:
        setup, step, grown, total = SQL_LOOPS[w.sql]
        for statement in setup:
            con.execute(statement)
        while True:
            for statement in step:
                con.execute(statement)
            if not con.execute(grown).fetchone()[0]:
                break
        count = con.execute(total).fetchone()[0]
    else:
        count = con.execute(w.sql).fetchone()[0]
    return {"count": count, "load": t1 - t0, "eval": clock() - t1}


CHILDREN = {"foilkit": child_foilkit, "duckdb": child_duckdb}


def child_factbase(n: int) -> dict:
    """Peak memory of a FactBase holding n binary facts over n/10 atom constants."""
    import random
    import resource

    from foilkit import FactBase

    base = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    rng = random.Random(5)
    nodes = [f"n{i}" for i in range(n // 10)]
    fb = FactBase()
    t0 = time.perf_counter()
    fb.add_tuples("edge", ((rng.choice(nodes), rng.choice(nodes)) for _ in range(n)), arity=2)
    rows = fb.count("edge", 2)
    fb.index("edge", 2, (0,))
    seconds = time.perf_counter() - t0
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    return {"rows": rows, "seconds": seconds, "import_kb": base, "peak_kb": peak}


def child_conformance(stems: list[str]) -> dict:
    sys.path.insert(0, str(ROOT))
    from datalog_conformance import YamlTestRunner

    from tests.conformance_adapter import FoilkitEvaluator, case_files, load_cases

    runner = YamlTestRunner(FoilkitEvaluator())
    out = {}
    for path in case_files(stems):
        t0 = time.perf_counter()
        cases = load_cases(path)
        t1 = time.perf_counter()
        failed = []
        for case in cases:
            try:
                runner.run_test_case(case)
            except Exception as err:  # noqa: BLE001 - reported, not raised
                failed.append(f"{case.name}: {str(err)[:200]}")
        out[path.stem] = {
            "cases": len(cases),
            "failed": failed,
            "load_s": t1 - t0,
            "eval_s": time.perf_counter() - t1,
        }
    return out


def _child_env() -> dict[str, str]:
    """The environment of a child: bytecode cached as in any normal installation,
    and single-threaded BLAS.

    This machine sets PYTHONDONTWRITEBYTECODE, which makes every process
    recompile foilkit from source (~0.1 s); a pip-installed package would have
    its .pyc files. They go to bench/_data/pycache, not into the source tree.
    numpy's OpenBLAS starts a thread pool at import whose threads spin for ~0.1 s
    of CPU on the other core; no engine here uses BLAS, so every child runs with
    OPENBLAS_NUM_THREADS=1.
    """
    env = dict(os.environ)
    env.pop("PYTHONDONTWRITEBYTECODE", None)
    env["PYTHONPYCACHEPREFIX"] = str(ROOT / "bench" / "_data" / "pycache")
    env["OPENBLAS_NUM_THREADS"] = "1"
    return env


#: Address space of a foilkit process (RLIMIT_AS): one that needs more fails with a
#: MemoryError, reported as an error, instead of taking the shared machine down.
FOILKIT_MEMORY = 12 << 30


def _cap_memory() -> None:
    import resource

    resource.setrlimit(resource.RLIMIT_AS, (FOILKIT_MEMORY, FOILKIT_MEMORY))


def run_process(
    cmd: list[str], timeout: float = TIMEOUT, stdout=None, env=None, capped: bool = False
) -> dict:
    """Run `cmd`; wall seconds, CPU seconds and peak RSS (MB) of the process, its output.

    The peak comes from GNU time when there is one: a process forked from this harness
    starts from the harness's own RSS high-water mark, which survives exec, so wait4's
    ru_maxrss is at least the harness's size whatever the command uses.
    """
    import signal
    import subprocess
    import tempfile

    from bench.peer_systems import gnu_time_peak, under_gnu_time

    with tempfile.NamedTemporaryFile(mode="r", suffix=".time") as usage_file:
        cmd = under_gnu_time(cmd, usage_file.name)
        t0 = time.perf_counter()
        proc = subprocess.Popen(
            cmd,
            cwd=ROOT,
            env=env if env is not None else _child_env(),
            stdout=stdout or subprocess.PIPE,
            stderr=subprocess.PIPE,
            preexec_fn=_cap_memory if capped else None,
            start_new_session=True,
        )
        deadline = t0 + timeout
        while True:
            pid, status, usage = os.wait4(proc.pid, os.WNOHANG)
            if pid:
                break
            if time.perf_counter() > deadline:
                os.killpg(proc.pid, signal.SIGKILL)
                os.wait4(proc.pid, 0)
                return {"timeout": True, "seconds": timeout}
            time.sleep(0.005)
        seconds = time.perf_counter() - t0
        out = proc.stdout.read().decode() if proc.stdout else ""
        err = proc.stderr.read().decode()
        noted = usage_file.read()
        mb = gnu_time_peak(noted, usage.ru_maxrss)
    code = os.waitstatus_to_exitcode(status)
    if code != 0:
        lines = err.strip().splitlines()
        killed = code < 0 or "terminated by signal" in noted
        return {"error": ("killed: " if killed else "") + (lines[-1] if lines else "failed"),
                "mb": mb}
    return {"seconds": seconds, "cpu": usage.ru_utime + usage.ru_stime, "mb": mb, "out": out}


def run_child(args: list[str], timeout: float = TIMEOUT) -> dict:
    """`python -m bench.datalog --child ...`, its JSON answer under "result"."""
    run = run_process(
        [sys.executable, "-m", "bench.datalog", "--child", *args],
        timeout,
        capped=args[0] != "duckdb",
    )
    if "out" in run:
        run["result"] = json.loads(run.pop("out"))
    return run


def run_cli(name: str, text: bool = False) -> dict:
    """The CLI, answers of the output predicate written to a file: on rules.pl with
    the facts from the files the API reads, or (`text`) on program.pl alone."""
    w = _workloads()[name]
    folder = data_dir(name)
    variables = ",".join(f"V{i}" for i in range(w.arity))
    if text or name in TEXT_FACTS:
        inputs = [str(folder / "program.pl")]
    else:
        inputs = [str(folder / "rules.pl")]
        for rel in w.inputs:
            inputs += ["--facts", str(folder / f"{rel}.facts")]
    out = DATA / "cli-answers.txt"
    with open(out, "w") as f:
        run = run_process(
            [sys.executable, "-m", "foilkit.cli", "datalog", *inputs,
             "--query", f"{w.output}({variables})"],
            stdout=f,
            capped=True,
        )
    if "cpu" in run:
        with open(out, "rb") as f:
            run["result"] = {
                "count": sum(chunk.count(b"\n") for chunk in iter(lambda: f.read(1 << 24), b""))
            }
    out.unlink()
    return run


def _souffle_count(text: str) -> int:
    return int(text.split()[-1])


def run_souffle(name: str, souffle: str, compiled: bool) -> dict:
    folder = data_dir(name)
    if not compiled:
        run = run_process(
            [souffle, "-j1", "-F", str(folder), "-D", str(folder), str(folder / "program.dl")]
        )
    else:
        exe = folder / "program-souffle"
        if not exe.exists():
            build = run_process([souffle, "-o", str(exe), str(folder / "program.dl")], 900)
            if "error" in build or "timeout" in build:
                return build
        run = run_process([str(exe), "-j1", "-F", str(folder), "-D", str(folder)])
    if "out" in run:
        run["result"] = {"count": _souffle_count(run.pop("out"))}
    return run


# -- the report --------------------------------------------------------------------------


def _cached_souffle() -> str | None:
    """Soufflé as ../shared/reference/peers.md builds it, in the peers' cache folder."""
    from bench.peer_systems import CACHE

    binary = CACHE / "souffle" / "bin" / "souffle"
    return str(binary) if binary.exists() else None


def _machine(souffle: str | None) -> str:
    # Versions from the metadata: importing the engines here would grow this process,
    # and Linux reports a child's peak RSS as at least its parent's size at the fork.
    import platform
    import subprocess
    from datetime import UTC, datetime
    from importlib.metadata import version

    free = subprocess.run(["free", "-h"], capture_output=True, text=True).stdout.strip()
    mem = free.splitlines()[1].split()[1] if free else "?"
    peer = "Soufflé: not found"
    if souffle:
        text = subprocess.run([souffle, "--version"], capture_output=True, text=True).stdout
        # Soufflé frames its version between lines of dashes.
        line = next((x for x in text.splitlines() if x.startswith("Version:")), "Version: ?")
        peer = "Soufflé " + line.removeprefix("Version:").strip()
    return (
        f"{datetime.now(UTC):%Y-%m-%d %H:%M} UTC; {os.cpu_count()} cores (`nproc`), "
        f"{mem} RAM (`free -h`); Python {platform.python_version()}, numpy {version('numpy')}, "
        f"DuckDB {version('duckdb')}, {peer}; load average at start {os.getloadavg()[0]:.1f}"
    )


ENGINES = ("foilkit", "cli", "cli-text", "duckdb", "souffle", "souffle-compiled")
TITLES = {
    "foilkit": "foilkit API",
    "cli": "foilkit CLI",
    "cli-text": "foilkit CLI, text",
    "duckdb": "DuckDB",
    "souffle": "Soufflé interp.",
    "souffle-compiled": "Soufflé compiled",
}


def _warm_up() -> None:
    """One unmeasured run of each Python engine, which fills the bytecode cache."""
    marker = ROOT / "bench" / "_data" / "pycache" / "warm-datalog"
    if not marker.exists():
        run_child(["foilkit", "chain1k"])
        run_child(["duckdb", "chain1k"])
        run_cli("chain1k")
        marker.parent.mkdir(parents=True, exist_ok=True)
        marker.touch()


def measure(name: str, souffle: str | None, engines: tuple[str, ...]) -> dict[str, dict]:
    data_dir(name)
    _warm_up()
    runs: dict[str, dict] = {}
    for engine in ENGINES:
        if engine not in engines or (engine.startswith("souffle") and not souffle):
            runs[engine] = {"skipped": True}
        elif engine.startswith("souffle"):
            runs[engine] = run_souffle(name, souffle, engine == "souffle-compiled")
        elif engine in ("cli", "cli-text"):
            runs[engine] = run_cli(name, text=engine == "cli-text")
        else:
            runs[engine] = run_child([engine, name])
        print(name, engine, runs[engine], flush=True)
    return runs


def _cpu(run: dict) -> str:
    if "timeout" in run:
        return f"> {TIMEOUT:.0f} s"
    if "skipped" in run:
        return "–"
    if "error" in run:
        return f"error ({run['error'][:60]}, {run.get('mb', 0):.0f} MB)"
    inner = run["result"].get("eval")
    return f"{run['cpu']:.2f}" + (f" ({inner:.2f})" if inner is not None else "")


def _verdicts(name: str, runs: dict[str, dict]) -> list[str]:
    """The issue's targets for one workload, judged on CPU seconds and peak MB."""
    ok = {e: r for e, r in runs.items() if "cpu" in r}
    fk = ok.get("foilkit")
    if fk is None:
        return ["foilkit API did not finish"]
    out = []
    # Only the peers this run measured are named: a verdict never covers one that did not run.
    best = [e for e in ("duckdb", "souffle") if e in ok]
    if best:
        top = min(ok[e]["cpu"] for e in best)
        out.append(
            f"API ≤ best of {'/'.join(TITLES[e] for e in best)} ({top:.2f}): "
            f"{'yes' if fk['cpu'] <= top else 'no'}"
        )
    if "souffle-compiled" in ok:
        c = ok["souffle-compiled"]["cpu"]
        if _workloads()[name].recursive:
            out.append(f"≤ compiled Soufflé ({c:.2f}): {'yes' if fk['cpu'] <= c else 'no'}")
        out.append(f"≤ 2× compiled Soufflé: {'yes' if fk['cpu'] <= 2 * c else 'no'}")
    peers = [e for e in ("duckdb", "souffle", "souffle-compiled") if e in ok]
    if peers:
        least = min(peers, key=lambda e: ok[e]["mb"])
        out.append(
            f"memory ≤ 2× best peer ({TITLES[least]}, {ok[least]['mb']:.0f} MB): "
            f"{'yes' if fk['mb'] <= 2 * ok[least]['mb'] else 'no'}"
        )
    if "cli" in ok:
        out.append(f"CLI ≤ 1.5× API: {'yes' if ok['cli']['cpu'] <= 1.5 * fk['cpu'] else 'no'}")
    return out


def bench_engines(
    names: list[str], souffle: str | None, engines: tuple[str, ...] = ENGINES
) -> tuple[list[str], list[str]]:
    head = " | ".join(f"{TITLES[e]} CPU s" for e in ENGINES)
    mb = " | ".join(f"{TITLES[e]} MB" for e in ENGINES)
    lines = [
        f"| workload | answers | {head} | {mb} |",
        "|---|---|" + "---|" * (2 * len(ENGINES)),
    ]
    notes, problems = [], []
    for name in names:
        runs = measure(name, souffle, engines)
        counts = {e: r["result"]["count"] for e, r in runs.items() if "result" in r}
        if len(set(counts.values())) > 1:
            problems.append(f"{name}: engines disagree on the answer count: {counts}")
        answers = f"{counts.get('foilkit', next(iter(counts.values()), 0)):,}" if counts else "?"
        cells = [_cpu(runs[e]) for e in ENGINES]
        cells += [f"{runs[e]['mb']:.0f}" if "cpu" in runs[e] else "–" for e in ENGINES]
        lines.append(f"| {name} | {answers} | " + " | ".join(cells) + " |")
        notes.append(f"- {name}: " + "; ".join(_verdicts(name, runs)) + ".")
        for engine, run in runs.items():
            if "error" in run:
                problems.append(f"{name} {engine}: {run['error']}")
    return lines + [""] + notes, problems


def run_as_child(kind: str, *rest: str) -> int:
    """`--child KIND ARGS...`: one measurement, its result printed as JSON."""
    if kind == "factbase":
        result = child_factbase(int(rest[0]))
    elif kind == "conformance":
        result = child_conformance(list(rest))
    else:
        result = CHILDREN[kind](rest[0])
    print(json.dumps(result))
    return 0


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    if argv[:1] == ["--child"] and len(argv) > 1:
        return run_as_child(*argv[1:])
    import argparse
    import shutil

    from foilkit.fileio import atomic_write

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--only", nargs="+", choices=sorted(_workloads()), help="workloads")
    parser.add_argument(
        "--souffle", help="the souffle binary (default: on PATH, else in the peers' cache)"
    )
    parser.add_argument("--out", type=Path, help="with --only: also write the table here")
    parser.add_argument(
        "--engines",
        nargs="+",
        choices=ENGINES,
        default=ENGINES,
        help="with --only: the engines to run",
    )
    args = parser.parse_args(argv)
    souffle = args.souffle or shutil.which("souffle") or _cached_souffle()

    names = args.only or list(_workloads())
    machine = _machine(souffle)
    table, problems = bench_engines(names, souffle, tuple(args.engines))
    if args.only or tuple(args.engines) != ENGINES:
        lines = table + [f"- problem: {p}" for p in problems]
        if args.out:
            command = " ".join(["python -m bench.datalog", *argv])
            atomic_write(
                args.out,
                "\n".join(
                    [
                        "# Datalog, some workloads",
                        "",
                        f"`{command}`, measured {machine}.",
                        "",
                        *lines,
                    ]
                )
                + "\n"
            )
        print("\n".join(lines))
        return 0
    fb = run_child(["factbase", "1000000"])
    conf = run_child(["conformance", "souffle_example_lubm", "souffle_example_hmmer"], 600)
    notes = {n: w.note for n, w in _workloads().items() if w.note}
    report = [
        "# Datalog: foilkit vs DuckDB and Soufflé",
        "",
        f"`python -m bench.datalog{' --souffle ' + args.souffle if args.souffle else ''}`, "
        f"measured {machine}.",
        "",
        "One run per engine and workload, each a fresh process. CPU seconds of the",
        "whole process (user + system, from `wait4`), in brackets the CPU seconds of the",
        "evaluation alone inside it where the engine reports them (foilkit: `evaluate`;",
        "DuckDB: the query or its semi-naive SQL loop, after loading the tables), and",
        "peak resident memory of the whole process (MB). Soufflé compiled: the",
        "binary's run only (its C++ compile is not counted). See the module docstring",
        "of bench/datalog.py for what each process does, and bench/datalog_workloads.py",
        "for the generators (fixed seeds) and the programs.",
        "",
        *(f"- {n}: {note}" for n, note in notes.items()),
        "",
        *table,
        "",
        *(f"- problem: {p}" for p in problems),
        "",
        "## FactBase memory",
        "",
    ]
    if "result" in fb:
        r = fb["result"]
        report += [
            f"1,000,000 binary facts over 100,000 atom constants (`add_tuples` from a "
            f"generator, then one column index): {r['rows']:,} unique rows, "
            f"{r['seconds']:.2f} s, peak RSS {r['peak_kb'] / 1024:.0f} MB for the whole "
            f"process ({r['import_kb'] / 1024:.0f} MB of it after `import foilkit`).",
        ]
    else:
        report.append(f"failed: {fb}")
    report += ["", "## Conformance files kept out of the per-commit tests", ""]
    if "result" in conf:
        for stem, r in conf["result"].items():
            status = "all pass" if not r["failed"] else f"FAILED: {r['failed']}"
            report.append(
                f"- {stem}: {r['cases']} cases, {status}; YAML load {r['load_s']:.1f} s, "
                f"evaluation {r['eval_s']:.1f} s (peak {conf['mb']:.0f} MB for both files)"
            )
    else:
        report.append(f"- failed: {conf}")
    RESULTS.parent.mkdir(parents=True, exist_ok=True)
    atomic_write(RESULTS, "\n".join(report) + "\n")
    print("\n".join(report))
    return 0


if __name__ == "__main__":
    sys.exit(main())
