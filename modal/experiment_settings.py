"""The settings of a reproduction run (`modal.experiment`): the protocol's seeds,
configurations and curve points, and the ModalModel parameters the paper's system
corresponds to."""

from __future__ import annotations

import importlib
from collections.abc import Mapping
from dataclasses import asdict, dataclass, field
from typing import Any

import numpy as np

from modal.errors import ModalError

MODELS = ("vx", "vy")
TARGETS = {"vx": "ball.vx", "vy": "ball.vy"}
TIE_TOL = 1e-9
"""Picks whose function errs by at most this much more than the best mode's are right (m/s)."""


MODEL_PARAMS = {"features": "state", "max_fp_rate": 0.8, "min_accuracy": 0.2, "lda_fp_rate": 0.0,
                "decision": "best", "update": "retrain"}
"""The reproduction's ModalModel: regressions on the whole state, as the paper's system.

FOIL keeps clauses down to 20% precision on their own (max_fp_rate 0.8,
min_accuracy 0.2): a contact clause holds at a bounce and at the step after,
so alone it is about 50% right, and its LDA (on the velocities) makes it
exact; the model's defaults (0.5, 0.5) drop such clauses in some orders.
Every clause with a false positive gets its LDA (lda_fp_rate 0): the step
after a floor bounce still touches the floor, and is 1% of a clause's cover.
The LDAs decide by a threshold on the projection ("best"), not by the
nearest training point, which on a fast bounce can be a separating step.
The learning curve's `partial_fit` calls retrain the classifier (update
"retrain"; each point has at least 1.5 times the blocks of the one before,
above `retrain_fraction`, so every point's classifier is the batch one):
"revise", the model's default, keeps clauses learned on fewer blocks and
errs more on vx (bench/results/modal_online.md).
Chosen on the development seeds (`spatial.physics.DEVELOPMENT_SEEDS`)."""


@dataclass(frozen=True)
class Settings:
    """Everything that decides a run. `points` are training-block counts on the curve.

    `svm_max_train` and `svm_max_iter` bound every SVM baseline's training (a seeded
    stratified sample of at most that many rows; libsvm's iterations per pair of modes):
    unbounded, held-out sets B and C each stalled inside libsvm for over 1,600 s CPU.
    6,000 rows keep the whole kernel matrix in the solver's cache; on the development
    seeds no SVM fit at that size needed more than 4,600 iterations, so the iteration cap
    stops only a solver that would not converge (results count the fits it stopped).
    """

    train_seeds: tuple[int, ...] = (0, 1, 2)
    test_seeds: tuple[int, ...] = (100, 101, 102)
    configs: tuple[str, ...] | None = None
    steps: int = 200
    orders: int = 5
    points: tuple[int, ...] = (1, 2, 5, 10, 20, 40, 80, 120)
    seed: int = 0
    lwr_k: int = 300
    svm_max_train: int | None = 6000
    svm_max_iter: int | None = 50_000
    model_params: Mapping[str, Any] = field(default_factory=lambda: dict(MODEL_PARAMS))
    name: str = "full"

    @classmethod
    def full(cls, seed: int = 0) -> Settings:
        """The paper's protocol: 120 training and 120 test blocks, 5 orders."""
        return cls(seed=seed)

    @classmethod
    def quick(cls, seed: int = 0) -> Settings:
        """One seed of every configuration (40 + 40 blocks): every step, in about two minutes."""
        return cls(
            train_seeds=(0,), test_seeds=(100,), points=(2, 5, 10, 20, 40), seed=seed,
            name="quick",
        )

    @classmethod
    def heldout(cls, name: str, seed: int = 0) -> Settings:
        """The full protocol on held-out seed set `name` ("A", "B" or "C"): the claims' data."""
        from spatial.physics import HELDOUT

        if name not in HELDOUT:
            raise ModalError(f"no held-out seed set {name!r} (there are {', '.join(HELDOUT)})")
        sets = HELDOUT[name]
        return cls(train_seeds=sets.train, test_seeds=sets.test, seed=seed,
                   name=f"heldout {name}")

    @classmethod
    def tiny(cls, seed: int = 0) -> Settings:
        """A few configurations and short blocks: seconds, for tests."""
        return cls(
            train_seeds=(0,), test_seeds=(100,),
            configs=("box-right/ramp-bounce-*", "box-right/ramp-slide-down",
                     "box-right/floor-bounce-*", "box-right/floor-roll-left",
                     "box-right/wall-left", "box-right/rattle-air-to-wall"),
            steps=120, orders=2, points=(4, 8), seed=seed, lwr_k=50, name="tiny",
            # Eight short blocks are too few for whole-state regressions: a static
            # object's pose still tells blocks apart, so modes regress on the velocities.
            model_params={**MODEL_PARAMS, "features": "properties"},
        )

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready: tuples become lists, so a dict read back from results.json is equal."""
        out = {k: list(v) if isinstance(v, tuple) else v for k, v in asdict(self).items()}
        out["model_params"] = dict(self.model_params)
        return out


def check_settings(settings: Settings, n_blocks: int | None = None) -> None:
    """ModalError naming the first setting that cannot run."""
    points = settings.points
    if not points or any(
        isinstance(p, bool) or not isinstance(p, int | np.integer) or p < 1 for p in points
    ):
        raise ModalError(f"points must be positive training-block counts, got {points!r}")
    if any(b <= a for a, b in zip(points, points[1:], strict=False)):
        raise ModalError(f"points must increase, got {points!r}")
    if n_blocks is not None and points[-1] > n_blocks:
        raise ModalError(
            f"the last curve point asks for {points[-1]} training blocks but the protocol "
            f"has {n_blocks}"
        )
    if isinstance(settings.orders, bool) or not isinstance(settings.orders, int) or (
        settings.orders < 1
    ):
        raise ModalError(f"orders must be a positive integer, got {settings.orders!r}")
    if not isinstance(settings.lwr_k, int) or settings.lwr_k < 1:
        raise ModalError(f"lwr_k must be a positive integer, got {settings.lwr_k!r}")


def model_class() -> type | None:
    """`modal.model.ModalModel`, or None while that module does not exist."""
    try:
        module = importlib.import_module("modal.model")
    except ModuleNotFoundError as err:
        if err.name == "modal.model":
            return None
        raise
    return getattr(module, "ModalModel", None)
