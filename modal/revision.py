"""Revising a mode classifier's pair rules on more examples instead of learning them afresh.

`ModeClassifier.revise` keeps each pair's clauses and checks them on every
row: a clause that now lets through negatives is specialised (FOIL on the
rows it covers, its body kept in front, `conjoin`), one that covers no
positive any more (the segmenter relabelled them) or that FOIL would no
longer accept (`acceptable`) is dropped, positives no clause covers get
clauses of their own, and the rule is judged by its two-part encoding length
(`rule_bits`) against the pair's last fresh theory. Each time the pair's rows
have doubled since that theory a fresh one is learned and kept when it is no
longer: a consistent rule's bits per example only fall as examples come, so
against the stale figure alone a clause learned on the first few examples,
never contradicted since but broader than what all of them support, would
stay for good (development seeds 101-103, order 1: 45 test steps apart from
the batch fit, 4 with the check). The fresh fits cost at most about twice
one fit of the pair on all its rows.
"""

from __future__ import annotations

import itertools
import string
from typing import TYPE_CHECKING

import numpy as np

from foilkit import Atom, Clause, Literal, Var
from modal.fact_patterns import FactPatterns, clause_coverage

if TYPE_CHECKING:
    from modal.classifier import ModeClassifier
    from modal.pair_rule import PairRule

REVISE_SLACK = 0.25
"""`revise` relearns a pair when the revision's bits per example exceed the last fresh
theory's by this share."""

_LITERAL_BITS = 8.0
"""Bits charged per body literal in `rule_bits`: about log2 of the candidate literals of
the spatial vocabulary (a dozen predicates over a few variables)."""


def revise_pair(clf: ModeClassifier, X: np.ndarray, patterns: FactPatterns, modes: np.ndarray,
                old: PairRule) -> tuple[PairRule, str]:
    """The pair rule `old` revised on all rows of its two modes, and what was done."""
    positive, negative = old.positive, old.negative
    rows = np.flatnonzero((modes == positive) | (modes == negative))
    is_pos = modes[rows] == positive
    covered = clause_coverage(old.clauses, patterns, clf.focus_)[patterns.row[rows]]
    clauses: list[Clause] = []
    how = []
    learned = old.stats.get("clauses", ())
    for k, clause in enumerate(old.clauses):
        hit = covered[:, k]
        if not (hit & is_pos).any():
            # The segmenter moved every positive the clause covered to another mode: it
            # describes none of the pair's examples now, and FOIL keeps no such clause
            # (nor can it grow one on rows without a positive).
            how.append("dropped")
            continue
        before = learned[k] if k < len(learned) else {"tp": 1, "fp": 0}
        rate = before["fp"] / max(before["tp"] + before["fp"], 1)
        fp = int((hit & ~is_pos).sum())
        # FOIL grows a clause until it covers no negative: one that covered none and
        # now does, or whose share of negatives grew past the LDAs' tolerance, grows on.
        grown = fp > 0 and (before["fp"] == 0 or fp / max(int(hit.sum()), 1) > (
            rate + clf.lda_fp_rate))
        if grown and len(clause.body) < clf.max_body:
            body = clf.learn_clauses(patterns, rows[hit], is_pos[hit], positive, negative,
                             clf.max_body - len(clause.body))
            if body:
                clauses.extend(specialise(clause, extra, patterns, clf.focus_) for extra in body)
                how.append("specialised")
                continue
        clauses.append(clause)
    if how:
        covered = clause_coverage(clauses, patterns, clf.focus_)[patterns.row[rows]]
    keep = acceptable(clf, covered, is_pos)
    if not keep.all():
        how += ["dropped"] * int((~keep).sum())
        clauses = [c for c, k in zip(clauses, keep, strict=True) if k]
        covered = covered[:, keep]
    missed = is_pos & ~covered.any(axis=1)
    # New positives that no clause covers: FOIL's covering loop would go on for them.
    if missed.sum() > old.stats.get("uncovered", 0):
        part = missed | ~is_pos
        extra = clf.learn_clauses(patterns, rows[part], is_pos[part], positive, negative)
        if extra:
            clauses.extend(extra)
            how.append("extended")
    rule = clf.complete_rule(positive, negative, clauses, X, patterns, rows, is_pos)
    fresh = old.stats.get("fresh_bits")
    if fresh is None or rule.stats["bits"] / max(len(rows), 1) > fresh * (1 + REVISE_SLACK):
        a, b = sorted((positive, negative))
        return clf.fit_pair(X, patterns, modes, a, b), "relearned"
    rule.stats["fresh_bits"] = fresh
    # A rule saved before "fresh_rows" was kept starts counting now.
    seen = old.stats.get("fresh_rows", len(rows))
    rule.stats["fresh_rows"] = seen
    if len(rows) >= 2 * seen:
        a, b = sorted((positive, negative))
        again = clf.fit_pair(X, patterns, modes, a, b)
        again.stats["fresh_rows"] = len(rows)
        if again.stats["bits"] <= rule.stats["bits"]:
            return again, "relearned"
        rule.stats["fresh_bits"] = again.stats["fresh_bits"]
        rule.stats["fresh_rows"] = len(rows)
    return rule, "+".join(how) or "kept"


def acceptable(clf: ModeClassifier, covered: np.ndarray, is_pos: np.ndarray) -> np.ndarray:
    """Which clauses (columns of `covered`, the pair's rows) FOIL's covering loop would
    accept in this order.

    FOIL takes a clause only when the positives it adds to those of the
    clauses before it are at least `min_accuracy` of what it covers besides
    them, and its false-positive rate is at most `max_fp_rate` (`foilkit.FOIL`:
    on the grow and the held-out split, here on all rows). A kept clause falls
    below that as negatives come when FOIL finds nothing to specialise it with:
    the batch fit has no such clause and leaves its positives to the final LDA,
    while the revision kept it with an LDA fitted on its few positives and many
    negatives, which took steps of the other mode on unseen data (ball.vx,
    Dynamics defaults, development seeds 0-2 / 100-102, order 3: `east_of(B,A),
    box(B)` at 157 positives to 421 negatives, 288 test steps apart from the
    batch fit; 4 with this check, the revised model the more accurate). A
    repeated clause, or one covering only positives that earlier ones cover,
    adds none and goes too.
    """
    keep = np.zeros(covered.shape[1], dtype=bool)
    earlier = np.zeros(covered.shape[0], dtype=bool)
    for k in range(covered.shape[1]):
        hit = covered[:, k]
        new = int((hit & is_pos & ~earlier).sum())
        fp = int((hit & ~is_pos).sum())
        rate_ok = clf.max_fp_rate is None or fp <= clf.max_fp_rate * int(hit.sum())
        if new and new >= clf.min_accuracy * (new + fp) and rate_ok:
            keep[k] = True
            earlier |= hit
    return keep


def rule_bits(rule: PairRule, accepted: np.ndarray, is_pos: np.ndarray) -> float:
    """The rule's two-part encoding length: its literals (and one rung per LDA), then
    its errors on the pair's rows (`foilkit.learning.mdl.exception_bits`). A rule of
    nearest-point LDAs is charged the errors of its twin with threshold LDAs
    (`ModeClassifier.complete_rule`): the nearest point recalls every training row."""
    from foilkit.learning import mdl

    size = sum(len(c.body) for c in rule.clauses) + sum(lda is not None for lda in rule.ldas)
    size += rule.fn_lda is not None
    fp = int((accepted & ~is_pos).sum())
    fn = int((~accepted & is_pos).sum())
    return size * _LITERAL_BITS + mdl.exception_bits(int(accepted.sum()), fp,
                                                     int((~accepted).sum()), fn)


def conjoin(clause: Clause, extra: Clause) -> Clause:
    """`clause` with the body of `extra` added, its variables other than the head's
    renamed apart from those of `clause`."""
    used = {v.name for lit in clause.body for v in _variables(lit.atom)}
    used |= {v.name for v in _variables(clause.head)}
    head_vars = {v.name for v in _variables(extra.head)}
    fresh = (name for name in _var_names() if name not in used)
    renamed = {}
    for lit in extra.body:
        for v in _variables(lit.atom):
            # Anonymous variables stay anonymous: each `_` is a variable of its own.
            if v.name not in head_vars and v.name not in renamed and v.name != "_":
                renamed[v.name] = next(fresh)

    def rename(term):
        return Var(renamed[term.name]) if isinstance(term, Var) and term.name in renamed else term

    body = tuple(Literal(Atom(lit.atom.pred, tuple(rename(a) for a in lit.atom.args)),
                         lit.negated) for lit in extra.body)
    return Clause(clause.head, clause.body + body)


def specialise(clause: Clause, extra: Clause, patterns: FactPatterns, focus: str) -> Clause:
    """`conjoin(clause, extra)`, without `extra`'s binding literal where it is redundant.

    FOIL puts a literal first to bind a head variable that only negated
    literals name (`foilkit.learning.safe_clauses`); after `clause`'s body, which binds
    that variable already, it is left out when the clause without it holds
    on exactly the same fact sets (a literal FOIL chose for its gain differs
    somewhere, and stays).
    """
    joined = conjoin(clause, extra)
    if not _binder_shaped(clause, extra):
        return joined
    shorter = conjoin(clause, Clause(extra.head, extra.body[1:]))
    same = clause_coverage([joined, shorter], patterns, focus)
    return shorter if np.array_equal(same[:, 0], same[:, 1]) else joined


def _binder_shaped(clause: Clause, extra: Clause) -> bool:
    """Is `extra`'s first literal positive, on head variables that `clause` binds and the
    rest of `extra` does not, its other variables named nowhere else in `extra`?"""
    if not extra.body:
        return False
    first, rest = extra.body[0], extra.body[1:]
    if first.negated or _is_comparison(first):
        return False
    head_vars = {v.name for v in _variables(extra.head)}
    names = {v.name for v in _variables(first.atom)}
    binds = names & head_vars
    bound = {v.name for lit in clause.body if not lit.negated and not _is_comparison(lit)
             for v in _variables(lit.atom)}
    rest_positive = {v.name for lit in rest if not lit.negated and not _is_comparison(lit)
                     for v in _variables(lit.atom)}
    rest_any = {v.name for lit in rest for v in _variables(lit.atom)}
    return bool(binds) and binds <= bound and not binds & rest_positive and not (
        (names - head_vars) & rest_any)


def _is_comparison(lit: Literal) -> bool:
    from foilkit.language.terms import COMPARISONS

    return lit.atom.pred in COMPARISONS


def _variables(atom: Atom) -> list[Var]:
    return [a for a in atom.args if isinstance(a, Var)]


def _var_names():
    """A, B, ..., Z, A1, B1, ...: FOIL's variable names, in order."""
    for n in itertools.count():
        for letter in string.ascii_uppercase:
            yield letter if n == 0 else f"{letter}{n}"
