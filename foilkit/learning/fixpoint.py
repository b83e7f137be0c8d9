"""A clause set's least model, by one evaluator: bottom-up by the Datalog engine where
it accepts the clauses, else top-down from the queries over binding tables (a
magic-set style evaluation: only the target tuples the queries need are ever
derived).

`least_model` gives the model's rows, or in its goal-directed mode (`goal=True`)
which query rows are in it; either leaves the store's target relation set to the model.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from ..errors import FoilkitError
from ..facts.bindings import Lit, Store, existence_only, extend
from ..facts.codec import RowCodec, rows_in, sorted_member
from ..facts.joins import Table
from ..facts.rows import unique_rows, unique_values
from ..language.terms import Clause, Program
from .clauses import clause_from_lits

# Rows a recursive call may expand to when some of its arguments are unbound, and rows a
# join may make while the fixpoint is evaluated top-down (past it, the theory is too costly).
CALL_LIMIT = 5_000_000

# Rows a derived relation may reach bottom-up. The whole model of a learned clause can be
# far larger than what its queries need (`q(A,B,C,D) :- e(A,B), e(C,D)` over 4,000 edges
# is 16 million rows: once 6 GB and a MemoryError); past this, top-down from the queries.
MODEL_LIMIT = 2_000_000


def least_model(
    plans: Sequence[Sequence[Lit]],
    key: tuple[str, int],
    store: Store,
    queries: np.ndarray,
    base: np.ndarray | None = None,
    goal: bool = False,
) -> np.ndarray:
    """The least model of the clause bodies `plans` for the target `key`, with the
    `base` tuples true from the start: computed bottom-up by the Datalog engine when
    it accepts the clauses (semi-naive: each round joins only what the last one
    derived), else top-down from `queries` (`top_down`). Returns the model's rows.

    With `goal`, only which `queries` rows are in the model matters (a boolean per
    query): then the recursive literals' unshared variables are projected away first
    (`_project_existentials`): the same model, often far fewer joins bottom-up.

    Raises FoilkitError when the engine refuses the clauses and they are too costly
    top-down. Leaves `store`'s target relation set to the model.
    """
    if goal:
        taken = {name for name, _ in store.facts.predicates()} | {key[0]}
        clauses = _project_existentials(plans, key, taken)
    else:
        clauses = tuple(clause_from_lits(key[0], key[1], False, plan) for plan in plans)
    rows = _bottom_up(clauses, key, store, base)
    if rows is None:
        rows = top_down(plans, key, store, queries, base)
    else:
        store.set_rows(key, rows)
    return rows_in(queries, rows) if goal else rows


def _fresh_name(stem: str, taken: set[str]) -> str:
    n = 1
    while f"{stem}_{n}" in taken:
        n += 1
    taken.add(f"{stem}_{n}")
    return f"{stem}_{n}"


def _bottom_up(clauses, key, store: Store, base: np.ndarray | None) -> np.ndarray | None:
    """The target's rows in the Datalog engine's model, None when it refuses the clauses
    or a relation grows past MODEL_LIMIT rows."""
    from ..datalog.engine import evaluate

    external = store.facts.externals
    if any(lit.atom.key in external for clause in clauses for lit in clause.body):
        return None  # the Datalog engine cannot call Prolog: top-down joins can
    facts = store.facts.copy()
    if base is not None and len(base):
        facts.add_rows(key, base)
    facts.declare(*key)
    try:
        rows = evaluate(Program(clauses), facts, max_rows=MODEL_LIMIT).relation(*key)
    except FoilkitError:
        return None
    return np.asarray(rows, dtype=np.int64)


def _project_existentials(
    plans: Sequence[Sequence[Lit]], key: tuple[str, int], taken: set[str]
) -> tuple[Clause, ...]:
    """The clauses of `plans` for `key`, each recursive literal with variables that
    occur nowhere else in its clause read through a projection of the target.

    `t(A,B) :- e(A,C), t(C,B), t(D,A).` becomes `t(A,B) :- e(A,C), t(C,B),
    t_exists_1(A).` with `t_exists_1(A) :- t(B,A).` (new predicate names avoid
    `taken`). The target's least model is the same; a semi-naive round then
    joins each new value of A once, not once per new `t(D,A)` (with D ranging
    over everything, that multiplies a round's joins by the size of the domain).
    """
    arity = key[1]
    names: dict[tuple[int, ...], str] = {}
    clauses = []
    for plan in plans:
        body = []
        for i, lit in enumerate(plan):
            if lit.key != key or lit.is_comparison:
                body.append(lit)
                continue
            elsewhere = {a for j, other in enumerate(plan) if j != i for a in other.args}
            hidden = {a for a in lit.args if a >= arity and a not in elsewhere}
            kept = list(dict.fromkeys(a for a in lit.args if a not in hidden))
            if not hidden or not kept:
                body.append(lit)
                continue
            order = kept + list(dict.fromkeys(a for a in lit.args if a in hidden))
            pattern = tuple(order.index(a) for a in lit.args)
            if pattern not in names:
                names[pattern] = name = _fresh_name(f"{key[0]}_exists", taken)
                clauses.append(
                    clause_from_lits(name, len(kept), False, [Lit(key[0], pattern)])
                )
            body.append(Lit(names[pattern], tuple(kept)))
        clauses.append(clause_from_lits(key[0], arity, False, body))
    return tuple(clauses)


def top_down(
    plans: Sequence[Sequence[Lit]],
    key: tuple[str, int],
    store: Store,
    queries: np.ndarray,
    base: np.ndarray | None = None,
) -> np.ndarray:
    """`least_model` top-down: the target tuples provable from `queries` and the
    recursive calls they make.

    `plans` are clause bodies over the stored head columns; `base` tuples are
    true from the start (the learner's known positives). Every round runs the
    clauses on all open queries with the target relation set to what is proved
    so far, and adds the calls of recursive literals as new queries (unbound
    call arguments range over the active domain); it stops when neither grows.
    Leaves `store`'s target relation set to the result.
    """
    domain = _active_domain(store, queries)
    # One codec for the whole evaluation: wide rows' keys are interned, and a key must
    # mean the same row in every round.
    codec = RowCodec(key[1], len(store.symbols) + 1)
    base = np.empty((0, key[1]), dtype=np.int64) if base is None else _unique_rows(base)
    # Queries stay in order of arrival (a query's index is its id, so the prefixes
    # below, which never change, are kept across rounds); `seen` holds their keys
    # sorted, for membership.
    queries = _unique_rows(np.concatenate([queries, base]))
    seen = np.sort(codec.encode_rows(queries))
    proved = rows_in(queries, base)
    prefixes = [_Prefix(plan, key) for plan in plans]
    for prefix in prefixes:
        prefix.add(store, queries[~proved], np.flatnonzero(~proved))
    expanded: dict[tuple[int, int], np.ndarray] = {}
    loaded = None
    while True:
        grew = False
        calls = []
        # Proved queries stay proved (no negated recursion), so only open ones are run.
        is_open = ~proved
        open_idx = np.flatnonzero(is_open)
        for p, prefix in enumerate(prefixes):
            if prefix.rest is None:
                hit = open_idx[prefix.holds[open_idx]]
            else:
                if loaded is None or loaded != int(proved.sum()):
                    # Proved only grows, so an equal count is an equal relation.
                    store.set_rows(key, queries[proved])
                    loaded = int(proved.sum())
                table = prefix.table.select_origins(is_open)
                for j, (lit, exists) in enumerate(prefix.rest):
                    if lit.key == key and not lit.is_comparison:
                        calls.append(_call_tuples(table, lit, domain, expanded, (p, j), codec))
                    if not len(table):
                        break
                    table = extend(store, table, lit, exists, CALL_LIMIT)
                reached = np.zeros(len(queries), dtype=bool)
                reached[table.origin] = True
                hit = np.flatnonzero(reached)
            if len(hit) and not proved[hit].all():
                proved[hit] = True
                grew = True
        new = _unique_rows(np.concatenate(calls)) if calls else queries[:0]
        if len(new):
            new_keys = codec.encode_rows(new)
            fresh = ~sorted_member(new_keys, seen)
            if fresh.any():
                grew = True
                added = new[fresh]
                added_ids = np.arange(len(queries), len(queries) + len(added))
                for prefix in prefixes:
                    prefix.add(store, added, added_ids)
                seen = np.sort(np.concatenate([seen, new_keys[fresh]]))
                queries = np.concatenate([queries, added])
                proved = np.concatenate([proved, np.zeros(len(added), dtype=bool)])
        if not grew:
            # Sorted, whatever order the queries arrived in.
            true = unique_rows(queries[proved])
            store.set_rows(key, true)
            return true


class _Prefix:
    """A clause body's literals before its first recursive one, joined once per query.

    They do not read the target relation, so their bindings for a query are the
    same in every round of `top_down`. A clause without recursion is only
    a prefix: it holds for a query or not (`holds`, by query id); otherwise
    `table` keeps the bindings (origin = query id) and `rest` the literals left.
    """

    def __init__(self, plan: Sequence[Lit], key: tuple[str, int]) -> None:
        steps = list(zip(plan, existence_only(plan, key[1]), strict=True))
        split = next(
            (i for i, (lit, _) in enumerate(steps) if lit.key == key and not lit.is_comparison),
            None,
        )
        self.head = steps if split is None else steps[:split]
        self.rest = None if split is None else steps[split:]
        self.holds = np.zeros(0, dtype=bool)
        self.table: Table | None = None

    def add(self, store: Store, queries: np.ndarray, ids: np.ndarray) -> None:
        """Join the prefix for more queries, whose ids are `ids`."""
        table = Table(Table.start(queries).cols, len(ids), ids)
        for lit, exists in self.head:
            if not len(table):
                # Nothing to join, but later batches need the columns to line up.
                table.cols += [table.origin[:0]] * lit.new_vars(table.width)
                continue
            table = extend(store, table, lit, exists, CALL_LIMIT)
        if self.rest is None:
            size = max(len(self.holds), int(ids.max(initial=-1)) + 1)
            holds = np.zeros(size, dtype=bool)
            holds[: len(self.holds)] = self.holds
            holds[table.origin] = True
            self.holds = holds
        elif self.table is None:
            self.table = table
        else:
            origin = np.concatenate([self.table.origin, table.origin])
            self.table = Table(
                [np.concatenate([a, b]) for a, b in zip(self.table.cols, table.cols, strict=True)],
                len(origin),
                origin,
            )


# Key spaces small enough to deduplicate rows through a flag per key.
_FLAGS_LIMIT = 1 << 22


def _unique_rows(rows: np.ndarray) -> np.ndarray:
    """Sorted unique rows; through a flag per possible row where the ids span few keys
    (no sort: the calls `top_down` deduplicates each round are many, the keys few)."""
    rows = np.asarray(rows, dtype=np.int64)
    width = rows.shape[1]
    if not len(rows) or not width or int(rows.min()) < 0:
        return unique_rows(rows)
    codec = RowCodec.for_rows(rows, exact=True)
    space = codec.space
    if space is None or space > _FLAGS_LIMIT or len(rows) * 4 < space:
        return unique_rows(rows)
    flags = np.zeros(space, dtype=bool)
    flags[codec.encode_rows(rows)] = True
    return codec.decode(np.flatnonzero(flags), order="C")


def _active_domain(store: Store, tuples: np.ndarray) -> np.ndarray:
    parts = [tuples.ravel()]
    for key in store.facts.predicates():
        parts.append(store.facts.relation(*key).ravel())
    return unique_values(np.concatenate(parts))


def _call_tuples(
    table: Table,
    lit: Lit,
    domain: np.ndarray,
    expanded: dict[tuple[int, int], np.ndarray],
    where: tuple[int, int],
    codec: RowCodec,
) -> np.ndarray:
    """The recursive call's argument tuples; unbound arguments range over the domain.

    A call with unbound arguments is expanded once per distinct bound part:
    `expanded[where]` keeps (sorted keys of) the bound parts expanded already,
    whose calls are queries from then on.
    """
    width = table.width
    if not len(table):
        return np.empty((0, len(lit.args)), dtype=np.int64)
    free = sorted({a for a in lit.args if a >= width})
    zeros = np.zeros(len(table), dtype=np.int64)
    base = _unique_rows(np.stack([table.cols[a] if a < width else zeros for a in lit.args], axis=1))
    if not free:
        return base
    if len(base) * float(len(domain)) ** len(free) > CALL_LIMIT:
        raise FoilkitError(
            f"recursive literal {lit.pred}/{len(lit.args)} has {len(free)} unbound "
            f"argument(s) over {len(domain)} constants for {len(base)} calls: too many to "
            "evaluate; bind them by an earlier literal"
        )
    keys = codec.encode_rows(base)
    done = expanded.get(where)
    if done is not None:
        fresh = ~sorted_member(keys, done)
        base, keys = base[fresh], keys[fresh]
        keys = np.concatenate([done, keys])
    expanded[where] = np.sort(keys)
    for var in free:
        positions = [j for j, a in enumerate(lit.args) if a == var]
        grown = np.repeat(base, len(domain), axis=0)
        grown[:, positions] = np.tile(domain, len(base))[:, None]
        base = grown
    return base
