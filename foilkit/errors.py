"""The package's exceptions: every error a user can cause is one of these."""

from __future__ import annotations


class FoilkitError(Exception):
    """Base class of every error foilkit raises on purpose."""


class ParseError(FoilkitError):
    """Text that is not valid clause syntax.

    `str(err)` is `file:line:col: message` followed by the offending line and
    a caret under the column.
    """

    def __init__(
        self,
        message: str,
        *,
        line: int | None = None,
        column: int | None = None,
        source_line: str | None = None,
        filename: str | None = None,
        expected: tuple[str, ...] = (),
    ) -> None:
        self.message = message
        self.line = line
        self.column = column
        self.source_line = source_line
        self.filename = filename
        self.expected = expected
        super().__init__(self._render())

    @property
    def location(self) -> str:
        parts = [self.filename or "<text>"]
        if self.line is not None:
            parts.append(str(self.line))
            if self.column is not None:
                parts.append(str(self.column))
        return ":".join(parts)

    def _render(self) -> str:
        text = f"{self.location}: {self.message}"
        if self.source_line is not None and self.column is not None:
            text += f"\n    {self.source_line}\n    {' ' * (self.column - 1)}^"
        return text


class DatalogError(FoilkitError):
    """A program the Datalog evaluator refuses; `code` is a stable tag.

    Codes follow the datalog-conformance suite: `safety_violations`,
    `unbound_variable`, `cyclic_negation`, `arity_mismatch`, `unsupported_term`,
    `type_error`, `evaluation_error`; and foilkit's own `row_limit` (a derived
    relation over `evaluate`'s `max_rows`).
    """

    def __init__(self, message: str, *, code: str, rule: object | None = None) -> None:
        self.code = code
        self.rule = rule
        super().__init__(message)


class TaskError(FoilkitError):
    """A learning task that cannot be learned from as given."""


class FileError(FoilkitError):
    """A file that cannot be read or written (missing, not text, a directory,
    read-only); the message names the path as it was given."""
