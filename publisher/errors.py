"""The errors the tool reports to users, one class per exit code.

Library code raises these with a message that names the file and the field (or row, element, rule);
the CLI prints ``publisher: error: <message>`` and exits with the class's ``exit_code``. Anything else
that escapes is a bug (exit code 1, traceback with ``--traceback``).
"""

from __future__ import annotations

from enum import IntEnum
from pathlib import Path

__all__ = ["ExitStatus", "PublisherError", "InputError", "ConfigError", "StageError", "OutputError",
           "PublisherWarning"]


class ExitStatus(IntEnum):
    """The process exit codes of every command (``publisher`` and ``build-all``'s children alike)."""

    SUCCESS = 0
    BUG = 1
    """An unexpected exception: a bug (the traceback with ``--traceback``)."""
    BAD_INPUT = 2
    """A scan file or the project file (or a command-line value) is invalid."""
    STAGE_FAILED = 3
    """A stage could not produce a usable result; ``build-all``: an object failed."""
    OUTPUT_FAILED = 4
    """The output folder cannot be written."""
    VERIFY_DIFFERS = 5
    """``verify``: the folder does not match its manifest."""
    INTERRUPTED = 130
    """Ctrl-C or SIGTERM (128 + SIGINT, as shells report it)."""


class PublisherError(Exception):
    """Base class: a failure we can explain in one line."""

    exit_code = ExitStatus.BUG

    def __init__(self, message: str, *, path: str | Path | None = None, where: str | None = None):
        self.path = None if path is None else Path(path)
        self.where = where
        self.message = message
        super().__init__(self.__str__())

    def __str__(self) -> str:
        head = ""
        if self.path is not None:
            head = f"{self.path}"
            if self.where:
                head += f": {self.where}"
            head += ": "
        elif self.where:
            head = f"{self.where}: "
        return head + self.message


class InputError(PublisherError):
    """An input file is missing, unreadable, corrupt, empty or unusable (exit code 2)."""

    exit_code = ExitStatus.BAD_INPUT


class ConfigError(PublisherError):
    """A project file or command-line value is invalid; ``where`` is the dotted field (exit code 2)."""

    exit_code = ExitStatus.BAD_INPUT


class StageError(PublisherError):
    """A processing stage could not produce a usable result from valid input (exit code 3)."""

    exit_code = ExitStatus.STAGE_FAILED


class OutputError(PublisherError):
    """The output folder cannot be written: permissions, full disk, a file in the way (exit code 4)."""

    exit_code = ExitStatus.OUTPUT_FAILED


class PublisherWarning(UserWarning):
    """Something the build can still get right, but the user should know (printed as one line)."""
