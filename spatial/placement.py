"""Placed shapes: an object's own-frame shape moved to its pose and scale.

`PlacedScene` (`spatial.placed_scene`) places the objects of one scene with Python arithmetic;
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

from functools import lru_cache

import numpy as np
import shapely

from .errors import SceneError
from .layout import Layout, check_contact_eps
from .polygons import ELLIPSE_VERTICES, ellipse_vertices, points_polygons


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
                gap[circle] = points_polygons(self._ref_x[tt, cc], self._ref_y[tt, cc],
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
        _pad(np.array(ellipse_vertices(local.radius[i])) if local.is_circle[i]
             else local.vertices[i], m)
        for i in idx.tolist()
    ])
