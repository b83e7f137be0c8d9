"""What `modal.Dynamics` is given, checked: its targets, its transitions, and the
order of a state's columns against the layout it was fitted on."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from modal.errors import ModalError


def check_targets(targets: object, layout) -> list[str]:
    """`targets` as a list of distinct "object.property" columns of `layout`."""
    if isinstance(targets, str) or not isinstance(targets, Sequence) or not targets:
        raise ModalError(f"targets must be a non-empty list of 'object.property' labels, "
                         f"not {targets!r}")
    out = []
    for t in targets:
        if not isinstance(t, str) or t.count(".") != 1 or "" in t.split("."):
            raise ModalError(f"a target must be 'object.property' such as 'ball.vx', not {t!r}")
        if t not in layout.labels:
            shown = ", ".join(layout.labels[:8])
            raise ModalError(f"target {t!r} is not a column of the state ({shown}, ...)")
        if t in out:
            raise ModalError(f"target {t!r} is given twice")
        out.append(t)
    return out


def transitions(data, next_states, layout):
    """(states, next states, layout) from a Dataset, or from two arrays and a layout."""
    from spatial import Layout
    from spatial.physics import Dataset

    if isinstance(data, Dataset):
        if next_states is not None or layout is not None:
            raise ModalError("a Dataset carries its next states and layout: pass neither")
        return np.asarray(data.states), np.asarray(data.next_states), data.layout
    if not isinstance(layout, Layout):
        raise ModalError("state arrays need their next_states and layout= (a spatial.Layout)")
    try:
        S = np.asarray(data, dtype=np.float64)
        N = np.asarray(next_states, dtype=np.float64)
    except (TypeError, ValueError) as err:
        raise ModalError(f"states and next_states must be numeric arrays: {err}") from None
    if S.ndim != 2 or S.shape[1] != layout.size or N.shape != S.shape:
        raise ModalError(f"states {S.shape} and next_states {N.shape} must both be "
                         f"(rows, {layout.size}) for this layout")
    return S, N, layout


def layout_permutation(given, model) -> np.ndarray:
    """perm[j] = the column of `given` holding the model layout's column j."""
    try:
        if sorted(given.names) != sorted(model.names):
            raise ValueError("other objects")
        for name in model.names:
            if given[name] != model[name]:
                raise ValueError(f"object {name!r} differs")
        return np.array([given.index(o, p) for o, p in model.columns], dtype=np.int64)
    except ValueError as err:
        raise ModalError(f"the state's layout does not describe the dynamics' objects ({err}): "
                         f"{given!r} vs {model!r}") from None
