"""FOIL's information gain, for one literal or, vectorised, for every threshold.

    >>> round(float(foil_gain(10, 10, 10, 10, 0)), 3)
    10.0
"""

from __future__ import annotations

import math

import numpy as np

_SCALARS = frozenset({int, float})


def info(p, n):
    """Bits to signal that a tuple is positive: -log2(p / (p + n))."""
    if p.__class__ in _SCALARS and n.__class__ in _SCALARS:
        # The search asks about one clause at a time, thousands of times a fit: no
        # arrays, no error state. numpy's log2 still, for the same bits as on arrays.
        if p > 0:
            return -float(np.log2(p / (p + n)))
        return math.inf if p + n > 0 else math.nan
    p = np.asarray(p, dtype=np.float64)
    n = np.asarray(n, dtype=np.float64)
    with np.errstate(divide="ignore", invalid="ignore"):
        return -np.log2(p / (p + n))


def foil_gain(t, p0, n0, p1, n1):
    """`t * (info(p0, n0) - info(p1, n1))`; no positive tuple left means no gain."""
    t = np.asarray(t, dtype=np.float64)
    with np.errstate(invalid="ignore"):
        gain = t * (info(p0, n0) - info(p1, n1))
    return np.where(np.asarray(p1) > 0, gain, 0.0)


def threshold_gains(values: np.ndarray, is_pos: np.ndarray, p0: int, n0: int):
    """Gains of `X =< c` and `X > c` for every midpoint c between distinct values.

    `values` holds X per binding (NaN where X is not a number), `is_pos` the
    label per binding. Returns (lows, highs, gain_le, gain_gt): cut c lies
    between lows[j] and highs[j].
    """
    ok = ~np.isnan(values)
    values, is_pos = values[ok], is_pos[ok]
    distinct, inverse = np.unique(values, return_inverse=True)
    if len(distinct) < 2:
        empty = np.empty(0)
        return empty, empty, empty, empty
    pos = np.bincount(inverse, weights=is_pos, minlength=len(distinct))
    allc = np.bincount(inverse, minlength=len(distinct)).astype(np.float64)
    p_le = np.cumsum(pos)[:-1]
    n_le = np.cumsum(allc)[:-1] - p_le
    p_gt = pos.sum() - p_le
    n_gt = (allc.sum() - pos.sum()) - n_le
    gain_le = foil_gain(p_le, p0, n0, p_le, n_le)
    gain_gt = foil_gain(p_gt, p0, n0, p_gt, n_gt)
    return distinct[:-1], distinct[1:], gain_le, gain_gt


def short_cut(low: float, high: float) -> float:
    """A number in [low, high) with as few digits as possible, near their midpoint.

    Thresholds print as `C =< 0.4` rather than `C =< 0.38950000000000001`.

        >>> short_cut(0.374, 0.405)
        0.4
    """
    mid = (low + high) / 2
    for digits in range(0, 16):
        cut = round(mid, digits)
        if low <= cut < high:
            return float(cut)
    return float(mid)
