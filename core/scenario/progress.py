"""Progress reports of a study: ``progress(fraction [1], message)`` callbacks and sub-ranges."""

from __future__ import annotations

from collections.abc import Callable

Progress = Callable[[float, str], None]


def noop(fraction: float, message: str) -> None:
    """A progress callback that ignores its reports."""
    return None


def scaled(progress: Progress, lo: float, hi: float) -> Progress:
    """``progress`` seen through a sub-range: a step's 0..1 becomes ``lo..hi`` [1]."""
    return lambda f, m: progress(lo + (hi - lo) * min(max(float(f), 0.0), 1.0), m)
