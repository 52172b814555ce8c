"""Exceptions of ductuav: one base class, config errors, convergence and output failures.

The command line maps them to exit codes: ConfigError 2 (bad input), every other DuctUAVError
1 (the computation or its output failed)."""


class DuctUAVError(Exception):
    """Base class of every error ductuav raises on purpose."""


class ConfigError(DuctUAVError, ValueError):
    """A file or argument holds a bad value; the message names the file, key and allowed range."""


class ConvergenceError(DuctUAVError, RuntimeError):
    """A solver did not converge. ``result`` holds the last iterate and residuals."""

    def __init__(self, message: str, result=None):
        super().__init__(message)
        self.result = result


class OutputError(DuctUAVError):
    """A result could not be written (disk full, permissions); the message names the path.
    The previous content of the output path is unchanged."""
