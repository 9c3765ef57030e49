"""Small input validators shared by the configuration classes (no torch)."""

from __future__ import annotations

from rrs.core.errors import ConfigError


def check_positive(name: str, value: float) -> None:
    """Raise :class:`ConfigError` naming ``name`` unless ``value > 0``."""
    if not value > 0:
        raise ConfigError(f"{name}={value!r} must be positive")


def check_range(name: str, value: float, low: float, high: float | None) -> None:
    """Raise :class:`ConfigError` naming ``name`` unless ``low <= value`` (and ``<= high``)."""
    if value < low or (high is not None and value > high):
        bound = f">= {low}" if high is None else f"in [{low}, {high}]"
        raise ConfigError(f"{name}={value!r} must be {bound}")


def check_probability(name: str, value: float) -> None:
    """Raise :class:`ConfigError` naming ``name`` unless ``0 <= value <= 1``."""
    check_range(name, value, 0.0, 1.0)
