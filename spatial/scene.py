"""Scenes: named, typed 2-D objects with a pose, a scale and a convex shape.

    >>> ball = SceneObject("b", "ball", 0.5, x=0, y=1, props={"vy": -1.0})
    >>> floor = SceneObject("f", "floor", [(-2, -1), (2, -1), (2, 0), (-2, 0)], x=0, y=0)
    >>> scene = Scene([ball, floor])
    >>> state = scene.to_state()
    >>> Scene.from_state(state, scene.layout) == scene
    True
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Iterator, Mapping, Sequence
from types import MappingProxyType
from typing import Any

import networkx as nx
import numpy as np
import shapely

from .errors import SceneError
from .layout import POSE, Layout, ObjectSpec, check_contact_eps, check_name
from .placed_scene import PlacedScene
from .shape import Shape

# Shared by every object without extra properties: it is read-only.
_NO_PROPS: Mapping[str, float] = MappingProxyType({})


class SceneObject:
    """One object: name, type, shape (own frame), pose, scale and extra properties.

    `shape` is a `Shape`, a radius (a circle), a shapely Polygon or a vertex
    list (a convex polygon). The placed shape is the own-frame shape scaled by
    (sx, sy), rotated by `rotation` (radians, counter-clockwise), then moved to
    (x, y). `props` are further continuous properties (vx, vy, ...) that the
    spatial layer carries but does not interpret. Immutable and hashable.
    """

    __slots__ = ("name", "type", "shape", "x", "y", "rotation", "sx", "sy", "props", "_spec")

    name: str
    type: str
    shape: Shape
    x: float
    y: float
    rotation: float
    sx: float
    sy: float
    props: Mapping[str, float]

    def __init__(
        self,
        name: str,
        type: str,
        shape: Any,
        x: float,
        y: float,
        rotation: float = 0.0,
        sx: float = 1.0,
        sy: float = 1.0,
        props: Mapping[str, float] | None = None,
    ) -> None:
        check_name(name, "an object name")
        check_name(type, f"the type of object {name!r}")
        where = f"object {name!r}"
        props = dict(props or {})
        clash = [p for p in props if p in POSE]
        if clash:
            raise SceneError(f"{where}: {clash[0]!r} is a pose property, not an extra one")
        values = {"x": x, "y": y, "rotation": rotation, "sx": sx, "sy": sy, **props}
        clean = {}
        for prop, value in values.items():
            check_name(prop, f"a property name of {where}")
            try:
                v = float(value)
            except (TypeError, ValueError):
                raise SceneError(f"{where} property {prop!r} is {value!r}, not a number") from None
            if not math.isfinite(v):
                raise SceneError(f"{where} property {prop!r} is {v}, not a finite number")
            clean[prop] = v
        for axis in ("sx", "sy"):
            if clean[axis] == 0:
                raise SceneError(f"{where}: scale {axis!r} is 0; a placed shape needs area")
        set_ = object.__setattr__
        set_(self, "name", name)
        set_(self, "type", type)
        set_(self, "shape", Shape.coerce(shape, where=where))
        for prop in POSE:
            set_(self, prop, clean.pop(prop))
        set_(self, "props", MappingProxyType(clean))
        set_(self, "_spec", None)

    @classmethod
    def _from_checked(cls, spec: ObjectSpec, values: Sequence[float]) -> SceneObject:
        """The object `spec` describes, with state values already checked (finite, scales
        non-zero) — what `Scene.from_state` builds for every object of every step."""
        obj = object.__new__(cls)
        set_ = object.__setattr__
        set_(obj, "name", spec.name)
        set_(obj, "type", spec.type)
        set_(obj, "shape", spec.shape)
        set_(obj, "x", values[0])
        set_(obj, "y", values[1])
        set_(obj, "rotation", values[2])
        set_(obj, "sx", values[3])
        set_(obj, "sy", values[4])
        props = spec.props
        set_(obj, "props", MappingProxyType(dict(zip(props, values[5:], strict=True)))
             if props else _NO_PROPS)
        set_(obj, "_spec", spec)
        return obj

    def __setattr__(self, name: str, value: object) -> None:
        raise AttributeError(f"SceneObject is immutable; use replace() to change {name!r}")

    def __reduce__(self) -> tuple:
        # Pickle through the constructor: the default path would call __setattr__.
        return (SceneObject, (self.name, self.type, self.shape, *self.values[:5],
                              dict(self.props)))

    def replace(self, **changes: Any) -> SceneObject:
        """A copy with some fields changed (`props` replaces the whole mapping)."""
        fields = {
            "name": self.name, "type": self.type, "shape": self.shape, "x": self.x,
            "y": self.y, "rotation": self.rotation, "sx": self.sx, "sy": self.sy,
            "props": dict(self.props),
        }
        unknown = set(changes) - set(fields)
        if unknown:
            raise TypeError(f"SceneObject has no field {sorted(unknown)[0]!r}")
        fields.update(changes)
        return SceneObject(**fields)

    @property
    def spec(self) -> ObjectSpec:
        """What a layout records of this object (everything but the numbers)."""
        if self._spec is None:
            spec = ObjectSpec._from_checked(self.name, self.type, self.shape, tuple(self.props))
            object.__setattr__(self, "_spec", spec)
        return self._spec

    @property
    def values(self) -> tuple[float, ...]:
        """The object's numbers in state-vector order: pose, scale, then props."""
        return (self.x, self.y, self.rotation, self.sx, self.sy, *self.props.values())

    def _key(self) -> tuple:
        return (self.name, self.type, self.shape, self.values[:5], tuple(self.props.items()))

    def __eq__(self, other: object) -> bool:
        return isinstance(other, SceneObject) and self._key() == other._key()

    def __hash__(self) -> int:
        return hash(self._key())

    def __repr__(self) -> str:
        extra = f", props={dict(self.props)}" if self.props else ""
        return (
            f"SceneObject({self.name!r}, {self.type!r}, {self.shape!r}, x={self.x}, y={self.y}, "
            f"rotation={self.rotation}, sx={self.sx}, sy={self.sy}{extra})"
        )


class Scene:
    """An immutable collection of uniquely named `SceneObject`s.

    `contact_eps` is the distance up to which two shapes count as touching;
    None means 1e-9 times the scene size (the larger side of the box around
    all placed shapes).
    """

    def __init__(self, objects: Iterable[SceneObject], contact_eps: float | None = None) -> None:
        objs = tuple(objects)
        by_name: dict[str, int] = {}
        for i, obj in enumerate(objs):
            if not isinstance(obj, SceneObject):
                raise SceneError(f"scene item {i} is a {type(obj).__name__}, not a SceneObject")
            if obj.name in by_name:
                raise SceneError(
                    f"duplicate object name {obj.name!r} (objects {by_name[obj.name]} and {i})"
                )
            by_name[obj.name] = i
        contact_eps = check_contact_eps(contact_eps)
        self._objects = objs
        self._by_name = by_name
        self.names: tuple[str, ...] = tuple(by_name)
        self.types: tuple[str, ...] = tuple([o.type for o in objs])
        self._contact_eps = contact_eps
        self._cache: dict[str, Any] = {}

    # -- state vectors -----------------------------------------------------------

    @classmethod
    def from_state(
        cls, state: np.ndarray, layout: Layout, contact_eps: float | None = None
    ) -> Scene:
        """The scene a state vector describes under `layout` (inverse of `to_state`)."""
        if not isinstance(layout, Layout):
            raise SceneError(f"from_state needs a spatial.Layout, not {type(layout).__name__}")
        arr = np.asarray(state, dtype=np.float64)
        if arr.ndim != 1:
            raise SceneError(f"from_state takes one state vector, not shape {arr.shape}")
        row = layout.check_states(arr)[0].tolist()
        objects = []
        start = 0
        for spec in layout:
            stop = start + 5 + len(spec.props)
            objects.append(SceneObject._from_checked(spec, row[start:stop]))
            start = stop
        scene = cls(objects, contact_eps)
        scene._cache["layout"] = layout
        scene._cache["state"] = arr.copy()
        return scene

    def to_state(self, layout: Layout | None = None) -> np.ndarray:
        """The state vector of this scene under `layout` (default: `self.layout`)."""
        if layout is None or layout is self._cache.get("layout"):
            layout = self.layout
            cached = self._cache.get("state")
            if cached is not None:
                return cached.copy()
        out = []
        for spec in layout:
            obj = self._objects[self._by_name[spec.name]] if spec.name in self._by_name else None
            if obj is None:
                raise SceneError(f"layout object {spec.name!r} is not in the scene")
            if obj.spec != spec:
                raise SceneError(
                    f"object {spec.name!r} does not match the layout: scene has {obj.spec}, "
                    f"layout has {spec}"
                )
            out.extend(obj.values)
        if len(layout) != len(self._objects):
            extra = sorted(set(self._by_name) - set(layout.names))
            raise SceneError(f"scene objects {', '.join(map(repr, extra))} are not in the layout")
        return np.array(out, dtype=np.float64)

    @property
    def layout(self) -> Layout:
        """The layout of this scene's objects, in scene order."""
        lay = self._cache.get("layout")
        if lay is None:
            lay = self._cache["layout"] = Layout([o.spec for o in self._objects])
        return lay

    # -- reading -----------------------------------------------------------------

    @property
    def objects(self) -> tuple[SceneObject, ...]:
        return self._objects

    @property
    def contact_eps(self) -> float | None:
        """The contact distance given at construction (None: relative default)."""
        return self._contact_eps

    def __len__(self) -> int:
        return len(self._objects)

    def __iter__(self) -> Iterator[SceneObject]:
        return iter(self._objects)

    def __contains__(self, name: object) -> bool:
        return name in self._by_name

    def __getitem__(self, name: str) -> SceneObject:
        return self._objects[self.position(name)]

    def position(self, name: str) -> int:
        """Index of object `name` in the scene's order."""
        try:
            return self._by_name[name]
        except (KeyError, TypeError):
            raise SceneError(
                f"no object {name!r} in the scene (objects: {', '.join(self.names)})"
            ) from None

    # -- geometry ----------------------------------------------------------------

    @property
    def placed(self) -> PlacedScene:
        """The placed shapes of this scene (computed once)."""
        placed = self._cache.get("placed")
        if placed is None:
            placed = self._cache["placed"] = PlacedScene(self._objects, self._contact_eps)
        return placed

    @property
    def size(self) -> float:
        """The larger side of the axis-aligned box around all placed shapes."""
        return self.placed.size

    @property
    def eps(self) -> float:
        """The contact distance in use: `contact_eps`, or 1e-9 × `size`."""
        return self.placed.eps

    def bounds(self, name: str) -> tuple[float, float, float, float]:
        """`(min x, min y, max x, max y)` of the placed shape of `name`."""
        return self.placed.bounds[self.position(name)]

    def distance(self, a: str, b: str) -> float:
        """Distance between the placed shapes of `a` and `b` (0 when they meet)."""
        return self.placed.distances([self.position(a)], [self.position(b)])[0]

    def geometry(self, name: str) -> shapely.Geometry:
        """The placed shape of `name` as a shapely polygon (a circle as a 64-gon)."""
        placed = self.placed
        i = self.position(name)
        r = placed.radius[i]
        geom = placed.geometry(i)
        return geom.buffer(r, quad_segs=16) if r > 0 else geom

    @property
    def graph(self) -> nx.Graph:
        """A complete networkx graph over the objects, frozen (`nx.Graph(g)` copies it).

        Nodes are object names with attribute `type`; every pair is an edge
        with `distance` (between the placed shapes) and `contact`
        (distance <= `eps`).
        """
        graph = self._cache.get("graph")
        if graph is None:
            graph = self._cache["graph"] = nx.freeze(self._build_graph())
        return graph

    def _build_graph(self) -> nx.Graph:
        n = len(self._objects)
        a, b = np.triu_indices(n, k=1)
        dist = self.placed.distances(a, b)
        eps = self.eps
        names = self.names
        graph = nx.Graph()
        graph.add_nodes_from((o.name, {"type": o.type}) for o in self._objects)
        graph.add_edges_from(
            (names[i], names[j], {"distance": d, "contact": d <= eps})
            for i, j, d in zip(a.tolist(), b.tolist(), dist, strict=True)
        )
        return graph

    def __reduce__(self) -> tuple:
        return (Scene, (self._objects, self._contact_eps))

    def __eq__(self, other: object) -> bool:
        return (
            isinstance(other, Scene)
            and self._objects == other._objects
            and self._contact_eps == other._contact_eps
        )

    def __hash__(self) -> int:
        return hash((self._objects, self._contact_eps))

    def __repr__(self) -> str:
        return f"Scene([{', '.join(f'{o.name}:{o.type}' for o in self._objects)}])"
