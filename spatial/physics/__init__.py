"""The paper's ball, box and ramp room in pymunk, as a generator of transition data.

    >>> from spatial import physics
    >>> len(physics.CONFIGS)
    40
    >>> ds = physics.generate([0], configs=["box-left/wall-right"], steps=200)
    >>> ds.layout.index("ball", "vx"), len(ds)
    (5, 200)

pymunk is imported only when a block is simulated, so datasets load and the
Table 1 modes classify without it.
"""

from __future__ import annotations

import importlib

from .configs import CONFIG_NAMES, CONFIGS, Config, config_index, select_configs
from .dataset import Dataset
from .errors import PhysicsError
from .modes import MODES, Mode, ModeLabels, classify, mode_counts, predict, summary, table1
from .world import CONSTANTS, LAYOUT, Room, RoomConstants, ramp_normal

_LAZY = {
    "generate": "simulate",
    "run_block": "simulate",
    "Block": "simulate",
    "protocol": "seeds",
    "Protocol": "seeds",
    "TRAIN_SEEDS": "seeds",
    "TEST_SEEDS": "seeds",
    "PROTOCOL_VERSION": "seeds",
    "DEVELOPMENT_SEEDS": "seeds",
    "HELDOUT": "seeds",
    "SeedSet": "seeds",
    "fingerprint": "seeds",
    "seed_status": "seeds",
}

__all__ = [
    "CONFIGS",
    "CONFIG_NAMES",
    "CONSTANTS",
    "Config",
    "Dataset",
    "LAYOUT",
    "MODES",
    "Mode",
    "ModeLabels",
    "PhysicsError",
    "Room",
    "RoomConstants",
    "classify",
    "config_index",
    "mode_counts",
    "predict",
    "ramp_normal",
    "select_configs",
    "summary",
    "table1",
    *_LAZY,
]


def __getattr__(name: str):
    module = _LAZY.get(name)
    if module is None:
        raise AttributeError(f"module 'spatial.physics' has no attribute {name!r}")
    loaded = importlib.import_module(f".{module}", __name__)
    value = getattr(loaded, name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(__all__)
