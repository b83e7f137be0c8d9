"""`Dynamics`: the models of several state variables, stepped together for planning.

The paper learns one `ModalModel` per dimension and predicts one step. A
planner needs the whole next state, and then the one after: `Dynamics`
holds one model per target (by default the ball's vx, vy, x and y), steps
them in order and recomputes the spatial facts from every predicted state.
A target's model reads the current state and, for a pose property (x, y,
...), the next values of the targets before it of the same object: so the
position is learned as a mode too, `x' = x + 0.0001*vx'` in the physics
room (dt = 1e-4 s), rather than integrated by a formula written in::

    from spatial import physics
    p = physics.protocol()
    dynamics = Dynamics().fit(p.train)
    print(dynamics)                                  # every target's modes and rules
    path = dynamics.rollout(p.test.states[0], 1000)  # (1001, 37): the start, then 1000 steps
    dynamics.save("room.json")

`rollout` takes one state or a stack of them (one per row, rolled side by
side: the facts of all of them come from one vectorised call, which is how
a planner trying many starts or actions should use it).
"""

from __future__ import annotations

import json
import os
from collections.abc import Mapping, Sequence

import numpy as np

from foilkit.estimator import Estimator
from modal.dynamics_inputs import check_targets, layout_permutation, transitions
from modal.errors import ModalError, NotFittedError
from modal.stepper import Stepper

FORMAT = "modal.Dynamics/1"
DEFAULT_TARGETS = ("ball.vx", "ball.vy", "ball.x", "ball.y")
_POSE = ("x", "y", "rotation", "sx", "sy")
POSE_TOLERANCES = {"sigma2": 1e-22, "fit_threshold": 1e-10}
"""The segmenter's tolerances for a pose target. A step moves the ball about 1e-5 m,
under the original's 1e-4 threshold, so with it any function near `x' = x` fits
every step and is never refitted; positions integrate exactly, to rounding."""
MODEL_DEFAULTS = {"lda_fp_rate": 0.001, "decision": "sparse", "prune_split": 0.0}
"""`ModalModel` hyper-parameters every model of a `Dynamics` takes unless `model_params`
says otherwise, chosen on the development seeds (bench/rollout.py's `DEVELOPMENT`: train
0-2, test 201, 202, 100; mean position error at 1,000 steps in mm / blocks of 40 exact):
`ModalModel`'s own (the paper's nearest-point LDAs, lda_fp_rate 0.01) 0.229 / 30, 0.459 /
32, 0.222 / 30; lda_fp_rate 0.001 with the midpoint decision 0.117 / 32, 0.122 / 33,
0.131 / 32; with the sparse decision instead 0.002 / 39, 0.000 / 40, 0.000 / 40. The
midpoint setting's misses were a wall (or box side) contact's LDA: slow approaches,
slower than any training bounce, fell on the wrong side of a threshold at the midpoint of
the projected means, and the direction took in vy, which called a fast fall while moving
away a bounce; "sparse" keeps vx alone there (`modal.lda`) and puts the threshold in the
gap between approach and departure. FOIL grows its clauses on all of a pair's rows
(prune_split 0): with a quarter held out to prune on, the pruned wall-contact clause of
the vertical-bounce pair can fall below min_accuracy on the rows it was grown on, which
ends FOIL's covering loop with the wall bounces uncovered (train 101-103, test 104: 114
of 152 bounces, 26 of 40 blocks exact; 38 without the split, and the same as with it on
the seeds above and on train 3-5/test 103, 10-12/110 and 20-22/120)."""


class Dynamics(Estimator):
    """The next state of a scene from the `ModalModel`s of several targets.

    Hyper-parameters:

    - `targets`: "object.property" labels, modeled in this order; every other
      column of the state is carried over unchanged (the static objects).
    - `model_params`: `ModalModel` hyper-parameters for every target's model,
      over `MODEL_DEFAULTS` (sparse LDAs, lda_fp_rate 0.001, no prune split: the settings
      bench/rollout.py measures).
    - `target_params`: per target, further ones that override those
      (e.g. {"ball.vx": {"decision": "nearest"}}).
    - `k`, `seed`, `progress`: as `ModalModel`'s, for every model.

    By default a target's model regresses on the non-pose properties of the
    state ("properties", the paper's velocities); a pose target (x, y, ...)
    on its own current value and the next values of the earlier targets of
    its object (`ball.vx'`), with the tolerances of `POSE_TOLERANCES`.

    Learned: `models_` (target -> fitted `ModalModel`, in stepping order),
    `targets_`, `layout_`, `target_columns_` (the state column of each
    target), `n_features_in_`.
    """

    param_error = ModalError

    def __init__(
        self,
        targets: Sequence[str] = DEFAULT_TARGETS,
        *,
        model_params: Mapping[str, object] | None = None,
        target_params: Mapping[str, Mapping[str, object]] | None = None,
        k: int = 1,
        seed: int = 0,
        progress: bool = False,
    ) -> None:
        self.targets = targets
        self.model_params = model_params
        self.target_params = target_params
        self.k = k
        self.seed = seed
        self.progress = progress

    # -- learning ------------------------------------------------------------------

    def fit(self, data: object, next_states: object = None, *, layout: object = None,
            facts: Mapping[str, Sequence[object]] | None = None) -> Dynamics:
        """Learn every target's model from scratch.

        `data` is a `spatial.physics.Dataset`, or a state array with its
        `next_states` and `layout`. `facts` ({focus object: one fact set per
        row}) saves recomputing them when they are at hand.
        """
        self.__dict__.pop("models_", None)
        return self.partial_fit(data, next_states, layout=layout, facts=facts)

    def partial_fit(self, data: object, next_states: object = None, *, layout: object = None,
                    facts: Mapping[str, Sequence[object]] | None = None) -> Dynamics:
        """Add transitions online: every target's model learns them (`ModalModel.partial_fit`)."""
        states, nxt, lay = transitions(data, next_states, layout)
        first = not hasattr(self, "models_")
        if first:
            self._start(lay)
        elif lay != self.layout_:
            raise ModalError("the data's layout differs from the one the dynamics was fitted on")
        row_facts = self._facts(data, states, facts)
        for j, (target, model) in enumerate(self.models_.items()):
            Z = np.hstack([states, nxt[:, self.target_columns_[:j]]])
            y = nxt[:, self.target_columns_[j]]
            focus = target.split(".")[0]
            if first:
                model.fit(Z, y, facts=row_facts[focus], feature_names=self._labels(j))
            else:
                model.partial_fit(Z, y, facts=row_facts[focus])
        self._steppers = None
        return self

    def _start(self, layout) -> None:
        from modal.model import ModalModel

        targets = check_targets(self.targets, layout)
        common = {**MODEL_DEFAULTS, **(self.model_params or {})}
        per = dict(self.target_params or {})
        unknown = sorted(set(per) - set(targets))
        if unknown:
            raise ModalError(f"target_params names {unknown[0]!r}, which is not a target")
        self.layout_ = layout
        self.n_features_in_ = layout.size
        self.target_columns_ = [layout.index(*t.split(".")) for t in targets]
        self.targets_ = tuple(targets)
        props = [f"{o.name}.{p}" for o in layout for p in o.props]
        models = {}
        for j, target in enumerate(targets):
            obj, prop = target.split(".")
            tight = {}
            if prop in _POSE:
                earlier = [f"{t}'" for t in targets[:j] if t.split(".")[0] == obj]
                features = [target, *earlier] if earlier else [target, *props]
                tight = POSE_TOLERANCES
            else:
                features = props or [target]
            params = {"features": features, "lda_features": props or [target], "k": self.k,
                      "seed": self.seed, "progress": self.progress, **tight, **common,
                      **dict(per.get(target, {}))}
            try:
                models[target] = ModalModel(target, **params)
            except TypeError as err:
                raise ModalError(f"model parameters of {target}: {err}") from None
        self.models_ = models

    def _labels(self, j: int) -> list[str]:
        """The column labels model j reads: the state's, then the earlier targets' next values."""
        return [*self.layout_.labels, *(f"{t}'" for t in self.targets_[:j])]

    def _facts(self, data, states: np.ndarray, facts) -> dict[str, list]:
        from modal.model import dataset_facts
        from spatial import block_facts
        from spatial.physics import Dataset

        out = {}
        for target in self.targets_:
            focus = target.split(".")[0]
            if focus in out:
                continue
            given = None if facts is None else facts.get(focus)
            if given is not None:
                out[focus] = list(given)
            elif isinstance(data, Dataset):
                out[focus] = dataset_facts(data, focus, self.k)
            else:
                out[focus] = block_facts(states, self.layout_, focus, self.k)
            if len(out[focus]) != len(states):
                raise ModalError(f"facts of {focus!r} have {len(out[focus])} fact sets for "
                                 f"{len(states)} rows")
        return out

    # -- predicting ----------------------------------------------------------------

    def _check_fitted(self) -> None:
        if not hasattr(self, "models_"):
            raise NotFittedError("this Dynamics is not fitted yet: call fit first")

    def step(self, state: object, *, layout: object = None) -> np.ndarray:
        """The predicted next state of one state (a vector, or a `spatial.Scene`) or of
        each row of a stack of them."""
        return self.rollout(state, 1, layout=layout)[..., 1, :]

    def rollout(self, state: object, n: int, *, layout: object = None) -> np.ndarray:
        """The predicted trajectory from `state` over `n` steps: (n + 1, d), start first.

        A (m, d) stack of states gives (m, n + 1, d), all rolled side by side.
        `layout` is the layout of the given state(s) when it orders the
        objects differently from the model's; the trajectory comes back in it.
        A `spatial.Scene` brings its own layout.
        """
        self._check_fitted()
        if isinstance(n, bool) or not isinstance(n, int | np.integer) or n < 0:
            raise ModalError(f"n (the number of steps) must be an int >= 0, not {n!r}")
        S, one, perm = self._states(state, layout)
        out = np.empty((S.shape[0], int(n) + 1, S.shape[1]))
        out[:, 0] = S
        steppers = self._compiled()
        streams = self._streams(steppers)
        for t in range(int(n)):
            try:
                S = self._advance(S, steppers, streams)
            except ModalError as err:
                raise ModalError(f"step {t + 1} of the rollout: {err}") from None
            out[:, t + 1] = S
        if perm is not None:
            out = out[..., np.argsort(perm)]
        return out[0] if one else out

    def _states(self, state, layout) -> tuple[np.ndarray, bool, np.ndarray | None]:
        from spatial import Layout, Scene

        lay = self.layout_
        if isinstance(state, Scene):
            if layout is not None:
                raise ModalError("a Scene brings its layout: do not pass layout= with it")
            layout = state.layout
            state = state.to_state()
        if layout is not None and not isinstance(layout, Layout):
            raise ModalError(f"layout must be a spatial.Layout, not {type(layout).__name__}")
        try:
            S = np.asarray(state, dtype=np.float64)
        except (TypeError, ValueError) as err:
            raise ModalError(f"state must be a numeric vector or array of them: {err}") from None
        one = S.ndim == 1
        if one:
            S = S[None, :]
        if S.ndim != 2 or S.shape[0] == 0:
            raise ModalError(f"state must be one vector or a (m, d) stack, not shape {S.shape}")
        perm = None
        if layout is not None and layout != lay:
            perm = layout_permutation(layout, lay)
        size = lay.size if layout is None else layout.size
        if S.shape[1] != size:
            raise ModalError(f"state has {S.shape[1]} values but the layout has {size} columns")
        if perm is not None:
            S = S[:, perm]
        try:
            lay.check_states(S)
        except Exception as err:
            raise ModalError(f"bad start state: {err}") from None
        return S.copy(), one, perm

    def _compiled(self) -> list:
        steppers = getattr(self, "_steppers", None)
        if steppers is None:
            steppers = self._steppers = [Stepper(m) for m in self.models_.values()]
        return steppers

    def _streams(self, steppers: list) -> dict:
        """A `spatial.FactStream` per (focus, k) the models read: only the objects
        whose pose is a target move, so the others are placed once per rollout."""
        from spatial import FactStream

        moving = [t.split(".")[0] for t in self.targets_ if t.split(".")[1] in _POSE]
        return {(s.focus, s.k): FactStream(self.layout_, s.focus, s.k, moving=moving)
                for s in steppers}

    def _advance(self, S: np.ndarray, steppers: list, streams: dict) -> np.ndarray:
        d = S.shape[1]
        facts: dict[tuple, tuple[list, list[bytes]]] = {}
        Z = np.empty((S.shape[0], d + len(steppers)))
        Z[:, :d] = S
        for j, stepper in enumerate(steppers):
            key = stepper.focus, stepper.k
            if key not in facts:
                try:
                    sets = streams[key](S)
                except Exception as err:
                    raise ModalError(f"no spatial facts for the predicted state: {err}") from None
                facts[key] = sets, [fs.rows.tobytes() for fs in sets]
            Z[:, d + j] = stepper.predict(Z[:, :d + j], *facts[key])
        out = S.copy()
        out[:, self.target_columns_] = Z[:, d:]
        return out

    # -- text and files ------------------------------------------------------------

    def __str__(self) -> str:
        if not hasattr(self, "models_"):
            return f"Dynamics({', '.join(self.targets)}), not fitted"
        head = f"Dynamics of {', '.join(self.targets_)} (other columns carried over)"
        return "\n\n".join([head, *(str(m) for m in self.models_.values())])

    def to_dict(self) -> dict:
        """The fitted dynamics as one JSON-ready document (each model as `modal.modelfile`)."""

        self._check_fitted()
        return {
            "format": FORMAT,
            "params": self.get_params(),
            "layout": self.layout_.to_dict(),
            "models": [m.to_dict() for m in self.models_.values()],
        }

    @classmethod
    def from_dict(cls, doc: object, source: str = "<dynamics>") -> Dynamics:
        """Rebuild a `Dynamics` from `to_dict()`; ModalError saying what is wrong."""
        from modal.model import ModalModel
        from spatial import Layout

        if not isinstance(doc, dict) or doc.get("format") != FORMAT:
            found = doc.get("format") if isinstance(doc, dict) else None
            raise ModalError(f"{source}: not a dynamics file (format {found!r}, expected "
                             f"{FORMAT!r})")
        try:
            params = dict(doc["params"])
            params["targets"] = tuple(params["targets"])
            dyn = cls(**params)
            lay = Layout.from_dict(doc["layout"])
            dyn._start(lay)
            models = doc["models"]
            if not isinstance(models, list) or len(models) != len(dyn.targets_):
                raise ValueError(f"{len(dyn.targets_)} targets but the file has models "
                                 f"{'of another count' if isinstance(models, list) else '?'}")
            for j, (target, data) in enumerate(zip(dyn.targets_, models, strict=True)):
                model = ModalModel.from_dict(data, f"{source}, model of {target}")
                if model.target != target or list(model.feature_names_) != dyn._labels(j):
                    raise ValueError(f"the model of {target} does not read the columns a "
                                     f"dynamics over {lay!r} gives it")
                dyn.models_[target] = model
        except ModalError:
            raise
        except (KeyError, TypeError, ValueError, AttributeError) as err:
            raise ModalError(f"{source}: damaged dynamics file ({type(err).__name__}: {err})"
                             ) from None
        except Exception as err:
            raise ModalError(f"{source}: damaged dynamics file ({err})") from None
        return dyn

    def save(self, path: str | os.PathLike) -> None:
        """Write the dynamics to `path` as one JSON file, atomically (each model with its
        training rows, so that the loaded dynamics can learn on)."""
        from foilkit.fileio import atomic_write

        text = json.dumps(self.to_dict(), indent=1, allow_nan=False)
        atomic_write(path, text + "\n", error=ModalError, what="dynamics file")

    @classmethod
    def load(cls, path: str | os.PathLike) -> Dynamics:
        """Read a file written by `save`; ModalError if it is missing or damaged."""
        from foilkit.fileio import read_text

        source = os.fspath(path)
        text = read_text(path, error=ModalError, what="dynamics file")
        try:
            doc = json.loads(text)
        except json.JSONDecodeError as err:
            raise ModalError(f"{source}: not a complete dynamics file (JSON error at line "
                             f"{err.lineno}, column {err.colno}: {err.msg})") from None
        return cls.from_dict(doc, source)
