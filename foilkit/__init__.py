"""foilkit: FOIL and Horn-clause learning with rules people can read.

    >>> import foilkit
    >>> print(foilkit.parse_clause("grandparent(X,Y) :- parent(X,Z), parent(Z,Y)."))
    grandparent(X,Y) :- parent(X,Z), parent(Z,Y).
"""

from __future__ import annotations

import importlib

from .errors import DatalogError, FileError, FoilkitError, ParseError, TaskError
from .terms import Atom, Clause, Compound, Const, Directive, ListTerm, Literal, Program, Var

__version__ = "0.1.0"

# Heavier parts load on first use so that `import foilkit` stays cheap (numpy too:
# `foilkit learn --help` and the CLI's dispatch never load it).
_LAZY = {
    "FactBase": "facts",
    "SymbolTable": "facts",
    "parse_program": "parser",
    "parse_clause": "parser",
    "parse_atom": "parser",
    "parse_term": "parser",
    "read_facts": "factfiles",
    "evaluate": "datalog",
    "FOIL": "foil",
    "Task": "task",
    "Theory": "theory",
    "read_database": "tables",
    "TableError": "tables",
    "fit_each": "parallel",
    "ParallelError": "parallel",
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
