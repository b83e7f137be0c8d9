"""How a `ModalModel` reads: `print(model)` (Table 1 and each mode's rules), a mode's
`equation`, and `explain` (which rule fired for one example, pair by pair)."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from modal.classifier import FactPatterns, clause_coverage
from modal.equations import format_equation, format_number, short_label
from modal.errors import ModalError
from modal.pair_rule import clause_body, lda_test


class ModelText:
    """`ModalModel`'s text (a mixin: the modes and the classifier are the model's)."""

    def _names(self) -> list[str]:
        return [short_label(n, self.focus) for n in self.feature_names_]

    def equation(self, mode: int, tol: float = 0.0) -> str:
        """Mode `mode`'s function, e.g. `vy' = -0.81*vy`; terms up to `tol` are left out
        (by default only exact zeros, so rounding dust such as 3e-17 stays visible)."""
        self._check_fitted()
        m = self.modes_[mode]
        names = [self._names()[j] for j in self.feature_columns_]
        return format_equation(m.coef_, m.intercept_, names,
                               f"{short_label(self.target, self.focus)}'", tol=tol)

    def __str__(self) -> str:
        if not hasattr(self, "modes_"):
            return f"ModalModel({self.target!r}), not fitted"
        noise = int((self.labels_ < 0).sum()) if hasattr(self, "labels_") else 0
        lines = [
            f"ModalModel of {self.target}' ({len(self.modes_)} modes from {self.n_examples_} "
            f"examples, {noise} noise)"
        ]
        names = self._lda_names()
        for i in range(len(self.modes_)):
            lines.append(f"mode {i}: {self.equation(i)}  ({self.mode_sizes_[i]} examples)")
            lines.extend(f"  {line}" for line in self._rules_of(i, names))
        if self.classifier_ is not None and self.classifier_.classes_.max() >= len(self.modes_):
            lines.append("noise: no mode applies (predicts no change)")
            lines.extend(f"  {line}" for line in self._rules_of(len(self.modes_), names))
        return "\n".join(lines)

    def _lda_names(self) -> list[str]:
        return [self._names()[j] for j in self.lda_columns_]

    def _label(self, mode: int) -> str:
        return "noise" if mode >= len(self.modes_) else f"mode {mode}"

    def _rules_of(self, mode: int, names: list[str]) -> list[str]:
        if self.classifier_ is None:
            return ["always" if len(self.modes_) == 1 else "no rules: nothing to choose from"]
        lines = []
        for rule in self.classifier_.pairs_:
            if mode not in (rule.positive, rule.negative):
                continue
            other = rule.negative if mode == rule.positive else rule.positive
            tests = [clause_body(c) + ("" if lda is None else f" and {lda_test(lda, names)}")
                     for c, lda in zip(rule.clauses, rule.ldas, strict=True)]
            if rule.fn_lda is not None:
                tests.append(f"(none of these) {lda_test(rule.fn_lda, names)}")
            text = " or ".join(tests) if tests else "never"
            if mode == rule.positive:
                lines.append(f"against {self._label(other)}: when {text}")
            else:
                lines.append(f"against {self._label(other)}: unless {text}")
        return lines

    def explain(self, data: object, *, facts: Sequence[object] | None = None,
                layout: object = None) -> str:
        """Which rule fired for one example: the vote of every pair and why."""
        X, modes, row_facts, details = self._decide(data, facts, layout)
        if X.shape[0] != 1:
            raise ModalError(f"explain takes one example, got {X.shape[0]} rows")
        mode = int(modes[0])
        value = float(self.predict(X, facts=row_facts)[0])
        if mode < 0:
            head = f"no mode applies: predicts no change, {format_number(value, 4)}"
        else:
            head = f"mode {mode}: {self.equation(mode)}, predicts {format_number(value, 4)}"
        lines = [head]
        if details is None:
            lines.append("  (the only mode: no classifier needed)" if self.modes_ else
                         "  (no modes learned yet)")
            return "\n".join(lines)
        names = self._lda_names()
        clf = self.classifier_
        votes = ", ".join(f"{self._label(int(c))}: {v}"
                          for c, v in zip(clf.classes_, details["votes"][0], strict=True))
        lines.append(f"  votes: {votes}")
        patterns = FactPatterns(row_facts)
        for p, rule in enumerate(clf.pairs_):
            winner = int(details["winners"][0, p])
            rung = int(details["rungs"][0, p])
            covered = clause_coverage(rule.clauses, patterns, clf.focus_)[0]
            pos, neg = self._label(rule.positive), self._label(rule.negative)
            if rung >= 0:
                why = f"clause {rung + 1} holds: {clause_body(rule.clauses[rung])}"
                if rule.ldas[rung] is not None:
                    why += f", and {lda_test(rule.ldas[rung], names)} says yes"
            elif rung == -1:
                why = f"no clause accepted; {lda_test(rule.fn_lda, names)} says {pos}"
            else:
                held = [k + 1 for k in np.flatnonzero(covered)]
                why = (f"clauses {held} hold but their LDAs say no" if held
                       else f"no clause of {pos} holds")
                if rule.fn_lda is not None:
                    why += f"; {lda_test(rule.fn_lda, names)} says no"
            lines.append(f"  {pos} vs {neg} -> {self._label(winner)}: {why}")
        return "\n".join(lines)
