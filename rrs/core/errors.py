"""The toolkit's one exception root.

Every error the toolkit raises on purpose derives from :class:`RainError`, so a
caller can catch the toolkit's own failures without hiding programming errors.
Messages name the offending file, episode, frame or feature and, where the input
was one of a fixed set, list the valid choices.
"""

from __future__ import annotations

from collections.abc import Iterable


class RainError(Exception):
    """Root of every error the RAIN data engine raises deliberately."""


class ConfigError(RainError, ValueError):
    """An option or configuration field has an invalid value."""


class DatasetError(RainError):
    """A dataset on disk is missing, malformed or violates the data contract."""


class DependencyError(RainError, ImportError):
    """An optional dependency is not installed."""


def choice_error(name: str, value: object, choices: Iterable[object]) -> ConfigError:
    """Build a :class:`ConfigError` for a value outside a fixed set of choices.

    Args:
        name: The option or field name, as the user wrote it.
        value: The rejected value.
        choices: The valid values.

    Returns:
        The error, ready to raise; its message lists the valid choices.
    """
    valid = ", ".join(repr(c) for c in choices)
    return ConfigError(f"{name}={value!r} is not valid; choose one of: {valid}")


class EmptyOutputError(RainError):
    """A run worked but produced nothing (e.g. 0 label sets); the CLIs exit with code 3.

    The message says why in one line, and what to pass to change it.
    """


class Interrupted(BaseException):  # noqa: N818  (a signal, not an error)
    """SIGINT or SIGTERM arrived; raised by the signal handler of :mod:`rrs.cli.signals`.

    A ``BaseException`` like ``KeyboardInterrupt``, so ``except Exception`` never swallows
    it and every ``finally`` (temporary output folders) runs on the way out.

    Attributes:
        signum: The signal number.
        exit_code: ``128 + signum``: 130 for SIGINT, 143 for SIGTERM.
    """

    def __init__(self, signum: int, name: str) -> None:
        super().__init__(f"interrupted by {name}")
        self.signum = signum
        self.name = name
        self.exit_code = 128 + signum
