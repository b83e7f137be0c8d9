"""The peer ILP systems the side-by-side bench runs: FOIL 6.4 (and Popper), each
kept in a cache folder outside the repository, run as a measured child process.

FOIL 6.4 comes as the shell archive `foil6.sh` (repository rainoftime/SpeedyFOIL).
It is never run with sh: `unpack_shar` reads the files out of it. Its printed
clauses (`not(p(A,_1))`, `A<>B`, `A<=0.5`, theory constants in place of the
variables equated to them) are read back into foilkit clauses by
`foil6_clauses`, so one scorer runs every system's program.
"""

from __future__ import annotations

import os
import re
import resource
import shutil
import signal
import subprocess
import tempfile
import threading
import time
from dataclasses import dataclass
from pathlib import Path

from foilkit.language.terms import Atom, Clause, Const, Literal, Var
from foilkit.learning.task import Task

CACHE = Path(os.environ.get("FOILKIT_PEERS", "~/.cache/foilkit-peers")).expanduser()
#: Address space of every measured child: a runaway learner fails alone.
MEMORY_CAP = 6_000_000_000

_SHAR_START = re.compile(r"""^sed 's/\^@//' > "([^"/]+)" <<'(@//E\*O\*F [^']+//)'$""")


def unpack_shar(text: str, out: Path) -> list[str]:
    """Write the files of a `sed 's/^@//'` shell archive into `out`; their names.

    Each file sits between `sed 's/^@//' > "NAME" <<'@//E*O*F NAME//'` and the
    line `@//E*O*F NAME//`; one leading `@` is stripped from every line between.
    """
    out.mkdir(parents=True, exist_ok=True)
    lines = text.split("\n")
    names, i = [], 0
    while i < len(lines):
        start = _SHAR_START.match(lines[i])
        i += 1
        if not start:
            continue
        name, end = start.groups()
        body = []
        while i < len(lines) and lines[i] != end:
            body.append(lines[i][1:] if lines[i].startswith("@") else lines[i])
            i += 1
        if i == len(lines):
            raise ValueError(f"shell archive: {name} has no end line {end!r}")
        i += 1
        (out / name).write_text("\n".join(body) + "\n", encoding="latin-1")
        names.append(name)
    return names


def build_foil6(src: Path) -> Path:
    """Compile FOIL 6.4 in `src` (its unpacked sources); the binary's path."""
    sources = sorted(p.name for p in src.glob("*.c") if p.name != "c4tofoil.c")
    if not sources:
        raise FileNotFoundError(f"{src}: no FOIL 6 sources (*.c)")
    binary = src / "foil"
    cmd = ["gcc", "-O2", "-fcommon", "-include", "stdlib.h", "-include", "string.h",
           "-include", "unistd.h", "-o", "foil", *sources, "-lm"]
    subprocess.run(cmd, cwd=src, check=True, capture_output=True)
    return binary


def find_foil6(binary: str | None = None, src: str | None = None) -> Path:
    """The FOIL 6 binary: given, built from `src`, or built in the cache from the
    cached sources or the cached `foil6.sh`."""
    if binary:
        return Path(binary)
    folder = Path(src) if src else CACHE / "foil6"
    if (folder / "foil").is_file():
        return folder / "foil"
    if not src and not (folder / "main.c").is_file():
        shar = CACHE / "foil6.sh"
        if not shar.is_file():
            raise FileNotFoundError(
                f"no FOIL 6: put foil6.sh (from github.com/rainoftime/SpeedyFOIL) at {shar}, "
                "or give --foil6-src DIR or --foil6 BINARY"
            )
        unpack_shar(shar.read_text(encoding="latin-1"), folder)
    return build_foil6(folder)


# -- running a child ------------------------------------------------------------


@dataclass
class Run:
    """A finished child process: its output and what it cost."""

    stdout: str
    stderr: str
    returncode: int
    cpu: float  # user + system seconds of the whole process
    rss_mb: float  # peak resident set size
    timed_out: bool
    wall: float

    @property
    def failure(self) -> str | None:
        if self.timed_out:
            return "timeout"
        if "MemoryError" in self.stderr:
            return "out of memory"
        if self.returncode < 0 or self.returncode > 128:
            signum = -self.returncode if self.returncode < 0 else self.returncode - 128
            return f"killed (signal {signum})"
        if self.returncode != 0:
            return f"exit {self.returncode}"
        return None


def _limit_memory() -> None:
    resource.setrlimit(resource.RLIMIT_AS, (MEMORY_CAP, MEMORY_CAP))


# A child forked from this (large) Python process inherits its RSS high-water mark,
# which survives exec; GNU time, itself small, forks the command afresh and reports
# the command's own figures.
GNU_TIME = shutil.which("time") or ("/usr/bin/time" if Path("/usr/bin/time").exists() else None)


def under_gnu_time(cmd: list[str], usage_path: str) -> list[str]:
    """`cmd` run by GNU time writing its peak RSS to `usage_path`, when GNU time is here."""
    return [GNU_TIME, "-f", "%M", "-o", usage_path, *cmd] if GNU_TIME else cmd


def gnu_time_peak(noted: str, maxrss_kb: int) -> float:
    """Peak RSS in MB: GNU time's figure in `noted`, else wait4's `maxrss_kb`."""
    measured = noted.split()
    # GNU time notes a non-zero exit on a line of its own before the figure.
    if measured and measured[-1].isdigit():
        return int(measured[-1]) / 1024
    return maxrss_kb / 1024


def run(cmd: list[str], *, timeout: float, stdin: Path | None = None, cwd: Path | None = None,
        env: dict | None = None) -> Run:
    """Run `cmd` to its end or `timeout` wall seconds, with its CPU and peak RSS."""
    with tempfile.TemporaryFile() as out, tempfile.TemporaryFile() as err, \
            tempfile.NamedTemporaryFile(mode="r", suffix=".time") as usage_file:
        cmd = under_gnu_time(cmd, usage_file.name)
        fin = open(stdin, "rb") if stdin else subprocess.DEVNULL  # noqa: SIM115
        start = time.perf_counter()
        try:
            child = subprocess.Popen(cmd, stdin=fin, stdout=out, stderr=err, cwd=cwd, env=env,
                                     start_new_session=True, preexec_fn=_limit_memory)
        finally:
            if stdin:
                fin.close()
        killed = threading.Event()

        def kill() -> None:
            killed.set()
            try:
                os.killpg(child.pid, signal.SIGKILL)
            except ProcessLookupError:
                pass

        timer = threading.Timer(timeout, kill)
        timer.start()
        try:
            _, status, usage = os.wait4(child.pid, 0)
        finally:
            timer.cancel()
        child.returncode = os.waitstatus_to_exitcode(status)
        wall = time.perf_counter() - start
        out.seek(0)
        err.seek(0)
        # CPU from wait4 (microseconds; it includes what GNU time waited for), the peak
        # RSS from GNU time, which has the command's own.
        cpu = usage.ru_utime + usage.ru_stime
        rss = gnu_time_peak(usage_file.read(), usage.ru_maxrss)
        return Run(
            out.read().decode("utf-8", "replace"),
            err.read().decode("utf-8", "replace"),
            child.returncode,
            cpu,
            rss,
            killed.is_set(),
            wall,
        )


# -- FOIL 6 ---------------------------------------------------------------------

_TUPLE_LIMIT = "exceeds tuple limit"
#: FOIL 6's own -m for tasks over its default 100,000 tuples (imdb-sized).
LARGE_TUPLES = 300_000


def run_foil6(binary: Path, d_file: Path, timeout: float) -> tuple[Run, list[str]]:
    """FOIL 6 with its defaults on `d_file`; rerun with `-m 300000` when it stops at its
    tuple limit. The run and the options it needed."""
    options: list[str] = []
    result = run([str(binary), "-v0"], stdin=d_file, timeout=timeout)
    if _TUPLE_LIMIT in result.stdout:
        options = ["-m", str(LARGE_TUPLES)]
        result = run([str(binary), "-v0", *options], stdin=d_file, timeout=timeout)
    return result, options


_SECTION = re.compile(r"^-{10}\n(.+):\n", re.M)


def foil6_definitions(output: str) -> dict[str, list[str]]:
    """The clauses FOIL 6 printed, per target relation name (as printed)."""
    out: dict[str, list[str]] = {}
    marks = list(_SECTION.finditer(output))
    for n, mark in enumerate(marks):
        end = marks[n + 1].start() if n + 1 < len(marks) else len(output)
        body = output[mark.end() : end]
        name = mark.group(1)
        out[name] = [
            line.strip() for line in body.splitlines()
            if line.startswith(f"{name}(") and line.rstrip().endswith(".")
        ]
    return out


_FOIL_VAR = re.compile(r"[A-Z]{1,2}\Z")
_UNBOUND = re.compile(r"_\d+\Z")
_COMPARISON = re.compile(r"(.+?)(<>|<=|>|=)(.+)\Z")
_OPS = {"<>": "\\=", "<=": "=<", ">": ">", "=": "="}
_NUMBER = re.compile(r"[-+]?(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?\Z")


def _head_var(i: int) -> str:
    """FOIL 6's name of variable i (1-based): A..Z, then AA, AB, ..."""
    if i <= 26:
        return chr(ord("A") + i - 1)
    return chr(ord("A") + (i - 27) // 26) + chr(ord("A") + (i - 27) % 26)


class Untranslatable(ValueError):
    """A printed FOIL 6 clause with a token that is neither a variable nor a constant."""


def foil6_clauses(lines: list[str], task: Task) -> list[Clause]:
    """FOIL 6's printed clauses for `task.target` as foilkit clauses.

    Tokens are FOIL 6's variable names (A, B, ..., AA; `_1` inside a negated
    literal), the task's constants as FOIL 6 prints them, or numbers
    (thresholds). The `_k` of one negated literal are its own variables.
    """
    constants = _constant_names(task)
    return [_clause(line, task, constants, n) for n, line in enumerate(lines)]


def _constant_names(task: Task) -> dict[str, object]:
    names: dict[str, object] = {}
    fb = task.background
    for key in fb.predicates():
        for row in fb.relation(*key).tolist():
            for v in fb.symbols.values(row):
                names.setdefault(str(v), v)
    for examples in (task.pos, task.neg or (), task.test_pos or (), task.test_neg or ()):
        for e in examples:
            for v in e:
                names.setdefault(str(v), v)
    for values in (task.domains or {}).values():
        for v in values:
            names.setdefault(str(v), v)
    return names


def _clause(line: str, task: Task, constants: dict, n: int) -> Clause:
    text = line.rstrip().rstrip(".")
    head_text, _, body_text = text.partition(" :- ")
    name, args = _split_atom(head_text, line)
    if name != task.target or len(args) != task.arity:
        raise Untranslatable(f"not a clause for {task.target}/{task.arity}: {line!r}")
    head_vars = {_head_var(i + 1) for i in range(task.arity)}

    def term(token: str, where: int) -> Var | Const:
        if _UNBOUND.match(token):
            return Var(f"U{where}{token}")
        if _FOIL_VAR.match(token) and (token in head_vars or token not in constants):
            return Var(token)
        if token in constants:
            return Const(constants[token])
        if _NUMBER.match(token):
            value = float(token)
            return Const(int(value) if value.is_integer() and "." not in token else value)
        raise Untranslatable(f"unknown token {token!r} in {line!r}")

    head = Atom(task.target, tuple(term(a, 0) for a in args))
    body = []
    for i, lit in enumerate(body_text.split(", ") if body_text else ()):
        negated = lit.startswith("not(") and lit.endswith(")")
        inner = lit[4:-1] if negated else lit
        if "(" in inner:
            pred, largs = _split_atom(inner, line)
            atom = Atom(pred, tuple(term(a, i + 1) for a in largs))
        else:
            comparison = _COMPARISON.match(inner)
            if not comparison:
                raise Untranslatable(f"unknown literal {lit!r} in {line!r}")
            left, op, right = comparison.groups()
            atom = Atom(_OPS[op], (term(left, i + 1), term(right, i + 1)))
        body.append(Literal(atom, negated))
    return Clause(head, tuple(body))


def _split_atom(text: str, line: str) -> tuple[str, list[str]]:
    name, paren, rest = text.partition("(")
    if not paren or not rest.endswith(")"):
        raise Untranslatable(f"not an atom {text!r} in {line!r}")
    return name, rest[:-1].split(",")
