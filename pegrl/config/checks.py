"""The one-line checks every recipe check is made of (`pegrl.config.validation`,
`pegrl.config.parts`): each raises a `PegrlError` that names the key and the value."""

from __future__ import annotations

import math
from collections.abc import Iterable

from pegrl.errors import PegrlError


def positive(items: dict[str, float]) -> None:
    """Every value finite and > 0, else a one-line `PegrlError` naming its key."""
    for key, value in items.items():
        if not (math.isfinite(value) and value > 0):
            raise PegrlError(f"{key} must be > 0, got {value}")


def at_least(items: dict[str, float], low: float) -> None:
    """Every value >= low."""
    for key, value in items.items():
        if not value >= low:
            raise PegrlError(f"{key} must be >= {low:g}, got {value}")


def within(key: str, value: float, low: float, high: float) -> None:
    """low <= value <= high."""
    if not low <= value <= high:
        raise PegrlError(f"{key} must be in [{low:g}, {high:g}], got {value}")


def one_of(key: str, value: str, allowed: Iterable[str]) -> None:
    """value is one of `allowed`."""
    allowed = tuple(allowed)
    if value not in allowed:
        raise PegrlError(f"{key} must be one of {', '.join(allowed)}, got {value!r}")
