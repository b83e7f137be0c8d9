"""The `ModalModel` file: one JSON document, versioned, written atomically.

`ModelFile` is the base class that gives `ModalModel` its `save`, `load`,
`to_dict` and `from_dict`; this module knows the format, `modal.model` the model.

Format `modal.ModalModel/1` (UTF-8 JSON object)::

    {
      "format": "modal.ModalModel/1",
      "params": {...},                 # ModalModel hyper-parameters (get_params())
      "layout": {...} | null,          # spatial.Layout.to_dict() of the state, if known
      "feature_names": [...],          # label of every state column
      "target_column": 5,              # the target's column (the no-change fallback)
      "feature_columns": [...],        # state columns the modes' functions read
      "lda_columns": [...],            # state columns the LDAs read
      "n_examples": 24000,
      "modes": [{"coef": [...], "intercept": 0.0, "columns": [...], "size": 7237}, ...],
      "classifier": {...} | null,      # ModeClassifier.to_dict(): clauses as Prolog text,
                                       # LDAs as FisherLDA.to_dict()
      "training": {...} | null         # the training rows (below), or null
    }

Floats are written by Python's `repr`, so they read back bit for bit and a
loaded model predicts exactly as the saved one. `training` keeps what a
loaded model needs to `partial_fit`: `columns` (the state columns the modes
and LDAs read), `X` and `y` (those columns and the targets of every training
row, little-endian float64, base64), `patterns` (each distinct fact set, as
[predicate, [arguments]] lists) and `fact_rows` (each row's fact set, int32,
base64). On `partial_fit` the rows are replayed through a new segmenter,
which ends where the saved one did (online EM is the batch algorithm), and
the saved classifier is revised from there. Without them a loaded model
predicts, explains and prints, and `partial_fit` on it is an error.

Saving writes a temporary file beside the target, flushes it to disk and
renames it over the target; if anything fails on the way, the previous file
stays as it was. Loading reports a missing, truncated, foreign or damaged
file as one `ModalError` naming the file and what is wrong.
"""

from __future__ import annotations

import json
import os
from collections.abc import Sequence

import numpy as np

from modal.equations import Mode, short_label
from modal.errors import ModalError

FORMAT = "modal.ModalModel/1"


class ModelFile:
    """A ModalModel's file methods (see the module docstring for the format)."""

    def save(self, path: str | os.PathLike, *, save_training: bool = True) -> None:
        """Write the model to `path` as JSON (`modal.modelfile`), atomically; with
        `save_training` its training rows too, so that the loaded model can learn on."""
        from foilkit.fileio import atomic_write

        text = json.dumps(self.to_dict(save_training), indent=1, allow_nan=False)
        atomic_write(path, text + "\n", error=ModalError, what="model file")

    @classmethod
    def load(cls, path: str | os.PathLike):
        """Read a model written by `save`; ModalError if the file is missing or damaged."""
        from foilkit.fileio import read_text

        source = os.fspath(path)
        text = read_text(path, error=ModalError, what="model file")
        try:
            doc = json.loads(text)
        except RecursionError:
            raise ModalError(f"{source}: not a model file (JSON nested too deep)") from None
        except json.JSONDecodeError as err:
            raise ModalError(
                f"{source}: not a complete model file (JSON error at line {err.lineno}, "
                f"column {err.colno}: {err.msg})"
            ) from None
        return cls.from_dict(doc, source)

    def to_dict(self, training: bool = True) -> dict:
        """The document of a fitted model (see `modal.modelfile`); with `training`, the
        training rows too, so that the loaded model can `partial_fit`."""
        self._check_fitted()
        layout = self.layout_
        return {
            "format": FORMAT,
            "params": self.get_params(),
            "layout": None if layout is None else layout.to_dict(),
            "feature_names": list(self.feature_names_),
            "target_column": int(self.target_column_),
            "feature_columns": [int(c) for c in self.feature_columns_],
            "lda_columns": [int(c) for c in self.lda_columns_],
            "n_examples": int(self.n_examples_),
            "n_noise": int((self.labels_ < 0).sum()),
            "modes": [
                {
                    "coef": mode.coef_.tolist(),
                    "intercept": float(mode.intercept_),
                    "columns": list(mode.columns_),
                    "size": int(size),
                }
                for mode, size in zip(self.modes_, self.mode_sizes_, strict=True)
            ],
            "classifier": None if self.classifier_ is None else self.classifier_.to_dict(),
            "training": self._training_dict() if training else None,
        }

    @classmethod
    def from_dict(cls, doc: object, source: str = "<model>"):
        """Rebuild a model from its document; ModalError saying what is wrong."""
        if not isinstance(doc, dict):
            raise ModalError(f"{source}: not a model file (a JSON object is expected)")
        if doc.get("format") != FORMAT:
            raise ModalError(
                f"{source}: not a model file of this version (format {doc.get('format')!r}, "
                f"expected {FORMAT!r})"
            )
        bad = _non_finite(doc)
        if bad is not None:
            raise ModalError(f"{source}: damaged model file: {bad} is not a finite number")
        try:
            model = cls(**doc["params"])
            model._restore(doc)
        except ModalError as err:
            raise ModalError(f"{source}: damaged model file: {err}") from None
        except (KeyError, TypeError, ValueError, AttributeError) as err:
            raise ModalError(f"{source}: damaged model file ({type(err).__name__}: {err})"
                             ) from None
        except Exception as err:
            # Layout and spatial errors say what they found; keep the file name in front.
            raise ModalError(f"{source}: damaged model file ({err})") from None
        return model

    def _restore(self, doc: dict) -> None:
        """The fitted state of a document, on a model made from its parameters."""
        from modal.classifier import ModeClassifier

        self._check_params()
        if doc["layout"] is None:
            self.layout_ = None
        else:
            from spatial import Layout

            self.layout_ = Layout.from_dict(doc["layout"])
        names = [str(n) for n in doc["feature_names"]]
        if self.layout_ is not None and names != list(self.layout_.labels):
            raise ValueError("feature_names do not match the layout")
        self.feature_names_ = names
        self.n_features_in_ = len(names)
        self.target_column_ = _column(doc["target_column"], len(names))
        self.feature_columns_ = [_column(c, len(names)) for c in doc["feature_columns"]]
        self.lda_columns_ = [_column(c, len(names)) for c in doc["lda_columns"]]
        focus = self.focus
        short = [short_label(names[j], focus) for j in self.feature_columns_]
        target_name = f"{short_label(self.target, focus)}'"
        self.modes_ = tuple(mode_from_dict(m, short, target_name) for m in doc["modes"])
        self.mode_sizes_ = np.array([int(m["size"]) for m in doc["modes"]], dtype=np.int64)
        self.n_examples_ = int(doc["n_examples"])
        n_noise = int(doc.get("n_noise", 0))
        self.labels_ = np.full(n_noise, -1, dtype=np.int64)
        clf = doc["classifier"]
        self.classifier_ = None if clf is None else ModeClassifier.from_dict(clf)
        if self.classifier_ is not None and self.classifier_.n_features_in_ != len(
            self.lda_columns_
        ):
            raise ValueError("the classifier reads a different number of columns")
        # Classes are mode numbers; one past the last mode is the noise class.
        if self.classifier_ is not None and self.classifier_.classes_.max() > len(self.modes_):
            raise ValueError(
                f"classifier.classes {self.classifier_.classes_.tolist()} name modes the "
                f"file does not have ({len(self.modes_)} modes)"
            )
        if doc.get("training") is not None:
            self._training = training_from_dict(doc["training"], len(names))
            if len(self._training[1]) != self.n_examples_:
                raise ValueError("the training rows are not the model's examples")
        self._loaded = True

    def _training_dict(self) -> dict | None:
        """The training rows a loaded model needs to learn on: the state columns its modes
        and LDAs read, the targets, and each row's facts (distinct fact sets once)."""
        if getattr(self, "_training", None) is not None:
            X, y, facts = self._training
        elif getattr(self, "_X", None):
            X, y, facts = np.vstack(self._X), np.concatenate(self._y), self._facts
        else:
            return None
        from modal.classifier import FactPatterns

        patterns = FactPatterns(facts)
        columns = sorted({*self.feature_columns_, *self.lda_columns_, self.target_column_})
        return {
            "columns": columns,
            "X": _pack(np.ascontiguousarray(X[:, columns], dtype="<f8")),
            "y": _pack(np.asarray(y, dtype="<f8")),
            "patterns": [[[pred, list(args)] for pred, args in p] for p in patterns.patterns],
            "fact_rows": _pack(patterns.row.astype("<i4")),
        }


def mode_from_dict(data: dict, feature_names: Sequence[str], target_name: str) -> Mode:
    """A `Mode` rebuilt from a model file (its members are not kept: an empty array)."""
    coef = np.asarray(data["coef"], dtype=np.float64)
    if coef.shape != (len(feature_names),):
        raise ValueError(f"a mode has {coef.size} coefficients for {len(feature_names)} features")
    coef.flags.writeable = False
    members = np.zeros(0, dtype=np.int64)
    members.flags.writeable = False
    return Mode(coef, float(data["intercept"]), tuple(int(c) for c in data["columns"]), members,
                tuple(feature_names), target_name)


def training_from_dict(doc: dict, d: int) -> tuple:
    """(X, y, facts) of `training_to_dict`; X has zeros in the columns not saved."""
    from foilkit import Atom, Const

    columns = [_column(c, d) for c in doc["columns"]]
    y = _unpack(doc["y"], "<f8")
    X = np.zeros((len(y), d))
    X[:, columns] = _unpack(doc["X"], "<f8").reshape(len(y), len(columns))
    sets = [[Atom(str(pred), tuple(Const(a) for a in args)) for pred, args in p]
            for p in doc["patterns"]]
    rows = _unpack(doc["fact_rows"], "<i4")
    if len(rows) != len(y) or (len(rows) and not 0 <= rows.min() <= rows.max() < len(sets)):
        raise ValueError("the training rows' facts do not match the rows")
    return X, y, [sets[r] for r in rows.tolist()]


def _pack(a: np.ndarray) -> str:
    import base64

    return base64.b64encode(a.tobytes()).decode("ascii")


def _unpack(text: str, dtype: str) -> np.ndarray:
    import base64

    return np.frombuffer(base64.b64decode(text.encode("ascii"), validate=True), dtype=dtype)


def _non_finite(doc: object, where: str = "") -> str | None:
    """The path (`modes[0].intercept`) of the first NaN or infinity in `doc`, if any.

    Python's json reads NaN and Infinity, which no saved model holds (saving
    refuses them), and a NaN coefficient would predict NaN without a word."""
    if isinstance(doc, float):
        return None if np.isfinite(doc) else where or "the document"
    if isinstance(doc, dict):
        items = ((f"{where}.{k}" if where else str(k), v) for k, v in doc.items())
    elif isinstance(doc, list):
        items = ((f"{where}[{i}]", v) for i, v in enumerate(doc))
    else:
        return None
    for path, value in items:
        found = _non_finite(value, path)
        if found is not None:
            return found
    return None


def _column(value: object, d: int) -> int:
    if isinstance(value, bool) or not isinstance(value, int) or not 0 <= value < d:
        raise ValueError(f"column {value!r} is not one of the {d} state columns")
    return value
