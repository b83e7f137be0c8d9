"""A learned theory: a disjunction of clauses for one target, as Prolog text.

Coverage runs each clause body as joins over binding tables, as the learner
does. A recursive theory is evaluated to its least fixpoint over the example
tuples and the calls they lead to (a magic-set style evaluation: only the
target tuples the examples need are ever derived).

    >>> from foilkit.facts.factbase import FactBase
    >>> bk = FactBase()
    >>> bk.add_tuples("edge", [("a", "b"), ("b", "c")])
    >>> theory = Theory.from_text(
    ...     "path(A,B) :- edge(A,B).\\npath(A,B) :- edge(A,C), path(C,B).")
    >>> theory.covers([("a", "c"), ("c", "a")], bk).tolist()
    [True, False]
"""

from __future__ import annotations

import os
import re
from collections.abc import Iterable, Sequence

import numpy as np

from ..errors import FoilkitError, TaskError
from ..facts.bindings import Lit, Store, Table, body_covers, existence_only, extend
from ..facts.factbase import FactBase, unique_rows, unique_values
from ..facts.keysets import radix_keys, row_keys
from ..fileio import atomic_write, read_text
from ..language.fastfacts import unquote
from ..language.terms import (
    COMPARISONS,
    Atom,
    Clause,
    Const,
    Literal,
    Program,
    Var,
    ground_value,
    quote_atom,
    value_term,
)

# Rows a recursive call may expand to when some of its arguments are unbound, and rows a
# join may make while the fixpoint is evaluated top-down (past it, the theory is too costly).
CALL_LIMIT = 5_000_000

_FLIP = {"<": ">", ">": "<", "=<": ">=", ">=": "=<", "=": "=", "\\=": "\\="}
_HEADER = re.compile(r"^%[ \t]*(target|interpretations):[ \t]*(\S.*?)[ \t]*$", re.M)


def var_name(i: int) -> str:
    """A, B, ..., Z, A1, B1, ...: FOIL 6's variable names."""
    letter = chr(ord("A") + i % 26)
    return letter if i < 26 else f"{letter}{i // 26}"


def clause_from_lits(target: str, arity: int, hidden: bool, body: Sequence[Lit]) -> Clause:
    """A learned clause over variable indices as a printable `Clause`.

    Variables are named A, B, C... in order of appearance; the hidden
    example argument (index 0 when `hidden`) is never shown.
    """
    names: dict[int, Var] = {}

    def term(i: int) -> Var:
        if i not in names:
            names[i] = Var(var_name(len(names)))
        return names[i]

    skip = 1 if hidden else 0
    head = Atom(target, tuple(term(i) for i in range(skip, skip + arity)))
    literals = []
    width = skip + arity
    for lit in body:
        if lit.is_comparison:
            right = value_term(lit.const) if lit.const is not None else term(lit.args[1])
            atom = Atom(lit.pred, (term(lit.args[0]), right))
        else:
            # A negated literal's new variables are anonymous: `\+ parent(A,_)`.
            atom = Atom(lit.pred, tuple(
                _ANONYMOUS if lit.negated and i >= width else term(i) for i in lit.args[skip:]
            ))
        literals.append(Literal(atom, lit.negated))
        width += lit.new_vars(width)
    return Clause(head, tuple(literals))


_ANONYMOUS = Var("_")


def _compile(clause: Clause, hidden: bool) -> list[Lit]:
    """The clause as a start width (the stored head) and a list of `Lit`s."""
    skip = 1 if hidden else 0
    index: dict[Var, int] = {}
    lits: list[Lit] = []
    for j, arg in enumerate(clause.head.args, start=skip):
        if isinstance(arg, Var) and arg.name != "_":
            if arg in index:
                lits.append(Lit("=", (index[arg], j)))
            else:
                index[arg] = j
        elif ground_value(arg) is not None:
            lits.append(Lit("=", (j,), const=ground_value(arg)))
        elif not isinstance(arg, Var):
            raise FoilkitError(f"clause {clause}: head argument {arg} is not a variable/constant")
    width = len(clause.head.args) + skip
    for literal in clause.body:
        atom = literal.atom
        if atom.pred in COMPARISONS:
            lit, width = _compile_comparison(clause, literal, index, width)
            if lit is not None:
                lits.append(lit)
            continue
        # A constant argument, `succ(0,D)`, is read as `V = 0, succ(V,D)` with V fresh.
        constants = {}
        for pos, arg in enumerate(atom.args):
            value = ground_value(arg)
            if value is not None:
                lits.append(Lit("=", (width,), const=value))
                constants[pos] = width
                width += 1
        local = dict(index)
        args, nxt = ([0] if hidden else []), width
        for pos, arg in enumerate(atom.args):
            if pos in constants:
                args.append(constants[pos])
                continue
            if not isinstance(arg, Var):
                raise FoilkitError(f"clause {clause}: {arg} in {atom} is not a variable")
            if arg.name == "_" or arg not in local:
                if arg.name != "_":
                    local[arg] = nxt
                args.append(nxt)
                nxt += 1
            else:
                args.append(local[arg])
        lits.append(Lit(atom.pred, tuple(args), literal.negated))
        if not literal.negated:
            index, width = local, nxt
    return lits


def _compile_comparison(clause, literal, index, width):
    left, right = literal.atom.args
    op = literal.atom.pred
    for side in (left, right):
        if not isinstance(side, Var) and ground_value(side) is None:
            raise FoilkitError(
                f"clause {clause}: {side} in {literal.atom} is not a variable or a constant; "
                "a theory's comparisons take no arithmetic (define it by a background rule)"
            )
    if isinstance(left, Const) and isinstance(right, Var):
        left, right, op = right, left, _FLIP[op]
    if isinstance(left, Const) and isinstance(right, Const):
        holds = _constant_comparison(op, left.value, right.value)
        if holds != literal.negated:
            return None, width
        return Lit("\\=", (0, 0)), width  # never holds
    if not isinstance(left, Var) or left.name == "_":
        raise FoilkitError(f"clause {clause}: cannot compare {literal.atom}")
    if left not in index:
        if op != "=" or literal.negated:
            raise FoilkitError(f"clause {clause}: {left} is unbound in {literal}")
        if ground_value(right) is not None:
            # `V = c` with V fresh binds V.
            index[left] = width
            return Lit("=", (width,), const=ground_value(right)), width + 1
        left, right = right, left
        if isinstance(left, Var) and left not in index:
            raise FoilkitError(f"clause {clause}: both sides of {literal.atom} are unbound")
    if ground_value(right) is not None:
        return Lit(op, (index[left],), literal.negated, const=ground_value(right)), width
    if right not in index:
        if op != "=" or literal.negated:
            raise FoilkitError(f"clause {clause}: {right} is unbound in {literal}")
        index[right] = width
        return Lit("=", (index[left], width)), width + 1
    return Lit(op, (index[left], index[right]), literal.negated), width


def _constant_comparison(op: str, a, b) -> bool:
    if op == "=":
        return a == b
    if op == "\\=":
        return a != b
    if isinstance(a, str) or isinstance(b, str):
        return False
    return {"<": a < b, "=<": a <= b, ">": a > b, ">=": a >= b}[op]


class Theory:
    """Clauses for `target/arity`, printable, testable and saved as Prolog text."""

    def __init__(
        self,
        clauses: Iterable[Clause],
        target: str,
        arity: int,
        interpretations: bool = False,
    ) -> None:
        from ..datalog.unfold import unfold

        clauses = tuple(clauses)
        self.clauses = tuple(c for c in clauses if c.head.key == (target, arity))
        #: Clauses of other predicates (invented ones), unfolded into the target's.
        self.helpers = tuple(c for c in clauses if c.head.key != (target, arity))
        self.target = target
        self.arity = arity
        self.interpretations = bool(interpretations)
        called = {x.atom.key for c in clauses for x in c.body}
        for clause in self.helpers:
            if clause.head.key not in called:
                raise FoilkitError(
                    f"clause {clause} is not a clause for {target}/{arity}, and no clause "
                    f"calls {clause.head.pred}/{clause.head.arity}"
                )
        flat = unfold(clauses, (target, arity)) if self.helpers else self.clauses
        self._plans = [_compile(c, self.interpretations) for c in flat]
        stored = (target, arity + (1 if self.interpretations else 0))
        self.recursive = any(
            lit.key == stored and not lit.is_comparison for plan in self._plans for lit in plan
        )
        if any(lit.key == stored and lit.negated for plan in self._plans for lit in plan):
            raise FoilkitError(f"theory of {target}/{arity} negates its own target")

    def __str__(self) -> str:
        return "\n".join(map(str, self.clauses + self.helpers))

    def __repr__(self) -> str:
        n = len(self.clauses)
        return f"<Theory {quote_atom(self.target)}/{self.arity}: {n} clause{'s' * (n != 1)}>"

    def __len__(self) -> int:
        return len(self.clauses)

    # -- coverage -------------------------------------------------------------

    def covers(self, examples, background: FactBase | None = None) -> np.ndarray:
        """Which examples the theory proves, as a boolean array.

        Tuples over `background`, or, for interpretations, `(facts, args)`
        pairs each with its own facts.
        """
        if isinstance(examples, str | bytes) or not isinstance(examples, Iterable):
            raise TypeError(
                f"Theory.covers: examples must be a list of tuples of values, not "
                f"{type(examples).__name__}"
            )
        examples = list(examples)
        if background is not None and not isinstance(background, FactBase):
            raise TypeError(
                f"Theory.covers: background must be a FactBase, not {type(background).__name__}"
            )
        if not self.interpretations:
            for example in examples:
                if isinstance(example, str | bytes) or not isinstance(example, Sequence):
                    raise TypeError(
                        f"Theory.covers: an example is a tuple of {self.arity} values, not "
                        f"{example!r}"
                    )
                if len(example) != self.arity:
                    raise TaskError(
                        f"Theory.covers: example {tuple(example)!r} has {len(example)} values; "
                        f"{self.target}/{self.arity} takes {self.arity}"
                    )
        if not examples:
            return np.zeros(0, dtype=bool)
        if self.interpretations:
            from .task import Task

            task = Task.from_interpretations(
                self.target, self.arity, [(facts, args, True) for facts, args in examples]
            )
            background, tuples = task.background, task.pos
        else:
            if background is None:
                raise FoilkitError("covers() needs the background facts the examples refer to")
            tuples = examples
        store = Store(background)
        return self.covers_ids(store, store.intern(tuples, self._stored_arity))

    @property
    def _stored_arity(self) -> int:
        return self.arity + (1 if self.interpretations else 0)

    def covers_ids(self, store: Store, tuples: np.ndarray) -> np.ndarray:
        """`covers` for example tuples already interned in `store`'s symbols (rows of
        ids, the hidden example id first for interpretations)."""
        if not self.recursive:
            out = np.zeros(len(tuples), dtype=bool)
            for plan in self._plans:
                out |= body_covers(store, tuples, plan)
            return out
        external = store.facts.externals
        uses = any(lit.key in external for plan in self._plans for lit in plan)
        if uses and not self.interpretations and getattr(store.facts, "prolog_recursion", True):
            # Recursion through Prolog predicates binds outputs no table holds: Prolog runs it.
            from ..datalog.external import covers_in_prolog

            return covers_in_prolog(
                self.clauses + self.helpers, (self.target, self.arity), store, tuples
            )
        return proves(self._plans, (self.target, self._stored_arity), store, tuples)

    def predict(self, frame, background: FactBase):
        """Which rows of a table of example tuples (pandas, polars, Arrow; one column
        per argument) the theory proves over `background`: a boolean column of the
        frame's kind (a pandas Series on the frame's index, a polars Series, an Arrow
        array)."""
        from ..facts.frames import intern_frame, like

        if self.interpretations:
            raise FoilkitError("predict() takes tuples over one background, not interpretations")
        ids = intern_frame(background.symbols, frame, self.arity, f"examples of {self.target}")
        store = Store(background)
        return like(frame, self.covers_ids(store, ids), self.target)

    def to_sql(
        self,
        dialect: str = "duckdb",
        background: FactBase | None = None,
        rules=None,
        view: str | None = None,
    ) -> str:
        """The theory as one SQL query over the background's tables (`dialect` "duckdb"
        or "sqlite"): every tuple it proves. `background` gives the tables' column
        names and the constants a variable bound by no positive literal ranges
        over; `rules` (a Program, its text or clauses) define background predicates
        that are not tables; `view` makes it `CREATE VIEW view AS ...`. See
        `foilkit.learning.sql`."""
        from .sql import theory_sql

        return theory_sql(self, dialect, background=background, rules=rules, view=view)

    # -- scores and files -----------------------------------------------------

    def score(self, task) -> dict:
        """Accuracy, precision, recall and the confusion counts on `task`'s examples.

        Negatives are the task's own, or closed-world ones when it has none.
        """
        from .task import Task

        if not isinstance(task, Task):
            raise TypeError(f"Theory.score: task must be a foilkit Task, not {type(task).__name__}")
        return confusion(*self.covers_task(task))

    def covers_task(self, task) -> tuple[np.ndarray, np.ndarray]:
        """Which of `task`'s examples the theory proves, and which are positive: two
        boolean arrays over its positives, then its negatives (closed-world ones when
        it has none), one entry per distinct example."""
        from .problem import build_problem
        from .task import Task

        if not isinstance(task, Task):
            raise TypeError(f"Theory.covers_task: task must be a foilkit Task, not "
                            f"{type(task).__name__}")
        if (task.target, task.arity) != (self.target, self.arity):
            raise TaskError(
                f"theory of {self.target}/{self.arity} cannot score task of "
                f"{task.target}/{task.arity}"
            )
        problem = build_problem(task, recursion=False)
        return self.covers_ids(Store(task.background), problem.examples), problem.is_pos

    def to_text(self) -> str:
        """The theory as a loadable file: a comment header, then one clause per line."""
        head = (
            "% foilkit theory\n"
            f"% target: {quote_atom(self.target)}/{self.arity}\n"
            f"% interpretations: {str(self.interpretations).lower()}\n"
        )
        return head + "".join(f"{c}\n" for c in self.clauses + self.helpers)

    def save(self, path: str | os.PathLike) -> None:
        """Write `to_text()` to `path` atomically (foilkit.fileio.atomic_write)."""
        atomic_write(path, self.to_text(), what="theory file")

    @classmethod
    def load(cls, path: str | os.PathLike) -> Theory:
        text = read_text(path, what="theory file")
        return cls.from_text(text, source=os.fspath(path))

    @classmethod
    def from_text(cls, text: str, source: str = "<text>") -> Theory:
        """Parse Prolog clauses; the header (if any) gives target and interpretations."""
        from ..language.parser import parse_program

        header = dict(_HEADER.findall(text))
        clauses = parse_program(text).clauses
        if "target" in header:
            name, _, arity = header["target"].rpartition("/")
            if name.startswith("'") and name.endswith("'") and len(name) > 1:
                try:
                    name = unquote(name)
                except ValueError:
                    name = ""
            if not name or not arity.isdigit():
                raise FoilkitError(f"{source}: bad target line {header['target']!r}")
            target, n = name, int(arity)
        elif clauses:
            target, n = clauses[0].head.key
        else:
            raise FoilkitError(f"{source}: no clauses and no '% target: name/arity' header")
        interp = header.get("interpretations", "false").lower() == "true"
        try:
            return cls(clauses, target, n, interp)
        except FoilkitError as err:
            if source == "<text>":
                raise
            raise FoilkitError(f"{source}: {err}") from None


def derive(
    plans: Sequence[Sequence[Lit]],
    key: tuple[str, int],
    store: Store,
    queries: np.ndarray,
    base: np.ndarray | None = None,
) -> np.ndarray:
    """`least_model`, computed bottom-up by the Datalog engine when it accepts the
    clauses (semi-naive: each round joins only what the last one derived), else
    top-down from the queries. Leaves `store`'s target relation set to the result."""
    clauses = tuple(clause_from_lits(key[0], key[1], False, plan) for plan in plans)
    rows = _bottom_up(clauses, key, store, base)
    if rows is None:
        return least_model(plans, key, store, queries, base)
    store.set_rows(key, rows)
    return rows


def proves(
    plans: Sequence[Sequence[Lit]],
    key: tuple[str, int],
    store: Store,
    queries: np.ndarray,
) -> np.ndarray:
    """Boolean per query row: is it in the least model of `plans` (as `derive` finds)?

    Where only that matters, not the model's rows in `derive`'s order, the
    recursive literals' unshared variables are projected away first
    (`_project_existentials`): the same model, often far fewer joins. Raises
    FoilkitError where `derive` does (clauses the engine refuses and that are too
    costly top-down). Leaves `store`'s target relation set to the model.
    """
    taken = {name for name, _ in store.facts.predicates()} | {key[0]}
    rows = _bottom_up(_project_existentials(plans, key, taken), key, store, None)
    if rows is None:
        rows = least_model(plans, key, store, queries)
    else:
        store.set_rows(key, rows)
    return np.isin(row_keys(queries), row_keys(rows))


def _fresh_name(stem: str, taken: set[str]) -> str:
    n = 1
    while f"{stem}_{n}" in taken:
        n += 1
    taken.add(f"{stem}_{n}")
    return f"{stem}_{n}"


def _bottom_up(clauses, key, store: Store, base: np.ndarray | None) -> np.ndarray | None:
    """The target's rows in the Datalog engine's model, None when it refuses the clauses."""
    from ..datalog.engine import evaluate

    external = store.facts.externals
    if any(lit.atom.key in external for clause in clauses for lit in clause.body):
        return None  # the Datalog engine cannot call Prolog: top-down joins can
    facts = store.facts.copy()
    if base is not None and len(base):
        facts.add_rows(key, base)
    facts.declare(*key)
    try:
        rows = evaluate(Program(clauses), facts).relation(*key)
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


def least_model(
    plans: Sequence[Sequence[Lit]],
    key: tuple[str, int],
    store: Store,
    queries: np.ndarray,
    base: np.ndarray | None = None,
) -> np.ndarray:
    """The target tuples provable from `queries` and the recursive calls they make.

    `plans` are clause bodies over the stored head columns; `base` tuples are
    true from the start (the learner's known positives). Every round runs the
    clauses on all open queries with the target relation set to what is proved
    so far, and adds the calls of recursive literals as new queries (unbound
    call arguments range over the active domain); it stops when neither grows.
    Leaves `store`'s target relation set to the result.
    """
    domain = _active_domain(store, queries)
    radix = len(store.symbols) + 1
    base = np.empty((0, key[1]), dtype=np.int64) if base is None else _unique_rows(base)
    # Queries stay in order of arrival (a query's index is its id, so the prefixes
    # below, which never change, are kept across rounds); `seen` holds their keys
    # sorted, for membership.
    queries = _unique_rows(np.concatenate([queries, base]))
    arrival = radix_keys(queries, radix)
    seen = np.sort(arrival)
    proved = np.isin(arrival, radix_keys(base, radix))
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
                        calls.append(_call_tuples(table, lit, domain, expanded, (p, j), radix))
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
            new_keys = radix_keys(new, radix)
            fresh = ~_sorted_member(new_keys, seen)
            if fresh.any():
                grew = True
                added = new[fresh]
                added_ids = np.arange(len(queries), len(queries) + len(added))
                for prefix in prefixes:
                    prefix.add(store, added, added_ids)
                seen = np.sort(np.concatenate([seen, new_keys[fresh]]))
                arrival = np.concatenate([arrival, new_keys[fresh]])
                queries = np.concatenate([queries, added])
                proved = np.concatenate([proved, np.zeros(len(added), dtype=bool)])
        if not grew:
            # In key order, whatever order the queries arrived in.
            true = queries[proved][np.argsort(arrival[proved])]
            store.set_rows(key, true)
            return true


class _Prefix:
    """A clause body's literals before its first recursive one, joined once per query.

    They do not read the target relation, so their bindings for a query are the
    same in every round of `least_model`. A clause without recursion is only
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
        table = Table(Table.start(queries).cols, ids)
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
            self.table = Table(
                [np.concatenate([a, b]) for a, b in zip(self.table.cols, table.cols, strict=True)],
                np.concatenate([self.table.origin, table.origin]),
            )


def _sorted_member(keys: np.ndarray, sorted_keys: np.ndarray) -> np.ndarray:
    """`np.isin(keys, sorted_keys)` for sorted integer keys, by binary search."""
    if sorted_keys.dtype.kind != "i" or not len(sorted_keys):
        return np.isin(keys, sorted_keys)
    pos = np.searchsorted(sorted_keys, keys)
    np.minimum(pos, len(sorted_keys) - 1, out=pos)
    return sorted_keys[pos] == keys


def confusion(covered: np.ndarray, is_pos: np.ndarray) -> dict:
    """The score dict of predictions `covered` against labels `is_pos`."""
    tp = int((covered & is_pos).sum())
    fp = int((covered & ~is_pos).sum())
    fn = int((~covered & is_pos).sum())
    tn = int((~covered & ~is_pos).sum())
    total = tp + fp + fn + tn
    return {
        "accuracy": (tp + tn) / total if total else 1.0,
        "precision": tp / (tp + fp) if tp + fp else 0.0,
        "recall": tp / (tp + fn) if tp + fn else 0.0,
        "tp": tp,
        "fp": fp,
        "tn": tn,
        "fn": fn,
    }


# Key spaces (radix ** width) small enough to deduplicate rows through a flag per key.
_FLAGS_LIMIT = 1 << 22


def _unique_rows(rows: np.ndarray) -> np.ndarray:
    """Sorted unique rows; through a flag per possible row where the ids span few keys
    (no sort: the calls `least_model` deduplicates each round are many, the keys few)."""
    rows = np.asarray(rows, dtype=np.int64)
    width = rows.shape[1]
    if not len(rows) or not width or int(rows.min()) < 0:
        return unique_rows(rows)
    radix = int(rows.max()) + 1
    if radix**width > _FLAGS_LIMIT or len(rows) * 4 < radix**width:
        return unique_rows(rows)
    keys = radix_keys(rows, radix)
    flags = np.zeros(radix**width, dtype=bool)
    flags[keys] = True
    keys = np.flatnonzero(flags)
    out = np.empty((len(keys), width), dtype=np.int64)
    for c in reversed(range(width)):
        keys, out[:, c] = np.divmod(keys, radix)
    return out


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
    radix: int,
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
    keys = radix_keys(base, radix)
    done = expanded.get(where)
    if done is not None:
        fresh = ~_sorted_member(keys, done)
        base, keys = base[fresh], keys[fresh]
        keys = np.concatenate([done, keys])
    expanded[where] = np.sort(keys)
    for var in free:
        positions = [j for j, a in enumerate(lit.args) if a == var]
        grown = np.repeat(base, len(domain), axis=0)
        grown[:, positions] = np.tile(domain, len(base))[:, None]
        base = grown
    return base
