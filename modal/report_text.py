"""report.md's text: one paragraph each for Table 1 and Figures 5 and 6 beside the
paper's figures, the baselines, the checks and the timing (`modal.report` writes it)."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

from modal.table1 import number

MODELS = ("vx", "vy")
PAPER = {
    "no_change_mae_vx": 8.38e-4,
    "no_change_mae_vy": 9.75e-4,
    "flat_share_vx": 0.94,
}
"""Numbers the paper's text gives (its figures' values are not in the text)."""


def _at(curve: Mapping[str, list[float]] | None, i: int = -1) -> str:
    if curve is None:
        return "not run"
    return f"{_num(curve['median'][i])} ({_num(curve['p5'][i])}–{_num(curve['p95'][i])})"


def _num(value: float) -> str:
    return f"{value:.3g}" if abs(value) >= 1e-3 or value == 0 else f"{value:.2e}"


def report_markdown(data: Mapping[str, Any]) -> str:
    """One paragraph each for Table 1 and Figures 5 and 6, beside what the paper reports."""
    settings, info, blocks = data["settings"], data["data"], data["fig5"]["vx"]["blocks"]
    n_orders = settings["orders"]
    last = blocks[-1]
    available = data["model_available"]
    lines = [
        f"# Reproduction of Xu & Laird's experiments ({data['protocol']} protocol)",
        "",
        f"{info['train_blocks']} training blocks and {info['test_blocks']} test blocks of "
        f"{settings['steps']} steps (training seeds {_seeds(settings['train_seeds'])}, test "
        f"seeds {_seeds(settings['test_seeds'])}), {n_orders} presentation orders (order seed "
        f"{settings['seed']}), curve points at {blocks} training blocks. Numbers are medians "
        f"over the {n_orders} orders with the 5th–95th percentile range in brackets. "
        f"Run time {data['seconds']:.0f} s with {data['timing'].get('jobs')} processes.",
        "",
        *_protocol_line(data["seeds"]),
    ]
    if not available:
        why = ("it failed: " + "; ".join(data["errors"]) if data.get("errors")
               else "`modal.model.ModalModel` could not be imported")
        lines += [
            f"**The modal model is not done:** {why}. So Table 1's learned column, the MM "
            "curve of Figure 5 and the FOIL curves of Figure 6 were not measured. The "
            "baselines below are real.",
            "",
        ]
    if available and data.get("errors"):
        runs = ", ".join(f"{m} in orders {data['model_orders'][m]}" for m in ("vx", "vy"))
        lines += [
            f"**The model failed in some runs:** {'; '.join(data['errors'])}. Its numbers "
            f"below are over the runs that finished ({runs}); the baselines' over all "
            f"{n_orders} orders.",
            "",
        ]
    lines += _table1_paragraph(data, available)
    lines += _fig5_paragraph(data, available, last)
    lines += _fig6_paragraph(data, available, last)
    lines += _baselines_section(data, available, last)
    lines += _checks_section(data)
    lines += _timing_section(data)
    return "\n".join(lines) + "\n"


def _protocol_line(seeds: Mapping[str, Any]) -> list[str]:
    if "protocol_hash" not in seeds:
        return []
    status = seeds["status"]
    note = ("seeds never used while developing" if status.startswith("heldout")
            else "development seeds: not a claim")
    return [f"Protocol version {seeds['protocol_version']}, hash `{seeds['protocol_hash'][:16]}`; "
            f"{status} ({note}).", ""]


def _seeds(values: Sequence[int]) -> str:
    return ", ".join(str(v) for v in values)


def _table1_paragraph(data: Mapping[str, Any], available: bool) -> list[str]:
    rows = [r for r in data["table1"] if r.get("mode") is not None]
    extra = [r for r in data["table1"] if r.get("mode") is None]
    head = ["## Table 1: the learned modes", ""]
    if not available:
        return head + ["Not measured (no model). The ideal modes from the simulation's "
                       "constants are in table1.md.", ""]
    found = ", ".join(f"{r['model']} {r['mode']} {r['orders_found']}/{r['orders_run']}"
                      for r in rows)
    worst = max((r["max_error"] for r in rows if r["max_error"] is not None), default=None)
    counts = data["mode_counts"]
    final = {m: [c[-1] for c in counts[m]] for m in counts}
    text = (
        f"Orders in which each ideal mode was learned within 1e-3: {found}. The largest "
        f"coefficient error of a matched mode over all orders is "
        f"{'—' if worst is None else number(worst)}. Modes per model after "
        f"{data['fig5']['vx']['blocks'][-1]} blocks, by order: vx {final.get('vx')}, "
        f"vy {final.get('vy')}; {len(extra)} learned "
        "mode(s) in all matched no Table 1 mode. The paper learned the same six modes with "
        "all constants correct up to rounding (e.g. 0.638·vx − 0.724·vy + 3.92e-4 on the "
        "ramp, −0.81·vy for the floor), merged rolling with bouncing on flat surfaces and on "
        "the ramp, and saw occasional irregular modes, most pruned with more training. "
        "Side by side in table1.md."
    )
    return head + [text, ""]


def _fig5_paragraph(data: Mapping[str, Any], available: bool, last: int) -> list[str]:
    fig5, info = data["fig5"], data["data"]
    mm = {m: fig5[m]["mm"] for m in ("vx", "vy")}
    lwr = {m: fig5[m]["lwr"] for m in ("vx", "vy")}
    text = (
        f"At {last} training blocks the error ratio (MAE over no-change MAE) of LWR is "
        f"{_at(lwr['vx'])} for vx on the ramp and bounce steps and {_at(lwr['vy'])} for vy on "
        "all steps"
    )
    if available:
        text += (
            f"; our model's is {_at(mm['vx'])} for vx and {_at(mm['vy'])} for vy, "
            f"{_factor(lwr['vx'], mm['vx'])} and {_factor(lwr['vy'], mm['vy'])} times lower"
        )
    text += (
        f". First curve point ({_blocks(fig5['vx']['blocks'][0])}): LWR vx {_at(lwr['vx'], 0)}, "
        f"vy {_at(lwr['vy'], 0)}"
        + (f"; model vx {_at(mm['vx'], 0)}, vy {_at(mm['vy'], 0)}" if available else "")
        + f". The no-change MAE on the test steps is {_num(info['no_change_mae_vx'])} (vx, all "
        f"steps), {_num(info['no_change_mae_vx_scored'])} (vx, ramp and bounce steps) and "
        f"{_num(info['no_change_mae_vy'])} (vy); the paper's are "
        f"{PAPER['no_change_mae_vx']:.3g} and {PAPER['no_change_mae_vy']:.3g}, with "
        f"{PAPER['flat_share_vx']:.0%} of test steps in the flat/flying x mode (here "
        f"{1 - info['hard_vx_share']:.1%})."
        + (f" {_separation(fig5)}" if available else "")
        + " The paper reports that its model outperforms LWR "
        "from the third curve point on with separated 5–95% ranges, and that LWR is not "
        "significantly better than no change."
    )
    return ["## Figure 5: prediction error against LWR", "", text, ""]


def _separation(fig5: Mapping[str, Any]) -> str:
    """From which curve point on the model's 5-95% range lies wholly below LWR's."""
    parts = []
    for m in ("vx", "vy"):
        mm, lwr, blocks = fig5[m]["mm"], fig5[m]["lwr"], fig5[m]["blocks"]
        apart = [hi < lo for hi, lo in zip(mm["p95"], lwr["p5"], strict=True)]
        first = next((i for i in range(len(apart)) if all(apart[i:])), None)
        parts.append(f"{m}: " + ("never" if first is None else
                                 f"from {blocks[first]} blocks on (point {first + 1})"))
    return "Our 5–95% range lies wholly below LWR's " + "; ".join(parts) + "."


def _blocks(n: int) -> str:
    return f"{n} block" if n == 1 else f"{n} blocks"


def _factor(a: Mapping[str, list[float]], b: Mapping[str, list[float]]) -> str:
    low = b["median"][-1]
    return "infinitely many" if low == 0 else f"{a['median'][-1] / low:.3g}"


def _fig6_paragraph(data: Mapping[str, Any], available: bool, last: int) -> list[str]:
    fig6 = data["fig6"]
    parts = []
    for cond, label in (("vx_all", "vx All"), ("vx_hard", "vx Hard"), ("vy_all", "vy All")):
        d = fig6[cond]
        entry = f"{label}: SVM {_at(d['svm'])}, 1-NN {_at(d['nn'])}"
        if available:
            entry = f"{label}: FOIL {_at(d['foil'])}, SVM {_at(d['svm'])}, 1-NN {_at(d['nn'])}"
        parts.append(entry)
    first = fig6["vx_hard"]
    early = f"SVM {_at(first['svm'], 0)}, 1-NN {_at(first['nn'], 0)}"
    if available:
        early = f"FOIL {_at(first['foil'], 0)}, " + early
    text = (
        f"Mode-classification accuracy at {last} training blocks — " + "; ".join(parts)
        + f". At {_blocks(first['blocks'][0])}, vx Hard: {early}. SVM and 1-NN see the "
        "ball-centred state and learn the Table 1 mode of each step; FOIL is scored against "
        "the model's own learned modes (the mode with the lowest error is the true one, as "
        "in the paper), so where a learned mode is itself wrong (the irregular modes of "
        "table1.md) a right pick still mispredicts: FOIL's accuracy and Figure 5's ratio "
        "measure different things. The paper reports that FOIL learns significantly faster and "
        "converges at a much higher accuracy than both SVM and nearest neighbour."
    )
    return ["## Figure 6: mode classifiers", "", text, ""]


def _baselines_section(data: Mapping[str, Any], available: bool, last: int) -> list[str]:
    """Every practitioner baseline at the last point, without and with the facts."""
    base = data.get("baselines") or {}
    if not base:
        return []
    point, best = base["last_point"], base["strongest"]
    lines = [f"## Practitioner baselines at {last} blocks", "",
             "Each without and with the spatial facts the model sees, as 0/1 columns. "
             "Error ratio (vx on the ramp and bounce steps, vy on all steps):", "",
             "| regressor | vx | vy |", "|---|---|---|"]
    for name, r in point["regressors"].items():
        lines.append(f"| {name} | {_num(r['vx'])} | {_num(r['vy'])} |")
    lines += ["", "Mode-classification accuracy on Table 1's modes:", "",
              "| classifier | vx All | vx Hard | vy All |", "|---|---|---|---|"]
    for name, r in point["classifiers"].items():
        lines.append(f"| {name} | {_num(r['vx']['all'])} | {_num(r['vx']['hard'])} | "
                     f"{_num(r['vy']['all'])} |")
    fig5, fig6 = data["fig5"], data["fig6"]
    if base.get("svm_budget"):
        lines += ["", svm_budget_sentence(base["svm_budget"])]
    lines += ["", f"Strongest regressor: {best['reg vx']} (vx), {best['reg vy']} (vy); "
              f"strongest classifier: {best['clf vx']} (vx Hard), {best['clf vy']} (vy); "
              "Figures 5 and 6 draw them beside the paper's baselines."]
    if available:
        worst = {m: max(r[-1] for r in fig5[m]["mm"]["runs"]) for m in MODELS}
        strong = {m: fig5[m]["best"]["median"][-1] for m in MODELS}
        foil = min(r[-1] for r in fig6["vx_hard"]["foil"]["runs"])
        with_facts = max(r["vx"]["hard"] for n, r in point["classifiers"].items() if "facts" in n)
        without = max(r["vx"]["hard"] for n, r in point["classifiers"].items()
                      if "facts" not in n)
        lines += ["", f"In one sentence: with the spatial facts as columns the best classifier "
                  f"reaches {_num(with_facts)} on the hard vx steps against {_num(without)} "
                  f"without (FOIL, worst order, {_num(foil)}), and the strongest regressor "
                  f"errs {_factor_of(strong['vx'], worst['vx'])} (vx) and "
                  f"{_factor_of(strong['vy'], worst['vy'])} (vy) times more than the modal "
                  "model's worst order: the relational facts are what matters, and the modal "
                  "model turns them into exact modes selected by readable rules."]
    return lines + [""]


def svm_budget_sentence(budget: Mapping[str, Any]) -> str:
    """What bounded the SVM baselines' training, and how often the bound bit."""
    rows = ("all training rows" if budget["max_train"] is None else
            f"a seeded stratified sample of at most {budget['max_train']:,} training rows")
    iters = ("no iteration limit" if budget["max_iter"] is None else
             f"at most {budget['max_iter']:,} libsvm iterations per pair of modes")
    return (f"The SVMs (quadratic and RBF, with and without facts) are trained on {rows} "
            f"with {iters}: of their {budget['fits']} fits, {budget['sampled']} were given "
            f"more rows than the cap (at most {budget['most_rows']:,}) and were sampled, and "
            f"{budget['stopped_at_max_iter']} stopped at the iteration limit.")


def _factor_of(baseline: float, model: float) -> str:
    return "infinitely many" if model == 0 else f"{baseline / model:.3g}"


def _checks_section(data: Mapping[str, Any]) -> list[str]:
    checks_ = data["checks"]
    if not checks_.get("model_available", True):
        return ["## Targets", "", "Not checked: the model is not available.", ""]
    lines = ["## Targets at the last curve point", "", "| target | value | met |", "|---|---|---|"]
    for name, entry in checks_.items():
        value = entry["value"]
        if isinstance(value, dict):
            shown = ", ".join(f"{k} {_num(v) if isinstance(v, float) else v}"
                              for k, v in value.items())
        else:
            shown = "—" if value is None else _num(value)
        lines.append(f"| {name} | {shown} | {'yes' if entry['pass'] else 'no'} |")
    return lines + [""]


def _timing_section(data: Mapping[str, Any]) -> list[str]:
    timing = data["timing"]
    lines = ["## Where the time went", "",
             f"Total {data['seconds']:.1f} s wall, "
             f"{timing.get('total experiment cpu', float('nan')):.1f} s CPU in all processes; "
             "simulating the protocol "
             f"{timing['simulate protocol']['wall']:.1f} s. Summed over {timing['tasks']} tasks "
             "(they overlap when several processes run):", "",
             "| part | wall s | CPU s |", "|---|---|---|"]
    for name, t in timing["parts"].items():
        lines.append(f"| {name} | {t['wall']:.1f} | {t['cpu']:.1f} |")
    return lines + [""]
