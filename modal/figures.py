"""The paper's Figures 5 and 6 drawn from a results dictionary (matplotlib, extra `plot`).

Both take the `fig5` / `fig6` parts of `results.json` (median, p5 and p95
per curve point) and write a PNG. matplotlib is imported only here, with the
non-interactive Agg backend, so the experiment itself never needs it.

    >>> fig5(results["fig5"], "fig5.png")                  # doctest: +SKIP
"""

from __future__ import annotations

import os
from collections.abc import Mapping
from typing import Any

import numpy as np

from modal.errors import ModalError

_STYLE = {
    "mm": ("MM (our model)", "#1f5fa8", "o"),
    "lwr": ("LWR", "#c0392b", "s"),
    "foil": ("FOIL (our classifier)", "#1f5fa8", "o"),
    "svm": ("SVM (quadratic kernel)", "#d68910", "s"),
    "nn": ("1-NN", "#7d3c98", "^"),
    "best": ("strongest practitioner baseline", "#27ae60", "D"),
}


def _pyplot():
    try:
        import matplotlib
    except ModuleNotFoundError:
        raise ModalError(
            "drawing the figures needs matplotlib: pip install 'foilkit[plot]'"
        ) from None
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _curve(ax: Any, blocks: list[int], curve: Mapping[str, list[float]] | None, key: str,
           floor: float | None = None, name: str | None = None) -> None:
    label, color, marker = _STYLE[key]
    if name:
        label = f"{name} (strongest baseline)"
    if curve is None:
        ax.plot([], [], color=color, label=f"{label}: not run")
        return
    lo, mid, hi = curve["p5"], curve["median"], curve["p95"]
    if floor is not None:
        lo, mid, hi = ([max(v, floor) for v in c] for c in (lo, mid, hi))
    ax.fill_between(blocks, lo, hi, color=color, alpha=0.18, linewidth=0)
    ax.plot(blocks, mid, color=color, marker=marker, markersize=4, linewidth=1.6, label=label)


def _save(fig: Any, path: str | os.PathLike[str]) -> None:
    """Write the PNG beside its final name, then rename: no half-written figure."""
    from foilkit.fileio import atomic_write

    atomic_write(path, lambda out: fig.savefig(out, format="png", dpi=130), error=ModalError,
                 what="figure")


def _axes_blocks(ax: Any, blocks: list[int]) -> None:
    ax.set_xscale("log")
    ax.set_xticks(blocks)
    ax.set_xticklabels([str(b) for b in blocks])
    ax.minorticks_off()
    ax.set_xlabel("training blocks")
    ax.grid(True, which="major", alpha=0.3)


def fig5(fig5_data: Mapping[str, Any], path: str | os.PathLike[str], note: str = "") -> None:
    """Error ratio (log scale) against training blocks, MM vs LWR, vx (hard steps) and vy."""
    plt = _pyplot()
    fig, axes = plt.subplots(1, 2, figsize=(10, 4.2), constrained_layout=True)
    titles = {"vx": "x velocity (ramp and bounce steps)", "vy": "y velocity (all steps)"}
    for ax, model in zip(axes, ("vx", "vy"), strict=True):
        data = fig5_data[model]
        # A perfect prediction has ratio 0, which a log axis cannot show.
        floor = 1e-7
        for key in ("mm", "lwr", "best"):
            if key == "best" and not data.get(key):
                continue
            _curve(ax, data["blocks"], data.get(key), key, floor=floor,
                   name=data.get("best_name") if key == "best" else None)
        ax.axhline(1.0, color="0.4", linestyle="--", linewidth=1, label="no change")
        lows = [v for key in ("mm", "lwr", "best") if data.get(key) for v in data[key]["p5"]]
        if any(v < floor for v in lows):
            ax.annotate(f"values below {floor:g} drawn at {floor:g}", (0.01, 0.01),
                        xycoords="axes fraction", fontsize=7, color="0.4")
        ax.set_yscale("log")
        _axes_blocks(ax, data["blocks"])
        ax.set_title(titles[model])
        ax.set_ylabel("prediction error / no-change error")
        ax.legend(loc="best", fontsize=8)
    fig.suptitle("Figure 5: prediction error, medians over orders with 5-95% bands"
                 + (f" ({note})" if note else ""), fontsize=10)
    _save(fig, path)
    plt.close(fig)


def fig6(fig6_data: Mapping[str, Any], path: str | os.PathLike[str], note: str = "") -> None:
    """Mode-classification accuracy against training blocks: FOIL vs SVM vs 1-NN."""
    plt = _pyplot()
    fig, axes = plt.subplots(1, 3, figsize=(13, 4.2), constrained_layout=True, sharey=True)
    titles = {
        "vx_all": "x velocity modes, All",
        "vx_hard": "x velocity modes, Hard (ramp and bounce)",
        "vy_all": "y velocity modes, All",
    }
    for ax, cond in zip(axes, ("vx_all", "vx_hard", "vy_all"), strict=True):
        data = fig6_data[cond]
        for key in ("foil", "svm", "nn", "best"):
            if key == "best" and not data.get(key):
                continue
            _curve(ax, data["blocks"], data.get(key), key,
                   name=data.get("best_name") if key == "best" else None)
        ax.set_ylim(-0.02, 1.02)
        _axes_blocks(ax, data["blocks"])
        ax.set_title(titles[cond], fontsize=10)
        ax.legend(loc="best", fontsize=8)
    axes[0].set_ylabel("classification accuracy")
    fig.suptitle("Figure 6: mode classifiers, medians over orders with 5-95% bands"
                 + (f" ({note})" if note else ""), fontsize=10)
    _save(fig, path)
    plt.close(fig)


def rollout_paths(predicted: Any, simulated: Any, layout: Any, path: str | os.PathLike[str],
                  obj: str = "ball", title: str = "") -> None:
    """A predicted path of `obj` against the simulated one, over the scene, and the
    distance between them at every step.

    `predicted` and `simulated` are (steps + 1, d) state arrays in `layout`;
    the other objects are drawn where the first simulated state has them.
    """
    from spatial import Scene

    plt = _pyplot()
    x, y = layout.index(obj, "x"), layout.index(obj, "y")
    pred, sim = np.asarray(predicted), np.asarray(simulated)
    fig, (room, gap) = plt.subplots(1, 2, figsize=(11, 4.6), constrained_layout=True)
    scene = Scene.from_state(sim[0], layout)
    for other in scene:
        if other.name == obj:
            continue
        xs, ys = scene.geometry(other.name).exterior.xy
        room.fill(xs, ys, color="0.85", edgecolor="0.45", linewidth=0.8)
    room.plot(sim[:, x], sim[:, y], color="#1f5fa8", linewidth=2.2, label="simulated")
    room.plot(pred[:, x], pred[:, y], color="#c0392b", linewidth=1.1, linestyle="--",
              label="predicted")
    room.plot(sim[0, x], sim[0, y], "o", color="0.2", markersize=4, label="start")
    both = np.concatenate([pred[:, [x, y]], sim[:, [x, y]]])
    lo, hi = both.min(axis=0), both.max(axis=0)
    # A block's path spans millimetres to centimetres, its hops far less: each
    # axis is zoomed on the path (unequal scales), with the objects beside it.
    pad = np.maximum((hi - lo) * 0.15, 5e-4)
    room.set_xlim(lo[0] - pad[0], hi[0] + pad[0])
    room.set_ylim(lo[1] - pad[1], hi[1] + pad[1])
    room.set_xlabel("x (m)")
    room.set_ylabel("y (m)")
    room.set_title(f"path of the {obj}'s centre (axes zoomed separately)", fontsize=10)
    room.legend(loc="best", fontsize=8)
    error = np.hypot(pred[:, x] - sim[:, x], pred[:, y] - sim[:, y]) * 1e3
    floor = 1e-9
    gap.plot(np.arange(len(error)), np.maximum(error, floor), color="#c0392b")
    gap.axhline(1e-3, color="0.4", linestyle="--", linewidth=1, label="1 µm")
    gap.set_yscale("log")
    gap.set_xlabel("step")
    gap.set_ylabel("distance predicted - simulated (mm)")
    gap.set_title(f"position error (values under {floor:g} mm drawn at {floor:g})", fontsize=10)
    gap.legend(loc="best", fontsize=8)
    gap.grid(True, alpha=0.3)
    if title:
        fig.suptitle(title, fontsize=10)
    _save(fig, path)
    plt.close(fig)
