"""What the figure scripts share (``base_slope_figure.py``, ``false_detail_figure.py`` and the others): the output
path argument and a labelled tile. A helper, not a benchmark."""

from __future__ import annotations

import argparse
from pathlib import Path

import cv2
import numpy as np

DOCS = Path(__file__).resolve().parents[1] / "docs"


def output_path(doc: str, default: Path) -> Path:
    """The figure's path from the command line (``OUT.png``, default ``default``)."""
    ap = argparse.ArgumentParser(description=doc.splitlines()[0])
    ap.add_argument("out", nargs="?", type=Path, default=default, metavar="OUT.png", help="default: docs/")
    return ap.parse_args().out


def labelled_tile(image: np.ndarray, label: str, *, strip: int = 0, scale: float = 0.6) -> np.ndarray:
    """``image`` (uint8, grey or RGB) as an RGB tile with ``label`` at its top left (over a black
    strip ``strip`` px high, if any; text ``scale`` as OpenCV's) and a 4 px gap on its right."""
    tile = cv2.cvtColor(image, cv2.COLOR_GRAY2RGB) if image.ndim == 2 else np.ascontiguousarray(image[..., :3])
    tile = np.pad(tile, ((strip, 0), (0, 0), (0, 0)))
    cv2.putText(tile, label, (8, 22), cv2.FONT_HERSHEY_SIMPLEX, scale, (255, 200, 0), 1, cv2.LINE_AA)
    return np.pad(tile, ((0, 0), (0, 4), (0, 0)))
