"""Placed shapes: an object's own-frame shape moved to its pose and scale.

`PlacedScene` places the objects of one scene with Python arithmetic;
`Placement` places a layout's objects over a whole block of steps with numpy.
Both do the same operations in the same order, so they give the same numbers,
and both measure distances the same way: with shapely between two polygons,
and with their own arithmetic (the same in both) where a circle is involved.
A circle scaled equally on both axes stays exact: its centre point and
radius, a distance being the distance from the centre minus the radius. A
circle scaled unequally is an ellipse and becomes an inscribed polygon of
`ELLIPSE_VERTICES` vertices (distances then err by at most
r·(1 − cos(π/64)) ≈ 0.12% of r).
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from functools import lru_cache
from typing import NamedTuple, Protocol

import numpy as np
import shapely

from .errors import SceneError
from .layout import Layout, Shape, check_contact_eps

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


class PlacedScene:
    """The placed shapes of one scene, as plain Python numbers.

    One scene is small: Python arithmetic on a few vertices is cheaper than a
    chain of numpy calls on tiny arrays. The arithmetic is the same, operation
    for operation, as `Placement` does for a block, so both give identical
    numbers. A polygon's bounds are found without keeping its placed
    vertices (an unrotated one's from its own-frame extremes: scaling and
    shifting keep the order of the coordinates); the vertices are placed only
    once a distance needs them, and shapely geometries are made only for
    pairs of polygons. `bounds[i]` is
    `(min x, min y, max x, max y)`, `radius[i]` is 0 for polygons.
    """

    __slots__ = ("bounds", "radius", "size", "eps", "slack", "_objects", "_ref", "_verts",
                 "_geoms")

    def __init__(
        self, objects: Sequence[Placeable], contact_eps: float | None
    ) -> None:
        n = len(objects)
        radius = self.radius = [0.0] * n
        self._objects = objects
        # A point inside each shape (a circle's centre, a polygon's first vertex).
        ref: list[tuple[float, float]] = []
        self._ref = ref
        # Placed polygon vertices as (xs, ys), made on first use; None for a round circle.
        verts: list[tuple[list[float], list[float]] | None] = [None] * n
        self._verts = verts
        # Shapely geometries, made on first use (None until then).
        self._geoms = np.full(n, None, dtype=object)
        bounds: list[tuple[float, float, float, float]] = []
        self.bounds = bounds
        cos, sin = math.cos, math.sin
        for i, obj in enumerate(objects):
            shape = obj.shape
            x, y, sx, sy = obj.x, obj.y, obj.sx, obj.sy
            rad = shape.radius
            if rad is not None and abs(sx) == abs(sy):
                r = radius[i] = rad * abs(sx)
                left, bottom, right, top = x - r, y - r, x + r, y + r
                ref.append((x, y))
            elif obj.rotation == 0 and rad is None:
                x0, y0, x1, y1 = _extremes(shape.vertices)
                vx, vy = shape.vertices[0]
                left, right = (x + sx * x0, x + sx * x1) if sx > 0 else (x + sx * x1, x + sx * x0)
                bottom, top = (y + sy * y0, y + sy * y1) if sy > 0 else (y + sy * y1, y + sy * y0)
                ref.append((x + sx * vx, y + sy * vy))
            else:
                # `_place`'s arithmetic, keeping only the extremes: about half the
                # cost of building the vertex lists, which `_vertices` makes if needed.
                c, s = cos(obj.rotation), sin(obj.rotation)
                xx, xy, yx, yy = c * sx, s * sy, s * sx, c * sy
                local = shape.vertices if rad is None else _ellipse_vertices(rad)
                vx, vy = local[0]
                left = right = x + xx * vx - xy * vy
                bottom = top = y + yx * vx + yy * vy
                ref.append((left, bottom))
                for vx, vy in local:
                    px = x + xx * vx - xy * vy
                    py = y + yx * vx + yy * vy
                    if px < left:
                        left = px
                    elif px > right:
                        right = px
                    if py < bottom:
                        bottom = py
                    elif py > top:
                        top = py
            bounds.append((left, bottom, right, top))
        far = 0.0
        if n:
            lo_x, lo_y, hi_x, hi_y = zip(*bounds, strict=True)
            left, bottom, right, top = min(lo_x), min(lo_y), max(hi_x), max(hi_y)
            self.size = max(right - left, top - bottom)
            far = max(-left, -bottom, right, top)
        else:
            self.size = 0.0
        self.eps = 1e-9 * self.size if contact_eps is None else float(contact_eps)
        # How far rounding may put a computed distance outside its bounds; it
        # grows with the coordinates, wherever the scene sits.
        self.slack = 1e-12 * (self.size + far)

    @classmethod
    def from_state(
        cls, state: np.ndarray, layout: Layout, contact_eps: float | None
    ) -> PlacedScene:
        """The placed shapes of one checked state vector, without building its Scene."""
        row = state.tolist()
        poses = []
        start = 0
        for spec in layout:
            poses.append(_Pose(spec.shape, *row[start:start + 5]))
            start += 5 + len(spec.props)
        return cls(poses, contact_eps)

    def _vertices(self, i: int) -> tuple[list[float], list[float]]:
        verts = self._verts[i]
        if verts is None:
            verts = self._verts[i] = _place(self._objects[i])
        return verts

    def _make(self, objects: Iterable[int]) -> None:
        # All at once: a shapely call costs about the same for one shape as for ten.
        geoms = self._geoms
        todo = [i for i in set(objects) if geoms[i] is None]
        circles = [i for i in todo if self.radius[i] > 0]
        polygons = [i for i in todo if self.radius[i] == 0]
        if circles:
            geoms[circles] = shapely.points(np.array([self._ref[i] for i in circles]))
        if polygons:
            rings = [list(zip(*self._vertices(i), strict=True)) for i in polygons]
            m = max(len(ring) for ring in rings)
            # Repeating the last vertex pads rings to one length without changing them.
            geoms[polygons] = shapely.polygons(np.array([ring + ring[-1:] * (m - len(ring))
                                                         for ring in rings]))

    def geometry(self, i: int) -> shapely.Geometry:
        """Object `i`'s placed shapely geometry: a polygon, or a circle's centre point."""
        self._make([i])
        return self._geoms[i]

    def distances(self, a: Sequence[int], b: Sequence[int]) -> list[float]:
        """Distances between the placed shapes of objects `a[k]` and `b[k]` (0 on contact).

        A pair with a round circle is measured here (centre to centre, or
        centre to polygon, minus the radii), a pair of polygons with shapely.
        """
        r = self.radius
        ref = self._ref
        verts = self._verts
        out: list[float] = []
        polygons = []
        for k, (i, j) in enumerate(zip(a, b, strict=True)):
            ri, rj = r[i], r[j]
            if ri > 0:
                if rj > 0:
                    (px, py), (qx, qy) = ref[i], ref[j]
                    dx, dy = qx - px, qy - py
                    gap = math.sqrt(dx * dx + dy * dy)
                else:
                    gap = _point_polygon(ref[i], verts[j] or self._vertices(j))
            elif rj > 0:
                gap = _point_polygon(ref[j], verts[i] or self._vertices(i))
            else:
                polygons.append(k)
                gap = 0.0
            out.append(max(gap - (ri + rj), 0.0))
        if polygons:
            # Each pair in one order: shapely's distance may differ in the last bit
            # with the order of its arguments.
            pa = [min(a[k], b[k]) for k in polygons]
            pb = [max(a[k], b[k]) for k in polygons]
            self._make(pa + pb)
            gaps = shapely.distance(self._geoms[pa], self._geoms[pb]).tolist()
            for k, gap in zip(polygons, gaps, strict=True):
                out[k] = gap
        return out

    def neighbourhood(self, focus: int, k: int) -> tuple[list[int], dict[int, float]]:
        """The objects touching `focus`, or else its `k` nearest; and the distances measured.

        Only objects that may be touching or among the `k` nearest are
        measured: those whose bounding-box gap (a lower bound) is within
        `eps`, or else within the k-th smallest distance between points
        inside the shapes (an upper bound). Equally near objects are taken in
        scene order. `Placement.gaps_from` and facts' block path use the same rule.
        """
        fx0, fy0, fx1, fy1 = self.bounds[focus]
        # The largest of the four box gaps, clipped at 0; plain comparisons
        # cost half what a max() call per object does.
        lower = []
        for x0, y0, x1, y1 in self.bounds:
            gap = x0 - fx1
            other = fx0 - x1
            if other > gap:
                gap = other
            other = y0 - fy1
            if other > gap:
                gap = other
            other = fy0 - y1
            if other > gap:
                gap = other
            lower.append(gap if gap > 0.0 else 0.0)
        lower[focus] = math.inf
        slack = self.slack
        eps = self.eps
        known: dict[int, float] = {}
        near = eps + slack
        close = [j for j, gap in enumerate(lower) if gap <= near]
        if close:
            known.update(zip(close, self.distances([focus] * len(close), close), strict=True))
            touching = [j for j in close if known[j] <= eps]
            if touching:
                return touching, known
        want = min(k, len(lower) - 1)
        if want <= 0:
            return [], known
        r = self.radius
        fx, fy = self._ref[focus]
        rf = r[focus]
        hypot = math.hypot
        upper = [hypot(x - fx, y - fy) - r[j] - rf for j, (x, y) in enumerate(self._ref)]
        del upper[focus]
        # The bound is clipped at 0 like the distances it bounds.
        limit = max(min(upper) if want == 1 else sorted(upper)[want - 1], 0.0) + slack
        batch = [j for j, gap in enumerate(lower) if gap <= limit and j not in known]
        if batch:
            known.update(zip(batch, self.distances([focus] * len(batch), batch), strict=True))
        if want == 1:
            return [min(known, key=lambda j: (known[j], j))], known
        return sorted(sorted(known, key=lambda j: (known[j], j))[:want]), known


class _Pose(NamedTuple):
    """What placing reads of an object: its shape, pose and scale."""

    shape: Shape
    x: float
    y: float
    rotation: float
    sx: float
    sy: float


def _place(obj: Placeable) -> tuple[list[float], list[float]]:
    """The placed vertices of a polygon (or ellipse) object, as x and y lists."""
    shape = obj.shape
    local = shape.vertices if shape.radius is None else _ellipse_vertices(shape.radius)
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


def _point_polygon(
    point: tuple[float, float], polygon: tuple[Sequence[float], Sequence[float]]
) -> float:
    """Distance from a point to a convex polygon (either orientation), 0 inside.

    The nearest point of each edge is its foot when that falls inside the
    edge, else an end vertex, measured from the vertex itself so that a
    repeated vertex adds nothing new. `_points_polygons` is the same for arrays.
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


def _points_polygons(px: np.ndarray, py: np.ndarray, xs: np.ndarray, ys: np.ndarray) -> np.ndarray:
    """`_point_polygon` for points (k,) and polygons (k, m), vertex for vertex the same."""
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
def _extremes(vertices: tuple[tuple[float, float], ...]) -> tuple[float, float, float, float]:
    xs, ys = zip(*vertices, strict=True)
    return min(xs), min(ys), max(xs), max(ys)


class Placement:
    """The placed shapes of a layout's objects over a block of steps.

    Built once per block from a (steps, size) state array; everything is
    arrays over (step, object). Vertices are transformed with numpy for all
    objects at once. Shapely polygons are made only where a distance between
    two polygons is asked for: once for an object whose pose does not change
    over the block, once a step otherwise.

    Attributes: `bounds`, the four (steps, objects) arrays min x, min y,
    max x, max y (kept apart: numpy reduces a contiguous array far faster
    than one axis of a stacked one); `radius` (steps, objects), 0 for
    polygons; `size` (steps,) the larger side of the box around everything;
    `eps` (steps,) the contact distance; `slack` (steps,) how far rounding
    may put a distance outside its bounds.
    """

    def __init__(
        self, states: np.ndarray, layout: Layout, contact_eps: float | None = None
    ) -> None:
        states = layout.check_states(states)
        steps, n = len(states), len(layout)
        cols = layout.pose_columns()
        x, y, rot, sx, sy = (states[:, cols[:, j]] for j in range(5))  # each (steps, objects)
        self.layout = layout
        self.steps = steps
        self._static = (states.min(axis=0) == states.max(axis=0))[cols].all(axis=1)
        self._geoms = np.empty((steps, n), dtype=object)
        self._made = np.zeros((steps, n), dtype=bool)
        # A point inside each shape (a circle's centre, a polygon's first
        # vertex): distances between them bound the true distances from above.
        self._ref_x, self._ref_y = x.copy(), y.copy()
        self._column = np.full(n, -1)
        local = _local_shapes(layout)
        round_ = local.is_circle & (np.abs(sx) == np.abs(sy))  # (steps, objects)
        self.radius = np.abs(sx) * np.where(round_, local.radius, 0.0)
        self.bounds = (x - self.radius, y - self.radius, x + self.radius, y + self.radius)
        # Polygons, and circles that are ellipses at some step, get vertices.
        poly = np.flatnonzero(~round_.all(axis=0))
        self._column[poly] = np.arange(len(poly))
        verts = local.vertices[poly]
        if local.is_circle[poly].any():
            verts = _with_ellipses(local, poly)
        self._local_verts = verts
        self._world = self._place_polygons(poly, verts, round_[:, poly], x, y, rot, sx, sy)
        self._measure_extent(check_contact_eps(contact_eps))
        self._base: Placement | None = None
        self._moving = np.zeros(n, dtype=bool)

    def _measure_extent(self, contact_eps: float | None) -> None:
        """`size`, `slack` and `eps` from the bounds."""
        lo_x, lo_y, hi_x, hi_y = self.bounds
        steps = self.steps
        if lo_x.shape[1]:
            self.size = np.maximum(hi_x.max(axis=1) - lo_x.min(axis=1),
                                   hi_y.max(axis=1) - lo_y.min(axis=1))
            far = np.max([np.abs(p).max(axis=1) for p in self.bounds], axis=0)
        else:
            self.size = far = np.zeros(steps)
        # How far rounding may put a computed distance outside its bounds; it
        # grows with the coordinates, wherever the scene sits.
        self.slack = 1e-12 * (self.size + far)
        if contact_eps is None:
            self.eps = 1e-9 * self.size
        else:
            self.eps = np.full(steps, float(contact_eps))
        self._contact_eps = contact_eps

    def _place_polygons(
        self, idx: np.ndarray, verts: np.ndarray, round_: np.ndarray, *pose: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray]:
        """World vertices, x and y each (steps, polygons, m), of objects `idx` with
        own-frame vertices `verts` (polygons, m, 2).

        Sets their bounds and reference points, except at steps where an
        object is a round circle (`round_`, (steps, polygons)).
        """
        x, y, rot, sx, sy = (p[:, idx, None] for p in pose)
        c, s = np.cos(rot), np.sin(rot)
        vx, vy = verts[:, :, 0], verts[:, :, 1]
        # The same operations, in the same order, as PlacedScene's Python loop.
        wx = x + (c * sx) * vx - (s * sy) * vy
        wy = y + (s * sx) * vx + (c * sy) * vy
        found = (wx.min(axis=2), wy.min(axis=2), wx.max(axis=2), wy.max(axis=2),
                 wx[:, :, 0], wy[:, :, 0])
        planes = (*self.bounds, self._ref_x, self._ref_y)
        for plane, value in zip(planes, found, strict=True):
            plane[:, idx] = np.where(round_, plane[:, idx], value)
        return wx, wy

    def moved(self, states: np.ndarray, objects: np.ndarray) -> Placement:
        """The placement of the same scenes with new `states` in which only the objects
        `objects` (a bool mask over the layout) may have moved.

        The other objects' vertices, shapely polygons and the distances between
        them are this placement's, not recomputed: equal, number for number, to
        `Placement(states, layout)`, at the cost of placing the moving objects.
        A moving object that needs vertices where this placement has none (a
        circle that became an ellipse) gets a placement made from scratch.
        """
        base = self if self._base is None else self._base
        states = base.layout.check_states(states)
        moving = np.asarray(objects, dtype=bool) | self._moving
        if states.shape[0] != base.steps or moving.shape != self._moving.shape:
            raise SceneError(f"moved() takes {base.steps} states and a mask of "
                             f"{len(self._moving)} objects, not {len(states)} and {moving.shape}")
        cols = base.layout.pose_columns()
        x, y, rot, sx, sy = (states[:, cols[moving, j]] for j in range(5))
        local = _local_shapes(base.layout)
        idx = np.flatnonzero(moving)
        round_ = local.is_circle[idx] & (np.abs(sx) == np.abs(sy))
        if (~round_.all(axis=0) & (base._column[idx] < 0)).any():
            return Placement(states, base.layout, base._contact_eps)
        new = object.__new__(Placement)
        new.layout, new.steps, new._base, new._moving = base.layout, base.steps, base, moving
        new._column = base._column
        # A moving object's polygons are made step by step, as for any that moves.
        new._static = base._static & ~moving
        new._geoms = base._geoms.copy()
        new._geoms[:, idx] = None
        new._made = base._made.copy()
        new._made[:, idx] = False
        new.radius = base.radius.copy()
        new.radius[:, idx] = np.abs(sx) * np.where(round_, local.radius[idx], 0.0)
        r = new.radius[:, idx]
        new.bounds = tuple(p.copy() for p in base.bounds)
        for plane, value in zip(new.bounds, (x - r, y - r, x + r, y + r), strict=True):
            plane[:, idx] = value
        new._ref_x, new._ref_y = base._ref_x.copy(), base._ref_y.copy()
        new._ref_x[:, idx], new._ref_y[:, idx] = x, y
        new._world, new._local_verts = base._world, base._local_verts
        poly = idx[base._column[idx] >= 0]
        if len(poly):
            pose = [states[:, cols[:, j]] for j in range(5)]
            full = np.abs(pose[3]) == np.abs(pose[4])
            wx, wy = new._place_polygons(poly, base._local_verts[base._column[poly]],
                                         (local.is_circle & full)[:, poly], *pose)
            new._world = tuple(w.copy() for w in base._world)
            for world, placed in zip(new._world, (wx, wy), strict=True):
                world[:, base._column[poly]] = placed
        new._measure_extent(base._contact_eps)
        return new

    def _make(self, t: np.ndarray, i: np.ndarray) -> None:
        """Make the shapely polygons of objects `i[k]` at steps `t[k]` that are missing."""
        need = ~self._made[t, i]
        if not need.any():
            return
        t, i = t[need], i[need]
        static = self._static[i]
        if static.any():
            objs = np.unique(i[static])
            self._geoms[:, objs] = self._build(np.zeros_like(objs), objs)
            self._made[:, objs] = True
        if not static.all():
            n = self._made.shape[1]
            key = np.unique(t[~static] * n + i[~static])
            t, i = key // n, key % n
            self._geoms[t, i] = self._build(t, i)
            self._made[t, i] = True

    def _build(self, t: np.ndarray, i: np.ndarray) -> np.ndarray:
        """Polygons of objects `i[k]` at steps `t[k]` (never round circles there)."""
        wx, wy = self._world
        col = self._column[i]
        return shapely.polygons(np.stack([wx[t, col], wy[t, col]], axis=-1))

    def distance(self, t: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
        """Distances between the placed shapes of objects `a[k]` and `b[k]` at step `t[k]`.

        0 when they overlap or touch; index arrays of equal length. Pairs with
        a round circle are measured with numpy, as `PlacedScene.distances`
        does; pairs of polygons with shapely.
        """
        ra, rb = self.radius[t, a], self.radius[t, b]
        gap = np.empty(len(t))
        both = (ra > 0) & (rb > 0)
        if both.any():
            tt, aa, bb = t[both], a[both], b[both]
            dx = self._ref_x[tt, bb] - self._ref_x[tt, aa]
            dy = self._ref_y[tt, bb] - self._ref_y[tt, aa]
            gap[both] = np.sqrt(dx * dx + dy * dy)
        wx, wy = self._world
        for circle, ci, pi in ((ra > 0) & ~both, a, b), ((rb > 0) & ~both, b, a):
            if circle.any():
                tt, cc, col = t[circle], ci[circle], self._column[pi[circle]]
                gap[circle] = _points_polygons(self._ref_x[tt, cc], self._ref_y[tt, cc],
                                               wx[tt, col], wy[tt, col])
        polygons = (ra == 0) & (rb == 0)
        if polygons.any():
            tt, aa, bb = t[polygons], a[polygons], b[polygons]
            if self._base is None:
                gap[polygons] = self._polygon_distances(tt, aa, bb)
            else:
                fixed = ~(self._moving[aa] | self._moving[bb])
                gap[np.flatnonzero(polygons)[fixed]] = self._base._fixed_distances(
                    tt[fixed], aa[fixed], bb[fixed])
                if not fixed.all():
                    rest = np.flatnonzero(polygons)[~fixed]
                    gap[rest] = self._polygon_distances(tt[~fixed], aa[~fixed], bb[~fixed])
        gap -= ra + rb
        return np.maximum(gap, 0.0, out=gap)

    def _polygon_distances(self, t: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
        # In one order, as PlacedScene.distances measures them.
        a, b = np.minimum(a, b), np.maximum(a, b)
        self._make(np.concatenate([t, t]), np.concatenate([a, b]))
        return shapely.distance(self._geoms[t, a], self._geoms[t, b])

    def _fixed_distances(self, t: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
        """`_polygon_distances` of pairs of objects that stay put in the placements `moved`
        makes from this one, each measured once and kept."""
        cache = getattr(self, "_pairs", None)
        if cache is None:
            n = len(self.layout)
            cache = self._pairs = np.full((self.steps, n, n), np.nan)
        out = cache[t, a, b]
        todo = np.isnan(out)
        if todo.any():
            out[todo] = cache[t[todo], a[todo], b[todo]] = self._polygon_distances(
                t[todo], a[todo], b[todo])
        return out

    def gaps_from(self, focus: int) -> tuple[np.ndarray, np.ndarray]:
        """(steps, objects) lower and upper bounds of the distances from `focus`.

        Lower: the gap between bounding boxes along the wider axis. Upper: the
        distance between points inside the two shapes. +inf for the focus.
        """
        x0, y0, x1, y1 = self.bounds
        f = focus
        lower = np.maximum(np.maximum(x0 - x1[:, f, None], x0[:, f, None] - x1),
                           np.maximum(y0 - y1[:, f, None], y0[:, f, None] - y1))
        np.maximum(lower, 0.0, out=lower)
        dx = self._ref_x - self._ref_x[:, f, None]
        dy = self._ref_y - self._ref_y[:, f, None]
        upper = np.hypot(dx, dy) - self.radius - self.radius[:, f, None]
        np.maximum(upper, 0.0, out=upper)
        lower[:, f] = upper[:, f] = np.inf
        return lower, upper


class _LocalShapes:
    """A layout's shapes as arrays: radii, and polygons padded to one vertex count.

    Padding repeats a polygon's last vertex, which changes neither its
    bounds nor its distances.
    """

    def __init__(self, layout: Layout) -> None:
        shapes = [o.shape for o in layout]
        self.is_circle = np.array([sh.is_circle for sh in shapes], dtype=bool)
        self.radius = np.array([sh.radius or 0.0 for sh in shapes])
        m = max((len(sh.vertices) for sh in shapes), default=3)
        self.vertices = np.zeros((len(shapes), max(m, 3), 2))
        for i, sh in enumerate(shapes):
            if not sh.is_circle:
                self.vertices[i] = _pad(sh.array, self.vertices.shape[1])


@lru_cache(maxsize=64)
def _local_shapes(layout: Layout) -> _LocalShapes:
    return _LocalShapes(layout)


def _pad(verts: np.ndarray, m: int) -> np.ndarray:
    return np.concatenate([verts, np.repeat(verts[-1:], m - len(verts), axis=0)])


def _with_ellipses(local: _LocalShapes, idx: np.ndarray) -> np.ndarray:
    m = max(local.vertices.shape[1], ELLIPSE_VERTICES)
    return np.stack([
        _pad(np.array(_ellipse_vertices(local.radius[i])) if local.is_circle[i]
             else local.vertices[i], m)
        for i in idx.tolist()
    ])


@lru_cache(maxsize=64)
def _ellipse_vertices(radius: float) -> tuple[tuple[float, float], ...]:
    """A circle of `radius` as a regular polygon, to be scaled into an ellipse."""
    step = 2 * math.pi / ELLIPSE_VERTICES
    return tuple(
        (radius * math.cos(k * step), radius * math.sin(k * step)) for k in range(ELLIPSE_VERTICES)
    )
