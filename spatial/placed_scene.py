"""The placed shapes of one scene, as plain Python numbers (`PlacedScene`): the
same operations, in the same order, as `spatial.placement.Placement` does for a
block of steps."""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from typing import NamedTuple

import numpy as np
import shapely

from .layout import Layout
from .polygons import Placeable, ellipse_vertices, extremes, place, point_polygon
from .shape import Shape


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
                x0, y0, x1, y1 = extremes(shape.vertices)
                vx, vy = shape.vertices[0]
                left, right = (x + sx * x0, x + sx * x1) if sx > 0 else (x + sx * x1, x + sx * x0)
                bottom, top = (y + sy * y0, y + sy * y1) if sy > 0 else (y + sy * y1, y + sy * y0)
                ref.append((x + sx * vx, y + sy * vy))
            else:
                # `place`'s arithmetic, keeping only the extremes: about half the
                # cost of building the vertex lists, which `_vertices` makes if needed.
                c, s = cos(obj.rotation), sin(obj.rotation)
                xx, xy, yx, yy = c * sx, s * sy, s * sx, c * sy
                local = shape.vertices if rad is None else ellipse_vertices(rad)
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
            verts = self._verts[i] = place(self._objects[i])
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
                    gap = point_polygon(ref[i], verts[j] or self._vertices(j))
            elif rj > 0:
                gap = point_polygon(ref[j], verts[i] or self._vertices(i))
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
