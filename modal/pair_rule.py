"""The pairs of a mode classifier (`modal.classifier`): one `PairRule` per pair of
modes, its readable form, and Figure 4's waterfall that decides a pair."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from foilkit import Clause
from modal.equations import format_number
from modal.lda import FisherLDA


@dataclass
class PairRule:
    """The binary classifier of one pair: `positive` mode when the waterfall says so.

    `clauses[k]` holds with `ldas[k]` (None: always yes) as one rung of the
    waterfall; `fn_lda` (None: no) decides where no rung accepted. `stats` are
    the training counts behind the thresholds.
    """

    positive: int
    negative: int
    clauses: tuple[Clause, ...]
    ldas: tuple[FisherLDA | None, ...]
    fn_lda: FisherLDA | None
    stats: dict = field(default_factory=dict)

    def describe(self, names: Sequence[str] | None = None) -> str:
        """One line: `mode i vs mode j: mode i when C1 [and lda] or C2 ...`."""
        head = f"mode {self.positive} vs mode {self.negative}: mode {self.positive}"
        parts = []
        for clause, lda in zip(self.clauses, self.ldas, strict=True):
            text = clause_body(clause)
            if lda is not None:
                text += f" and {lda_test(lda, names)}"
            parts.append(text)
        if self.fn_lda is not None:
            parts.append(f"(otherwise) {lda_test(self.fn_lda, names)}")
        if not parts:
            return f"{head} never (always mode {self.negative})"
        return f"{head} when " + " or ".join(parts)


def clause_body(clause: Clause) -> str:
    """A clause's body as text (`true` when empty)."""
    return ", ".join(map(str, clause.body)) if clause.body else "true"


def lda_test(lda: FisherLDA, names: Sequence[str] | None = None, terms: int = 3) -> str:
    """The LDA as a readable test: its largest terms and its decision rule."""
    coef = lda.coef_
    if names is None:
        names = [f"x{j}" for j in range(coef.size)]
    scale = float(np.abs(coef).max()) if coef.size else 0.0
    if scale == 0:
        return "lda(constant state: no)"
    order = np.argsort(-np.abs(coef), kind="stable")[:terms]
    text = ""
    for j in order:
        value = coef[j] / scale
        if abs(value) < 1e-3:
            continue
        mag = format_number(abs(value), 2)
        term = names[j] if mag == "1" else f"{mag}*{names[j]}"
        text += ("-" if value < 0 else "") + term if not text else (
            (" - " if value < 0 else " + ") + term
        )
    if np.count_nonzero(np.abs(coef) > 1e-3 * scale) > len(order):
        text += " + ..."
    if lda.decision == "nearest":
        return f"lda[{text}: nearest training point]"
    return f"lda[{text} > {format_number(lda.threshold_ / scale, 3)}]"


def waterfall(rule: PairRule, covered: np.ndarray, X: np.ndarray, cascade: str,
               with_fn: bool = True) -> tuple[np.ndarray, np.ndarray]:
    """Figure 4 on every row: (accepted as the positive mode, the rung that decided)."""
    n = X.shape[0]
    accepted = np.zeros(n, dtype=bool)
    decided = np.zeros(n, dtype=bool)
    rung = np.full(n, -2, dtype=np.int64)
    for k, lda in enumerate(rule.ldas):
        hit = covered[:, k] & ~decided
        if not hit.any():
            continue
        yes = hit.copy()
        if lda is not None:
            yes[hit] = lda.predict(X[hit])
        accepted |= yes
        rung[yes] = k
        decided |= hit if cascade == "first" else yes
    if with_fn and rule.fn_lda is not None:
        rest = ~decided
        if rest.any():
            yes = np.zeros(n, dtype=bool)
            yes[rest] = rule.fn_lda.predict(X[rest])
            accepted |= yes
            rung[yes] = -1
    return accepted, rung


def rung_errors(rule: PairRule, covered: np.ndarray, X: np.ndarray, is_pos: np.ndarray) -> int:
    """Errors of each rung on every row its clause covers, as if it alone decided them.

    The waterfall hides a rung's errors on rows an earlier rung accepted; a new
    row that only the later clause covers then meets them.
    """
    total = 0
    for k, lda in enumerate(rule.ldas):
        hit = covered[:, k]
        yes = lda.predict(X[hit]) if lda is not None else np.ones(int(hit.sum()), dtype=bool)
        total += int((yes != is_pos[hit]).sum())
    return total
