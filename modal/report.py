"""Write a reproduction's files: results.json, table1.md, report.md (and the figures).

Every file is written to a temporary name beside its final one and renamed,
so an interrupted run never leaves a half-written result behind.

    >>> paths = write(results, "out/")                     # doctest: +SKIP
    >>> sorted(p.name for p in paths)                      # doctest: +SKIP
    ['fig5.png', 'fig6.png', 'report.md', 'results.json', 'table1.md']
"""

from __future__ import annotations

import json
import os
import platform
import sys
import tempfile
from collections.abc import Mapping, Sequence
from importlib import metadata
from pathlib import Path
from typing import Any

from modal.errors import ModalError
from modal.report_text import report_markdown
from modal.table1 import (  # noqa: F401 (match_table1 and ideal_table1 are imported from here)
    MATCH_TOL,
    formula,
    ideal_table1,
    match_table1,
    number,
    table1_markdown,
)

FORMAT = "modal.reproduce/1"
TARGETS = {"ratio_vx": 0.01, "ratio_vy": 0.02, "factor": 5.0, "foil_hard": 0.999}
"""Issue 16's bars at the last curve point, for every order: the ratios, the factor below
the strongest practitioner baseline, FOIL's accuracy on the hard vx steps."""


def atomic_write(path: str | os.PathLike[str], text: str) -> None:
    """Write `text` to `path` completely or not at all (foilkit.fileio.atomic_write)."""
    from foilkit.fileio import atomic_write as write_file

    write_file(path, text, error=ModalError)


def versions() -> dict[str, str | None]:
    """Versions of Python and of every library the experiment touches."""
    out: dict[str, str | None] = {"python": platform.python_version()}
    for dist in ("foilkit", "numpy", "scipy", "scikit-learn", "pymunk", "shapely", "matplotlib",
                 "threadpoolctl"):
        try:
            out[dist] = metadata.version(dist)
        except metadata.PackageNotFoundError:
            out[dist] = None
    return out


def results_dict(results: Any) -> dict[str, Any]:
    """The results file's content: every number behind Table 1 and Figures 5 and 6."""
    curves = results.curves()
    return {
        "format": FORMAT,
        "protocol": results.settings.name,
        "model_available": results.model_available,
        "errors": results.errors,
        "model_orders": results.model_orders,
        "table1": results.table1,
        "baselines": results.baselines,
        "fig5": curves["fig5"],
        "fig6": curves["fig6"],
        "checks": checks(curves, results.table1, results.model_available),
        "seconds": results.seconds,
        "timing": results.timing,
        "settings": results.settings.to_dict(),
        "seeds": results.seeds,
        "data": results.data,
        "mode_counts": results.mode_counts,
        "models": results.model_texts,
        "versions": versions(),
        "machine": {
            "platform": platform.platform(), "cpus": os.cpu_count(),
            "load_average_at_end": list(os.getloadavg()),
            "argv": sys.argv,
        },
    }


def prepare_folder(out: str | os.PathLike[str]) -> Path:
    """Create the output folder (and parents) and make sure files can be written in it.

    Called before a long run, so a bad --out fails in a second, not after it.
    """
    out = Path(out)
    try:
        out.mkdir(parents=True, exist_ok=True)
        fd, probe = tempfile.mkstemp(dir=out, prefix=".probe.")
        os.close(fd)
        os.unlink(probe)
    except OSError as err:
        raise ModalError(f"cannot write to the output folder {os.fspath(out)!r}: "
                         f"{err.strerror or err}") from None
    return out


def write(results: Any, out: str | os.PathLike[str], figures: bool = True) -> list[Path]:
    """Write results.json, table1.md, report.md and (with `figures`) fig5.png, fig6.png."""
    return render(results_dict(results), out, figures)


def render(data: Mapping[str, Any], out: str | os.PathLike[str], figures: bool = True
           ) -> list[Path]:
    """Write the files from a results dictionary (what results.json holds).

    `render(json.load(open("results.json")), "out/")` redraws a finished run.
    """
    out = prepare_folder(out)
    paths = []
    if figures:
        from modal import figures as figs

        note = "" if data["model_available"] else "model not available"
        figs.fig5(data["fig5"], out / "fig5.png", note)
        figs.fig6(data["fig6"], out / "fig6.png", note)
        paths += [out / "fig5.png", out / "fig6.png"]
    texts = {
        "results.json": json.dumps(data, indent=1, allow_nan=False) + "\n",
        "table1.md": table1_markdown(data["table1"], data["model_available"]),
        "report.md": report_markdown(data),
    }
    for name, text in texts.items():
        atomic_write(out / name, text)
        paths.append(out / name)
    return paths


def checks(curves: Mapping[str, Any], table: Sequence[Mapping[str, Any]], model_available: bool
           ) -> dict[str, Any]:
    """Issue 16's targets at the last curve point, each with its numbers and pass / fail.

    Every order must meet them: the worst order's ratio and accuracy are checked.
    """
    if not model_available:
        return {"model_available": False}
    fig5, fig6 = curves["fig5"], curves["fig6"]
    out: dict[str, Any] = {}
    for m in ("vx", "vy"):
        worst = max(run[-1] for run in fig5[m]["mm"]["runs"])
        bar = TARGETS[f"ratio_{m}"]
        out[f"{m}_ratio_at_most_{bar:g}_every_order"] = {"value": worst, "pass": worst <= bar}
        best = fig5[m].get("best")
        if best is not None:
            strong = best["median"][-1]
            factor = strong / worst if worst > 0 else float("inf")
            out[f"{m}_{TARGETS['factor']:g}x_below_strongest_baseline"] = {
                "value": factor if factor != float("inf") else None,
                "pass": factor >= TARGETS["factor"],
            }
    foil = min(run[-1] for run in fig6["vx_hard"]["foil"]["runs"])
    out[f"foil_hard_at_least_{TARGETS['foil_hard']:g}_every_order"] = {
        "value": foil, "pass": foil >= TARGETS["foil_hard"]}
    ideal = [row for row in table if row.get("mode") is not None]
    out["table1_within_1e-3"] = {
        "value": {f"{r['model']} {r['mode']}": r["orders_found"] for r in ideal},
        "pass": all(r["orders_found"] == r["orders_run"] for r in ideal),
    }
    irregular: dict[str, int] = {}
    for row in table:
        if row.get("mode") is None:
            key = f"{row['model']} order {row['order']}"
            irregular[key] = irregular.get(key, 0) + 1
    most = max(irregular.values(), default=0)
    out["at_most_one_irregular_mode_per_model"] = {"value": most, "pass": most <= 1}
    return out
