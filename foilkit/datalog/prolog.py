"""A bridge to SWI-Prolog for background predicates only Prolog can run.

One persistent `swipl` child process (foilkit/prolog_server.pl) answers
batches of calls: the input arguments of many bindings go out in one
request, the output tuples of every answer come back as one line of JSON per
input. Why a child process and not an embedded engine: it needs nothing but
Debian's `swi-prolog-nox` (9.0 works; janus-swi needs 9.1), a Prolog crash or
stack overflow cannot take Python down, and on a batch of 10k bound inputs it
answers as fast as pyswip (bench/prolog_bridge.py measures both).

Every call has a time and an answer budget. A call over budget (or raising an
error, or leaving an output unbound) counts as a failure; the first such
call of each predicate gives a `PrologWarning` naming it, and
`Prolog.overruns` counts them all.

    >>> from foilkit.datalog.prolog import Prolog, prolog_available
    >>> if prolog_available():
    ...     with Prolog() as engine:
    ...         engine.call("succ", 2, (0,), [(1,), (41,)])
    ... else:
    ...     [[(2,)], [(42,)]]
    [[(2,)], [(42,)]]
"""

from __future__ import annotations

import json
import os
import selectors
import shutil
import subprocess
import tempfile
import time
import warnings
from collections import Counter
from collections.abc import Sequence
from pathlib import Path

from ..errors import FoilkitError
from ..language.terms import Compound, Const, ListTerm, Value, format_number, quote_atom

__all__ = ["Prolog", "PrologError", "PrologWarning", "prolog_available", "value_text"]

_SERVER = Path(__file__).with_name("prolog_server.pl")
# Inputs sent in one request: bounds the size of a request and of its reply.
_CHUNK = 2000
# Seconds the child may take beyond the calls' own budgets before it is restarted.
_SLACK = 10.0


class PrologError(FoilkitError):
    """SWI-Prolog is missing, or refused a program or a request."""


class PrologWarning(UserWarning):
    """A Prolog call went over its budget (or failed with an error) and counted as false."""


def find_swipl() -> str | None:
    """Path of the `swipl` executable, or None.

    `$FOILKIT_SWIPL` names it; set but empty, it disables Prolog.
    """
    if "FOILKIT_SWIPL" in os.environ:
        return os.environ["FOILKIT_SWIPL"] or None
    return shutil.which("swipl")


def prolog_available() -> bool:
    """Is there an SWI-Prolog to run background predicates with?"""
    return find_swipl() is not None


def value_text(value: Value) -> str:
    """A value as Prolog text."""
    if isinstance(value, str):
        return quote_atom(value)
    if isinstance(value, int | float):
        return format_number(value)
    return str(value)


def _term(data: object):
    """A term from the server's JSON (see prolog_server.pl)."""
    if isinstance(data, str | int | float) and not isinstance(data, bool):
        return Const(data)
    if isinstance(data, list):
        return ListTerm(tuple(map(_term, data)))
    if isinstance(data, dict) and len(data) == 1:
        ((functor, args),) = data.items()
        if functor == "[|]" and len(args) == 2:
            head, tail = _term(args[0]), _term(args[1])
            if isinstance(tail, ListTerm):
                return ListTerm((head, *tail.items), tail.tail)
            return ListTerm((head,), tail)
        return Compound(functor, tuple(map(_term, args)))
    raise PrologError(f"unexpected answer from Prolog: {data!r}")


def _value(data: object) -> Value:
    if isinstance(data, str | int | float) and not isinstance(data, bool):
        return data
    return _term(data)


class Prolog:
    """A persistent SWI-Prolog child process.

    `time_limit` (seconds) and `max_answers` bound every single call.
    """

    def __init__(
        self,
        *,
        time_limit: float = 2.0,
        max_answers: int = 10_000,
        executable: str | None = None,
    ) -> None:
        if time_limit <= 0 or max_answers < 1:
            raise ValueError("time_limit must be positive and max_answers at least 1")
        self.time_limit = float(time_limit)
        self.max_answers = int(max_answers)
        self.executable = executable or find_swipl()
        if self.executable is None:
            raise PrologError(
                "this background needs SWI-Prolog, which is not installed: install it "
                "(Debian/Ubuntu: apt-get install swi-prolog-nox) or set FOILKIT_SWIPL "
                "to its swipl executable"
            )
        self.overruns: Counter[tuple[str, str]] = Counter()
        self._loaded: list[Path] = []
        self._temporary: list[str] = []
        self._proc: subprocess.Popen | None = None
        self._buffer = b""
        self._stderr = tempfile.TemporaryFile()
        self._start()

    # -- the child process ------------------------------------------------------

    def _start(self) -> None:
        try:
            self._proc = subprocess.Popen(
                [self.executable, "-q", "--no-signals", "--no-tty", "-g", "main", "-t", "halt",
                 str(_SERVER)],
                stdin=subprocess.PIPE,
                stdout=subprocess.PIPE,
                stderr=self._stderr,
            )
        except OSError as err:
            raise PrologError(f"cannot start SWI-Prolog ({self.executable}): {err}") from None
        self._buffer = b""
        for path in self._loaded:
            self._load(path)

    def close(self) -> None:
        """Stop the child process (and remove the files `load_text` wrote)."""
        for tmp in self._temporary:
            Path(tmp).unlink(missing_ok=True)
        self._temporary.clear()
        proc, self._proc = self._proc, None
        if proc is None:
            return
        try:
            proc.stdin.write(b"halt.\n")
            proc.stdin.close()
            proc.wait(timeout=5)
        except (OSError, subprocess.TimeoutExpired):
            proc.kill()
            proc.wait()
        proc.stdout.close()

    def __enter__(self) -> Prolog:
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def __del__(self) -> None:
        try:
            self.close()
        except Exception:  # noqa: BLE001 - never raise from a finaliser
            pass

    def _send(self, text: str) -> None:
        try:
            self._proc.stdin.write(text.encode("utf-8"))
            self._proc.stdin.flush()
        except (OSError, AttributeError):
            raise PrologError(f"SWI-Prolog stopped: {self._last_error()}") from None

    def _last_error(self) -> str:
        self._stderr.seek(0)
        lines = self._stderr.read().decode("utf-8", "replace").strip().splitlines()
        return lines[-1] if lines else "no message"

    def _line(self, deadline: float) -> bytes | None:
        """The next reply line, or None when none came before `deadline`."""
        out = self._proc.stdout
        with selectors.DefaultSelector() as sel:
            sel.register(out, selectors.EVENT_READ)
            while b"\n" not in self._buffer:
                left = deadline - time.monotonic()
                if left <= 0 or not sel.select(left):
                    return None
                chunk = os.read(out.fileno(), 1 << 16)
                if not chunk:
                    raise PrologError(f"SWI-Prolog stopped: {self._last_error()}")
                self._buffer += chunk
        line, _, self._buffer = self._buffer.partition(b"\n")
        return line

    def _restart(self) -> None:
        proc, self._proc = self._proc, None
        if proc is not None:
            proc.kill()
            proc.wait()
            proc.stdout.close()
        self._start()

    # -- requests ---------------------------------------------------------------

    def load(self, path: str | os.PathLike) -> list[str]:
        """Consult a Prolog file; the errors and warnings it printed, one line each.

        As in Prolog, a clause that cannot be loaded (a syntax error, a built-in
        predicate redefined) is skipped, the rest loaded.
        """
        path = Path(path).resolve()
        messages = self._load(path)
        self._loaded.append(path)
        return messages

    def _load(self, path: Path) -> list[str]:
        self._send(f"load({value_text(str(path))}).\n")
        line = self._line(time.monotonic() + 60 + _SLACK)
        if line is None:
            self._restart()
            raise PrologError(f"{path}: SWI-Prolog did not finish loading it within 60 s")
        data = json.loads(line)
        if "failed" in data:
            raise PrologError(f"{path}: SWI-Prolog cannot load it: {data['failed']}")
        return [" ".join(m.split()) for m in data["loaded"]]

    def defined(self, keys: Sequence[tuple[str, int]]) -> list[bool]:
        """Which predicates Prolog can call: loaded, built in, or autoloadable."""
        if not keys:
            return []
        self._send(f"defined([{','.join(f'{quote_atom(n)}/{a}' for n, a in keys)}]).\n")
        line = self._line(time.monotonic() + 60 + _SLACK)
        if line is None:
            self._restart()
            raise PrologError("SWI-Prolog did not answer which predicates it defines")
        data = json.loads(line)
        if isinstance(data, dict):
            raise PrologError(f"SWI-Prolog cannot tell which predicates it defines: {data}")
        return [bool(flag) for flag in data]

    def load_text(self, text: str, name: str = "background") -> list[str]:
        """Consult Prolog text (kept in a temporary file for restarts)."""
        fd, tmp = tempfile.mkstemp(prefix="foilkit-", suffix=".pl")
        with os.fdopen(fd, "w", encoding="utf-8") as fh:
            fh.write(text)
        self._temporary.append(tmp)
        try:
            return [m.replace(tmp, name) for m in self.load(tmp)]
        except PrologError as err:
            raise PrologError(str(err).replace(tmp, name)) from None

    def call(
        self,
        name: str,
        arity: int,
        inputs: Sequence[int],
        rows: Sequence[Sequence[Value]],
    ) -> list[list[tuple[Value, ...]]]:
        """The output tuples of `name/arity` for each row of input values.

        `inputs` are the 0-based positions the rows bind; the outputs are the
        other positions in order. A call over budget gives no answers.
        """
        ins = sorted(set(inputs))
        if ins != list(inputs) or any(not 0 <= i < arity for i in ins):
            raise ValueError(f"inputs of {name}/{arity} must be increasing positions, not {inputs}")
        out: list[list[tuple[Value, ...]]] = []
        for lo in range(0, len(rows), _CHUNK):
            out.extend(self._call_chunk(name, arity, ins, rows[lo : lo + _CHUNK]))
        return out

    def _call_chunk(self, name, arity, ins, rows) -> list[list[tuple[Value, ...]]]:
        args = ",".join("[" + ",".join(map(value_text, row)) + "]" for row in rows)
        positions = ",".join(str(i + 1) for i in ins)
        self._send(
            f"call({quote_atom(name)},{arity},[{positions}],{self.time_limit!r},"
            f"{self.max_answers},[{args}]).\n"
        )
        deadline = time.monotonic() + len(rows) * self.time_limit + _SLACK
        out = []
        while True:
            line = self._line(deadline)
            if line is None:
                self._restart()
                self._overrun(name, arity, "time", len(rows) - len(out))
                return out + [[] for _ in range(len(rows) - len(out))]
            data = json.loads(line)
            if data == "end":
                return out
            if isinstance(data, dict) and "failed" in data:
                raise PrologError(
                    f"SWI-Prolog failed on a call of {name}/{arity}: {data['failed']}"
                )
            if isinstance(data, dict):
                self._overrun(name, arity, data.get("over") or "error", 1, data.get("error"))
                out.append([])
            else:
                out.append([tuple(map(_value, answer)) for answer in data])

    def _overrun(self, name: str, arity: int, kind: str, n: int, detail: str | None = None) -> None:
        key = (f"{name}/{arity}", kind)
        first = key not in self.overruns
        self.overruns[key] += n
        if not first:
            return
        what = {
            "time": f"ran past its time budget of {self.time_limit:g} s",
            "answers": f"had more than {self.max_answers} answers",
            "nonground": "left an output argument unbound",
        }.get(kind, f"raised an error ({' '.join((detail or '').split())[:200]})")
        warnings.warn(
            f"Prolog call of {key[0]} {what}; such calls count as false",
            PrologWarning,
            stacklevel=4,
        )

