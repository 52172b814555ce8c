"""Exceptions of ductuav: one base class, config errors and convergence failures."""


class DuctUAVError(Exception):
    """Base class of every error ductuav raises on purpose."""


class ConfigError(DuctUAVError, ValueError):
    """A file or argument holds a bad value; the message names the file, key and allowed range."""


class ConvergenceError(DuctUAVError, RuntimeError):
    """A solver did not converge. ``result`` holds the last iterate and residuals."""

    def __init__(self, message: str, result=None):
        super().__init__(message)
        self.result = result
