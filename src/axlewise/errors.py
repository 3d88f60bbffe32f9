"""User-facing errors.

Every mistake a user can make in an input (a preset, a route file, a CLI option, an experiment
file) is reported as one :class:`InputError` that names the file, the line or field, the value
that was given and what is allowed. The CLI prints it without a traceback and exits with code 2.
"""

from __future__ import annotations

from pathlib import Path


class InputError(ValueError):
    """A bad user input, with enough context to fix it.

    Parameters
    ----------
    message
        What is wrong and what is allowed.
    source
        The file (or ``"--set"``, ``"option --mu"``, ...) the value came from.
    location
        The field path (``axles[1].drive.gear_ratio``) or column name.
    line
        1-based line number in ``source`` when known.
    value
        The offending value, shown with ``repr``.
    """

    def __init__(
        self,
        message: str,
        *,
        source: str | Path | None = None,
        location: str | None = None,
        line: int | None = None,
        value: object = ...,
    ) -> None:
        self.message = message
        self.source = None if source is None else str(source)
        self.location = location
        self.line = line
        self.value = value
        super().__init__(self.__str__())

    def __str__(self) -> str:
        where = []
        if self.source:
            where.append(self.source + (f":{self.line}" if self.line else ""))
        elif self.line:
            where.append(f"line {self.line}")
        if self.location:
            where.append(f"field '{self.location}'")
        head = ", ".join(where)
        val = "" if self.value is ... else f" (got {self.value!r})"
        return f"{head}: {self.message}{val}" if head else f"{self.message}{val}"


class SimulationError(RuntimeError):
    """A simulation could not proceed for a reason that is not a user input error."""
