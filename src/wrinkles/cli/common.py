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


ALLOW_OUTSIDE_HELP = (
    "read buffers and images a uri places outside the asset's folder (absolute or ../ paths); only for assets you trust"
)


def add_character_args(p, character_help: str) -> None:
    """The character, ``--allow-outside-uris`` and ``--poses`` (optional for an exported glb)."""
    p.add_argument("character", metavar="CHARACTER", help=character_help)
    p.add_argument("--allow-outside-uris", action="store_true", help=ALLOW_OUTSIDE_HELP)
    p.add_argument(
        "--poses",
        metavar="POSES",
        help="poses file (JSON, docs/reference/formats.md); default: the one an exported glb carries",
    )


def add_rig_args(p) -> None:
    """The wrinkle rig's settings: head bone, bone position, Eq. 5 mode, curve."""
    from .. import choices

    p.add_argument(
        "--head-bone", metavar="NAME", help="bone whose frame positions are taken in (default: found by name)"
    )
    p.add_argument(
        "--bone-position", choices=choices.BONE_POSITIONS, help="a bone's position: joint origin (paper) or tail"
    )
    p.add_argument(
        "--mode",
        choices=choices.COEFFICIENT_MODES,
        default="paper",
        help="Eq. 5 as in the paper (default), or weighted",
    )
    p.add_argument(
        "--curve",
        default=None,
        metavar="NAME|FILE",
        help="modulation curve: " + ", ".join(choices.CURVES) + " or a JSON table (default theta, Eq. 6)",
    )
