"""Luminance in linear light, the ratio image (Eq. 1) and its clean-up.

All functions are arrays in, arrays out; images are ``(H, W)`` float32 unless stated.
"""

from __future__ import annotations

import cv2
import numpy as np

from ..conventions import LUMA_WEIGHTS, decode_table

EPS = 1e-4  # linear luminance below this is treated as black: no ratio there
MEDIAN_SAMPLES = 1 << 20
SPECULAR_SIGMA = 4.0


def luminance(image: np.ndarray, linear: bool = False) -> np.ndarray:
    """Linear-light luminance of a photo.

    Parameters
    ----------
    image : (H, W) or (H, W, 3) uint8, uint16 or float in [0, 1]
        sRGB-encoded code values unless ``linear`` is true.
    """
    img = np.asarray(image)
    if img.dtype == np.uint8 or img.dtype == np.uint16:
        table = decode_table(8 if img.dtype == np.uint8 else 16, linear)
        if img.ndim == 2:
            return table[img] if img.dtype == np.uint16 else cv2.LUT(img, table.reshape(256, 1))
        if img.dtype == np.uint8:
            lin = cv2.LUT(img[..., :3], np.repeat(table.reshape(256, 1, 1), 3, axis=2))
        else:
            lin = table[img[..., :3]]
    else:
        f = np.clip(img.astype(np.float32), 0.0, 1.0)
        lin = f if linear else np.where(f <= 0.04045, f / 12.92, ((f + 0.055) / 1.055) ** 2.4).astype(np.float32)
        if lin.ndim == 2:
            return lin
        lin = lin[..., :3]
    return cv2.transform(np.ascontiguousarray(lin), LUMA_WEIGHTS.reshape(1, 3))


def linear_rgb(image: np.ndarray, linear: bool = False) -> np.ndarray:
    """An RGB photo decoded to linear light, (H, W, 3) float32."""
    img = np.asarray(image)
    if img.dtype == np.uint8:
        return cv2.LUT(img[..., :3], np.repeat(decode_table(8, linear).reshape(256, 1, 1), 3, axis=2))
    if img.dtype == np.uint16:
        return decode_table(16, linear)[img[..., :3]]
    f = np.clip(img[..., :3].astype(np.float32), 0.0, 1.0)
    return f if linear else np.where(f <= 0.04045, f / 12.92, ((f + 0.055) / 1.055) ** 2.4).astype(np.float32)


def skin_colour(rgb: np.ndarray, weight: np.ndarray) -> np.ndarray:
    """Median linear colour where ``weight > 0.5``, scaled to unit luminance, (3,) float32."""
    step = max(1, int(np.sqrt(weight.size / MEDIAN_SAMPLES)))
    sel = weight[::step, ::step] > 0.5
    px = rgb[::step, ::step][sel] if sel.any() else rgb.reshape(-1, 3)
    c = np.median(px, axis=0).astype(np.float32)
    return c / max(float(LUMA_WEIGHTS @ c), 1e-6)


def diffuse_luminance(rgb: np.ndarray, colour: np.ndarray) -> np.ndarray:
    """Luminance of the diffuse part of a linear RGB photo, with white specular removed.

    Each pixel is modelled as ``D * colour + S * (1, 1, 1)`` (dichromatic reflection with the
    skin's colour and a white flash) and ``D`` is solved by least squares: a fixed linear
    projection per pixel, so cheap at any size. ``colour`` has unit luminance, so ``D`` is the
    diffuse luminance.
    """
    basis = np.stack([np.asarray(colour, dtype=np.float64), np.ones(3)], axis=1)
    proj = np.linalg.pinv(basis)[0].astype(np.float32)
    return cv2.transform(np.ascontiguousarray(rgb), proj.reshape(1, 3))


def remove_specular(rgb: np.ndarray, colour: np.ndarray, sigma: float | None = None) -> np.ndarray:
    """Linear luminance of a photo less its (smoothed) white specular part, (H, W) float32.

    The specular estimate ``Y - diffuse_luminance`` is noisy, since it comes from the colour
    channels' small differences (and JPEG keeps colour at half resolution), so it is blurred,
    then clipped at 0, before it is taken off.
    """
    y = cv2.transform(np.ascontiguousarray(rgb), LUMA_WEIGHTS.reshape(1, 3))
    spec = blur(y - diffuse_luminance(rgb, colour), SPECULAR_SIGMA if sigma is None else sigma)
    np.maximum(spec, 0.0, out=spec)
    y -= spec
    np.maximum(y, 0.0, out=y)
    return y


def ratio_image(warped_expression: np.ndarray, neutral: np.ndarray, valid: np.ndarray | None = None) -> np.ndarray:
    """Eq. 1, ``R = I'_d / I``, guarded: 1 where the neutral is black or the warp left the photo."""
    den = np.maximum(neutral, EPS)
    r = np.divide(warped_expression, den, dtype=np.float32)
    bad = neutral < EPS
    if valid is not None:
        bad |= ~valid
    r[bad] = 1.0
    return r


def weighted_median(values: np.ndarray, weights: np.ndarray, threshold: float = 0.5) -> float:
    """Median of ``values`` where ``weights > threshold`` (subsampled on large images); 1 if empty."""
    step = max(1, int(np.sqrt(values.size / MEDIAN_SAMPLES)))
    v = values[::step, ::step]
    sel = v[weights[::step, ::step] > threshold]
    if sel.size == 0:
        return 1.0
    return float(np.median(sel))


def blur(image: np.ndarray, sigma: float) -> np.ndarray:
    """Gaussian blur with standard deviation ``sigma`` pixels (0: unchanged)."""
    if sigma <= 0:
        return image
    return cv2.GaussianBlur(image, (0, 0), float(sigma), borderType=cv2.BORDER_REFLECT)


def shading_lowpass(ratio: np.ndarray, weight: np.ndarray, sigma: float, crease_margin: float = 0.02) -> np.ndarray:
    """The ratio's broad shading level, ignoring the wrinkles themselves.

    A first low-pass gives the local level; pixels darker than it by more than ``crease_margin``
    (creases) are then left out of a second one, so wrinkles do not pull the level down and get
    flattened away with the shading.
    """
    level = masked_lowpass(ratio, weight, sigma)
    keep = weight * (ratio > level * np.float32(1.0 - crease_margin))
    return masked_lowpass(ratio, keep.astype(np.float32), sigma)


def masked_lowpass(image: np.ndarray, weight: np.ndarray, sigma: float) -> np.ndarray:
    """Normalised convolution: ``blur(image * weight) / blur(weight)`` at a large ``sigma``.

    Computed on a downsampled copy (the result is smooth), so its cost does not grow with sigma.
    Where the weight vanishes the unweighted low-pass is used.
    """
    h, w = image.shape
    factor = max(1, int(sigma / 4))
    sh, sw = max(1, h // factor), max(1, w // factor)
    small = cv2.resize(image * weight, (sw, sh), interpolation=cv2.INTER_AREA)
    small_w = cv2.resize(weight.astype(np.float32), (sw, sh), interpolation=cv2.INTER_AREA)
    small_i = cv2.resize(image, (sw, sh), interpolation=cv2.INTER_AREA)
    s = sigma / factor
    num, den = blur(small, s), blur(small_w, s)
    plain = blur(small_i, s)
    lp = np.where(den > 1e-3, num / np.maximum(den, 1e-3), plain)
    return cv2.resize(lp.astype(np.float32), (w, h), interpolation=cv2.INTER_LINEAR)
