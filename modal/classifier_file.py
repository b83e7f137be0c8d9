"""A fitted `ModeClassifier` as JSON-ready data and back (`to_dict`, `from_dict`),
the part of a model file that holds the classifier."""

from __future__ import annotations

import copy

import numpy as np

from foilkit.errors import FoilkitError
from modal.errors import ModalError
from modal.fact_patterns import TARGET
from modal.lda import FisherLDA
from modal.pair_rule import PairRule


class ClassifierFile:
    """`ModeClassifier`'s saving and loading (a mixin: the state is the classifier's)."""

    def to_dict(self) -> dict:
        """The fitted classifier as JSON-ready data (clauses as Prolog text)."""
        self._check_fitted()
        return {
            "params": {k: v for k, v in self.get_params().items() if k != "progress"},
            "classes": self.classes_.tolist(),
            "focus": self.focus_,
            "n_features_in": self.n_features_in_,
            "feature_names": list(self.feature_names_),
            "pairs": [
                {
                    "positive": r.positive,
                    "negative": r.negative,
                    "clauses": [str(c) for c in r.clauses],
                    "ldas": [None if lda is None else lda.to_dict() for lda in r.ldas],
                    "fn_lda": None if r.fn_lda is None else r.fn_lda.to_dict(),
                    "stats": copy.deepcopy(r.stats),
                }
                for r in self.pairs_
            ],
        }

    @classmethod
    def from_dict(cls, data: dict):
        """Rebuild a classifier saved by `to_dict`; ModalError naming what is wrong."""
        from foilkit import parse_clause

        try:
            clf = cls(**data["params"])
            cls._check_params(clf)
            clf.classes_ = np.asarray(data["classes"], dtype=np.int64)
            clf.focus_ = str(data["focus"])
            clf.n_features_in_ = int(data["n_features_in"])
            clf.feature_names_ = tuple(str(n) for n in data["feature_names"])
            classes = clf.classes_.tolist()
            if not classes or clf.classes_.ndim != 1 or min(classes) < 0 or any(
                a >= b for a, b in zip(classes, classes[1:], strict=False)
            ):
                raise ValueError(f"classes {classes} are not increasing mode numbers")
            expected = {(a, b) for i, a in enumerate(classes) for b in classes[i + 1:]}
            if len(data["pairs"]) != len(expected):
                raise ValueError(
                    f"classes {classes} need {len(expected)} pairs, the file has "
                    f"{len(data['pairs'])}"
                )
            pairs = []
            for i, p in enumerate(data["pairs"]):
                pair = (p["positive"], p["negative"])
                if pair not in expected and pair[::-1] not in expected:
                    raise ValueError(
                        f"pairs[{i}] is modes {pair!r}, not a pair of the classes {classes}"
                    )
                expected.discard(pair)
                expected.discard(pair[::-1])
                clauses = tuple(parse_clause(text) for text in p["clauses"])
                if any(c.head.key != (TARGET, 1) for c in clauses):
                    raise ValueError(f"pair {i}: a clause is not a clause of {TARGET}/1")
                ldas = tuple(None if d is None else FisherLDA.from_dict(d) for d in p["ldas"])
                if len(ldas) != len(clauses):
                    raise ValueError(f"pair {i}: {len(clauses)} clauses but {len(ldas)} LDAs")
                fn = None if p["fn_lda"] is None else FisherLDA.from_dict(p["fn_lda"])
                for lda in (*ldas, fn):
                    if lda is not None and lda.n_features_in_ != clf.n_features_in_:
                        raise ValueError(f"pair {i}: an LDA has the wrong number of columns")
                pairs.append(PairRule(int(p["positive"]), int(p["negative"]), clauses, ldas,
                                      fn, dict(p.get("stats", {}))))
            clf.pairs_ = pairs
        except ModalError as err:
            raise ModalError(f"not a saved mode classifier: {err}") from None
        except (KeyError, TypeError, ValueError, AttributeError, FoilkitError) as err:
            raise ModalError(f"not a saved mode classifier: {type(err).__name__}: {err}") from None
        return clf
