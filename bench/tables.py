"""Benchmark of tables in and out: 1,000,000 rows of a two-column integer table.

    python -m bench.tables [--rows 1000000] [--repeats 3] [--seed 0]

Target (issue 18): loading 1,000,000 rows of a two-column integer table from
DuckDB or from a pandas frame takes < 1 s CPU and < 100 MB beyond the data
itself. Each measurement is a fresh `python` process: it first makes the data
ready (opens the DuckDB or SQLite file; builds the pandas or polars frame from
numpy; for `text`, nothing), then loads it into a FactBase and settles it
(`len(fb)`: rows deduplicated and sorted). Reported: CPU seconds of the load
(`time.process_time`, every thread of the process, DuckDB's included), and
the peak resident memory of the process (VmHWM) minus its resident memory
just before the load ("beyond the data": for DuckDB the data is on disk, so its
reads count against us too). Out: `to_pandas` / `to_arrow` of the loaded
relation, against iterating `FactBase.query()` over it (one dict per row).
A rule applied where the data lives: DuckDB running the SQL of a learned
two-step rule, against foilkit's Datalog engine deriving the same facts
("rows" is then the number of derived facts).
Rows are random pairs over 100,000 nodes (seed `--seed`); medians over
repeats. The script writes bench/results/tables.md.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import statistics
import subprocess
import sys
import tempfile
import time
from datetime import UTC, datetime
from pathlib import Path

import numpy as np

from foilkit.fileio import atomic_write

ROOT = Path(__file__).resolve().parent.parent
NODES = 100_000

CASES = {
    "duckdb": "read_database on a DuckDB file with one table edge(a BIGINT, b BIGINT)",
    "pandas": "FactBase.from_dataframe on a pandas frame of two int64 columns",
    "polars": "FactBase.from_dataframe on a polars frame of two Int64 columns",
    "sqlite": "read_database on a SQLite file (its API hands out one tuple per row)",
    "text": "read_facts on the same rows as edge(A,B). lines (the parse path, for comparison)",
    "to_pandas": "FactBase.to_pandas of the loaded relation (from a pandas frame)",
    "to_arrow": "FactBase.to_arrow of the loaded relation (from a pandas frame)",
    "query": "list(FactBase.query(edge(X,Y))) over the loaded relation: one dict per row",
    "sql": "the rule two(A,B) :- edge(A,C), edge(C,B). as Theory.to_sql, counted by DuckDB "
    "over the DuckDB file",
    "evaluate": "the same rule by foilkit.evaluate over the loaded relation (Datalog engine)",
}
RULE = "two(A,B) :- edge(A,C), edge(C,B)."


def data(rows: int, seed: int) -> np.ndarray:
    rng = np.random.default_rng(seed)
    return rng.integers(0, NODES, size=(rows, 2), dtype=np.int64)


def _status_mb(field: str) -> float:
    """A memory line of /proc/self/status in MB: VmRSS now, VmHWM the peak. (Not
    getrusage's ru_maxrss: Linux carries it over from the parent across exec.)"""
    with open("/proc/self/status") as fh:
        for line in fh:
            if line.startswith(field + ":"):
                return int(line.split()[1]) / 1024
    raise RuntimeError(f"no {field} in /proc/self/status")


def child(case: str, folder: str, rows: int, seed: int) -> None:
    """Runs in the fresh process: make the data ready, then measure one step."""
    import foilkit
    from foilkit import FactBase, Theory
    from foilkit.facts.factfiles import read_facts
    from foilkit.language.terms import Atom, Var

    folder = Path(folder)
    source = None
    if case in ("duckdb", "sql"):
        import duckdb

        source = duckdb.connect(str(folder / "edge.duckdb"), read_only=True)
    elif case == "sqlite":
        import sqlite3

        source = sqlite3.connect(folder / "edge.sqlite")
    elif case in ("pandas", "to_pandas", "to_arrow", "query", "evaluate"):
        import pandas as pd

        source = pd.DataFrame(data(rows, seed), columns=["a", "b"])
    elif case == "polars":
        import polars as pl

        source = pl.from_numpy(data(rows, seed), schema=["a", "b"])
    import pyarrow  # noqa: F401  (imported before the clock starts, as every case needs it)

    if case in ("to_pandas", "to_arrow", "query", "evaluate"):
        source = FactBase.from_dataframe("edge", source)
        len(source)
    if case == "sql":
        # The tables' columns are all to_sql needs of the background: no facts are read.
        schema = FactBase()
        schema.declare("edge", 2)
        schema.columns[("edge", 2)] = ("a", "b")
        sql = Theory.from_text(RULE).to_sql("duckdb", background=schema)
    with open("/proc/self/clear_refs", "w") as fh:
        fh.write("5")  # resets VmHWM to the current RSS: the peak below is this step's
    before_mb, cpu0 = _status_mb("VmRSS"), time.process_time()
    if case in ("duckdb", "sqlite"):
        fb = foilkit.read_database(source)
        count = len(fb)
    elif case in ("pandas", "polars"):
        fb = FactBase.from_dataframe("edge", source)
        count = len(fb)
    elif case == "text":
        fb = read_facts(folder / "edge.pl")
        count = len(fb)
    elif case == "to_pandas":
        count = len(source.to_pandas("edge", 2))
    elif case == "to_arrow":
        count = source.to_arrow("edge", 2).num_rows
    elif case == "query":
        count = len(list(source.query(Atom("edge", (Var("X"), Var("Y"))))))
    elif case == "sql":
        count = source.execute(f"SELECT count(*) FROM ({sql})").fetchone()[0]
    else:
        count = foilkit.evaluate(RULE, source).count("two", 2)
    cpu = time.process_time() - cpu0
    peak = _status_mb("VmHWM")
    print(json.dumps({"cpu": cpu, "beyond_mb": peak - before_mb, "peak_mb": peak,
                      "before_mb": before_mb, "rows": count}))


def prepare(folder: Path, rows: int, seed: int) -> None:
    import sqlite3

    import duckdb
    import pandas as pd

    pairs = data(rows, seed)
    frame = pd.DataFrame(pairs, columns=["a", "b"])
    con = duckdb.connect(str(folder / "edge.duckdb"))
    con.register("frame", frame)
    con.execute("CREATE TABLE edge AS SELECT a::BIGINT AS a, b::BIGINT AS b FROM frame")
    con.close()
    lite = sqlite3.connect(folder / "edge.sqlite")
    lite.execute("CREATE TABLE edge (a INTEGER, b INTEGER)")
    lite.executemany("INSERT INTO edge VALUES (?, ?)", pairs.tolist())
    lite.commit()
    lite.close()
    with open(folder / "edge.pl", "w") as fh:
        fh.writelines(f"edge({a},{b}).\n" for a, b in pairs.tolist())


def measure(case: str, folder: Path, rows: int, seed: int) -> dict:
    env = {**os.environ, "OPENBLAS_NUM_THREADS": "1"}
    out = subprocess.run(
        [sys.executable, "-m", "bench.tables", "--child", case, str(folder),
         "--rows", str(rows), "--seed", str(seed)],
        check=True, capture_output=True, text=True, cwd=ROOT, env=env,
    ).stdout
    return json.loads(out.strip().splitlines()[-1])


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rows", type=int, default=1_000_000)
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--cases", nargs="*", default=list(CASES))
    parser.add_argument("--out", default=str(ROOT / "bench" / "results" / "tables.md"))
    parser.add_argument("--child", nargs=2, help=argparse.SUPPRESS)
    args = parser.parse_args(argv)
    if args.child:
        child(args.child[0], args.child[1], args.rows, args.seed)
        return
    import duckdb
    import pandas
    import polars
    import pyarrow

    load = os.getloadavg()[0]
    lines = [
        "# Tables in and out (bench/tables.py)",
        "",
        f"{datetime.now(UTC):%Y-%m-%d %H:%M} UTC, nproc {os.cpu_count()}, load average "
        f"{load:.1f} at the start; Python {platform.python_version()}, numpy {np.__version__}, "
        f"pyarrow {pyarrow.__version__}, pandas {pandas.__version__}, polars "
        f"{polars.__version__}, duckdb {duckdb.__version__}. {args.rows:,} rows of random "
        f"pairs over {NODES:,} nodes (seed {args.seed}); medians of {args.repeats} fresh "
        "processes. Target: from DuckDB or pandas in < 1 s CPU and < 100 MB beyond the data.",
        "",
        "| case | what | rows | CPU s | MB beyond the data | peak RSS MB |",
        "|---|---|---|---|---|---|",
    ]
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        prepare(folder, args.rows, args.seed)
        for case in args.cases:
            runs = [measure(case, folder, args.rows, args.seed) for _ in range(args.repeats)]
            med = {k: statistics.median(r[k] for r in runs) for k in runs[0]}
            line = (
                f"| {case} | {CASES[case]} | {med['rows']:,.0f} | {med['cpu']:.2f} "
                f"| {med['beyond_mb']:.0f} | {med['peak_mb']:.0f} |"
            )
            print(line, flush=True)
            lines.append(line)
    lines += ["", f"Load average at the end: {os.getloadavg()[0]:.1f}.", ""]
    atomic_write(Path(args.out), "\n".join(lines))
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
