"""Typed errors. Each subclasses a builtin so callers can catch them the usual way;
the CLI turns them into one line on stderr and exit code 2."""
from __future__ import annotations


class LieReduceError(Exception):
    """Base of every error lie_reduce raises on purpose (never raised directly)."""


class SpecError(LieReduceError, ValueError):
    """A task spec is malformed.

    Parameters
    ----------
    message : str
        What is wrong and, where possible, how to fix it.
    file : str, optional
        The spec's file name (or ``<string>``).
    field : str, optional
        The dotted field, e.g. ``system.inputs.w``.
    line : int, optional
        1-based line in the file, where YAML gives it.
    """

    def __init__(self, message: str, *, file: str | None = None, field: str | None = None,
                 line: int | None = None):
        self.message = message
        self.file = file
        self.field = field
        self.line = line
        super().__init__(self.one_line())

    def one_line(self) -> str:
        place = ""
        if self.file:
            place = f"{self.file}:{self.line}: " if self.line else f"{self.file}: "
        field = f"{self.field}: " if self.field else ""
        return f"{place}{field}{self.message}"

    def located(self, *, file: str | None = None, field: str | None = None,
                line: int | None = None) -> "SpecError":
        """The same error with missing location parts filled in."""
        return type(self)(self.message, file=self.file or file, field=self.field or field,
                         line=self.line or line)


def reject_unknown(mapping, known, *, file: str | None = None, field: str | None = None):
    """Raise a :class:`SpecError` naming the keys of ``mapping`` that are not in ``known``.

    >>> reject_unknown({"runs": 3, "rns": 4}, ("runs", "seed"), field="study.grid")
    Traceback (most recent call last):
    ...
    lie_reduce.errors.SpecError: study.grid: unknown field(s) rns (known: runs, seed)
    """
    bad = set(mapping) - set(known)
    if bad:
        raise SpecError(f"unknown field(s) {', '.join(sorted(bad))} (known: "
                        f"{', '.join(known)})", file=file, field=field)


class GroupError(LieReduceError, ValueError):
    """A group operation got an argument of the wrong shape or an unknown group name."""


class OutputError(LieReduceError, OSError):
    """An output file could not be written (nothing is left half written)."""
