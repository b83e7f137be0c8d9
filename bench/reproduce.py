"""How long `foilkit reproduce` takes, where the time goes, and what it found.

    python -m bench.reproduce [--quick] [--jobs N] [--out DIR]
                              [--from DIR] [--results bench/results/reproduce.md]

Runs the protocol (the paper's full one unless --quick) through the same
code as the command, or with --from reads the results.json of a finished
run, and writes a markdown report: the machine, wall and CPU time against
the 30-minute target, the time of each part (simulation, spatial facts, the
model's learning and prediction, LWR, SVM, 1-NN), and the numbers of Table 1
and Figures 5 and 6 at the last curve point.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import subprocess
import time
from datetime import UTC, datetime
from pathlib import Path

TARGET_SECONDS = {"full": 30 * 60, "quick": 120}


def machine(load_start: tuple[float, ...]) -> str:
    free = subprocess.run(["free", "-h"], capture_output=True, text=True).stdout.strip()
    start = " ".join(f"{x:.1f}" for x in load_start)
    end = " ".join(f"{x:.1f}" for x in os.getloadavg())
    return (
        f"{datetime.now(UTC):%Y-%m-%d %H:%M} UTC, {platform.machine()}, nproc {os.cpu_count()}, "
        f"Python {platform.python_version()}; load average at the start {start}, at the end "
        f"{end} (the machine is shared with other sessions, so wall times are inflated and "
        f"CPU times are the steadier measure)\n\n```\n{free}\n```"
    )


def run(args: argparse.Namespace) -> tuple[dict, Path]:
    from modal import experiment, report

    settings = (experiment.Settings.quick if args.quick else experiment.Settings.full)()
    out = report.prepare_folder(args.out)
    results = experiment.run(settings, jobs=args.jobs, progress=True)
    report.write(results, out)
    return json.loads((out / "results.json").read_text()), out


def breakdown(data: dict) -> list[str]:
    timing = data["timing"]
    parts = timing["parts"]
    cpu_total = timing.get("total experiment cpu") or sum(p["cpu"] for p in parts.values())
    lines = [
        "| part | CPU s | share of CPU | wall s (summed over tasks) |",
        "|---|---|---|---|",
    ]
    for name, t in sorted(parts.items(), key=lambda kv: -kv[1]["cpu"]):
        lines.append(f"| {name} | {t['cpu']:.1f} | {t['cpu'] / cpu_total:.1%} | {t['wall']:.1f} |")
    accounted = sum(p["cpu"] for p in parts.values())
    lines.append(
        f"| other (process start-up, imports, data to workers, scoring) | "
        f"{cpu_total - accounted:.1f} | {(cpu_total - accounted) / cpu_total:.1%} | |"
    )
    return lines


def last(curve: dict | None) -> str:
    if curve is None:
        return "not run"
    return f"{curve['median'][-1]:.3g} ({curve['p5'][-1]:.3g}–{curve['p95'][-1]:.3g})"


def numbers(data: dict) -> list[str]:
    fig5, fig6 = data["fig5"], data["fig6"]
    n = fig5["vx"]["blocks"][-1]
    lines = [
        f"At {n} training blocks, medians over the orders (5–95% range):",
        "",
        "| measure | MM / FOIL | LWR / SVM | 1-NN |",
        "|---|---|---|---|",
        f"| error ratio vx (ramp and bounce steps) | {last(fig5['vx']['mm'])} | "
        f"{last(fig5['vx']['lwr'])} | |",
        f"| error ratio vy (all steps) | {last(fig5['vy']['mm'])} | {last(fig5['vy']['lwr'])} | |",
    ]
    for cond in ("vx_all", "vx_hard", "vy_all"):
        d = fig6[cond]
        lines.append(
            f"| accuracy {cond} | {last(d['foil'])} | {last(d['svm'])} | {last(d['nn'])} |"
        )
    lines += ["", "Table 1 (learned within 1e-3 of the ideal mode, in how many orders):", "",
              "| model | mode | ideal | learned (first order) | orders | max error |",
              "|---|---|---|---|---|---|"]
    from modal.report import formula

    for row in data["table1"]:
        if row.get("mode") is None:
            continue
        rec = row.get("learned")
        learned = "not learned" if rec is None else formula(rec["coefficients"], rec["intercept"])
        err = row.get("max_error")
        lines.append(f"| {row['model']} | {row['mode']} | {row['ideal']} | {learned} | "
                     f"{row.get('orders_found')}/{row.get('orders_run')} | "
                     f"{'—' if err is None else f'{err:.2g}'} |")
    irregular = [r for r in data["table1"] if r.get("mode") is None]
    lines += ["", f"Irregular learned modes (no Table 1 match), all orders: {len(irregular)}."]
    checks = data.get("checks", {})
    if checks.get("model_available", True) and checks:
        lines += ["", "Targets of the issue at the last point: " + "; ".join(
            f"{k} {'met' if v['pass'] else 'NOT met'}" for k, v in checks.items())]
    return lines


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true")
    parser.add_argument("--jobs", type=int, default=None)
    parser.add_argument("--out", type=Path, default=Path("bench_reproduce_run"),
                        help="folder for the run's files (relative to the working directory)")
    parser.add_argument("--from", dest="source", type=Path, default=None,
                        help="read DIR/results.json of a finished run instead of running")
    parser.add_argument("--results", type=Path, default=Path("bench/results/reproduce.md"))
    args = parser.parse_args(argv)
    load_start = os.getloadavg()
    wall = time.perf_counter()
    if args.source is not None:
        data = json.loads((args.source / "results.json").read_text())
        out = args.source
    else:
        data, out = run(args)
    wall = time.perf_counter() - wall
    target = TARGET_SECONDS.get(data["protocol"])
    cpu = data["timing"].get("total experiment cpu") or sum(
        p["cpu"] for p in data["timing"]["parts"].values()
    )
    lines = [
        f"# bench.reproduce — `foilkit reproduce` ({data['protocol']} protocol)",
        "",
        machine(load_start) if args.source is None else
        f"Read from {out}/results.json (a run of {data['machine']['argv']}).",
        "",
        f"- Experiment wall time: **{data['seconds']:.0f} s** "
        + (f"(target < {target} s: {'met' if data['seconds'] < target else 'NOT met'})"
           if target else "")
        + f"; CPU in all processes {cpu:.0f} s with {data['timing']['jobs']} processes"
        + f" (CPU / 2 cores = {cpu / 2:.0f} s: the wall time of an unshared 2-core machine, "
        "at best)",
        f"- Simulating the protocol: {data['timing']['simulate protocol']['wall']:.1f} s wall.",
        f"- {data['timing']['tasks']} tasks (model per order and velocity; LWR, SVM, 1-NN per "
        "distinct training set: every order's last point is the same set, trained once).",
        "",
        "## Where the time goes",
        "",
        *breakdown(data),
        "",
        "## What it found",
        "",
        *numbers(data),
        "",
    ]
    text = "\n".join(lines)
    print(text)
    if args.source is None:
        print(f"(bench wall {wall:.0f} s)")
    args.results.parent.mkdir(parents=True, exist_ok=True)
    args.results.write_text(text)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
