"""Polygon arithmetic shared by `PlacedScene` and `Placement`: an object's placed
vertices, point-to-convex-polygon distances (scalar and vectorised, vertex for vertex
the same) and the polygon that stands in for an ellipse."""

from __future__ import annotations

import math
from collections.abc import Sequence
from functools import lru_cache
from typing import Protocol

import numpy as np

from .shape import Shape

ELLIPSE_VERTICES = 64
"""Vertices of the polygon that stands in for a circle scaled unequally (an ellipse)."""


class Placeable(Protocol):
    """What placing reads of an object (a `SceneObject` or a pose): shape, pose, scale."""

    shape: Shape
    x: float
    y: float
    rotation: float
    sx: float
    sy: float


def place(obj: Placeable) -> tuple[list[float], list[float]]:
    """The placed vertices of a polygon (or ellipse) object, as x and y lists."""
    shape = obj.shape
    local = shape.vertices if shape.radius is None else ellipse_vertices(shape.radius)
    c, s = math.cos(obj.rotation), math.sin(obj.rotation)
    sx, sy, x, y = obj.sx, obj.sy, obj.x, obj.y
    # The same operations, in the same order, as Placement's numpy code.
    xx, xy, yx, yy = c * sx, s * sy, s * sx, c * sy
    xs: list[float] = []
    ys: list[float] = []
    # A plain loop: cheaper than two comprehensions over three or four vertices.
    for vx, vy in local:
        xs.append(x + xx * vx - xy * vy)
        ys.append(y + yx * vx + yy * vy)
    return xs, ys


def point_polygon(
    point: tuple[float, float], polygon: tuple[Sequence[float], Sequence[float]]
) -> float:
    """Distance from a point to a convex polygon (either orientation), 0 inside.

    The nearest point of each edge is its foot when that falls inside the
    edge, else an end vertex, measured from the vertex itself so that a
    repeated vertex adds nothing new. `points_polygons` is the same for arrays.
    """
    px, py = point
    xs, ys = polygon
    ax, ay = xs[-1], ys[-1]
    pos = neg = False
    best = math.inf
    for bx, by in zip(xs, ys, strict=True):
        ex, ey = bx - ax, by - ay
        wx, wy = px - ax, py - ay
        cross = ex * wy - ey * wx
        if cross > 0:
            pos = True
        elif cross < 0:
            neg = True
        t = (wx * ex + wy * ey) / (ex * ex + ey * ey or 1.0)
        if t <= 0:
            dx, dy = wx, wy
        elif t >= 1:
            dx, dy = px - bx, py - by
        else:
            dx, dy = wx - t * ex, wy - t * ey
        sq = dx * dx + dy * dy
        if sq < best:
            best = sq
        ax, ay = bx, by
    return math.sqrt(best) if pos and neg else 0.0


def points_polygons(px: np.ndarray, py: np.ndarray, xs: np.ndarray, ys: np.ndarray) -> np.ndarray:
    """`point_polygon` for points (k,) and polygons (k, m), vertex for vertex the same."""
    # Each vertex's predecessor (np.roll, but without its overhead).
    ax = np.concatenate([xs[:, -1:], xs[:, :-1]], axis=1)
    ay = np.concatenate([ys[:, -1:], ys[:, :-1]], axis=1)
    ex, ey = xs - ax, ys - ay
    wx, wy = px[:, None] - ax, py[:, None] - ay
    cross = ex * wy - ey * wx
    outside = (cross > 0).any(axis=1) & (cross < 0).any(axis=1)
    length = ex * ex + ey * ey
    t = (wx * ex + wy * ey) / np.where(length == 0, 1.0, length)
    dx = np.where(t <= 0, wx, np.where(t >= 1, px[:, None] - xs, wx - t * ex))
    dy = np.where(t <= 0, wy, np.where(t >= 1, py[:, None] - ys, wy - t * ey))
    best = (dx * dx + dy * dy).min(axis=1)
    return np.where(outside, np.sqrt(best), 0.0)


@lru_cache(maxsize=256)
def extremes(vertices: tuple[tuple[float, float], ...]) -> tuple[float, float, float, float]:
    xs, ys = zip(*vertices, strict=True)
    return min(xs), min(ys), max(xs), max(ys)


@lru_cache(maxsize=64)
def ellipse_vertices(radius: float) -> tuple[tuple[float, float], ...]:
    """A circle of `radius` as a regular polygon, to be scaled into an ellipse."""
    step = 2 * math.pi / ELLIPSE_VERTICES
    return tuple(
        (radius * math.cos(k * step), radius * math.sin(k * step)) for k in range(ELLIPSE_VERTICES)
    )
