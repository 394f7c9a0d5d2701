"""Values as they appear in error messages and warnings: points, short excerpts of the input,
and the stack level that makes a warning point at the user's code."""

from __future__ import annotations

import json
import sys

import numpy as np

__all__ = ["pt", "short", "caller_level"]


def pt(p) -> str:
    """A point as '(x, y)' with 12 significant digits."""
    return f"({p[0]:.12g}, {p[1]:.12g})"


def short(value) -> str:
    """``value`` as JSON (an array as its repr), cut to 60 characters."""
    text = json.dumps(value, default=str) if not isinstance(value, np.ndarray) else repr(value)
    return text if len(text) <= 60 else text[:57] + "..."


def caller_level() -> int:
    """The ``warnings.warn`` stacklevel, called from the warning function, of its first caller
    outside the autoquad package (so the warning names the user's line)."""
    frame, level = sys._getframe(1), 1
    while frame is not None and frame.f_globals.get("__name__", "").split(".")[0] == "autoquad":
        frame, level = frame.f_back, level + 1
    return level
