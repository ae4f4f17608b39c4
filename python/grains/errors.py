"""Exceptions of the grains package. Every one carries grains' own one-line message."""


class GrainsError(Exception):
    """Base class of every error the package raises."""


class RunDirError(GrainsError):
    """A run or sweep directory that is missing, unfinished or damaged (grains.load, grains.load_sweep)."""


class LibraryError(GrainsError):
    """libgrains.so cannot be found or loaded, or is of an older API level (grains.run)."""


class RunError(GrainsError):
    """A run through libgrains.so that did not finish; ``status`` is the exit status of ``grains run``."""

    status = None

    def __init__(self, message, status=None):
        super().__init__(message)
        self.message = message
        if status is not None:
            self.status = status


class BadInputError(RunError, ValueError):
    """Status 2: a parameter, an impossible combination or an unusable directory; nothing was written."""

    status = 2


class RunFailedError(RunError, RuntimeError):
    """Status 1: a failure while running (a full disk, an inelastic collapse, ...)."""

    status = 1


class RunInterruptedError(RunError):
    """Status 3: interrupted by SIGINT/SIGTERM (Ctrl-C) with a checkpoint written; continue with grains.resume."""

    status = 3


def run_error(status, message):
    """The exception for a non-zero status of grains_api_run."""
    kinds = {1: RunFailedError, 2: BadInputError, 3: RunInterruptedError}
    kind = kinds.get(status, RunError)
    return kind(message or "grains run ended with status %d" % status, status)
