"""Exceptions raised by the GINO core.

Every message is meant for a surveyor: it names the file, line and column or the
argument, says what was found and what was expected.  The core never prints or exits;
the CLI and the GUI turn these exceptions into a one-line reason or a message box.
"""

from __future__ import annotations


class GinoError(Exception):
    """Base class of every error the GINO core raises on purpose."""


class InputError(GinoError, ValueError):
    """An argument of a public function has the wrong shape, unit or value."""


class FileFormatError(GinoError, ValueError):
    """A file could not be read as the format it claims to be.

    Parameters
    ----------
    message : str
        What was found and what was expected.
    path : str, optional
        The file.
    line : int, optional
        1-based line number (or record number for binary files).
    column : int, optional
        1-based column number.
    """

    def __init__(self, message: str, path: str | None = None, line: int | None = None,
                 column: int | None = None):
        self.path = None if path is None else str(path)
        self.line = line
        self.column = column
        where = ""
        if self.path is not None:
            where = self.path
            if line is not None:
                where += f":{line}"
                if column is not None:
                    where += f":{column}"
            where += ": "
        super().__init__(where + message)
        self.reason = message


class RunFileError(GinoError, ValueError):
    """The run file (TOML) is invalid; the message names the key."""


class AlignmentError(GinoError, RuntimeError):
    """Alignment could not produce a trustworthy initial state."""


class ProcessingError(GinoError, RuntimeError):
    """Processing failed for a reason that is not an input error."""


class Cancelled(GinoError):
    """The user asked a long computation to stop (``should_stop()`` returned True)."""
