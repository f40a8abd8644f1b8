"""The demo's figures laid out: labelled rows of renders, and the points that frame the face."""

from __future__ import annotations

import numpy as np

from ..acquisition.preview import side_by_side

FIGURE_SIZE = 448


def face_points(ch) -> np.ndarray:
    """The front of the head, for framing the figures."""
    p = ch.primitives[0].positions
    return p[(p[:, 2] > 0.02) & (p[:, 1] > -0.1)]


def label_grid(rows: list[list[tuple[str, np.ndarray]]]) -> np.ndarray:
    """Rows of labelled pictures, one under the other (white gaps)."""
    lines = [side_by_side(r, height=FIGURE_SIZE) for r in rows]
    w = max(x.shape[1] for x in lines)
    pad = [np.pad(x, ((0, 4), (0, w - x.shape[1]), (0, 0)), constant_values=255) for x in lines]
    return np.concatenate(pad, axis=0)[:-4]
