"""Writing a Task as a FOIL 6 `.d` file, with the argument types the learner infers.

`foilkit.formats.foil6` reads such files back (`Task.from_foil6`). The types come from
`build_problem`, so a written file declares what foilkit would learn with.
"""

from __future__ import annotations

import re
from pathlib import Path
from typing import TYPE_CHECKING

from ..errors import TaskError
from ..facts.rows import unique_values
from ..fileio import atomic_write
from ..formats.foil6_syntax import MISSING
from ..language.terms import Value
from .problem import build_problem

if TYPE_CHECKING:
    from .task import Task

__all__ = ["format_foil6", "write_foil6"]

_DELIMITERS = re.compile(r"([\\,.():;|])")


def _escape(value: Value, where: str) -> str:
    text = str(value)
    if text in (MISSING, "^") or not text.strip() or text != text.strip() or "\n" in text:
        raise TaskError(
            f"{where}: constant {text!r} cannot be written to a FOIL 6 file (FOIL 6 reads "
            f"'?' and '^' as missing values and drops spaces at either end of a name)"
        )
    return _DELIMITERS.sub(r"\\\1", text)


def format_foil6(task: Task) -> str:
    """`task` as the text of a FOIL 6 `.d` file (`read_foil6` reads it back).

    Relations outside the task's body predicates are left out; the target's
    keys come from its modes or directions. Strings that read as numbers come
    back as numbers, as from any `.d` file.
    """
    where = task.name or f"{task.target}/{task.arity}"
    if task.interpretations:
        raise TaskError(f"{where}: a task of interpretations has no FOIL 6 form")
    problem = build_problem(task, recursion=False, max_negatives=1)
    symbols = problem.store.symbols
    external = [sig.key for sig in problem.signatures if sig.key in task.background.externals]
    if external:
        raise TaskError(
            f"{where}: {', '.join(f'{n}/{a}' for n, a in external)} are defined in Prolog, "
            "not by facts: a FOIL 6 file cannot hold them"
        )
    relations = [(sig.key, sig.types) for sig in problem.signatures]
    relations.append((task.key, problem.head_types))
    continuous = problem.continuous
    if task.neg is None and continuous & set(problem.head_types):
        raise TaskError(
            f"{where}: FOIL 6 cannot take the closed world of a target with continuous "
            f"arguments; give negative examples"
        )
    values: dict[str, dict[Value, None]] = {}
    for tname in task.ordered:
        values[tname] = dict.fromkeys((task.domains or {}).get(tname, ()))
    for key, types in relations:
        rows = task.background.relation(*key) if key != task.key else problem.examples[:0]
        for i, tname in enumerate(types):
            column = values.setdefault(tname, {})
            column.update(dict.fromkeys(symbols.values(unique_values(rows[:, i]).tolist())))
    examples = [*task.pos, *(task.neg or ()), *(task.test_pos or ()), *(task.test_neg or ())]
    for i, tname in enumerate(problem.head_types):
        values[tname].update(dict.fromkeys(e[i] for e in examples))
    for tname, domain in (task.domains or {}).items():
        if tname in values:
            values[tname].update(dict.fromkeys(domain))
    theory = {
        t: set(symbols.values(ids.tolist())) for t, ids in problem.constants.items()
    }
    lines = []
    for tname, domain in values.items():
        name = ("*" if tname in task.ordered else "") + _escape(tname, where)
        if tname in continuous:
            lines.append(f"{name}: continuous.")
            continue
        listed = [
            ("*" if v in theory.get(tname, ()) else "") + _escape(v, where) for v in domain
        ]
        lines.append(f"{name}: {', '.join(listed)}.")
    lines.append("")
    modes = task.modes or {}
    for key, types in relations:
        patterns = modes.get(key) or ([task.directions[key]] if key in (task.directions or {})
                                      else [])
        keys = "/".join("".join("#" if m == "in" else "-" for m in p) for p in patterns)
        header = f"{'' if key == task.key else '*'}{_escape(key[0], where)}({_tuple(types, where)})"
        lines.append(f"{header} {keys}".rstrip())
        if key == task.key:
            lines += [_tuple(e, where) for e in task.pos]
            if task.neg is not None:
                lines.append(";")
                lines += [_tuple(e, where) for e in task.neg]
        else:
            rows = task.background.relation(*key)
            lines += [_tuple(symbols.values(r), where) for r in rows.tolist()]
        lines.append(".")
    if task.test_pos or task.test_neg:
        lines += ["", _escape(task.target, where)]
        lines += [f"{_tuple(e, where)}: +" for e in task.test_pos or ()]
        lines += [f"{_tuple(e, where)}: -" for e in task.test_neg or ()]
        lines.append(".")
    return "\n".join(lines) + "\n"


def _tuple(values, where: str) -> str:
    return ",".join(_escape(v, where) for v in values)


def write_foil6(task: Task, path: str | Path) -> None:
    """Write `format_foil6(task)` to `path` atomically (foilkit.fileio.atomic_write)."""
    atomic_write(path, format_foil6(task), error=TaskError, what="FOIL 6 file")
