"""The paper's experimental protocol, frozen: seeds, presentation orders and a content hash.

40 configurations × 3 seeds = 120 training blocks, 120 test blocks generated
the same way from other seeds, and 5 random orders in which the training
blocks are presented to an online learner.

    >>> p = protocol(train_seeds=[0], test_seeds=[1], configs=["box-left/*"], steps=10)
    >>> len(p.orders), len(p.train.block_ids), len(p.ordered(0))
    (5, 20, 200)

A result counts only on seeds nobody tuned on. `DEVELOPMENT_SEEDS` names
every seed the learners and the room were developed with; the claims are
measured on the `HELDOUT` sets, each a training and a test seed triple
never used while developing. `fingerprint()` hashes the room's generator
(its source, constants and configurations) with `PROTOCOL_VERSION` and the
seeds, so a results file says which room it measured: a change to the
generator changes the hash, and held-out numbers of another hash are not
comparable.

    >>> sorted(HELDOUT), HELDOUT["A"].train
    (['A', 'B', 'C'], (7001, 7002, 7003))
    >>> len(fingerprint())
    64
"""

from __future__ import annotations

import hashlib
import json
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .configs import CONFIGS, PLANNED_STEPS, Config
from .dataset import Dataset
from .errors import PhysicsError
from .simulate import check_seeds, generate
from .world import CONSTANTS

TRAIN_SEEDS = (0, 1, 2)
TEST_SEEDS = (100, 101, 102)

PROTOCOL_VERSION = 2
"""1: the room until 2026-12-13 (re-balanced after results were seen); 2: frozen on 2026-12-18."""

DEVELOPMENT_SEEDS: dict[str, tuple[tuple[int, ...], tuple[int, ...]]] = {
    "default": (TRAIN_SEEDS, TEST_SEEDS),
    "quick": ((0,), (100,)),
    "issue 16 review": ((101, 102, 103), (201,)),
    "issue 16 development": ((3, 4, 5), (103, 104, 105)),
    **{f"parting contacts {t}": ((t, t + 1, t + 2), (t + 100, t + 101, t + 102))
       for t in range(300, 360, 10)},
}
"""(train, test) seeds the learners and the room were developed and tuned with.

Every seed below 1000 counts as seen: tests, benchmarks and tutorials use
seeds 0-9 and 100-109 freely."""

SEEN_BELOW = 1000


@dataclass(frozen=True)
class SeedSet:
    """One held-out protocol: training and test seeds never used while developing."""

    name: str
    train: tuple[int, ...]
    test: tuple[int, ...]


HELDOUT: dict[str, SeedSet] = {
    s.name: s
    for s in (
        SeedSet("A", (7001, 7002, 7003), (7101, 7102, 7103)),
        SeedSet("B", (8001, 8002, 8003), (8101, 8102, 8103)),
        SeedSet("C", (9001, 9002, 9003), (9101, 9102, 9103)),
    )
}
"""The three disjoint held-out sets; a claim's headline is the worst of the three."""

# The modules whose code decides what a block holds.
_GENERATOR = ("configs.py", "world.py", "room.py", "simulate.py", "modes.py")


def fingerprint() -> str:
    """SHA-256 of the protocol: version, generator source, constants, configurations, seeds."""
    here = Path(__file__).parent
    digest = hashlib.sha256()
    meta = {
        "version": PROTOCOL_VERSION,
        "constants": CONSTANTS.to_dict(),
        "configs": [[c.name, c.description] for c in CONFIGS],
        "planned_steps": PLANNED_STEPS,
        "development": {k: [list(a), list(b)] for k, (a, b) in DEVELOPMENT_SEEDS.items()},
        "heldout": {k: [list(s.train), list(s.test)] for k, s in HELDOUT.items()},
    }
    digest.update(json.dumps(meta, sort_keys=True).encode())
    for name in _GENERATOR:
        digest.update(name.encode())
        # Line endings normalised, so a checkout on another OS hashes the same.
        digest.update((here / name).read_bytes().replace(b"\r\n", b"\n"))
    return digest.hexdigest()


def seed_status(seeds: Iterable[int]) -> str:
    """"heldout A" (etc.) when `seeds` are exactly a held-out set's, "development" otherwise."""
    key = tuple(seeds)
    for s in HELDOUT.values():
        if key in (s.train, s.test, s.train + s.test):
            return f"heldout {s.name}"
    return "development"


@dataclass(frozen=True)
class Protocol:
    """Training and test datasets and the block orders of the repetitions.

    `orders[i]` is a permutation of `train.block_ids`: the i-th repetition
    presents the training blocks in that order (`ordered(i)`).
    """

    train: Dataset
    test: Dataset
    orders: tuple[np.ndarray, ...]

    def ordered(self, i: int) -> Dataset:
        """The training data of repetition i, block by block in its order."""
        if not 0 <= i < len(self.orders):
            raise PhysicsError(f"repetition {i} does not exist (there are {len(self.orders)})")
        return self.train.blocks(self.orders[i])


def protocol(
    train_seeds: Iterable[int] = TRAIN_SEEDS,
    test_seeds: Iterable[int] = TEST_SEEDS,
    orders: int = 5,
    order_seed: int = 0,
    configs: Sequence[str | Config] | str | None = None,
    steps: int = 200,
    progress: bool = False,
) -> Protocol:
    """Generate the protocol's blocks and draw `orders` presentation orders with `order_seed`."""
    train_seeds, test_seeds = check_seeds(train_seeds), check_seeds(test_seeds)
    shared = sorted(set(train_seeds) & set(test_seeds))
    if shared:
        raise PhysicsError(f"seed {shared[0]} is in both the training and the test seeds")
    if isinstance(orders, bool) or not isinstance(orders, int) or orders < 1:
        raise PhysicsError(f"orders must be a positive integer, not {orders!r}")
    train = generate(train_seeds, configs, steps, progress)
    test = generate(test_seeds, configs, steps, progress)
    rng = np.random.default_rng(check_seeds(order_seed)[0])
    ids = train.block_ids
    return Protocol(train, test, tuple(rng.permutation(ids) for _ in range(orders)))
