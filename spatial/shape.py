"""An object's geometry in its own frame (`Shape`): a circle kept exactly as a radius,
or a convex polygon with counter-clockwise vertices.

    >>> Shape.circle(0.5).radius
    0.5
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import shapely

from .errors import SceneError

# Relative tolerance for calling a polygon convex or non-degenerate: vertex
# lists coming from floats are never exactly collinear or exactly convex.
_REL_TOL = 1e-9



@dataclass(frozen=True, slots=True)
class Shape:
    """Convex geometry in an object's own frame: a circle or a polygon.

    A circle keeps its radius, so distances to it are exact (point distance
    minus radius) rather than those of a polygonised circle. A polygon must be
    convex and have positive area; its vertices are stored counter-clockwise,
    without the closing repeat. Non-convex input is an error, not silently
    replaced by its hull: use `Shape.hull(points)` to ask for the hull.

        >>> Shape.coerce(0.5).radius, Shape.coerce([(0, 0), (2, 0), (0, 1)]).area
        (0.5, 1.0)
    """

    radius: float | None = None
    vertices: tuple[tuple[float, float], ...] = ()
    _array: np.ndarray | None = field(default=None, compare=False, repr=False)

    # -- constructors ---------------------------------------------------------

    @classmethod
    def circle(cls, radius: float, *, where: str = "shape") -> Shape:
        r = float(radius)
        if not math.isfinite(r) or r <= 0:
            raise SceneError(f"{where}: a circle needs a finite radius > 0, not {radius!r}")
        return cls(radius=r)

    @classmethod
    def polygon(cls, vertices: Iterable[Sequence[float]], *, where: str = "shape") -> Shape:
        """A convex polygon from its vertices (either orientation, closed or not)."""
        try:
            pts = np.array([tuple(map(float, v)) for v in vertices], dtype=np.float64)
        except (TypeError, ValueError) as err:
            raise SceneError(f"{where}: vertices must be (x, y) number pairs ({err})") from None
        if pts.ndim != 2 or pts.shape[1] != 2:
            raise SceneError(f"{where}: vertices must be (x, y) pairs, got shape {pts.shape}")
        if not np.isfinite(pts).all():
            raise SceneError(f"{where}: vertices must be finite numbers")
        if len(pts) > 1 and np.array_equal(pts[0], pts[-1]):
            pts = pts[:-1]
        if len(pts) < 3:
            raise SceneError(f"{where}: a polygon needs at least 3 vertices, got {len(pts)}")
        area = _signed_area(pts)
        if area < 0:
            pts = pts[::-1]
        poly = shapely.Polygon(pts)
        hull_area = poly.convex_hull.area
        span = float(np.ptp(pts, axis=0).max())
        if hull_area <= _REL_TOL * span * span:
            raise SceneError(f"{where}: degenerate polygon (zero area): {pts.tolist()}")
        if not poly.is_valid or hull_area - abs(area) > _REL_TOL * hull_area:
            raise SceneError(
                f"{where}: polygon is not convex (area {abs(area):.6g}, hull area "
                f"{hull_area:.6g}); pass Shape.hull(vertices) to use its convex hull"
            )
        return cls(vertices=tuple((float(x), float(y)) for x, y in pts))

    @classmethod
    def hull(cls, points: Iterable[Sequence[float]], *, where: str = "shape") -> Shape:
        """The convex hull of a point cloud, as a polygon shape."""
        pts = np.array([tuple(map(float, p)) for p in points], dtype=np.float64)
        hull = shapely.MultiPoint(pts).convex_hull if len(pts) else shapely.Polygon()
        if not isinstance(hull, shapely.Polygon) or hull.is_empty:
            raise SceneError(f"{where}: the convex hull of {len(pts)} points has no area")
        return cls.polygon(hull.exterior.coords, where=where)

    @classmethod
    def coerce(cls, value: Any, *, where: str = "shape") -> Shape:
        """A Shape from a Shape, a radius, a shapely Polygon or a vertex list."""
        if isinstance(value, Shape):
            return value
        if isinstance(value, bool):
            raise SceneError(f"{where}: {value!r} is not a shape")
        if isinstance(value, int | float | np.floating | np.integer):
            return cls.circle(value, where=where)
        if isinstance(value, shapely.Polygon):
            if len(value.interiors):
                raise SceneError(f"{where}: a polygon with holes is not convex")
            return cls.polygon(value.exterior.coords, where=where)
        if isinstance(value, shapely.geometry.base.BaseGeometry):
            raise SceneError(f"{where}: a {value.geom_type} is not a convex polygon")
        if isinstance(value, str) or not isinstance(value, Iterable):
            raise SceneError(f"{where}: {value!r} is not a radius, polygon or vertex list")
        return cls.polygon(value, where=where)

    # -- reading ---------------------------------------------------------------

    @property
    def is_circle(self) -> bool:
        return self.radius is not None

    @property
    def array(self) -> np.ndarray:
        """Vertices as a read-only (m, 2) float array (empty for a circle)."""
        if self._array is None:
            arr = np.array(self.vertices, dtype=np.float64).reshape(-1, 2)
            arr.setflags(write=False)
            object.__setattr__(self, "_array", arr)
        return self._array

    @property
    def area(self) -> float:
        if self.radius is not None:
            return math.pi * self.radius**2
        return _signed_area(self.array)

    def to_dict(self) -> dict[str, Any]:
        if self.radius is not None:
            return {"kind": "circle", "radius": self.radius}
        return {"kind": "polygon", "vertices": [list(v) for v in self.vertices]}

    @classmethod
    def from_dict(cls, data: dict[str, Any], *, where: str = "shape") -> Shape:
        kind = data.get("kind") if isinstance(data, dict) else None
        if kind == "circle":
            return cls.circle(data.get("radius"), where=where)
        if kind == "polygon":
            return cls.polygon(data.get("vertices", ()), where=where)
        raise SceneError(f"{where}: unknown shape description {data!r}")


def _signed_area(pts: np.ndarray) -> float:
    x, y = pts[:, 0], pts[:, 1]
    return 0.5 * float(np.dot(x, np.roll(y, -1)) - np.dot(np.roll(x, -1), y))
