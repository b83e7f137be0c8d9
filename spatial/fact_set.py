"""`FactSet`: the spatial facts of one scene, an immutable set of ground atoms kept as
rows of predicate and constant ids (`spatial.facts` makes them)."""

from __future__ import annotations

from collections.abc import Iterator, Sequence

import numpy as np

from foilkit import Atom, Const, FactBase, SymbolTable

Key = tuple[str, int]


class FactSet:
    """The spatial facts of one scene (one step): an immutable set of ground atoms.

    Iterating yields `foilkit.Atom`s, so a FactSet is an interpretation that
    `foilkit.Task.from_interpretations` takes as it is; `to_factbase()` gives
    a `foilkit.FactBase` without building atoms. Stored compactly as rows of
    (predicate, object, object) numbers; atoms are built on first use.

    `objects` are the names of the objects the facts are about (the focus and
    its neighbours), `focus` the focus object's name or None. Membership
    takes an `Atom` or its text: `"intersect(b,f)" in fs`. Two fact sets are
    equal when they hold the same facts, in whatever order.
    """

    __slots__ = ("_vocab", "_consts", "_rows", "_atoms", "_keys", "focus", "objects")

    def __init__(
        self,
        vocab: Sequence[Key],
        consts: Sequence[Const],
        rows: np.ndarray | list[tuple[int, int, int]],
        objects: Sequence[str],
        focus: str | None = None,
    ) -> None:
        self._vocab = tuple(vocab)
        self._consts = tuple(consts)
        # (predicate, A, B) numbers, B repeating A for a type fact: an int
        # array (block path) or a list of tuples (scene path), kept as given.
        self._rows = rows
        self._atoms: tuple[Atom, ...] | None = None
        self._keys: frozenset | None = None
        self.objects = tuple(objects)
        self.focus = focus

    @property
    def atoms(self) -> tuple[Atom, ...]:
        """The facts as atoms, grouped by predicate in table order (types first)."""
        if self._atoms is None:
            vocab, consts = self._vocab, self._consts
            self._atoms = tuple(
                Atom(vocab[p][0], (consts[a], consts[b]) if vocab[p][1] == 2 else (consts[a],))
                for p, a, b in self._row_list()
            )
        return self._atoms

    @property
    def rows(self) -> np.ndarray:
        """The facts as a read-only (facts, 3) int array of (predicate, A, B) numbers:
        the predicate indexes `predicates()`, A and B index the objects of the
        scene or layout the facts came from (B repeats A for a type fact), in
        stored order. Fact sets of one layout and predicate table hold equal
        facts in the same order when these rows are equal."""
        rows = self._rows
        if not isinstance(rows, np.ndarray) or rows.flags.writeable:
            rows = np.array(rows, dtype=np.int64).reshape(-1, 3)
            rows.setflags(write=False)
            self._rows = rows
        return rows

    def _row_list(self) -> list:
        rows = self._rows
        return rows.tolist() if isinstance(rows, np.ndarray) else rows

    def __iter__(self) -> Iterator[Atom]:
        return iter(self.atoms)

    def __len__(self) -> int:
        return len(self._rows)

    def _keyset(self) -> frozenset:
        if self._keys is None:
            names = [c.value for c in self._consts]
            vocab = self._vocab
            self._keys = frozenset(
                (*vocab[p], names[a], names[b] if vocab[p][1] == 2 else None)
                for p, a, b in self._row_list()
            )
        return self._keys

    def __contains__(self, item: object) -> bool:
        if isinstance(item, str):
            return any(str(a) == item for a in self.atoms)
        if not isinstance(item, Atom) or item.arity not in (1, 2):
            return False
        if not all(isinstance(arg, Const) for arg in item.args):
            return False
        values = [arg.value for arg in item.args]
        return (item.pred, item.arity, values[0], values[1] if item.arity == 2 else None) in (
            self._keyset()
        )

    def __eq__(self, other: object) -> bool:
        if isinstance(other, FactSet):
            return self._keyset() == other._keyset()
        return NotImplemented

    def __hash__(self) -> int:
        return hash(self._keyset())

    def tuples(self, pred: str) -> list[tuple[str, ...]]:
        """Argument tuples of the facts of `pred` (object names), in stored order."""
        names = [c.value for c in self._consts]
        return [
            (names[a], names[b])[: self._vocab[p][1]]
            for p, a, b in self._row_list()
            if self._vocab[p][0] == pred
        ]

    def predicates(self) -> list[Key]:
        """Every `(name, arity)` this fact set could hold: its types and relations."""
        return list(self._vocab)

    def to_factbase(self, symbols: SymbolTable | None = None) -> FactBase:
        """The facts in a new `foilkit.FactBase`; relations that hold nowhere are declared."""
        base = FactBase(symbols=symbols)
        ids = base.symbols.intern_many(c.value for c in self._consts)
        table = np.asarray(self._rows, dtype=np.int64).reshape(-1, 3)
        pids = table[:, 0]
        for p, (name, arity) in enumerate(self._vocab):
            rows = table[pids == p, 1:1 + arity]
            if len(rows):
                base.add_rows((name, arity), ids[rows])
            elif arity == 2:
                base.declare(name, arity)
        return base

    def __str__(self) -> str:
        """Prolog facts, one a line, sorted (readable by `foilkit.read_facts`)."""
        return "\n".join(f"{line}." for line in sorted(map(str, self.atoms)))

    def __repr__(self) -> str:
        focus = f", focus={self.focus!r}" if self.focus is not None else ""
        return f"<FactSet {len(self)} facts about {', '.join(self.objects)}{focus}>"
