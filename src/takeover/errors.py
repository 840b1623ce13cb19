"""Exceptions with one-line, user-facing messages."""

__all__ = ["TakeoverError", "ConfigError", "InputFileError"]


class TakeoverError(Exception):
    """Base class for errors the CLI reports as one line with exit code 2."""


class ConfigError(TakeoverError):
    """A configuration file or field is malformed or out of range."""


class InputFileError(TakeoverError):
    """A data file (e.g. a measurement CSV) is malformed."""
