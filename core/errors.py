"""One error hierarchy for the whole project.

Every error a user can meet is a subclass of :class:`MPCStudioError`. Errors about input data name
the file, the line or column, what was expected and what was found, so the UI can show the
sentence as is (``str(err)``).
"""

from __future__ import annotations


class MPCStudioError(Exception):
    """Base of every error MPC Studio raises on purpose."""


class DataError(MPCStudioError):
    """Malformed or unusable input data.

    Parameters are optional; those given are woven into the message in a fixed order:
    ``<file>, line <line>, column '<column>': <message> (expected <expected>, found <found>)``.
    """

    def __init__(
        self,
        message: str,
        *,
        file: str | None = None,
        line: int | None = None,
        column: str | None = None,
        expected: str | None = None,
        found: str | None = None,
    ) -> None:
        self.message = message
        self.file = file
        self.line = line
        self.column = column
        self.expected = expected
        self.found = found
        super().__init__(self._compose())

    def _compose(self) -> str:
        where = []
        if self.file:
            where.append(str(self.file))
        if self.line is not None:
            where.append(f"line {self.line}")
        if self.column is not None:
            where.append(f"column '{self.column}'")
        text = (", ".join(where) + ": " if where else "") + self.message
        detail = []
        if self.expected is not None:
            detail.append(f"expected {self.expected}")
        if self.found is not None:
            detail.append(f"found {self.found}")
        if detail:
            text += " (" + ", ".join(detail) + ")"
        return text


class UnitError(DataError):
    """An unknown unit, or a unit of the wrong dimension for a quantity."""


class FMUError(MPCStudioError):
    """An FMU could not be inspected or simulated."""


class FMUArchiveError(FMUError):
    """The FMU archive is unsafe or malformed (not a zip, traversal, too large, bad XML...)."""


class FMUCrashError(FMUError):
    """The FMU's native code crashed the sandbox worker."""


class FMUTimeoutError(FMUError):
    """The FMU did not return within the wall-time limit."""


class FMUMemoryError(FMUError):
    """The FMU exceeded the memory limit of the sandbox worker."""


class ModelError(MPCStudioError):
    """An RC model is ill-defined (unknown node, missing parameter, bad value)."""


class EstimationError(MPCStudioError):
    """Parameter or state estimation failed or gave an untrustworthy model."""


class OptimizationError(MPCStudioError):
    """An optimal control problem could not be built or solved."""


class InfeasibleError(OptimizationError):
    """The problem has no solution; the message says which constraint cannot hold and when."""


class StoreError(MPCStudioError):
    """The run store cannot be opened or written."""


class StoreInUseError(StoreError):
    """The store file is locked by another process."""


class StoreCorruptError(StoreError):
    """The file is not an MPC Studio store, or it is damaged."""


class ScenarioError(MPCStudioError):
    """A Scenario is invalid or cannot be run."""


class PathError(DataError):
    """A path outside the allowed data roots, or a name that would become an unsafe path."""
