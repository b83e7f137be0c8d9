"""The `ModalModel` file: one JSON document, versioned, written atomically.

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

import numpy as np

from modal.errors import ModalError

FORMAT = "modal.ModalModel/1"


def model_to_dict(model, training: bool = True) -> dict:
    """The document of a fitted model (see the module docstring); with `training`, the
    training rows too, so that the loaded model can `partial_fit`."""
    model._check_fitted()
    layout = model.layout_
    return {
        "format": FORMAT,
        "params": model.get_params(),
        "layout": None if layout is None else layout.to_dict(),
        "feature_names": list(model.feature_names_),
        "target_column": int(model.target_column_),
        "feature_columns": [int(c) for c in model.feature_columns_],
        "lda_columns": [int(c) for c in model.lda_columns_],
        "n_examples": int(model.n_examples_),
        "n_noise": int((model.labels_ < 0).sum()),
        "modes": [
            {
                "coef": mode.coef_.tolist(),
                "intercept": float(mode.intercept_),
                "columns": list(mode.columns_),
                "size": int(size),
            }
            for mode, size in zip(model.modes_, model.mode_sizes_, strict=True)
        ],
        "classifier": None if model.classifier_ is None else model.classifier_.to_dict(),
        "training": training_to_dict(model) if training else None,
    }


def training_to_dict(model) -> dict | None:
    """The training rows a loaded model needs to learn on: the state columns its modes
    and LDAs read, the targets, and each row's facts (distinct fact sets once)."""
    if getattr(model, "_training", None) is not None:
        X, y, facts = model._training
    elif getattr(model, "_X", None):
        X, y, facts = np.vstack(model._X), np.concatenate(model._y), model._facts
    else:
        return None
    from modal.classifier import FactPatterns

    patterns = FactPatterns(facts)
    columns = sorted({*model.feature_columns_, *model.lda_columns_, model.target_column_})
    return {
        "columns": columns,
        "X": _pack(np.ascontiguousarray(X[:, columns], dtype="<f8")),
        "y": _pack(np.asarray(y, dtype="<f8")),
        "patterns": [[[pred, list(args)] for pred, args in p] for p in patterns.patterns],
        "fact_rows": _pack(patterns.row.astype("<i4")),
    }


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


def model_from_dict(doc: object, source: str = "<model>"):
    """Rebuild a model from its document; ModalError saying what is wrong."""
    from modal.classifier import ModeClassifier
    from modal.model import ModalModel, _short, mode_from_dict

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
        model = ModalModel(**doc["params"])
        model._check_params()
        if doc["layout"] is None:
            model.layout_ = None
        else:
            from spatial import Layout

            model.layout_ = Layout.from_dict(doc["layout"])
        names = [str(n) for n in doc["feature_names"]]
        if model.layout_ is not None and names != list(model.layout_.labels):
            raise ValueError("feature_names do not match the layout")
        model.feature_names_ = names
        model.n_features_in_ = len(names)
        model.target_column_ = _column(doc["target_column"], len(names))
        model.feature_columns_ = [_column(c, len(names)) for c in doc["feature_columns"]]
        model.lda_columns_ = [_column(c, len(names)) for c in doc["lda_columns"]]
        focus = model.focus
        short = [_short(names[j], focus) for j in model.feature_columns_]
        target_name = f"{_short(model.target, focus)}'"
        model.modes_ = tuple(mode_from_dict(m, short, target_name) for m in doc["modes"])
        model.mode_sizes_ = np.array([int(m["size"]) for m in doc["modes"]], dtype=np.int64)
        model.n_examples_ = int(doc["n_examples"])
        n_noise = int(doc.get("n_noise", 0))
        model.labels_ = np.full(n_noise, -1, dtype=np.int64)
        clf = doc["classifier"]
        model.classifier_ = None if clf is None else ModeClassifier.from_dict(clf)
        if model.classifier_ is not None and model.classifier_.n_features_in_ != len(
            model.lda_columns_
        ):
            raise ValueError("the classifier reads a different number of columns")
        # Classes are mode numbers; one past the last mode is the noise class.
        if model.classifier_ is not None and model.classifier_.classes_.max() > len(model.modes_):
            raise ValueError(
                f"classifier.classes {model.classifier_.classes_.tolist()} name modes the "
                f"file does not have ({len(model.modes_)} modes)"
            )
        if doc.get("training") is not None:
            model._training = training_from_dict(doc["training"], len(names))
            if len(model._training[1]) != model.n_examples_:
                raise ValueError("the training rows are not the model's examples")
    except ModalError as err:
        raise ModalError(f"{source}: damaged model file: {err}") from None
    except (KeyError, TypeError, ValueError, AttributeError) as err:
        raise ModalError(f"{source}: damaged model file ({type(err).__name__}: {err})") from None
    except Exception as err:
        # Layout and spatial errors say what they found; keep the file name in front.
        raise ModalError(f"{source}: damaged model file ({err})") from None
    model._loaded = True
    return model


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


def save_model(model, path: str | os.PathLike, training: bool = True) -> None:
    """Write `model` to `path` atomically: the old file survives any failure."""
    from foilkit.fileio import atomic_write

    text = json.dumps(model_to_dict(model, training), indent=1, allow_nan=False)
    atomic_write(path, text + "\n", error=ModalError, what="model file")


def load_model(path: str | os.PathLike):
    """Read a model file; ModalError if it is missing, not JSON or not a model."""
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
    return model_from_dict(doc, source)
