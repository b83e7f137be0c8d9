"""The side-by-side bench's own parts: the shell-archive reader, FOIL 6's printed
clauses read back, Popper's printed solution, and the scorer's Prolog file."""

from __future__ import annotations

from bench.peer_systems import foil6_clauses, foil6_definitions, unpack_shar
from bench.peers import popper_program
from bench.prolog_score import program_text
from foilkit.language.parser import parse_program
from foilkit.learning.task import parse_foil6

ARCHIVE = """\
# This is a shell archive.
echo x - a.c
sed 's/^@//' > "a.c" <<'@//E*O*F a.c//'
int main() { return 0; }
@@include <lines starting with at>
@//E*O*F a.c//
echo x - b.d
sed 's/^@//' > "b.d" <<'@//E*O*F b.d//'
T: x.
@//E*O*F b.d//
exit 0
"""


def test_unpack_shar_strips_one_at(tmp_path):
    assert unpack_shar(ARCHIVE, tmp_path) == ["a.c", "b.d"]
    assert (tmp_path / "a.c").read_text() == (
        "int main() { return 0; }\n@include <lines starting with at>\n"
    )
    assert (tmp_path / "b.d").read_text() == "T: x.\n"


TASK = """\
T: Ab, Ft, c.
S: continuous.

*q(T,T)
Ab,c
.
*size(T,S)
Ab,0.5
.
Big(T,T,S)
Ab,Ft,0.5
;
c,c,1.5
.
"""

OUTPUT = """\
FOIL 6.4   [January 1996]
----------
Big:

Big(A,Ft,C) :- not(q(A,_1)), A<>B, C<=0.75, not(size(B,_1)).
Big(A,A,C) :- C>1.

Time 0.0 secs
"""


def test_foil6_output_becomes_prolog_clauses():
    (task,) = [t for t in parse_foil6(TASK) if t.target == "Big"]
    lines = foil6_definitions(OUTPUT)["Big"]
    clauses = foil6_clauses(lines, task)
    assert [str(c) for c in clauses] == [
        "'Big'(A,'Ft',C) :- \\+ q(A,U1_1), A \\= B, C =< 0.75, \\+ size(B,U4_1).",
        "'Big'(A,A,C) :- C > 1.",
    ]


def test_popper_program_is_the_last_solution():
    output = (
        "********** SOLUTION **********\nPrecision:1.00 Recall:0.50 TP:1 FN:1 TN:2 FP:0 Size:2\n"
        "f(A):- p(A).\n******************************\n"
        "********** SOLUTION **********\nPrecision:1.00 Recall:1.00 TP:2 FN:0 TN:2 FP:0 Size:3\n"
        "f(A):- p(A).\nf(A):- q(A,B),p(B).\n******************************\n"
    )
    text = popper_program(output)
    assert [str(c) for c in parse_program(text).clauses] == [
        "f(A) :- p(A).", "f(A) :- q(A,B), p(B).",
    ]
    assert popper_program("NO SOLUTION\n") is None
    # Newer versions start every line with the time.
    timed = "\n".join(f"11.3s {line}" for line in output.splitlines())
    assert popper_program(timed) == text


def test_scored_program_renames_predicates_away_from_builtins():
    (task,) = parse_foil6("L: a, b.\n\nsort(L,L)\na,a\n;\na,b\n.\n*append(L,L)\na,b\n.\n")
    clauses = parse_program("sort(A,B) :- append(A,B).").clauses
    text = program_text(list(clauses), task, [("a", "a")])
    assert "t_sort(A,B) :- t_append(A,B)." in text
    assert "t_append(a,b)." in text and "ex(t_sort(a,a))." in text
    assert ":- table(t_sort/2)." in text


def test_prolog_tasks_scores_every_program_with_one_scorer(tmp_path):
    from bench import prolog_tasks

    task_dir = tmp_path / "examples" / "tiny"
    task_dir.mkdir(parents=True)
    (task_dir / "bk.pl").write_text("p(a).\np(b).\nq(c).\n")
    (task_dir / "exs.pl").write_text("pos(f(a)).\npos(f(b)).\nneg(f(c)).\n")
    case, error = prolog_tasks._case(task_dir)
    assert error is None
    ours = {"status": "learned", "accuracy": 1.0, "theory": "f(A) :- p(A).", "cpu": 0.5,
            "examples": [2, 1], "prolog": []}
    prolog_tasks._scored(case, ours)
    assert ours["scored"] == 1.0
    partial = {**ours, "theory": "f(A) :- q(A)."}
    prolog_tasks._scored(case, partial)
    assert partial["scored"] == 0.0  # the scorer's figure, not the worker's own
    popper = {"status": "error", "error": "no solution | none", "cpu": 1.0}
    rows = [("tiny", {"default": ours, "mdl=False": partial}, popper)]
    text = prolog_tasks.report(rows, tmp_path / "examples", tmp_path / "popper", 60, "cmd")
    assert "foilkit default 1 of 1, foilkit mdl=False 0 of 1, Popper 0 of 1" in text
    assert "mdl=False: Theory.score says 1.000" in text
    assert "Popper: no solution \\| none" in text


def test_development_tasks_are_marked_and_left_out_of_the_counts(tmp_path):
    from bench.peers import Case, summary

    def case(name):
        return Case(name, "popper", tmp_path, tmp_path / f"{name}.d", [])

    lines = summary([(case("zendo1"), {"acc >= FOIL 6": False}),
                     (case("trains2"), {"acc >= FOIL 6": True})])
    assert lines[0] == "- **acc >= FOIL 6**: met on 1 of 1"
    assert lines[1] == "- Not counted above, as developed and tuned on: popper/zendo1"
