"""The literals FOIL may add to a clause.

A candidate uses at least one variable already in the clause; the others
are new. Arguments respect the types of the clause's variables and the
in/out modes of the predicate (an `in` argument must be an existing
variable). Negations are tried too, their new variables anonymous
(`\\+ parent(A,_)`: A has no child); `X = Y` and
`X \\= Y` between variables of one type; `X = c` for the task's theory
constants; thresholds on continuous variables are scanned separately
(`threshold_vars`, scored all at once by `gain.threshold_gains`).
"""

from __future__ import annotations

import functools
import math
from collections.abc import Iterator, Sequence
from dataclasses import dataclass

import numpy as np

from ..facts.bindings import Lit
from .problem import EXAMPLE, Problem, Signature

_NEW = -1


def _argument_options(sig: Signature, var_types: Sequence[str], width: int) -> list[list[int]]:
    options = []
    for pos, tname in enumerate(sig.types):
        if sig.hidden and pos == 0:
            options.append([0])
            continue
        existing = [v for v in range(width) if var_types[v] == tname]
        options.append(existing + [_NEW])
    return options


@dataclass
class LiteralGroup:
    """Candidate literals of one predicate that take existing variables at the same
    argument positions (`bound`), so one probe of the relation scores them all.

    Row i of `args` gives the variables of one argument tuple (new ones numbered
    from the clause width up), `newest[i]` the highest existing variable it takes;
    `offset + positive[i]` and `offset + negated[i]` are the places of the literal
    and of its negation in the enumeration, -1 for one that is not a candidate.
    Literal objects are made only for the candidates that score (`scoring`).
    """

    sig: Signature
    bound: tuple[int, ...]
    args: np.ndarray
    positive: np.ndarray
    negated: np.ndarray
    newest: np.ndarray
    offset: int = 0


def relation_candidates(
    problem: Problem,
    var_types: Sequence[str],
    body: Sequence[Lit],
    *,
    max_vars: int,
    negation: bool | str = True,
    depths: Sequence[int] | None = None,
    max_depth: int | None = None,
) -> tuple[list[LiteralGroup], int]:
    """Every predicate literal that may extend a clause with these variable types,
    grouped by bound positions, and how many there are.

    The enumeration runs, per signature, through every mix of existing and new
    variables (existing ones in order, new last, the first argument slowest),
    each literal followed by its negation; that order is FOIL's last tie-break.
    A literal already implied by the body (`_matches_any`) is left out.
    `negation` True negates every literal, "bound" only those without new
    variables, False none. With
    `max_depth`, a literal may introduce variables only where those it takes
    have `depths` under it (FOIL 6's variable depth: the head's are 0, a new
    one is one deeper than the deepest it is introduced from).
    """
    width = len(var_types)
    start = 1 if problem.hidden else 0
    by_key: dict[tuple, list[tuple[int, ...]]] = {}
    for lit, args in zip(body, _private_args(body, len(problem.head_types)), strict=True):
        if not lit.is_comparison:
            by_key.setdefault((lit.key, lit.negated), []).append(args)
    groups: list[LiteralGroup] = []
    count = 0
    for sig in problem.signatures:
        recursive = sig.key == problem.target
        parts, n = _signature_candidates(
            sig,
            tuple(tuple(o) for o in _argument_options(sig, var_types, width)),
            width,
            max_vars,
            start,
            recursive,
            False if recursive else negation,
            tuple(by_key.get((sig.key, False), ())),
            tuple(by_key.get((sig.key, True), ())),
            None if max_depth is None or depths is None else tuple(depths),
            max_depth,
        )
        groups += [LiteralGroup(sig, *part, offset=count) for part in parts]
        count += n
    return groups, count


# An entry holds arrays only (ncm's 3-ary predicates over 13 variables: about 110 KB).
@functools.lru_cache(maxsize=128)
def _signature_candidates(
    sig: Signature,
    options: tuple[tuple[int, ...], ...],
    width: int,
    max_vars: int,
    start: int,
    recursive: bool,
    negation: bool | str,
    present: tuple[tuple[int, ...], ...],
    negated_present: tuple[tuple[int, ...], ...],
    depths: tuple[int, ...] | None = None,
    max_depth: int | None = None,
):
    """`relation_candidates` of one signature, as the fields of its `LiteralGroup`s
    (but the signature and offset), and their count. The same few come back for
    every clause, so they are kept (arrays read-only); `present` and
    `negated_present` are the argument tuples of the body's literals of this
    predicate."""
    combos = _allowed_combos(sig, options, width, max_vars, start, recursive)
    if combos is None:
        return (), 0
    is_new = combos == _NEW
    new = is_new[:, start:].sum(axis=1)
    args = np.where(is_new, width + np.cumsum(is_new, axis=1) - 1, combos)
    if depths is not None and max_depth is not None and width:
        depth = np.array(depths, dtype=np.int64)[np.where(is_new, 0, combos)]
        deepest = np.where(is_new, 0, depth).max(axis=1, initial=0)
        shallow = (new == 0) | (deepest < max_depth)
        combos, is_new, new, args = combos[shallow], is_new[shallow], new[shallow], args[shallow]
    positive = ~_matches_any(args, present, width)
    if negation:
        anonymous = negation is True
        negated = (anonymous | (new == 0)) & ~_matches_any(args, negated_present, width)
    else:
        negated = np.zeros(len(args), dtype=bool)
    flags = np.stack([positive, negated], axis=1)
    places = (np.cumsum(flags.ravel()) - 1).reshape(-1, 2)
    keep = positive | negated
    codes = np.where(keep, is_new @ (1 << np.arange(sig.arity, dtype=np.int64)), -1)
    parts = []
    for code in dict.fromkeys(codes[keep].tolist()):
        rows = np.flatnonzero(codes == code)
        bound = tuple(int(j) for j in np.flatnonzero(~is_new[rows[0]]))
        arrays = (
            args[rows],
            np.where(positive[rows], places[rows, 0], -1),
            np.where(negated[rows], places[rows, 1], -1),
            args[rows][:, list(bound)].max(axis=1, initial=0),
        )
        for a in arrays:
            a.flags.writeable = False
        parts.append((bound, *arrays))
    return tuple(parts), int(flags.sum())


#: FOIL 6 skips a relation when the product of its arguments' choices exceeds this
#: ("too many possibilities", literal.c); the product is never built as one array.
MAX_ARGUMENT_PRODUCT = 10**7
#: A relation with more allowed argument tuples than this is skipped too: each costs
#: a literal object and a scoring column (about 0.5 KB), so this bounds it at ~130 MB.
MAX_LITERALS = 1 << 18
_CHUNK = 1 << 16


def _allowed_combos(
    sig: Signature,
    options: tuple[tuple[int, ...], ...],
    width: int,
    max_vars: int,
    start: int,
    recursive: bool,
) -> np.ndarray | None:
    """The argument choices (existing variable or `_NEW`) that make a candidate, in
    enumeration order; None when there are too many (`MAX_ARGUMENT_PRODUCT`,
    `MAX_LITERALS`). The product of the options is walked in chunks, so memory
    follows the allowed ones only."""
    if not options:
        return np.zeros((1, 0), dtype=np.int64)
    shape = tuple(len(o) for o in options)
    total = math.prod(shape)
    if total > MAX_ARGUMENT_PRODUCT:
        return None
    columns = [np.array(o, dtype=np.int64) for o in options]
    identity = np.arange(sig.arity)
    kept, n_kept = [], 0
    for lo in range(0, total, _CHUNK):
        digits = np.unravel_index(np.arange(lo, min(lo + _CHUNK, total)), shape)
        combos = np.stack([c[d] for c, d in zip(columns, digits, strict=True)], axis=1)
        is_new = combos == _NEW
        new = is_new[:, start:].sum(axis=1)
        ok = (width + new <= max_vars) & _modes_ok(sig, is_new)
        if sig.arity > start:
            ok &= new < sig.arity - start
        if recursive:
            args = np.where(is_new, width + np.cumsum(is_new, axis=1) - 1, combos)
            ok &= ~np.all(args == identity, axis=1)
        kept.append(combos[ok])
        n_kept += len(kept[-1])
        if n_kept > MAX_LITERALS:
            return None
    return np.concatenate(kept)


def _modes_ok(sig: Signature, is_new: np.ndarray) -> np.ndarray:
    """Per combination: does some mode pattern put no new variable at an `in` position?"""
    ok = np.zeros(len(is_new), dtype=bool)
    for pattern in sig.modes:
        ins = [j for j, m in enumerate(pattern[: is_new.shape[1]]) if m == "in"]
        ok |= ~is_new[:, ins].any(axis=1)
    return ok


def _private_args(body: Sequence[Lit], width: int) -> list[tuple[int, ...]]:
    """Each literal's arguments with PRIVATE where it has a variable that no other
    literal uses: one it introduces and nothing after it reads, or, in a negated
    literal, any new one (those stand for "some value")."""
    widths, used = [], set()
    for lit in body:
        widths.append(width)
        used.update(a for a in lit.args if a < width)
        if not lit.negated:
            width += lit.new_vars(width)
    return [
        tuple(
            PRIVATE if a >= w and (lit.negated or a not in used) and lit.args.count(a) == 1
            else a
            for a in lit.args
        )
        for lit, w in zip(body, widths, strict=True)
    ]


PRIVATE = -2


def _matches_any(args: np.ndarray, existing: Sequence[tuple[int, ...]], width: int) -> np.ndarray:
    """Per row: is some body literal of the same predicate and sign a repeat of it, equal
    but for private variables?

    That is implication: where the other literal has a variable that
    nothing else uses (PRIVATE), a new variable of the candidate can stand for
    it, and the candidate would exclude nothing. Where that variable is used
    further on, a second literal with a fresh variable says something else
    (a train with a long car and a train with another car that has three
    wheels), as FOIL 6's `Repetitious` allows.
    """
    out = np.zeros(len(args), dtype=bool)
    free = args >= width
    for other in existing:
        other = np.array(other, dtype=np.int64)
        out |= np.all(np.where(other == PRIVATE, free, args == other), axis=1)
    return out


def comparison_literals(
    problem: Problem, var_types: Sequence[str], body: Sequence[Lit], *, equality: bool = True,
    order: bool = False,
) -> Iterator[Lit]:
    """`X = Y`, `X \\= Y` within a type, and `X = c`, `X \\= c` for theory constants;
    with `order`, `X > Y` and `X =< Y` between two variables of one continuous type
    (FOIL 6's `GTVAR`)."""
    present = set(body)
    values = problem.store.symbols.value
    for x, tx in enumerate(var_types):
        if tx == EXAMPLE:
            continue
        if tx in problem.continuous:
            ops = (">", "=<") if order else ()
        else:
            ops = ("=", "\\=") if equality else ()
        for y in range(x + 1, len(var_types)):
            if ops and var_types[y] == tx:
                for op in ops:
                    lit = Lit(op, (x, y))
                    if lit not in present:
                        yield lit
        for ident in problem.constants.get(tx, ()):
            for op in ("=", "\\="):
                lit = Lit(op, (x,), const=values(int(ident)))
                if lit not in present:
                    yield lit


def threshold_vars(problem: Problem, var_types: Sequence[str]) -> list[int]:
    """Variables of a continuous type, on which `X =< c` / `X > c` are tried."""
    return [v for v, t in enumerate(var_types) if t in problem.continuous]


def literal_shape(lit: Lit, width: int) -> tuple:
    """A literal up to the names of its new variables."""
    return (lit.pred, lit.negated, lit.const, tuple(a if a < width else -1 for a in lit.args))


def without_literal(body: list[Lit], i: int, head_width: int) -> list[Lit] | None:
    """`body` without literal i, renumbering later variables; None if they need its variables."""
    width = head_width
    for lit in body[:i]:
        width += lit.new_vars(width)
    dropped = body[i].new_vars(width)
    if not dropped:
        return body[:i] + body[i + 1 :]
    introduced = range(width, width + dropped)
    rest = body[i + 1 :]
    if any(a in introduced for lit in rest for a in lit.args):
        return None
    shifted = [
        Lit(lit.pred, tuple(a - dropped if a >= width else a for a in lit.args), lit.negated,
            lit.const)
        for lit in rest
    ]
    return body[:i] + shifted
