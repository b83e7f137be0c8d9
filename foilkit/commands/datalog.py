"""`foilkit datalog FILE`: evaluate a Datalog program and print what it derives.

    $ foilkit datalog foilkit/examples/datalog/family.pl
    ancestor(ann,beth).
    ...
    $ foilkit datalog family.pl --query 'ancestor(ann,X)'
    $ foilkit datalog family.pl --json
    $ foilkit datalog rules.pl --facts data/        # data/edge.facts, data/node.csv, ...

Facts print one per line as Prolog clauses, sorted by predicate and then by
the standard order of terms, so the output is deterministic and reads back as
a program. By default only the predicates that rules define are printed;
`--all` adds the stored facts, `--query` prints the facts of one predicate
that match an atom (constants must match, a repeated variable must take one
value). `--json` prints `{"name/arity": [[arg, ...], ...]}` instead. Stored
facts may also come from a database (`--db`) and from delimited files
(`--facts`, `foilkit.facts.delimited`).
"""

from __future__ import annotations

import argparse
import json
import re
import sys

import numpy as np

from ..datalog.answers import FORMATS, sorted_chunks, write_rows
from ..errors import DatalogError, FoilkitError, ParseError
from ..facts.factbase import FactBase
from ..language.terms import Atom, Clause, Const, Var

Key = tuple[str, int]


def register(subparsers) -> None:
    parser = subparsers.add_parser(
        "datalog",
        help="evaluate a Datalog program and print the derived facts",
        description="Evaluate a Datalog program bottom-up (stratified negation, "
        "comparisons) and print the facts it derives, one per line.",
    )
    parser.add_argument("file", help="a Prolog-syntax file of facts and rules")
    parser.add_argument(
        "--db", metavar="FILE", help="a DuckDB or SQLite file whose tables are stored facts"
    )
    parser.add_argument(
        "--facts",
        "-F",
        metavar="PATH",
        action="append",
        default=[],
        help="stored facts from a delimited file (.facts and .tsv tab-separated, .csv with a "
        "header row), named after the file, or from every such file of a folder (as "
        "Soufflé's -F); repeatable",
    )
    parser.add_argument("--query", "-q", metavar="ATOM", help="print only facts matching ATOM")
    parser.add_argument("--json", action="store_true", help="print one JSON object")
    parser.add_argument(
        "--format",
        choices=FORMATS,
        default="prolog",
        help="prolog: one fact per line (default); tsv or csv: the arguments only",
    )
    parser.add_argument(
        "--count", action="store_true", help="print only the number of facts per predicate"
    )
    parser.add_argument(
        "--unsorted",
        action="store_true",
        help="print in evaluation order (still deterministic), skipping the sort",
    )
    parser.add_argument(
        "--all", action="store_true", help="print the stored facts too, not only derived ones"
    )
    parser.add_argument(
        "--dialect",
        choices=("prolog", "souffle"),
        default="prolog",
        help="souffle: bare identifiers are variables, one arity per predicate",
    )
    parser.set_defaults(func=run)


_END = re.compile(r"""'(?:[^'\\]|\\.)*'|"(?:[^"\\]|\\.)*"|%[^\n]*|/\*.*?\*/|\.(?=\s|%|$)""", re.S)


def _rule_line(text: str, rule: Clause, dialect: str) -> int | None:
    """The line where `rule` starts in `text`, for error messages.

    Cuts the text at every clause-ending `.` (outside quotes and comments) and
    parses each rule-looking piece until one equals `rule`.
    """
    from ..language.parser import parse_clause

    start = 0
    for m in _END.finditer(text):
        if m.group() != ".":
            continue
        piece, begin, start = text[start : m.end()], start, m.end()
        if ":-" not in piece:
            continue
        try:
            clause = parse_clause(piece, dialect=dialect)
        except FoilkitError:
            continue
        if clause == rule:
            return text.count("\n", 0, _first_code(text, begin)) + 1
    return None


def _first_code(text: str, pos: int) -> int:
    """The first position from `pos` that is neither layout nor a comment."""
    while True:
        pos = len(text) - len(text[pos:].lstrip())
        if text.startswith("%", pos):
            end = text.find("\n", pos)
            pos = len(text) if end < 0 else end
        elif text.startswith("/*", pos):
            end = text.find("*/", pos)
            pos = len(text) if end < 0 else end + 2
        else:
            return pos


def _query_atom(text: str, dialect: str) -> Atom:
    from ..language.parser import parse_atom

    atom = parse_atom(text, filename="--query", dialect=dialect)
    if atom.is_comparison:
        raise FoilkitError(f"--query needs an atom such as path(a,X), not the comparison {atom}")
    for arg in atom.args:
        if not isinstance(arg, Var | Const):
            raise FoilkitError(f"--query arguments are constants or variables, not {arg}")
    return atom


def _matching(facts: FactBase, atom: Atom):
    """The facts of `atom`'s predicate that match it, chunk by chunk."""
    consts, same, first = [], [], {}
    for pos, arg in enumerate(atom.args):
        if isinstance(arg, Const):
            ident = facts.symbols.lookup(arg.value)
            if ident is None:
                return
            consts.append((pos, ident))
        elif arg.name != "_":
            if arg in first:
                same.append((first[arg], pos))
            else:
                first[arg] = pos
    for rows in facts.row_chunks(atom.pred, atom.arity):
        if consts or same:
            mask = np.ones(len(rows), dtype=bool)
            for pos, ident in consts:
                mask &= rows[:, pos] == ident
            for a, b in same:
                mask &= rows[:, a] == rows[:, b]
            rows = rows[mask]
        yield rows


def _warn_undefined(program, facts: FactBase, text: str, args: argparse.Namespace) -> None:
    """One warning per body predicate that nothing defines (SWI-Prolog's "unknown procedure")."""
    from ..datalog.undefined import declared, message, undefined

    known = set(facts.predicates()) | declared(program.directives)
    for key, clause in undefined(program.rules, known):
        line = _rule_line(text, clause, args.dialect)
        where = f"{args.file}:{line}" if line is not None else args.file
        print(f"foilkit datalog: warning: {message(key, clause, where)}", file=sys.stderr)


def run(args: argparse.Namespace) -> int:
    from ..datalog.engine import evaluate
    from ..fileio import read_text
    from ..language.parser import parse_program

    text = read_text(args.file)
    try:
        query = _query_atom(args.query, args.dialect) if args.query else None
        facts = FactBase()
        if args.db is not None:
            from ..formats.tables import open_database, read_database

            facts = read_database(open_database(args.db))
        if args.facts:
            from ..facts.delimited import read_facts_files

            read_facts_files(args.facts, facts)
        program = parse_program(text, filename=args.file, dialect=args.dialect, facts=facts)
        _warn_undefined(program, facts, text, args)
        try:
            result = evaluate(program, facts, dialect=args.dialect, filename=args.file)
        except DatalogError as err:
            line = None
            if err.rule is not None and hasattr(err, "detail"):
                line = _rule_line(text, err.rule, args.dialect)
            if line is None:
                raise
            message = f"{args.file}:{line}: {err.detail}\n    in: {err.rule}"
            raise DatalogError(message, code=err.code, rule=err.rule) from None
    except ParseError as err:
        # The caret display is for humans at a terminal; the CLI keeps to one line.
        print(f"foilkit datalog: {err.location}: {err.message}", file=sys.stderr)
        return 1

    if query is not None:
        if (query.pred, query.arity) not in result.predicates():
            print(
                f"foilkit datalog: no predicate {query.pred}/{query.arity} in {args.file}",
                file=sys.stderr,
            )
        keys = [(query.pred, query.arity)]

        def chunks(key: Key):
            return _matching(result, query)

    else:
        # Ground facts went into `facts`; every clause left in the program is a rule.
        derived = {clause.head.key for clause in program.clauses}
        keys = result.predicates() if args.all else sorted(derived)

        def chunks(key: Key):
            return result.row_chunks(*key)

    if args.count:
        for key in keys:
            n = sum(map(len, chunks(key))) if query is not None else result.count(*key)
            print(n if query is not None else f"{key[0]}/{key[1]} {n}")
        return 0
    values = result.symbols.values_by_id
    if args.json:
        out = {
            f"{name}/{arity}": [
                [values[i] for i in row]
                for part in sorted_chunks(result.symbols, chunks((name, arity)), arity)
                for row in part.tolist()
            ]
            for name, arity in keys
        }
        print(json.dumps(out, indent=None, ensure_ascii=False))
        return 0
    # Answers are written in chunks as they are decoded, never as one string per fact.
    sys.stdout.flush()
    out = sys.stdout.buffer
    for key in keys:
        parts = chunks(key) if args.unsorted else sorted_chunks(result.symbols, chunks(key), key[1])
        write_rows(out, result.symbols, key[0], parts, args.format)
    out.flush()
    return 0
