"""foilkit: FOIL and Horn-clause learning with rules people can read.

The subpackages read in pipeline order, each importing only those before it
(pyproject.toml's import contract): `language` (text to terms), `facts` (fact
bases and the relational kernel: binding tables, indexes, row keys), `datalog`
(rules evaluated over fact bases), `formats` (learning tasks from files and
tables), `learning` (FOIL: a task to a theory, and the theory's exports); `cli`
and `commands` are the `foilkit` command. `foilkit` itself exports the public names.

    >>> import foilkit
    >>> print(foilkit.parse_clause("grandparent(X,Y) :- parent(X,Z), parent(Z,Y)."))
    grandparent(X,Y) :- parent(X,Z), parent(Z,Y).
"""

from __future__ import annotations

import importlib

from .errors import DatalogError, FileError, FoilkitError, ParseError, TaskError
from .language.terms import (
    Atom,
    Clause,
    Compound,
    Const,
    Directive,
    ListTerm,
    Literal,
    Program,
    Var,
)

__version__ = "0.1.0"

# Heavier parts load on first use so that `import foilkit` stays cheap (numpy too:
# `foilkit learn --help` and the CLI's dispatch never load it).
_LAZY = {
    "FactBase": "facts.factbase",
    "SymbolTable": "facts.symbols",
    "parse_program": "language.parser",
    "parse_clause": "language.parser",
    "parse_atom": "language.parser",
    "parse_term": "language.parser",
    "read_facts": "facts.factfiles",
    "read_delimited": "facts.delimited",
    "read_facts_files": "facts.delimited",
    "evaluate": "datalog.engine",
    "FOIL": "learning.foil",
    "Task": "learning.task",
    "Theory": "learning.theory",
    "read_database": "formats.tables",
    "TableError": "formats.tables",
    "fit_each": "learning.parallel",
    "ParallelError": "learning.parallel",
}

__all__ = [
    "Atom",
    "Clause",
    "Compound",
    "Const",
    "DatalogError",
    "Directive",
    "FileError",
    "FoilkitError",
    "ListTerm",
    "Literal",
    "ParseError",
    "Program",
    "TaskError",
    "Var",
    *_LAZY,
]


def __getattr__(name: str):
    module = _LAZY.get(name)
    if module is None:
        raise AttributeError(f"module 'foilkit' has no attribute {name!r}")
    value = getattr(importlib.import_module(f".{module}", __name__), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(__all__)
