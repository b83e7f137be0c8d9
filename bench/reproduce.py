"""The paper's claims on held-out seeds: the reproduction on three seed sets nobody tuned on.

    python -m bench.reproduce [--sets A B C] [--jobs N] [--out DIR]
                              [--results bench/results/reproduce.md] [--figures docs/figures]
    python -m bench.reproduce --development [--quick]    # the development seeds instead
    python -m bench.reproduce --from DIR [--sets A B C]  # the report of finished runs in DIR

Runs the full protocol (120 training and 120 test blocks, 5 orders) once per
held-out seed set of `spatial.physics.HELDOUT`, through the same code as
`foilkit reproduce`, writes each set's files to DIR/NAME, and writes the
markdown report: the protocol's version and hash, every seed, each set's
numbers and the headline (the worst set), every baseline with and without
the spatial facts, Table 1, and the time against the 30-minute target. The
figures of the first set go to --figures. The report is rewritten after
each set, so an interrupted run keeps the sets it finished; `--from` writes
it from the files of runs made separately (say one set per process). A
section headed "## Reading" in an existing report (hand-written) is kept as
it is.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import shlex
import shutil
import subprocess
import sys
import time
from datetime import UTC, datetime
from pathlib import Path

from foilkit.fileio import atomic_write

TARGET_SECONDS = 30 * 60
READING = "## Reading"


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


def commit(outputs: tuple[Path, ...] = ()) -> str:
    """HEAD, and whether the tracked files differ from it, the run's own outputs aside.

    After the first set the report and figures this script writes are changed files, which
    says nothing about the code that measured.
    """
    out = subprocess.run(["git", "rev-parse", "--short", "HEAD"], capture_output=True, text=True)
    ignore = [f":(exclude){p}" for p in outputs]
    dirty = subprocess.run(["git", "status", "--porcelain", "--untracked-files=no", "--", ".",
                            *ignore], capture_output=True, text=True).stdout.strip()
    return (out.stdout.strip() or "unknown") + (" with uncommitted changes" if dirty else "")


def _n(value: float | None) -> str:
    if value is None:
        return "—"
    return f"{value:.3g}" if value == 0 or abs(value) >= 1e-3 else f"{value:.2e}"


def _acc(value: float | None) -> str:
    """An accuracy to five decimals: three significant digits round 0.9996 up to 1."""
    return "—" if value is None else f"{value:.5f}"


def last(curve: dict | None) -> str:
    if curve is None:
        return "not run"
    return (f"{_acc(curve['median'][-1])} ({_acc(curve['p5'][-1])}–"
            f"{_acc(curve['p95'][-1])})")


def worst_order(curve: dict | None, high: bool = True) -> float | None:
    if curve is None:
        return None
    values = [run[-1] for run in curve["runs"]]
    return max(values) if high else min(values)


def set_row(name: str, data: dict) -> dict:
    fig5, fig6 = data["fig5"], data["fig6"]
    irregular: dict[str, int] = {}
    for row in data["table1"]:
        if row.get("mode") is None:
            key = f"{row['model']} {row['order']}"
            irregular[key] = irregular.get(key, 0) + 1
    ideal = [r for r in data["table1"] if r.get("mode") is not None]
    return {
        "set": name,
        "vx": worst_order(fig5["vx"]["mm"]), "vy": worst_order(fig5["vy"]["mm"]),
        "best vx": fig5["vx"]["best"]["median"][-1], "best vy": fig5["vy"]["best"]["median"][-1],
        "best names": (fig5["vx"]["best_name"], fig5["vy"]["best_name"]),
        "lwr vx": fig5["vx"]["lwr"]["median"][-1], "lwr vy": fig5["vy"]["lwr"]["median"][-1],
        "foil hard": worst_order(fig6["vx_hard"]["foil"], high=False),
        "table1": min((r["orders_found"] or 0) for r in ideal),
        "orders": max((r["orders_run"] or 0) for r in ideal),
        "irregular": max(irregular.values(), default=0),
        "seconds": data["seconds"],
        "cpu": data["timing"].get("total experiment cpu"),
    }


def factor(baseline: float, model: float | None) -> float | None:
    if model is None:
        return None
    return float("inf") if model == 0 else baseline / model


def headline(rows: list[dict]) -> list[str]:
    lines = [
        "| set | vx ratio, worst order | vy ratio, worst order | strongest baseline vx / vy "
        "| × below it (vx / vy) | LWR v' vx / vy | FOIL hard, worst order | Table 1 orders "
        "| irregular modes, most per model | wall s | CPU s |",
        "|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        fx, fy = factor(r["best vx"], r["vx"]), factor(r["best vy"], r["vy"])
        lines.append(
            f"| {r['set']} | {_n(r['vx'])} | {_n(r['vy'])} | {_n(r['best vx'])} / "
            f"{_n(r['best vy'])} ({r['best names'][0]} / {r['best names'][1]}) | "
            f"{_n(fx)} / {_n(fy)} | {_n(r['lwr vx'])} / {_n(r['lwr vy'])} | "
            f"{_acc(r['foil hard'])} | {r['table1']}/{r['orders']} | {r['irregular']} | "
            f"{r['seconds']:.0f} | {_n(r['cpu'])} |"
        )
    return lines


def targets(rows: list[dict], pending: list[str]) -> list[str]:
    def worst(key: str, high: bool = True) -> float:
        values = [r[key] for r in rows]
        return max(values) if high else min(values)

    fx = min(factor(r["best vx"], r["vx"]) for r in rows)
    fy = min(factor(r["best vy"], r["vy"]) for r in rows)
    total = sum(r["seconds"] for r in rows)
    cpu = sum(r["cpu"] or 0.0 for r in rows)
    checks = [
        ("vx error ratio ≤ 0.01, every order of every set", worst("vx"), worst("vx") <= 0.01),
        ("vy error ratio ≤ 0.02, every order of every set", worst("vy"), worst("vy") <= 0.02),
        ("≥ 5× below the strongest practitioner baseline, vx", fx, fx >= 5),
        ("≥ 5× below the strongest practitioner baseline, vy", fy, fy >= 5),
        ("Table 1 within 1e-3 in 5/5 orders",
         worst("table1", high=False), all(r["table1"] == r["orders"] for r in rows)),
        ("at most one irregular mode per model", worst("irregular"), worst("irregular") <= 1),
        ("FOIL accuracy on hard vx steps ≥ 0.999, every order",
         worst("foil hard", high=False), worst("foil hard", high=False) >= 0.999),
        ("the held-out protocol under 30 min: wall s, all sets run one after another",
         total, total < TARGET_SECONDS and not pending),
        ("the same: CPU s in all processes / 2 cores", cpu / 2,
         cpu / 2 < TARGET_SECONDS and not pending),
    ]
    lines = ["| target | worst over the sets | met |", "|---|---|---|"]
    for name, value, ok in checks:
        shown = _acc(value) if name.startswith("FOIL") else _n(value)
        lines.append(f"| {name} | {shown} | {'yes' if ok else '**NO**'} |")
    if pending:
        lines += ["", f"Sets {', '.join(pending)} are missing, so no target is met for the "
                  "protocol as a whole; the values are those of the finished sets."]
    return lines


def baselines(name: str, data: dict) -> list[str]:
    point = data["baselines"]["last_point"]
    lines = [f"Set {name}, at 120 blocks: error ratio of each regressor, accuracy of each "
             "classifier (Table 1 modes), without and with the spatial facts as 0/1 columns.",
             "", "| regressor | vx (hard steps) | vy |", "|---|---|---|"]
    for reg, r in point["regressors"].items():
        lines.append(f"| {reg} | {_n(r['vx'])} | {_n(r['vy'])} |")
    fig6 = data["fig6"]
    lines += ["", "| classifier | vx All | vx Hard | vy All |", "|---|---|---|---|",
              f"| FOIL (the modal model, median over orders) | {last(fig6['vx_all']['foil'])} | "
              f"{last(fig6['vx_hard']['foil'])} | {last(fig6['vy_all']['foil'])} |"]
    for clf, r in point["classifiers"].items():
        lines.append(f"| {clf} | {_acc(r['vx']['all'])} | {_acc(r['vx']['hard'])} | "
                     f"{_acc(r['vy']['all'])} |")
    budget = data["baselines"].get("svm_budget")
    if budget:
        from modal.report_text import svm_budget_sentence

        lines += ["", svm_budget_sentence(budget)]
    return lines


def table1(name: str, data: dict) -> list[str]:
    from modal.report import formula

    lines = [f"Set {name}:", "", "| model | mode | ideal | learned (first order) | orders | "
             "max error |", "|---|---|---|---|---|---|"]
    for row in data["table1"]:
        if row.get("mode") is None:
            continue
        rec = row.get("learned")
        learned = "not learned" if rec is None else formula(rec["coefficients"], rec["intercept"])
        lines.append(f"| {row['model']} | {row['mode']} | {row['ideal']} | {learned} | "
                     f"{row['orders_found']}/{row['orders_run']} | {_n(row.get('max_error'))} |")
    extra = [r for r in data["table1"] if r.get("mode") is None]
    if extra:
        lines += ["", "Irregular modes: " + "; ".join(
            f"{r['model']} order {r['order']}: "
            f"{formula(r['learned']['coefficients'], r['learned']['intercept'])} "
            f"({r['learned'].get('members')} members)" for r in extra)]
    return lines


def report(command: str, runs: dict[str, dict], load_start, pending: list[str],
           kind: str, outputs: tuple[Path, ...] = ()) -> str:
    first = next(iter(runs.values()))
    seeds = first["seeds"]
    rows = [set_row(n, d) for n, d in runs.items()]
    lines = [
        f"# bench.reproduce — the paper's claims on {kind} seeds",
        "",
        f"Written by `{command}` on commit {commit(outputs)}.",
        "",
        machine(load_start),
        "",
        f"Protocol version {seeds['protocol_version']}, hash `{seeds['protocol_hash']}` "
        "(`spatial.physics.fingerprint()`: the generator's source, constants, configurations "
        "and seeds). The modal model's settings: "
        f"`{json.dumps(first['settings']['model_params'])}`.",
        "",
        "| set | status | training seeds | test seeds | order seed | run by |",
        "|---|---|---|---|---|---|",
        *(f"| {n} | {d['seeds']['status']} | {d['seeds']['train']} | {d['seeds']['test']} | "
          f"{d['seeds']['order_seed']} | `{_argv(d)}` |" for n, d in runs.items()),
        "",
    ]
    if pending:
        lines += [f"**Not finished: sets {', '.join(pending)}** (the run was cut short or is "
                  "still going); the numbers below are the finished sets only.", ""]
    lines += ["## Headline", "",
              "Each set's numbers at 120 training blocks; the ratio is the model's worst order "
              "(mean absolute error over no-change error, vx on the ramp and bounce steps, vy "
              "on all steps); the strongest baseline is the best of every practitioner "
              "baseline, with and without facts. The headline is the worst set, the "
              "targets' middle column.", "", *headline(rows), "", *targets(rows, pending), ""]
    lines += ["## Baselines", ""]
    for n, d in runs.items():
        lines += [*baselines(n, d), ""]
    lines += ["## Table 1", ""]
    for n, d in runs.items():
        lines += [*table1(n, d), ""]
    lines += ["## Each set's report", ""]
    for n, d in runs.items():
        lines += [f"### Set {n}", "", "```", d["_report"].strip(), "```", ""]
    return "\n".join(lines) + "\n"


def _argv(data: dict) -> str:
    argv = data["machine"]["argv"]
    return " ".join(["python -m bench.reproduce", *argv[1:]]) if argv else "?"


def keep_reading(path: Path) -> str:
    """The hand-written "## Reading" section of an existing report, or ''."""
    if not path.exists():
        return ""
    text = path.read_text()
    at = text.find(f"\n{READING}")
    return text[at + 1:] if at >= 0 else ""


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sets", nargs="+", default=["A", "B", "C"])
    parser.add_argument("--development", action="store_true",
                        help="the development seeds (0-2 / 100-102) instead of held-out sets")
    parser.add_argument("--quick", action="store_true", help="with --development: 40 + 40 blocks")
    parser.add_argument("--jobs", type=int, default=None)
    parser.add_argument("--out", type=Path, default=Path("bench_reproduce_run"),
                        help="folder for the run's files (relative to the working directory)")
    parser.add_argument("--results", type=Path, default=Path("bench/results/reproduce.md"))
    parser.add_argument("--figures", type=Path, default=Path("docs/figures"))
    parser.add_argument("--from", dest="source", type=Path, default=None,
                        help="write the report from DIR/NAME/results.json of finished runs")
    args = parser.parse_args(argv)
    from modal import experiment
    from modal import report as rep

    command = "python -m bench.reproduce " + " ".join(map(shlex.quote, sys.argv[1:] if argv is None
                                                          else argv))
    print(command, flush=True)
    if args.development:
        names = ["development"]
        make = {"development": (experiment.Settings.quick if args.quick
                                else experiment.Settings.full)()}
    else:
        names = list(args.sets)
        make = {n: experiment.Settings.heldout(n) for n in names}
    load_start = os.getloadavg()
    reading = keep_reading(args.results)
    outputs = (args.results, *(args.figures / f for f in ("fig5.png", "fig6.png")))
    runs: dict[str, dict] = {}
    if args.source is not None:
        for name in names:
            folder = args.source / name
            if (folder / "results.json").exists():
                runs[name] = json.loads((folder / "results.json").read_text())
                runs[name]["_report"] = (folder / "report.md").read_text()
        if not runs:
            raise SystemExit(f"no finished run in {args.source}")
        first = args.source / next(iter(runs))
        if args.figures:
            args.figures.mkdir(parents=True, exist_ok=True)
            for fig in ("fig5.png", "fig6.png"):
                shutil.copyfile(first / fig, args.figures / fig)
        text = report(command, runs, load_start, [n for n in names if n not in runs],
                      "development" if args.development else "held-out", outputs)
        atomic_write(args.results, text + ("\n" + reading if reading else ""))
        print(text)
        return 0
    for i, name in enumerate(names):
        out = rep.prepare_folder(args.out / name)
        started = time.perf_counter()
        results = experiment.run(make[name], jobs=args.jobs, progress=True)
        rep.write(results, out)
        data = json.loads((out / "results.json").read_text())
        data["_report"] = (out / "report.md").read_text()
        runs[name] = data
        if i == 0 and args.figures:
            args.figures.mkdir(parents=True, exist_ok=True)
            for fig in ("fig5.png", "fig6.png"):
                shutil.copyfile(out / fig, args.figures / fig)
        text = report(command, runs, load_start, names[i + 1:],
                      "development" if args.development else "held-out", outputs)
        args.results.parent.mkdir(parents=True, exist_ok=True)
        atomic_write(args.results, text + ("\n" + reading if reading else ""))
        print(f"set {name}: {time.perf_counter() - started:.0f} s; wrote {args.results}",
              flush=True)
    print(args.results.read_text())
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
