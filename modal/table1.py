"""The paper's Table 1 against what was learned: matching modes, and their formulas.

`match_table1` pairs each ideal mode (from the simulation's constants,
`spatial.physics.table1`) with the learned mode of every presentation order
within `MATCH_TOL` and lists the learned modes that match none (irregular
modes); `table1_markdown` writes table1.md; `formula` and `number` print a
mode in the table's style.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

MODELS = ("vx", "vy")
MATCH_TOL = 1e-3
"""A learned mode is an ideal Table 1 mode when every coefficient is within this."""


# --------------------------------------------------------------- Table 1 rows


def match_table1(
    records_by_order: Sequence[Mapping[str, Sequence[Mapping[str, Any]]]], constants: Any
) -> list[dict[str, Any]]:
    """Table 1 rows: each ideal mode and what each order learned for it, then unmatched modes.

    A learned mode matches an ideal one when all its coefficients (vx, vy,
    the constant, and zero for every other state column) are within
    MATCH_TOL (1e-3); the row's `learned` is the first order's match. An order
    whose records lack a model (its run failed) is left out of that model's
    rows: `orders_run` counts the others, `by_order` holds None there too.
    """
    from spatial.physics import table1

    rows = []
    ideal = table1(constants)
    claimed: set[tuple[int, str, int]] = set()
    for mode in ideal:
        target = {"ball.vx": mode.weights[0], "ball.vy": mode.weights[1]}
        per_order = []
        run = 0
        for o, records in enumerate(records_by_order):
            run += mode.model in records
            best = None
            for i, rec in enumerate(records.get(mode.model, ())):
                diff = _coef_distance(rec, target, mode.constant)
                if diff <= MATCH_TOL and (best is None or diff < best[0]):
                    best = (diff, i, rec)
            if best is not None:
                claimed.add((o, mode.model, best[1]))
            per_order.append(None if best is None else {**best[2], "error": best[0]})
        found = [p for p in per_order if p is not None]
        rows.append({
            "model": mode.model,
            "mode": mode.name,
            "title": mode.title,
            "ideal": mode.formula(),
            "ideal_symbolic": mode.ideal,
            "ideal_coefficients": {**{k: v for k, v in target.items() if v != 0}},
            "ideal_intercept": mode.constant,
            "learned": found[0] if found else None,
            "orders_found": len(found),
            "orders_run": run,
            "max_error": max((p["error"] for p in found), default=None),
            "by_order": per_order,
        })
    for o, records in enumerate(records_by_order):
        for model in MODELS:
            for i, rec in enumerate(records.get(model, ())):
                if (o, model, i) not in claimed:
                    rows.append({
                        "model": model, "mode": None, "title": "irregular (no Table 1 mode)",
                        "ideal": None, "learned": rec, "order": o,
                    })
    return rows


def _coef_distance(rec: Mapping[str, Any], target: Mapping[str, float], constant: float) -> float:
    coefs = rec["coefficients"]
    names = set(coefs) | set(target)
    diff = max((abs(coefs.get(n, 0.0) - target.get(n, 0.0)) for n in names), default=0.0)
    return max(diff, abs(rec["intercept"] - constant))


def ideal_table1(constants: Any) -> list[dict[str, Any]]:
    """Table 1's rows with nothing learned (the model did not run)."""
    rows = match_table1([], constants)
    for row in rows:
        row["orders_found"] = None
    return rows


# ------------------------------------------------------------------ formatting


def number(value: float) -> str:
    """Table 1's style: three significant digits, powers of ten for small magnitudes.

        >>> number(0.63799), number(-3.04e-17), number(3.92e-4), number(9.8e-4)
        ('0.638', '-3.04e-17', '3.92e-4', '9.8e-4')
    """
    if value == 0:
        return "0"
    if abs(value) >= 1e-3:
        return f"{value:.3g}"
    mantissa, exponent = f"{value:.2e}".split("e")
    return f"{mantissa.rstrip('0').rstrip('.')}e{int(exponent)}"


def formula(coefficients: Mapping[str, float], intercept: float) -> str:
    """`0.638·vx − 0.724·vy + 3.92e-4`: the ball's own columns by short name, vx and vy first.

        >>> formula({"ball.vy": -0.81}, 4.87e-19)
        '−0.81·vy + 4.87e-19'
    """
    order = {"ball.vx": 0, "ball.vy": 1}
    terms = sorted(coefficients.items(), key=lambda kv: (order.get(kv[0], 2), kv[0]))
    parts = []
    for name, value in terms:
        short = name.removeprefix("ball.") if name in order else name
        mag = abs(value)
        body = short if f"{mag:.3g}" == "1" else f"{number(mag)}·{short}"
        parts.append((value < 0, body))
    if intercept != 0 or not parts:
        parts.append((intercept < 0, number(abs(intercept))))
    text = ""
    for i, (negative, body) in enumerate(parts):
        if i == 0:
            text = f"−{body}" if negative else body
        else:
            text += f" {'−' if negative else '+'} {body}"
    return text


def _learned(rec: Mapping[str, Any] | None) -> str:
    if rec is None:
        return "not learned"
    return formula(rec["coefficients"], rec["intercept"])


def table1_markdown(rows: Sequence[Mapping[str, Any]], model_available: bool) -> str:
    """The paper's Table 1: ideal and learned modes side by side, for both models."""
    lines = [
        "# Table 1: ideal modes and the learned modes",
        "",
        "Ideal: from the simulation's own constants (restitution 0.9² = 0.81, gravity "
        "step 9.8 m/s² × 1e-4 s, ramp normal (1, 2)/√5). Learned: the first presentation "
        "order's mode within 1e-3 of the ideal one, after all training blocks.",
        "",
    ]
    if not model_available:
        lines += ["**The modal model (modal.model.ModalModel) is not available: "
                  "nothing was learned, only the ideal modes are listed.**", ""]
    lines += ["| model | mode | ideal | ideal with numbers | learned | orders | max error |",
              "|---|---|---|---|---|---|---|"]
    for row in rows:
        if row.get("mode") is None:
            continue
        found = row.get("orders_found")
        n_orders = row.get("orders_run", len(row.get("by_order") or ()))
        lines.append(
            f"| {row['model']} | {row['title']} | {row['ideal_symbolic']} | {row['ideal']} | "
            f"{_learned(row.get('learned')) if model_available else '—'} | "
            f"{'—' if found is None else f'{found}/{n_orders}'} | "
            f"{'—' if row.get('max_error') is None else number(row['max_error'])} |"
        )
    extra = [row for row in rows if row.get("mode") is None]
    if extra:
        lines += ["", "Modes that match no Table 1 mode (irregular modes left after training):",
                  "", "| model | order | learned | members |", "|---|---|---|---|"]
        for row in extra:
            rec = row["learned"]
            lines.append(f"| {row['model']} | {row['order']} | {_learned(rec)} | "
                         f"{rec.get('members', '—')} |")
    return "\n".join(lines) + "\n"
