"""Helpers shared by subcommands: progress lines, number-or-file options."""

from __future__ import annotations

import sys
import time
from pathlib import Path


class Progress:
    """Stage lines on stderr with elapsed time, silent with ``--quiet``."""

    def __init__(self, command: str, quiet: bool = False):
        self.command, self.quiet, self.t0 = command, quiet, time.perf_counter()

    def __call__(self, message: str) -> None:
        if not self.quiet:
            print(f"[{time.perf_counter() - self.t0:6.2f}s] {message}", file=sys.stderr, flush=True)


def number_or_path(text: str) -> float | Path:
    try:
        return float(text)
    except ValueError:
        return Path(text)
