"""Benchmark of reading fact files: 1,000,000 binary facts into a FactBase.

    python -m bench.parse [--facts 1000000] [--repeats 3] [--seed 0]

Target (issue 2): 1,000,000 binary facts parse and load into a FactBase in
under 10 s, peak resident memory of the whole process under 100 MB. Each
measurement is a fresh `python` process (imports included) that reads one
generated file with `read_facts` and then settles the fact base (`len(fb)`,
which deduplicates and sorts the rows). Reported: wall seconds, CPU seconds
of the process (user + system; on a shared machine wall includes waiting for
a core), the load/settle split, and peak RSS from `getrusage`. Medians over
repeats.
"""

from __future__ import annotations

import argparse
import json
import os
import random
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

SHAPES = {
    "random": "edge(nI,nJ). over 100,000 nodes (tight, the usual big-file shape)",
    "spaced": "edge(nI, nJ).  % comment lines, spaces: the regular-expression path",
    "mixed": "w('quoted atom', -12, 3.5e-3). three columns of mixed kinds",
    "distinct": "edge(nI,nI+1). a chain: 1,000,001 distinct constants",
    "program-facts": "parse_program on 100,000 random edge facts: Clause objects",
    "program-rules": "parse_program on 5,000 rules: the grammar, about 0.5 ms a clause",
}


def generate(shape: str, n: int, path: Path, seed: int) -> None:
    rng = random.Random(seed)
    nodes = 100_000
    with open(path, "w", encoding="utf-8") as f:
        if shape == "random":
            for _ in range(n):
                f.write(f"edge(n{rng.randrange(nodes)},n{rng.randrange(nodes)}).\n")
        elif shape == "spaced":
            for i in range(n):
                if i % 10_000 == 0:
                    f.write(f"% block {i // 10_000}\n\n")
                f.write(f"edge(n{rng.randrange(nodes)}, n{rng.randrange(nodes)}).\n")
        elif shape == "mixed":
            for _ in range(n):
                f.write(
                    f"w('item {rng.randrange(nodes)}',{rng.randrange(-1000, 1000)},"
                    f"{rng.randrange(1, 10_000) / 1000:.3e}).\n"
                )
        elif shape == "distinct":
            for i in range(n):
                f.write(f"edge(n{i},n{i + 1}).\n")
        elif shape == "program-facts":
            for _ in range(n // 10):
                f.write(f"edge(n{rng.randrange(nodes)},n{rng.randrange(nodes)}).\n")
        elif shape == "program-rules":
            for i in range(5000):
                f.write(f"p{i}(X,Y) :- edge(X,Z), \\+ q{i}(Z,'a b'), Z >= {i}, path(Z,Y).\n")
        else:
            raise ValueError(shape)


def child(path: str) -> None:
    """Runs in the fresh process: read, settle, report as one JSON line.

    Files named `program-*` are read with `parse_program` (Clause objects),
    the others with `read_facts`.
    """
    import resource

    t0 = time.perf_counter()
    from foilkit.facts.factfiles import read_facts
    from foilkit.language.parser import parse_program

    t1 = time.perf_counter()
    if Path(path).name.startswith("program-"):
        prog = parse_program(Path(path).read_text(encoding="utf-8"))
        t2 = time.perf_counter()
        rows, symbols = len(prog), 0
    else:
        fb = read_facts(Path(path))
        t2 = time.perf_counter()
        rows, symbols = len(fb), len(fb.symbols)
    t3 = time.perf_counter()
    usage = resource.getrusage(resource.RUSAGE_SELF)
    print(
        json.dumps(
            {
                "import": t1 - t0,
                "load": t2 - t1,
                "settle": t3 - t2,
                "total": t3 - t0,
                "cpu": usage.ru_utime + usage.ru_stime,
                "peak_mb": usage.ru_maxrss / 1024,
                "rows": rows,
                "symbols": symbols,
                "lark": "lark" in sys.modules,
            }
        )
    )


def measure(path: Path) -> dict:
    start = time.perf_counter()
    out = subprocess.run(
        [sys.executable, "-m", "bench.parse", "--child", str(path)],
        check=True,
        capture_output=True,
        text=True,
        cwd=Path(__file__).resolve().parent.parent,
    ).stdout
    result = json.loads(out.strip().splitlines()[-1])
    result["wall"] = time.perf_counter() - start
    return result


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--facts", type=int, default=1_000_000)
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--shapes", nargs="*", default=list(SHAPES))
    parser.add_argument("--child", help=argparse.SUPPRESS)
    args = parser.parse_args(argv)
    if args.child:
        child(args.child)
        return
    print(f"nproc {os.cpu_count()}, load average {os.getloadavg()[0]:.1f}, {args.facts} facts")
    print(
        "| file | MB | rows | symbols | wall s | CPU s | import s | load s | settle s | peak MB |"
    )
    print("|---|---|---|---|---|---|---|---|---|---|")
    with tempfile.TemporaryDirectory() as tmp:
        for shape in args.shapes:
            path = Path(tmp) / f"{shape}.pl"
            generate(shape, args.facts, path, args.seed)
            runs = [measure(path) for _ in range(args.repeats)]
            med = {k: statistics.median(r[k] for r in runs) for k in runs[0] if k != "lark"}
            print(
                f"| {shape} | {path.stat().st_size / 2**20:.1f} | {med['rows']:.0f} "
                f"| {med['symbols']:.0f} | {med['wall']:.2f} | {med['cpu']:.2f} "
                f"| {med['import']:.2f} | {med['load']:.2f} | {med['settle']:.2f} "
                f"| {med['peak_mb']:.0f} |",
                flush=True,
            )
            if any(r["lark"] for r in runs):
                print(f"  note: {shape} imported lark (some lines left the fast path)")
    print(f"load average after: {os.getloadavg()[0]:.1f}")


if __name__ == "__main__":
    main()
