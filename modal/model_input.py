"""Reading a `ModalModel`'s inputs: a Dataset, scenes, or a state array with its facts.

`read_input` turns any accepted input into (state rows, next values, one
fact set per row, layout), checking it against what the model was fitted
on; the helpers check and resolve the model's target and column choices.
"""

from __future__ import annotations

import os
from collections.abc import Iterable, Sequence

import numpy as np

from modal.baselines import as_state_matrix
from modal.errors import ModalError

FEATURES = ("properties", "state")


def read_input(model, data, y, facts, layout, *, fitting: bool):
    """(X, target or None, facts per row, layout) for `model` (a ModalModel) from any of the
    accepted inputs; the model's fitted layout and width, when it has them, must match."""
    from spatial import Layout, Scene, block_facts
    from spatial import facts as scene_facts
    from spatial.physics import Dataset

    obj, prop = split_target(model.target)
    known = getattr(model, "layout_", None)
    if isinstance(data, str | bytes | os.PathLike):
        raise ModalError(
            f"data must be a Dataset, scenes or a state array X, not the file name "
            f"{os.fsdecode(data)!r}: read the file first (spatial.physics.Dataset.load)"
        )
    if isinstance(data, Dataset):
        if y is not None or layout is not None:
            raise ModalError("a Dataset carries its targets and layout: pass neither y nor "
                             "layout")
        lay = data.layout
        same_layout(known, lay)
        if facts is None:
            facts = dataset_facts(data, obj, model.k)
        target = data.next_states[:, target_index(lay, obj, prop)] if fitting else None
        return np.asarray(data.states), target, list(facts), lay
    if isinstance(data, Scene):
        data = [data]
    if not isinstance(data, np.ndarray) and isinstance(data, Iterable):
        items = data if isinstance(data, list | tuple) else list(data)
        if len(items) and _is_scene_item(items[0]):
            return _read_scenes(model, items, y, facts, layout, fitting, scene_facts)
        data = items
    try:
        X = np.asarray(data, dtype=np.float64)
    except (TypeError, ValueError) as err:
        raise ModalError(f"X must be a numeric state array: {err}") from None
    if X.ndim == 1:
        X = X.reshape(1, -1)
    X = as_state_matrix(X, "X", getattr(model, "n_features_in_", None))
    lay = layout if layout is not None else known
    if lay is not None and not isinstance(lay, Layout):
        raise ModalError(f"layout must be a spatial.Layout, not {type(lay).__name__}")
    same_layout(known, lay)
    if lay is not None and X.shape[1] != lay.size:
        raise ModalError(f"X has {X.shape[1]} columns but the layout has {lay.size}")
    if facts is None:
        if lay is None:
            raise ModalError("give facts= (one fact set per row) or layout= to compute them")
        facts = block_facts(X, lay, obj, model.k)
    target = None
    if fitting:
        if y is None:
            raise ModalError("fit(X, y): the target's next values y are missing")
        target = np.asarray(y, dtype=np.float64).reshape(-1)
        if target.shape != (X.shape[0],):
            raise ModalError(f"y has {target.size} values but X has {X.shape[0]} rows")
    return X, target, list(facts), lay

def _read_scenes(model, items, y, facts, layout, fitting, scene_facts):
    obj, prop = split_target(model.target)
    if fitting:
        if y is not None:
            raise ModalError("fitting on scenes takes (scene, next value) pairs, not y")
        try:
            scenes, target = zip(*items, strict=True)
        except (TypeError, ValueError):
            raise ModalError("fitting on scenes takes (scene, next value) pairs") from None
        target = np.asarray(target, dtype=np.float64)
    else:
        scenes = [s[0] if isinstance(s, tuple) else s for s in items]
        target = None
    lay = getattr(model, "layout_", None) or layout or scenes[0].layout
    try:
        X = np.vstack([s.to_state(lay) for s in scenes])
    except Exception as err:
        raise ModalError(f"a scene does not fit the model's layout: {err}") from None
    if facts is None:
        facts = [scene_facts(s, obj, model.k) for s in scenes]
    return X, target, list(facts), lay


def check_length(row_facts: list, X: np.ndarray) -> None:
    if len(row_facts) != len(X):
        raise ModalError(
            f"facts has {len(row_facts)} fact sets but there are {len(X)} rows; give one per row"
        )


def _is_scene_item(item: object) -> bool:
    from spatial import Scene

    return isinstance(item, Scene) or (
        isinstance(item, tuple) and len(item) == 2 and isinstance(item[0], Scene)
    )


def dataset_facts(data, focus: str, k: int = 1) -> list:
    """The spatial facts of every row of a `spatial.physics.Dataset`, about `focus`.

    Computed block by block, so static objects are placed once per block; pass
    the result as `facts=` to fit and predict several models on the same rows.
    """
    from spatial import block_facts

    out: list = [None] * len(data)
    order = np.argsort(data.block, kind="stable")
    blocks = data.block[order]
    cuts = np.flatnonzero(np.diff(blocks)) + 1
    for rows in np.split(order, cuts):
        if len(rows):
            for r, f in zip(rows.tolist(), block_facts(data.states[rows], data.layout, focus, k),
                            strict=True):
                out[r] = f
    return out


def split_target(target: object) -> tuple[str, str]:
    if not isinstance(target, str) or target.count(".") != 1 or "" in target.split("."):
        raise ModalError(f"target must be 'object.property' such as 'ball.vx', not {target!r}")
    obj, prop = target.split(".")
    return obj, prop


def target_index(layout, obj: str, prop: str) -> int:
    try:
        return layout.index(obj, prop)
    except Exception:
        raise ModalError(f"target {obj}.{prop} is not in the layout ({few(layout.labels)})"
                         ) from None


def state_names(layout, d: int, names: Sequence[str] | None) -> list[str]:
    if layout is not None:
        if names is not None and list(names) != list(layout.labels):
            raise ModalError("feature_names differ from the layout's column labels")
        return list(layout.labels)
    if names is None:
        raise ModalError("plain arrays need their column labels: pass layout= or feature_names=")
    names = [str(n) for n in names]
    if len(names) != d:
        raise ModalError(f"feature_names has {len(names)} labels but X has {d} columns")
    if len(set(names)) != len(names):
        raise ModalError("feature_names repeat a label")
    return names


def same_layout(known, layout) -> None:
    if known is not None and layout is not None and known != layout:
        raise ModalError("the data's layout differs from the one the model was fitted on")


def columns(spec, layout, names: list[str], what: str) -> list[int]:
    if isinstance(spec, str):
        if spec == "state":
            return list(range(len(names)))
        if spec == "properties":
            if layout is None:
                return list(range(len(names)))
            return [layout.index(o.name, p) for o in layout for p in o.props]
        raise ModalError(f"{what} must be one of {FEATURES} or a list of column labels, "
                         f"not {spec!r}")
    cols = []
    for label in spec:
        if label not in names:
            raise ModalError(f"{what}: {label!r} is not a state column ({few(names)})")
        cols.append(names.index(label))
    if not cols:
        raise ModalError(f"{what} names no columns")
    return cols


def few(names: Sequence[str]) -> str:
    shown = ", ".join(names[:8])
    return shown + (f" and {len(names) - 8} more" if len(names) > 8 else "")


def check_facts(patterns, layout, focus: str) -> None:
    """ModalError naming the first row whose facts name an object `layout` does not have,
    or do not mention the modeled object `focus`."""
    known = None if layout is None else set(layout.names)
    for p, pattern in enumerate(patterns.patterns):
        names = {v for _, args in pattern for v in args}
        row = int(patterns.first_row[p])
        if known is not None and names - known:
            strange = ", ".join(map(repr, sorted(names - known, key=str)))
            raise ModalError(
                f"facts of row {row} name objects not in the scene: {strange} "
                f"(the layout has {', '.join(sorted(known))})"
            )
        if pattern and focus not in names:
            raise ModalError(
                f"facts of row {row} do not mention the modeled object {focus!r}"
            )
