"""Angular error of an acquisition against a ground-truth pair."""

from __future__ import annotations

import numpy as np

from .skin import SkinPair


def angular_error_deg(estimate: np.ndarray, truth: np.ndarray) -> np.ndarray:
    """Per-pixel angle between two unit normal fields, degrees."""
    d = np.clip(np.sum(estimate.astype(np.float64) * truth, axis=-1), -1.0, 1.0)
    return np.degrees(np.arccos(d))


def crease_error(pair: SkinPair, normals: np.ndarray, min_tilt_deg: float = 3.0, border: int = 16) -> float:
    """Mean angular error (degrees) over the crease pixels of ``pair``."""
    sel = pair.crease_pixels(min_tilt_deg, border)
    return float(angular_error_deg(normals, pair.true_normals)[sel].mean())
