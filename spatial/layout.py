"""What each object is and where its numbers sit in a state vector.

A `Shape` is an object's geometry in its own frame: a circle (kept exactly as
a radius) or a convex polygon (vertices, counter-clockwise). A `Layout` lists
the objects of a scene, each with its type, shape and extra property names,
and so fixes the columns of the state vector in the paper's order: for every
object `x, y, rotation, sx, sy`, then its extra properties.

    >>> lay = Layout([ObjectSpec("ball", "ball", 0.03, ("vx", "vy")),
    ...               ObjectSpec("floor", "floor", [(0, 0), (1, 0), (1, 0.1), (0, 0.1)])])
    >>> lay.size, lay.index("ball", "vx"), lay.index("floor", "x")
    (12, 5, 7)
"""

from __future__ import annotations

import json
import math
from collections.abc import Iterable, Iterator, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from .errors import SceneError
from .shape import Shape

POSE = ("x", "y", "rotation", "sx", "sy")
"""The properties every object has, first in its slice of the state vector."""

def check_name(value: object, what: str) -> str:
    if not isinstance(value, str) or not value:
        raise SceneError(f"{what} must be a non-empty string, not {value!r}")
    return value


def check_contact_eps(value: object) -> float | None:
    """`value` as a contact distance (a finite float >= 0), None kept as None."""
    if value is None:
        return None
    try:
        eps = float(value)  # type: ignore[arg-type]
    except (TypeError, ValueError):
        eps = math.nan
    if isinstance(value, bool) or not math.isfinite(eps) or eps < 0:
        raise SceneError(f"contact_eps must be a finite number >= 0, not {value!r}")
    return eps


@dataclass(frozen=True, slots=True)
class ObjectSpec:
    """One object of a layout: its name, type, shape and extra property names."""

    name: str
    type: str
    shape: Shape
    props: tuple[str, ...] = ()

    def __post_init__(self) -> None:
        check_name(self.name, "an object name")
        check_name(self.type, f"the type of object {self.name!r}")
        object.__setattr__(self, "shape", Shape.coerce(self.shape, where=f"object {self.name!r}"))
        props = tuple(self.props) if not isinstance(self.props, str) else (self.props,)
        for p in props:
            check_name(p, f"a property name of object {self.name!r}")
        clash = [p for p in props if p in POSE]
        if clash or len(set(props)) != len(props):
            bad = clash or [p for p in props if props.count(p) > 1]
            raise SceneError(f"object {self.name!r}: property {bad[0]!r} given twice")
        object.__setattr__(self, "props", props)

    @property
    def properties(self) -> tuple[str, ...]:
        """All property names in state-vector order: the pose, then the extras."""
        return POSE + self.props

    @classmethod
    def _from_checked(
        cls, name: str, type: str, shape: Shape, props: tuple[str, ...]
    ) -> ObjectSpec:
        """An ObjectSpec from parts that were validated already (by a SceneObject)."""
        spec = object.__new__(cls)
        for attr, value in (("name", name), ("type", type), ("shape", shape), ("props", props)):
            object.__setattr__(spec, attr, value)
        return spec


class Layout:
    """The columns of a state vector: which object's which property is where.

    Immutable and comparable; `to_dict()` gives plain JSON data (what a dataset
    saves beside its arrays) and `from_dict()` reads it back.
    """

    __slots__ = ("_objects", "_offsets", "_by_name", "_size", "_hash", "_pose_columns", "names",
                 "types")

    def __init__(self, objects: Iterable[ObjectSpec | Sequence[Any]]) -> None:
        specs = tuple(o if isinstance(o, ObjectSpec) else ObjectSpec(*o) for o in objects)
        by_name: dict[str, int] = {}
        offsets = []
        size = 0
        for i, spec in enumerate(specs):
            if spec.name in by_name:
                raise SceneError(
                    f"duplicate object name {spec.name!r} (objects {by_name[spec.name]} and {i})"
                )
            by_name[spec.name] = i
            offsets.append(size)
            size += len(spec.properties)
        self._objects = specs
        self.names: tuple[str, ...] = tuple(o.name for o in specs)
        self.types: tuple[str, ...] = tuple(o.type for o in specs)
        self._offsets = tuple(offsets)
        self._by_name = by_name
        self._size = size
        # Hash and column array wait until asked for: a scene builds its
        # layout often, and hashing every vertex of every shape is not free.
        self._hash: int | None = None
        self._pose_columns: np.ndarray | None = None

    # -- reading ---------------------------------------------------------------

    @property
    def objects(self) -> tuple[ObjectSpec, ...]:
        return self._objects

    @property
    def size(self) -> int:
        """Length of a state vector in this layout."""
        return self._size

    def __len__(self) -> int:
        return len(self._objects)

    def __iter__(self) -> Iterator[ObjectSpec]:
        return iter(self._objects)

    def __contains__(self, name: object) -> bool:
        return name in self._by_name

    def __getitem__(self, name: str) -> ObjectSpec:
        return self._objects[self.position(name)]

    def position(self, name: str) -> int:
        """Index of object `name` in the layout's object order."""
        try:
            return self._by_name[name]
        except (KeyError, TypeError):
            raise SceneError(
                f"no object {name!r} in the layout (objects: {', '.join(self.names)})"
            ) from None

    def slice(self, name: str) -> slice:
        """The columns of object `name`."""
        i = self.position(name)
        start = self._offsets[i]
        return slice(start, start + len(self._objects[i].properties))

    def index(self, name: str, prop: str) -> int:
        """The column of property `prop` of object `name`.

            >>> Layout([("b", "ball", 1.0, ("vx",))]).index("b", "vx")
            5
        """
        i = self.position(name)
        props = self._objects[i].properties
        if prop not in props:
            raise SceneError(
                f"object {name!r} has no property {prop!r} (it has: {', '.join(props)})"
            )
        return self._offsets[i] + props.index(prop)

    @property
    def columns(self) -> tuple[tuple[str, str], ...]:
        """`(object, property)` for every column, in order."""
        return tuple((o.name, p) for o in self._objects for p in o.properties)

    @property
    def labels(self) -> tuple[str, ...]:
        """`object.property` for every column, in order (for tables and plots)."""
        return tuple(f"{n}.{p}" for n, p in self.columns)

    def pose_columns(self) -> np.ndarray:
        """An (objects, 5) int array: the columns of x, y, rotation, sx, sy."""
        if self._pose_columns is None:
            cols = np.array(self._offsets, dtype=np.int64).reshape(-1, 1) + np.arange(len(POSE))
            cols.setflags(write=False)
            self._pose_columns = cols
        return self._pose_columns

    def check_states(self, states: np.ndarray) -> np.ndarray:
        """`states` as a float (steps, size) array, or SceneError saying what is wrong.

        A 1-D vector is one step. Values must be finite and scales non-zero.
        """
        arr = np.asarray(states, dtype=np.float64)
        one = arr.ndim == 1
        if one:
            arr = arr[None, :]
        if arr.ndim != 2 or arr.shape[1] != self._size:
            got = arr.shape[-1] if arr.ndim else 0
            raise SceneError(
                f"state has {got} values per step but the layout has {self._size} columns "
                f"({len(self)} objects: {', '.join(self.names)})"
            )
        bad = ~np.isfinite(arr)
        if bad.any():
            step, col = map(int, np.argwhere(bad)[0])
            name, prop = self.columns[col]
            at = "" if one else f" at step {step}"
            raise SceneError(
                f"state value {arr[step, col]} of object {name!r} property {prop!r}{at} "
                f"(column {col}) is not finite"
            )
        scales = self.pose_columns()[:, 3:5]
        zero = arr[:, scales] == 0
        if zero.any():
            step, obj, axis = map(int, np.argwhere(zero)[0])
            at = "" if one else f" at step {step}"
            raise SceneError(
                f"scale {POSE[3 + axis]!r} of object {self.names[obj]!r}{at} is 0: "
                "a placed shape needs non-zero scales"
            )
        return arr

    # -- comparing and saving --------------------------------------------------

    def __eq__(self, other: object) -> bool:
        return self is other or (isinstance(other, Layout) and self._objects == other._objects)

    def __hash__(self) -> int:
        if self._hash is None:
            self._hash = hash(self._objects)
        return self._hash

    def __repr__(self) -> str:
        inner = ", ".join(f"{o.name}:{o.type}" for o in self._objects)
        return f"Layout([{inner}], size={self._size})"

    def to_dict(self) -> dict[str, Any]:
        """Plain JSON-able data: `Layout.from_dict(json.loads(json.dumps(d)))` is equal."""
        return {
            "format": "spatial.Layout/1",
            "objects": [
                {"name": o.name, "type": o.type, "shape": o.shape.to_dict(), "props": list(o.props)}
                for o in self._objects
            ],
        }

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> Layout:
        if not isinstance(data, dict) or not isinstance(data.get("objects"), list):
            raise SceneError("a layout description needs a list under 'objects'")
        specs = []
        for i, o in enumerate(data["objects"]):
            if not isinstance(o, dict):
                raise SceneError(f"layout object {i} must be a mapping, not {o!r}")
            name = o.get("name")
            shape = Shape.from_dict(o.get("shape"), where=f"object {name!r}")
            specs.append(ObjectSpec(name, o.get("type"), shape, tuple(o.get("props", ()))))
        return cls(specs)

    def to_json(self) -> str:
        return json.dumps(self.to_dict(), separators=(",", ":"))

    @classmethod
    def from_json(cls, text: str | bytes | np.ndarray) -> Layout:
        """Read `to_json()` output; also takes a 0-d numpy string array (from an .npz)."""
        if isinstance(text, np.ndarray):
            text = text.item()
        if isinstance(text, bytes):
            text = text.decode()
        try:
            data = json.loads(text)
        except (TypeError, json.JSONDecodeError) as err:
            raise SceneError(f"not a layout description: {err}") from None
        return cls.from_dict(data)
