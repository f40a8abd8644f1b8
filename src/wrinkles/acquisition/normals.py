"""From the ratio image to normals (Eq. 2 and 3).

Convention: normals ``(H, W, 3)`` float32, unit, OpenGL tangent frame (x right, y up, z out).
"""

from __future__ import annotations

import cv2
import numpy as np

from ..conventions import image_to_normal_frame

SIGNS = {"valley": -1.0, "bulge": 1.0}


def gradient(image: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Central-difference gradient in the normal frame: ``(d/dx, d/dy_up)``."""
    gx = cv2.Sobel(image, cv2.CV_32F, 1, 0, ksize=1, scale=0.5, borderType=cv2.BORDER_REPLICATE)
    gy_down = cv2.Sobel(image, cv2.CV_32F, 0, 1, ksize=1, scale=0.5, borderType=cv2.BORDER_REPLICATE)
    return image_to_normal_frame(gx, gy_down)


def normals_from_ratio(
    ratio_tilt: np.ndarray,
    ratio_direction: np.ndarray | None = None,
    nz: float | np.ndarray = 1.0,
    sign: float = -1.0,
    gradient_floor: float = 1e-6,
) -> np.ndarray:
    """Normals from a ratio image.

    ``N'z = clamp(R * Nz, 0, 1)`` (Eq. 2 with the flash on the view axis) from ``ratio_tilt``;
    ``N'xy = sign * G * sqrt(1 - N'z^2)`` (Eq. 3) with ``G`` the unit gradient of
    ``ratio_direction`` (``ratio_tilt`` itself when None, as in the paper).

    Where the gradient is weak the azimuth is unreliable: the tilt is faded out smoothly by
    ``|g|^2 / (|g|^2 + gradient_floor^2)``, so a vanishing gradient gives the flat normal.

    Parameters
    ----------
    ratio_tilt, ratio_direction : (H, W) float32
    nz : float or (H, W) float32
        The neutral normal's z (1: skin parallel to the image plane).
    sign : float
        -1 for valleys (the default: a crease photographs dark and its walls face it), +1 bulges.
    """
    rd = ratio_tilt if ratio_direction is None else ratio_direction
    gx, gy = gradient(rd)
    mag2 = gx * gx + gy * gy
    nzp = ratio_tilt * nz if not np.isscalar(nz) or nz != 1.0 else ratio_tilt.copy()
    np.clip(nzp, 0.0, 1.0, out=nzp)
    sin = np.sqrt(np.maximum(1.0 - nzp * nzp, 0.0))
    # sign * sin * fade / |g|, where fade = |g|^2 / (|g|^2 + floor^2): scale = sign * sin * |g| / (|g|^2 + floor^2)
    scale = sin * np.sqrt(mag2) / np.maximum(mag2 + np.float32(gradient_floor) ** 2, np.float32(1e-30))
    scale *= np.float32(sign)
    out = np.empty(ratio_tilt.shape + (3,), dtype=np.float32)
    nx = gx * scale
    ny = gy * scale
    nz_out = np.sqrt(np.maximum(1.0 - nx * nx - ny * ny, 0.0))
    out[..., 0], out[..., 1], out[..., 2] = nx, ny, nz_out
    return out


def apply_mask(normals: np.ndarray, mask: np.ndarray) -> np.ndarray:
    """Fade normals to flat ``(0, 0, 1)`` outside a soft mask in [0, 1], keeping them unit, in place."""
    m = mask.astype(np.float32, copy=False)
    normals[..., 0] *= m
    normals[..., 1] *= m
    normals[..., 2] = np.sqrt(np.maximum(1.0 - normals[..., 0] ** 2 - normals[..., 1] ** 2, 0.0))
    return normals
