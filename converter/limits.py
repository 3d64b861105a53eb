"""Size limits of one realisation: checked from the plan, before any large array is allocated.

The engine raises `LimitExceeded`; the CLI prints it as a one-line error and the server answers 413
naming the limit. The numbers themselves are the caller's (CLI defaults, server configuration).
"""

from __future__ import annotations


class LimitExceeded(ValueError):  # noqa: N818 - "exceeded" reads as the condition, like TimeoutExpired
    """A request is valid but bigger than a stated limit (name, limit, actual)."""

    def __init__(self, name: str, limit: float, actual: float, message: str, hint: str | None = None) -> None:
        super().__init__(message)
        self.name = name
        self.limit = limit
        self.actual = actual
        self.message = message
        self.hint = hint


# The highest output frame rate, for the CLI and the server alike (a server may configure less).
MAX_FPS = 120.0
