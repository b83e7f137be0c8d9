"""FOIL: learn a disjunction of Horn clauses by covering, one greedy literal at a time.

Quinlan's algorithm (1990) with the refinements of FOIL 6 (Quinlan and
Cameron-Jones): cover the positives one clause at a time; grow each clause
by the literal of highest information gain, adding determinate literals when
nothing gains enough; stop growing when no negative is left, the clause is
as long as allowed, or its encoding would cost more than the positives it
covers; then prune literals and clauses that do not pay for themselves.

    >>> from foilkit.facts.factbase import FactBase
    >>> from foilkit.learning.task import Task
    >>> bk = FactBase()
    >>> bk.add_tuples("parent", [(f"{x}0", f"{x}1") for x in "abcd"])
    >>> bk.add_tuples("parent", [(f"{x}1", f"{x}2") for x in "abcd"])
    >>> task = Task(bk, "grandparent", 2, pos=[(f"{x}0", f"{x}2") for x in "abcd"])
    >>> print(FOIL().fit(task).theory_)
    grandparent(A,B) :- parent(C,B), parent(A,C).
"""

from __future__ import annotations

import os
import time

import numpy as np

from ..errors import FoilkitError, TaskError
from ..estimator import Estimator
from . import mdl
from .covering import Covering
from .task import Task
from .theory import Theory


class FOIL(Estimator):
    """Quinlan's FOIL as refined in FOIL 6, on vectorised binding tables.

    Hyper-parameters (None takes the task's bias, then the default):
    `max_body` literals per clause (10), `max_vars` visible variables per
    clause (head arity + 12), `max_clauses`; `min_accuracy` of an accepted
    clause; `mdl` encoding-length stopping and pruning, a clause growing only
    while its bits stay under `allowance` times those of listing the positives it
    covers among all the training examples (FOIL 6.4: 1.1): True, False, or "auto"
    (the default: True, unless the examples are too few for the encoding to pay for
    any theory — the learned one leaves training errors yet encodes the examples in
    no fewer bits than listing their positives — and the fit without it explains
    every training example; then that one, the data being consistent); `negatives` "auto"
    (given when the task has them), "given" or "closed_world", with
    `max_negatives` sampled by `seed`; `negation` True (negated literals,
    their new variables anonymous: `\\+ parent(A,_)`), "bound" (over the
    clause's variables only), False, or "auto" ("bound" for interpretations,
    whose facts describe a neighbourhood, where a missing fact is no
    evidence of a false one; True otherwise); `equality`, `thresholds`,
    `determinate` (added when the best gain is under `determinate_ratio` of
    the maximum possible), `recursion`; `backups` alternatives kept while a
    clause grows, each within `min_alt_frac` of the chosen literal's gain;
    `max_depth` of a variable (None: any); `max_weak` literals in a row that
    exclude no negative example; `search` "greedy" (FOIL 6's), "beam" (a beam of
    `beam_width` clauses, `foilkit.learning.search`) or "auto" (the default: the
    beam too where the greedy clause still covers negatives); `prune` True (the
    theory's literals and clauses while that shortens its two-part encoding,
    `foilkit.learning.pruning`), "foil6" (FOIL 6.4's: then only the clauses that no
    positive example needs alone go) or False; every clause's literals are pruned
    while its errors do not rise, whatever `prune` says; `prune_split` > 0 holds out
    that fraction of the examples to prune literals on (as the modal layer
    does, 0.25) and drops clauses whose false-positive rate there exceeds
    `max_fp_rate`; `time_limit` seconds (for a recursive target, the pass
    without recursion gets half); `max_tuples` rows a clause's binding table
    may reach (a literal that would join it into more is not chosen: with the
    fixpoints' `MODEL_LIMIT`, the learner's memory budget); `progress` bar on a terminal;
    `verbose` 1 or 2 reports the learner's steps on standard error
    (`foilkit.learning.trace`).

    `FOIL.foil6()` sets FOIL 6.4's defaults (docs/foil6.md). Literals are
    chosen by FOIL gain. Gains within a bit of the best count as
    ties: these go to the literal that separates more examples (its gain
    counted on examples, not bindings), then to more new variables, then to
    positive literals. A recursive literal is admitted, and kept by pruning,
    only while all the theory's recursive literals decrease one lexicographic
    measure of the arguments, each position in a well-founded order, so
    learned programs also terminate when run top-down (on a type that is not
    numeric, while new data keep the order its pairs formed;
    `foilkit.learning.recursion`).

    Learned: `theory_`, `n_examples_`, `seconds_`, `timed_out_`. The search
    state of a fit (its problem, trace, deadline, partial definition) lives in
    a `Covering` that `fit` drops, so a fitted FOIL holds its theory only.
    `predict` and `score` apply `theory_` (`Theory.covers`, `Theory.score`).
    """

    param_error = TaskError

    def __init__(
        self,
        *,
        max_body: int | None = None,
        max_vars: int | None = None,
        max_clauses: int | None = None,
        min_accuracy: float = 0.8,
        mdl: bool | str = "auto",
        allowance: float = 1.0,
        negatives: str = "auto",
        max_negatives: int = 20000,
        negation: bool | str = "auto",
        equality: bool = True,
        thresholds: bool = True,
        determinate: bool = True,
        determinate_ratio: float = 0.5,
        recursion: bool = True,
        backups: int = 20,
        min_alt_frac: float = 0.8,
        max_depth: int | None = None,
        max_weak: int = 3,
        search: str = "auto",
        beam_width: int = 5,
        prune: bool | str = True,
        prune_split: float = 0.0,
        max_fp_rate: float | None = None,
        seed: int = 0,
        time_limit: float | None = None,
        max_tuples: int = 100_000,
        progress: bool = False,
        verbose: int = 0,
    ) -> None:
        self.max_tuples = max_tuples
        self.max_body = max_body
        self.max_vars = max_vars
        self.max_clauses = max_clauses
        self.min_accuracy = min_accuracy
        self.mdl = mdl
        self.allowance = allowance
        self.negatives = negatives
        self.max_negatives = max_negatives
        self.negation = negation
        self.equality = equality
        self.thresholds = thresholds
        self.determinate = determinate
        self.determinate_ratio = determinate_ratio
        self.recursion = recursion
        self.backups = backups
        self.min_alt_frac = min_alt_frac
        self.max_depth = max_depth
        self.max_weak = max_weak
        self.search = search
        self.beam_width = beam_width
        self.prune = prune
        self.prune_split = prune_split
        self.max_fp_rate = max_fp_rate
        self.seed = seed
        self.time_limit = time_limit
        self.progress = progress
        self.verbose = verbose

    @classmethod
    def foil6(cls, **params) -> FOIL:
        """FOIL with FOIL 6.4's defaults (its `-a 80 -f 80 -g 80 -d 4 -w 3 -t 20 -V 52`),
        its clause allowance, its encoding-length stopping always (`mdl=True`) and its
        pruning, where foilkit has the option; `params` override them."""
        defaults = dict(min_accuracy=0.8, min_alt_frac=0.8, determinate_ratio=0.8,
                        max_depth=4, max_weak=3, backups=20, max_vars=52, max_body=None,
                        search="greedy", allowance=mdl.FOIL6_ALLOWANCE, prune="foil6",
                        mdl=True)
        return cls(**{**defaults, **params})

    # -- the estimator ---------------------------------------------------------

    def fit(self, task) -> FOIL:
        """Learn a theory of `task.target` from its examples; returns self."""
        start = time.perf_counter()
        self._check_params()
        if not isinstance(task, Task):
            hint = " (Task.from_directory(path) reads a task directory)" if isinstance(
                task, str | os.PathLike) else ""
            raise TypeError(f"FOIL.fit: task must be a foilkit Task{hint}, not "
                            f"{type(task).__name__}")
        covering = Covering(self, task, start)
        self.theory_ = covering.run()
        if self.mdl == "auto" and covering.compresses_ is False and not covering.timed_out_:
            consistent = Covering(self, task, start, use_mdl=False)
            theory = consistent.run()
            if consistent.exact_:
                covering, self.theory_ = consistent, theory
        self.n_examples_ = len(covering.problem.examples)
        self.timed_out_ = covering.timed_out_
        self.seconds_ = time.perf_counter() - start
        return self

    def predict(self, X, background=None) -> np.ndarray:
        """Which examples `theory_` proves, as a boolean array: a Task's (its positives,
        then its negatives, as `Theory.covers_task`), or tuples over `background`
        (`Theory.covers`)."""
        theory = self._fitted("predict")
        if isinstance(X, Task):
            if background is not None:
                raise TypeError("FOIL.predict: a Task brings its own background; "
                                "give background only with tuples")
            return theory.covers_task(X)[0]
        return theory.covers(X, background)

    def score(self, task) -> float:
        """The accuracy of `theory_` on `task`'s examples (`Theory.score` gives
        precision, recall and the counts as well)."""
        return self._fitted("score").score(task)["accuracy"]

    def _fitted(self, method: str) -> Theory:
        theory = self.__dict__.get("theory_")
        if theory is None:
            raise FoilkitError(f"FOIL.{method}: this FOIL is not fitted yet; call fit(task) first")
        return theory

    def _check_params(self) -> None:
        for name in ("max_body", "max_vars", "max_clauses"):
            value = getattr(self, name)
            if value is not None and (not isinstance(value, int) or value < 1):
                raise TaskError(f"FOIL: {name} must be a positive int or None, not {value!r}")
        if self.search not in ("greedy", "beam", "auto"):
            raise TaskError(f"FOIL: search must be 'greedy', 'beam' or 'auto', not "
                            f"{self.search!r}")
        if isinstance(self.beam_width, bool) or not isinstance(self.beam_width, int) \
                or self.beam_width < 1:
            raise TaskError(f"FOIL: beam_width must be a positive int, not {self.beam_width!r}")
        if self.negation not in (True, False, "bound", "auto"):
            raise TaskError(f"FOIL: negation must be True, False, 'bound' or 'auto', not "
                            f"{self.negation!r}")
        if self.mdl not in (True, False, "auto"):
            raise TaskError(f"FOIL: mdl must be True, False or 'auto', not {self.mdl!r}")
        if self.prune not in (True, False, "foil6"):
            raise TaskError(f"FOIL: prune must be True, False or 'foil6', not {self.prune!r}")
        if isinstance(self.allowance, bool) or not isinstance(self.allowance, int | float) \
                or not self.allowance > 0:
            raise TaskError(f"FOIL: allowance must be a number > 0, not {self.allowance!r}")
        if not 0 <= self.min_accuracy <= 1:
            raise TaskError(f"FOIL: min_accuracy must be in [0, 1], not {self.min_accuracy!r}")
        if not 0 <= self.prune_split < 1:
            raise TaskError(f"FOIL: prune_split must be in [0, 1), not {self.prune_split!r}")
        for name in ("max_depth",):
            value = getattr(self, name)
            if value is not None and (isinstance(value, bool) or not isinstance(value, int)
                                      or value < 1):
                raise TaskError(f"FOIL: {name} must be a positive int or None, not {value!r}")
        for name in ("backups", "max_weak"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, int) or value < 0:
                raise TaskError(f"FOIL: {name} must be an int >= 0, not {value!r}")
        for name in ("max_negatives", "max_tuples"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, int) or value < 1:
                raise TaskError(f"FOIL: {name} must be a positive int, not {value!r}")
        for name in ("determinate_ratio", "max_fp_rate", "min_alt_frac"):
            value = getattr(self, name)
            if value is not None and not 0 <= value <= 1:
                raise TaskError(f"FOIL: {name} must be in [0, 1], not {value!r}")
        if self.time_limit is not None and not self.time_limit >= 0:
            raise TaskError(f"FOIL: time_limit must be >= 0 seconds or None, not "
                            f"{self.time_limit!r}")
        if isinstance(self.verbose, bool) or not isinstance(self.verbose, int) or self.verbose < 0:
            raise TaskError(f"FOIL: verbose must be 0, 1 or 2, not {self.verbose!r}")

