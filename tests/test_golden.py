"""Golden theories: what FOIL learns on every shipped and shared task, as committed text.

A change that alters a learned theory fails here until the expected file is
rewritten (`FOILKIT_UPDATE_GOLDEN=1 python -m pytest tests/test_golden.py`),
and the commit that does it names each changed theory with its accuracy before
and after. Each file holds the printed theory, then its training accuracy as
a comment, so a diff shows both.
"""

from __future__ import annotations

import os
from pathlib import Path

import pytest

from foilkit import FOIL
from foilkit.commands.examples import shipped_examples
from foilkit.learning.task import read_tasks
from tests.shared_data import DATA, require

GOLDEN = Path(__file__).parent / "golden"
UPDATE = os.environ.get("FOILKIT_UPDATE_GOLDEN") == "1"

FOIL6_FILES = ["ackermann", "crx", "hinton", "member", "ncm", "qs44", "sort"]
ILP_TASKS = ["ancestor", "aunt", "eastbound", "grandparent", "path", "zendo"]
POPPER_TASKS = [
    "iggp-rps-next-score", "imdb3", "kinship-pi", "trains1", "trains2", "trains4", "zendo1",
    "zendo2",
]


def _cases() -> list[tuple[str, str]]:
    cases = [(f"example-{e.name}", e.name) for e in shipped_examples() if e.kind != "datalog"]
    cases += [(f"ilp-{name}", name) for name in ILP_TASKS]
    cases += [(f"popper-{name}", name) for name in POPPER_TASKS]
    cases += [(f"foil6-{name}", name) for name in FOIL6_FILES]
    return cases


def _source(case: str, name: str):
    """A context manager giving the path of the task the case names."""
    import contextlib

    if case.startswith("example-"):
        (example,) = [e for e in shipped_examples() if e.name == name]
        return example.path()
    if case.startswith("ilp-"):
        return contextlib.nullcontext(require(DATA / "ilp" / name / "train"))
    if case.startswith("popper-"):
        return contextlib.nullcontext(require(DATA / "popper" / name))
    return contextlib.nullcontext(require(DATA / "foil6" / f"{name}.d"))


def learned_text(case: str, name: str) -> str:
    """Every target's theory and training accuracy, as the golden file holds them."""
    with _source(case, name) as path:
        tasks = read_tasks(path)
    parts = []
    for task in tasks:
        theory = FOIL().fit(task).theory_
        accuracy = theory.score(task)["accuracy"]
        body = str(theory) if len(theory) else f"% no clauses for {task.target}/{task.arity}"
        parts.append(f"{body}\n% {task.target}/{task.arity}: training accuracy {accuracy:.4f}\n")
    return "".join(parts)


@pytest.mark.parametrize(("case", "name"), _cases(), ids=[c for c, _ in _cases()])
def test_learned_theory_is_the_golden_one(case, name):
    expected_file = GOLDEN / f"{case}.pl"
    text = learned_text(case, name)
    if UPDATE:
        expected_file.write_text(text, encoding="utf-8")
    assert expected_file.is_file(), f"no golden theory for {case}: run with FOILKIT_UPDATE_GOLDEN=1"
    assert text == expected_file.read_text(encoding="utf-8")
