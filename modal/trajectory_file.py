"""Rollout files: a predicted trajectory beside the simulated one, in one `.npz`
(`foilkit rollout --out`)."""

from __future__ import annotations

import json
import os
from collections.abc import Mapping

import numpy as np

from modal.errors import ModalError


def save_trajectory(path: str | os.PathLike, predicted: np.ndarray, simulated: np.ndarray,
                    layout, error: np.ndarray, meta: Mapping[str, object]) -> None:
    """Write a rollout and its simulated truth to one .npz, atomically.

    Arrays `predicted`, `simulated` ((steps + 1, d) states), `labels` (the d
    column labels), `error` (the position error at each step, m) and `meta`
    (JSON: `meta` plus the layout).
    """
    doc = json.dumps({**meta, "layout": layout.to_dict()})

    def write(out) -> None:
        np.savez_compressed(out, predicted=predicted, simulated=simulated,
                            labels=np.array(layout.labels), error=error, meta=np.array(doc))

    from foilkit.fileio import atomic_write

    atomic_write(path, write, error=ModalError, what="trajectory file")
