"""Reading Prolog text (and Soufflé-style Datalog) into foilkit's value objects.

    >>> from foilkit.language.parser import parse_program
    >>> prog = parse_program("edge(a,b).\\npath(X,Y) :- edge(X,Y).")
    >>> [str(c) for c in prog]
    ['edge(a,b).', 'path(X,Y) :- edge(X,Y).']

How a file is read: lines that hold one plain ground fact (bare or quoted
atoms, numbers, strings as arguments) take the fast path of
foilkit/language/fastfacts.py, which splits whole blocks of such lines at once and
never touches the grammar. The rest is cut into items (one clause or
directive each) by a small scanner that knows quotes and comments, and each
item is parsed by the lark grammar in foilkit/grammar.lark (about 0.5 ms a
clause), unless it is a plain rule, which foilkit/language/fastrules.py reads
without lark (sparing a script of a few rules lark's import). All paths
give equal objects (the tests check it) and every error names its true file
position. Pass `facts=FactBase()` to `parse_program` to
have ground facts of constants go straight into a fact base instead of the
returned Program; `foilkit.facts.factfiles.read_facts` loads a fact file that way and
nothing else.

Dialects: "prolog" (default) and "souffle", the convention of the
datalog-conformance suite, where every bare identifier in an argument is a
variable (lowercase `x` becomes the variable `X`, renamed if that name is
taken), constants are numbers or "strings", `!p(x)` is negation, `<=` and
`!=` are `=<` and `\\=`, and the final `.` may be left out. Arithmetic
`a+b`, `a-b`, `a*b`, `a/b` is read in both dialects as the compound terms
'+'(a,b) etc., never evaluated here.

A directive `:- goal.` is read as a clause body; one that is not is a
ParseError at its line, as SWI-Prolog reports it. The one exception is the
declarations SWI-Prolog writes with prefix operators (`:- dynamic p/1, q/2.`,
also `discontiguous`, `multifile`, `table`, `public`), which are kept as
`Directive((), text=...)`.

Terms nest at most MAX_DEPTH (100) levels, counting brackets and operators
(`X+X+...+X` with 101 operands is too deep): deeper text is a ParseError
saying so, not a RecursionError in whatever walks the terms later.
"""

from __future__ import annotations

import re
from collections import defaultdict
from collections.abc import Callable, Iterator
from typing import IO, TYPE_CHECKING

from ..errors import ParseError
from .fastfacts import DIALECTS, Dialect, FastPathMiss, block_clauses, load_block
from .fastrules import plain_atom, plain_clause
from .grammar import STARTS, BadToken, NotAGoal, build_parser, name_variables
from .syntax_errors import Source, goal_error, syntax_error
from .terms import Atom, Clause, Compound, Const, Directive, ListTerm, Literal, Program, Term

if TYPE_CHECKING:

    from ..facts.factbase import FactBase

__all__ = ["parse_program", "parse_clause", "parse_atom", "parse_term", "load_text", "load_blocks"]

BLOCK = 1 << 18  # characters of fact lines decoded at once: bounds the transient memory

MAX_DEPTH = 100
"""How deep terms may nest; deeper ones would exhaust Python's stack where they are used."""

# `:- dynamic p/1, 'q r'/2.` and its kin: SWI-Prolog's prefix-operator declarations.
_PI = r"(?:[^\W\d_A-Z]\w*|'(?:[^'\\\n]|\\.)*')\s*/\s*[0-9]+"
_DECLARATION = re.compile(
    rf"(?:dynamic|discontiguous|multifile|table|public)\s+{_PI}(?:\s*,\s*{_PI})*\Z"
    r"|style_check\(\s*[-+]?[a-z]\w*\s*\)\Z"
)
# Such a declaration as a whole statement is read without the grammar, which refuses
# its prefix operators (and a file that only adds one to plain facts is then read
# without importing lark).
_DIRECTIVE = re.compile(r":-\s*(?P<goal>.*?)\s*\.\Z", re.S)


# ---------------------------------------------------------------- reading ----

# Cuts text into items without parsing them: quotes and comments are skipped
# whole, so a '.' inside them never ends a clause.
_SCAN = re.compile(
    r"""
    (?P<quoted>'(?:[^'\\\n]|''|\\(?:x[0-9a-fA-F]+\\|[0-7]+\\|[\s\S]))*')
  | (?P<string>"(?:[^"\\\n]|""|\\(?:x[0-9a-fA-F]+\\|[0-7]+\\|[\s\S]))*")
  | (?P<comment>%[^\n]*)
  | (?P<block>/\*[\s\S]*?\*/)
  | (?P<open>/\*)
  | (?P<end>\.(?=[\s%]|\Z))
  | (?P<newline>\n)
  | (?P<space>[ \t\r\f\v]+)
  | (?P<other>[^'"%/.\s]+|[\s\S])
    """,
    re.X,
)
_LAYOUT = frozenset({"comment", "block", "space"})


def _unterminated_comment(chunk: str, limit: int) -> int | None:
    """Offset of a `/*` never closed, at or before `limit`, if there is one."""
    for m in _SCAN.finditer(chunk):
        if m.start() > limit:
            return None
        if m.lastgroup == "open":
            return m.start()
    return None


def _comment_error(source: Source, offset: int) -> ParseError:
    return source.error("unterminated block comment: '/*' is never closed by '*/'", offset)


def _check_text(text: object, function: str) -> None:
    if not isinstance(text, str):
        raise TypeError(f"{function}: text must be a str, not {type(text).__name__}")


class _Reader:
    """Parses one text: fast blocks of clean fact lines, grammar for the rest."""

    def __init__(self, text: str, filename: str | None, dialect: str, first_line: int = 1) -> None:
        if dialect not in STARTS:
            raise ValueError(f"dialect must be 'prolog' or 'souffle', not {dialect!r}")
        if text.startswith("\ufeff"):
            # A byte-order mark reads as layout; offsets stay those of the text.
            text = " " + text[1:]
        self.text = text
        self.source = Source(text, filename, first_line)
        self.dialect: Dialect = DIALECTS[dialect]
        self.starts = STARTS[dialect]

    # parsing one piece of text with the grammar
    def parse(self, start: str, begin: int = 0, end: int | None = None):
        """The object the grammar reads from `text[begin:end]` as rule `start`."""
        from lark.exceptions import UnexpectedInput

        chunk = self.text[begin:end]
        rule = self.starts[start]
        try:
            obj = build_parser().parse(chunk, start=rule)
            if len(chunk) > MAX_DEPTH and _depth(obj) > MAX_DEPTH:
                raise RecursionError
        except RecursionError:
            raise self.source.error(
                f"terms nest more than {MAX_DEPTH} levels deep here (brackets, or a chain of "
                f"operators such as X+X+...); foilkit reads at most {MAX_DEPTH}",
                begin + len(chunk) - len(chunk.lstrip()),
            ) from None
        except UnexpectedInput as exc:
            opened = _unterminated_comment(chunk, len(chunk))
            if opened is not None:
                raise _comment_error(self.source, begin + opened) from None
            raise syntax_error(exc, chunk, begin, self.source, self.dialect.name) from None
        except NotAGoal as exc:
            raise goal_error(chunk, rule, begin, self.source, exc.term) from None
        except BadToken as exc:
            offset = begin + exc.token.start_pos + exc.offset
            raise self.source.error(exc.message, offset) from None
        if self.dialect.name == "souffle":
            obj = name_variables(obj)
        return obj

    def _item(self, begin: int, end: int):
        if self.dialect.name == "prolog":
            clause = plain_clause(self.text[begin:end])
            if clause is not None:
                return clause
            m = _DIRECTIVE.match(self.text, begin, end)
            if m is not None and _DECLARATION.match(m["goal"]):
                return Directive((), text=m["goal"])
        return self.parse("item", begin, end)

    def _line_items(self, pos: int) -> Iterator[tuple[int, object]]:
        """Items from `pos` to the first line end outside any clause; sets `self.stop`."""
        text = self.text
        begin = None
        for m in _SCAN.finditer(text, pos):
            kind = m.lastgroup
            if kind == "newline":
                if begin is None:
                    self.stop = m.end()
                    return
            elif kind == "end":
                begin = m.start() if begin is None else begin
                yield begin, self._item(begin, m.end())
                begin = None
            elif kind == "open":
                raise _comment_error(self.source, m.start())
            elif kind not in _LAYOUT and begin is None:
                begin = m.start()
        if begin is not None:
            yield begin, self._item(begin, len(text))
        self.stop = len(text)

    def items(self, on_block: Callable[[str, bool], bool]) -> Iterator[tuple[int, object]]:
        """(offset, object) for every item the grammar reads, in file order.

        Clean fact lines are offered to `on_block(block_text, uniform)`
        instead, first a whole block at a time with `uniform=True` (every line
        a plain fact of one arity), then runs of clean lines between the
        others; what it does not take (returns False) the grammar reads.
        """
        text, n = self.text, len(self.text)
        pos = 0
        while pos < n:
            end = text.find("\n", pos + BLOCK) + 1 or n
            if on_block(text[pos:end], True):
                pos = end
                continue
            while pos < end:
                m = self.dialect.dirty.search(text, pos, end)
                clean_end = end if m is None else m.start()
                if pos < clean_end and on_block(text[pos:clean_end], False):
                    pos = clean_end
                while pos < clean_end:
                    yield from self._line_items(pos)
                    pos = self.stop
                if m is not None:
                    # A clause may run past `end`; the next block starts where it stops.
                    yield from self._line_items(pos)
                    pos = self.stop


def _depth(obj: object) -> int:
    """How deep the terms of a parsed object nest (iteratively: it may be deep)."""
    deepest, stack = 0, [(obj, 0)]
    while stack:
        x, d = stack.pop()
        if isinstance(x, Compound):
            stack.extend((a, d + 1) for a in x.args)
        elif isinstance(x, ListTerm):
            stack.extend((a, d + 1) for a in x.items)
            if x.tail is not None:
                stack.append((x.tail, d + 1))
        elif isinstance(x, Atom):
            stack.extend((a, d) for a in x.args)
        elif isinstance(x, Literal):
            stack.append((x.atom, d))
        elif isinstance(x, Clause):
            stack.append((x.head, d))
            stack.extend((lit, d) for lit in x.body)
        elif isinstance(x, Directive):
            stack.extend((lit, d) for lit in x.body)
        deepest = max(deepest, d)
    return deepest


def _constant_args(clause: Clause) -> tuple | None:
    """The argument values of a fact whose arguments are all constants."""
    if clause.body or not all(isinstance(a, Const) for a in clause.head.args):
        return None
    return tuple(a.value for a in clause.head.args)


class _Pending:
    """Ground facts read by the grammar, added to a FactBase in one go per predicate."""

    def __init__(self) -> None:
        self.tuples: dict[tuple[str, int], list[tuple]] = defaultdict(list)

    def add(self, clause: Clause) -> bool:
        values = _constant_args(clause)
        if values is None:
            return False
        self.tuples[clause.head.key].append(values)
        return True

    def flush(self, facts: FactBase) -> None:
        for (name, arity), rows in self.tuples.items():
            facts.add_tuples(name, rows, arity=arity)


def parse_program(
    text: str,
    *,
    filename: str | None = None,
    dialect: str = "prolog",
    facts: FactBase | None = None,
) -> Program:
    """Clauses and directives of `text`, in order.

    With `facts`, every ground fact whose arguments are constants is added to
    that FactBase instead of the returned Program (the fast way to read
    background knowledge: no Clause objects are built for plain fact lines).

    >>> from foilkit import FactBase
    >>> fb = FactBase()
    >>> prog = parse_program("e(a,b). e(b,c).\\np(X) :- e(X,_).", facts=fb)
    >>> len(fb), [str(c) for c in prog]
    (2, ['p(X) :- e(X,_).'])
    """
    _check_text(text, "parse_program")
    if facts is not None and not callable(getattr(facts, "add_rows", None)):
        raise TypeError(f"parse_program: facts must be a FactBase or None, not "
                        f"{type(facts).__name__}")
    reader = _Reader(text, filename, dialect)
    items: list[Clause | Directive] = []
    pending = _Pending()

    def on_block(block: str, uniform: bool) -> bool:
        try:
            if facts is not None:
                return load_block(block, reader.dialect, facts, uniform=uniform)
            clauses = block_clauses(block, reader.dialect, uniform=uniform)
        except FastPathMiss:
            return False
        if clauses is None:
            return False
        items.extend(clauses)
        return True

    for _, obj in reader.items(on_block):
        if facts is None or not isinstance(obj, Clause) or not pending.add(obj):
            items.append(obj)
    if facts is not None:
        pending.flush(facts)
    return Program(tuple(items))


def parse_clause(text: str, *, filename: str | None = None, dialect: str = "prolog") -> Clause:
    """One clause: `parse_clause("p(X) :- q(X).")`."""
    _check_text(text, "parse_clause")
    return _Reader(text, filename, dialect).parse("clause")


def parse_atom(text: str, *, filename: str | None = None, dialect: str = "prolog") -> Atom:
    """One atom or comparison: `parse_atom("edge(a,X)")`, `parse_atom("X =< 3")`."""
    _check_text(text, "parse_atom")
    atom = plain_atom(text) if dialect == "prolog" else None
    return atom if atom is not None else _Reader(text, filename, dialect).parse("atom")


def parse_term(text: str, *, filename: str | None = None, dialect: str = "prolog") -> Term:
    """One term: `parse_term("f(X,[a|T])")`."""
    _check_text(text, "parse_term")
    return _Reader(text, filename, dialect).parse("term")


def load_text(
    facts: FactBase, text: str, filename: str | None, dialect: str, first_line: int = 1
) -> None:
    """Add the ground facts of `text` to `facts` (a ParseError for anything else but
    directives); `first_line` is the file line `text` starts at, for errors."""
    reader = _Reader(text, filename, dialect, first_line)
    pending = _Pending()

    def on_block(block: str, uniform: bool) -> bool:
        try:
            return load_block(block, reader.dialect, facts, uniform=uniform)
        except FastPathMiss:
            return False

    for offset, obj in reader.items(on_block):
        if isinstance(obj, Directive) or pending.add(obj):
            continue
        what = "a rule" if obj.body else "not a ground fact of constants"
        raise reader.source.error(
            f"{obj.head.pred}/{obj.head.arity} is {what}; read_facts loads ground facts only "
            "(use parse_program(text, facts=...) for facts mixed with rules)",
            offset,
        )
    pending.flush(facts)


def stream_blocks(f: IO[str]) -> Iterator[str]:
    """An open text file in blocks of about BLOCK characters cut at line ends."""
    while block := f.read(BLOCK):
        if not block.endswith("\n"):
            block += f.readline()
        yield block


def load_blocks(
    facts: FactBase, blocks: Iterator[str], filename: str | None, dialect: str
) -> None:
    """Load a file block by block, so that a big file of plain facts is never
    held whole in memory; from the first block that is not uniform on, the
    rest of the file is read at once and parsed as text."""
    line = 1
    for block in blocks:
        try:
            taken = load_block(block, DIALECTS[dialect], facts, uniform=True)
        except FastPathMiss:
            taken = False
        if not taken:
            load_text(facts, block + "".join(blocks), filename, dialect, line)
            return
        line += block.count("\n")
