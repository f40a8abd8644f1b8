"""Helpers shared by subcommands: progress lines, number-or-file options."""

from __future__ import annotations

import math
import sys
import time
from pathlib import Path


class Progress:
    """Stage lines on stderr with elapsed time, silent with ``--quiet``."""

    def __init__(self, command: str, quiet: bool = False):
        self.command, self.quiet, self.t0 = command, quiet, time.perf_counter()

    def __call__(self, message: str) -> None:
        """Print ``message`` with the seconds since the command started (unless quiet)."""
        if not self.quiet:
            print(f"[{time.perf_counter() - self.t0:6.2f}s] {message}", file=sys.stderr, flush=True)


def number_or_path(text: str) -> float | Path:
    """An option that is a number or a file: the float when it parses, else the path."""
    try:
        return float(text)
    except ValueError:
        return Path(text)


def json_safe(value):
    """``value`` with every non-finite float replaced by None (JSON has no NaN or Infinity)."""
    if isinstance(value, float):
        return value if math.isfinite(value) else None
    if isinstance(value, dict):
        return {k: json_safe(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [json_safe(v) for v in value]
    return value
