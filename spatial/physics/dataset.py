"""Recorded transitions of the room: one row per simulated step, saved as one .npz.

Row i is the transition `states[i] -> next_states[i]` of step `step[i]` of
block `block[i]`. A state pairs the ball's position with the velocity that
carried it there: the position at which the engine detects this step's
contacts, and the velocity the step starts from. So the relations of
`scene(i)` (is the ball touching the floor?) are the ones that decide how the
velocity changes from `states[i]` to `next_states[i]`.

    >>> ds = Dataset.load("train.npz")                        # doctest: +SKIP
    >>> vx = ds.states[:, ds.layout.index("ball", "vx")]      # doctest: +SKIP
    >>> first = ds.blocks(ds.block_ids[:3])                   # doctest: +SKIP
"""

from __future__ import annotations

import json
import os
from collections.abc import Sequence
from typing import Any

import numpy as np

from foilkit.fileio import atomic_write

from ..layout import Layout
from ..scene import Scene
from .configs import CONFIG_NAMES
from .errors import PhysicsError
from .world import CONSTANTS, LAYOUT, RoomConstants

FORMAT = "spatial.physics.Dataset/1"

_ROW_ARRAYS = ("block", "config", "seed", "step")


class Dataset:
    """Transitions of the ball, box and ramp room (see the module docstring).

    Attributes (read-only numpy arrays, N rows): `states`, `next_states`
    (N × D float64, columns per `layout`), `block`, `config`, `seed`, `step`
    (N int64: block id, configuration id into `config_names`, the block's
    seed, the step within the block) and `contacts` (N × objects bool: which
    layout objects the ball touched in that step's collision detection).
    """

    def __init__(
        self,
        states: np.ndarray,
        next_states: np.ndarray,
        block: np.ndarray,
        config: np.ndarray,
        seed: np.ndarray,
        step: np.ndarray,
        contacts: np.ndarray,
        layout: Layout = LAYOUT,
        config_names: Sequence[str] = CONFIG_NAMES,
        constants: RoomConstants = CONSTANTS,
    ) -> None:
        self.layout = layout
        self.config_names = tuple(config_names)
        self.constants = constants
        n = len(states)
        self.states = _frozen(states, np.float64, (n, layout.size), "states")
        self.next_states = _frozen(next_states, np.float64, (n, layout.size), "next_states")
        for name, values in zip(_ROW_ARRAYS, (block, config, seed, step), strict=True):
            setattr(self, name, _frozen(values, np.int64, (n,), name))
        self.contacts = _frozen(contacts, np.bool_, (n, len(layout)), "contacts")
        if n and (self.config.min() < 0 or self.config.max() >= len(self.config_names)):
            raise PhysicsError(
                f"configuration ids must lie in 0..{len(self.config_names) - 1}, "
                f"found {int(self.config.min())}..{int(self.config.max())}"
            )

    # -- reading -------------------------------------------------------------------

    def __len__(self) -> int:
        return len(self.states)

    def __repr__(self) -> str:
        return (
            f"Dataset({len(self)} steps, {len(self.block_ids)} blocks, "
            f"{len(np.unique(self.config))} configurations)"
        )

    @property
    def block_ids(self) -> np.ndarray:
        """The ids of the blocks present, in the order their rows appear."""
        ids, first = np.unique(self.block, return_index=True)
        return ids[np.argsort(first, kind="stable")]

    def scene(self, i: int) -> Scene:
        """The `spatial.Scene` of row i's state (the state the transition starts from)."""
        return Scene.from_state(self.states[self._row(i)], self.layout)

    def next_scene(self, i: int) -> Scene:
        """The `spatial.Scene` of row i's next state."""
        return Scene.from_state(self.next_states[self._row(i)], self.layout)

    def config_name(self, i: int) -> str:
        """The name of row i's configuration."""
        return self.config_names[int(self.config[self._row(i)])]

    def _row(self, i: int) -> int:
        n = len(self)
        if not isinstance(i, int | np.integer) or isinstance(i, bool) or not -n <= i < n:
            raise PhysicsError(f"row {i!r} is not an index into a dataset of {n} rows")
        return int(i)

    # -- selecting ---------------------------------------------------------------

    def select(self, rows: np.ndarray | slice | Sequence[int]) -> Dataset:
        """The rows picked by a slice, an index array or a boolean mask of length N."""
        if isinstance(rows, slice):
            index = np.arange(len(self))[rows]
        else:
            index = np.asarray(rows)
            if index.dtype == np.bool_:
                if index.shape != (len(self),):
                    raise PhysicsError(
                        f"a row mask needs {len(self)} entries, not shape {index.shape}"
                    )
                index = np.flatnonzero(index)
            elif index.size and not np.issubdtype(index.dtype, np.integer):
                raise PhysicsError(f"rows must be integers or a boolean mask, not {index.dtype}")
            index = index.astype(np.int64).ravel()
            if index.size and (index.min() < -len(self) or index.max() >= len(self)):
                raise PhysicsError(f"row index out of range for a dataset of {len(self)} rows")
        return Dataset(
            self.states[index], self.next_states[index], self.block[index],
            self.config[index], self.seed[index], self.step[index], self.contacts[index],
            self.layout, self.config_names, self.constants,
        )

    def __getitem__(self, rows: np.ndarray | slice | Sequence[int]) -> Dataset:
        if isinstance(rows, int | np.integer):
            raise PhysicsError(
                "dataset[i] takes a slice, mask or index array; for one row use "
                "dataset.states[i] or dataset.scene(i)"
            )
        return self.select(rows)

    def blocks(self, ids: Sequence[int] | np.ndarray | int) -> Dataset:
        """The rows of the given blocks, block by block in the order of `ids`.

        The order matters: it is the presentation order of an online learner.
        """
        ids = np.atleast_1d(np.asarray(ids, dtype=np.int64))
        order = np.argsort(self.block, kind="stable")
        sorted_blocks = self.block[order]
        start = np.searchsorted(sorted_blocks, ids, side="left")
        stop = np.searchsorted(sorted_blocks, ids, side="right")
        missing = ids[start == stop]
        if missing.size:
            raise PhysicsError(
                f"block {int(missing[0])} is not in this dataset "
                f"({len(self.block_ids)} blocks, ids {int(self.block.min(initial=0))}.."
                f"{int(self.block.max(initial=0))})"
            )
        if len(np.unique(ids)) != len(ids):
            raise PhysicsError("a block id is given twice")
        rows = np.concatenate([order[a:b] for a, b in zip(start, stop, strict=True)] or [[]])
        return self.select(rows.astype(np.int64))

    # -- comparing -------------------------------------------------------------------

    def __eq__(self, other: object) -> bool:
        """Bit-for-bit equality of every array and of the metadata."""
        if not isinstance(other, Dataset):
            return NotImplemented
        same_meta = (
            self.layout == other.layout
            and self.config_names == other.config_names
            and self.constants == other.constants
        )
        return same_meta and all(
            np.array_equal(getattr(self, k), getattr(other, k)) for k in _ARRAYS
        )

    __hash__ = None  # type: ignore[assignment]  # equal datasets compare arrays

    # -- files -------------------------------------------------------------------------

    def save(self, path: str | os.PathLike[str]) -> None:
        """Write the dataset to one .npz file; an interrupted save leaves no partial file.

        The arrays are written to a temporary file beside `path`, which then
        replaces `path` in one step.
        """
        meta = {
            "format": FORMAT,
            "layout": self.layout.to_dict(),
            "config_names": list(self.config_names),
            "constants": self.constants.to_dict(),
        }
        atomic_write(
            path,
            lambda out: np.savez_compressed(
                out, meta=np.array(json.dumps(meta)), **{k: getattr(self, k) for k in _ARRAYS}
            ),
            error=PhysicsError,
            what="dataset",
        )

    @classmethod
    def load(cls, path: str | os.PathLike[str]) -> Dataset:
        """Read a file written by `save`; PhysicsError if it is missing, truncated or foreign."""
        _check_npz(path)
        try:
            with np.load(path, allow_pickle=False) as data:
                arrays = {k: data[k] for k in (*_ARRAYS, "meta") if k in data.files}
        except FileNotFoundError:
            raise PhysicsError(f"cannot read dataset {os.fspath(path)!r}: no such file") from None
        except OSError as err:
            raise PhysicsError(
                f"cannot read dataset {os.fspath(path)!r}: {err.strerror or err}"
            ) from None
        except Exception as err:
            # A damaged archive fails in zipfile, zlib, numpy's header parser
            # (tokenize, ast) or allocation, each in its own way.
            raise PhysicsError(
                f"cannot read dataset {os.fspath(path)!r}: not a complete .npz file "
                f"({type(err).__name__}: {err})"
            ) from None
        missing = [k for k in (*_ARRAYS, "meta") if k not in arrays]
        if missing:
            raise PhysicsError(
                f"{os.fspath(path)!r} is not a physics dataset: no array {missing[0]!r}"
            )
        meta = _read_meta(arrays.pop("meta"), path)
        try:
            return cls(
                **arrays,
                layout=Layout.from_dict(meta["layout"]),
                config_names=meta["config_names"],
                constants=RoomConstants.from_dict(meta["constants"]),
            )
        except PhysicsError as err:
            raise PhysicsError(f"{os.fspath(path)!r}: {err}") from None


_ARRAYS = ("states", "next_states", *_ROW_ARRAYS, "contacts")
_ZIP_MAGIC = b"PK\x03\x04"


def _check_npz(path: Any) -> None:
    """A file that does not start as a zip archive is no .npz (numpy would try pickle)."""
    try:
        with open(path, "rb") as f:
            head = f.read(len(_ZIP_MAGIC))
    except FileNotFoundError:
        raise PhysicsError(f"cannot read dataset {os.fspath(path)!r}: no such file") from None
    except IsADirectoryError:
        raise PhysicsError(
            f"cannot read dataset {os.fspath(path)!r}: it is a directory, not a file"
        ) from None
    except OSError as err:
        raise PhysicsError(
            f"cannot read dataset {os.fspath(path)!r}: {err.strerror or err}"
        ) from None
    if head != _ZIP_MAGIC:
        raise PhysicsError(
            f"cannot read dataset {os.fspath(path)!r}: not a .npz file (one written by "
            "`foilkit world --out` or Dataset.save)"
        )


def _read_meta(value: np.ndarray, path: Any) -> dict:
    try:
        meta = json.loads(value.item())
    except (ValueError, TypeError, AttributeError) as err:
        raise PhysicsError(f"{os.fspath(path)!r}: unreadable metadata ({err})") from None
    if not isinstance(meta, dict) or meta.get("format") != FORMAT:
        found = meta.get("format") if isinstance(meta, dict) else None
        raise PhysicsError(
            f"{os.fspath(path)!r} is not a physics dataset (format {found!r}, expected {FORMAT!r})"
        )
    for key in ("layout", "config_names", "constants"):
        if key not in meta:
            raise PhysicsError(f"{os.fspath(path)!r}: metadata has no {key!r}")
    return meta


def _frozen(values: Any, dtype: type, shape: tuple[int, ...], name: str) -> np.ndarray:
    """A read-only copy of `values` with the given dtype and shape, or PhysicsError."""
    arr = np.asarray(values)
    if arr.size == 0 and shape[0] == 0:
        arr = arr.reshape(shape)
    if arr.shape != shape:
        raise PhysicsError(f"array {name!r} has shape {arr.shape}, expected {shape}")
    if not np.can_cast(arr.dtype, dtype, casting="same_kind"):
        raise PhysicsError(f"array {name!r} has dtype {arr.dtype}, expected {np.dtype(dtype)}")
    arr = np.array(arr, dtype=dtype)
    arr.setflags(write=False)
    return arr
