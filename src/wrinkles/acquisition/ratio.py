"""Luminance in linear light, the ratio image (Eq. 1) and its clean-up.

All functions are arrays in, arrays out; images are ``(H, W)`` float32 unless stated.
"""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np

from ..conventions import LUMA_WEIGHTS, decode_table
from .blocks import for_row_blocks

EPS = 1e-4  # linear luminance below this is treated as black: no ratio there
MEDIAN_SAMPLES = 1 << 18  # medians of the ratio over the mask use at most about this many pixels


def luminance(image: np.ndarray, linear: bool = False) -> np.ndarray:
    """Linear-light luminance of a photo.

    Parameters
    ----------
    image : (H, W) or (H, W, 3) uint8, uint16 or float in [0, 1]
        sRGB-encoded code values unless ``linear`` is true.
    """
    img = np.asarray(image)
    if img.ndim == 2:
        if img.dtype == np.uint8:
            return cv2.LUT(img, decode_table(8, linear).reshape(256, 1))
        if img.dtype == np.uint16:
            return decode_table(16, linear)[img]
        return linear_rgb(img, linear)
    out = np.empty(img.shape[:2], np.float32)
    weights = LUMA_WEIGHTS.reshape(1, 3)

    def block(r0, r1):
        out[r0:r1] = cv2.transform(linear_rgb(img[r0:r1], linear), weights)

    for_row_blocks(img.shape[0], block)
    return out


def linear_rgb(image: np.ndarray, linear: bool = False) -> np.ndarray:
    """A photo (RGB or grey) decoded to linear light, float32 of the same shape (alpha dropped)."""
    img = np.asarray(image)
    if img.ndim == 3 and img.shape[2] != 3:
        img = img[..., :3]
    if img.dtype == np.uint8:
        table = decode_table(8, linear)
        lut = table.reshape(256, 1) if img.ndim == 2 else np.repeat(table.reshape(256, 1, 1), 3, axis=2)
        return cv2.LUT(np.ascontiguousarray(img), lut)
    if img.dtype == np.uint16:
        return decode_table(16, linear)[img]
    f = np.clip(img.astype(np.float32), 0.0, 1.0)
    return f if linear else np.where(f <= 0.04045, f / 12.92, ((f + 0.055) / 1.055) ** 2.4).astype(np.float32)


def skin_colour(image: np.ndarray, weight: np.ndarray, linear: bool = False) -> np.ndarray:
    """Median linear colour of a photo where ``weight > 0.5``, scaled to unit luminance, (3,) float32."""
    step = max(1, int(np.sqrt(weight.size / (MEDIAN_SAMPLES / 4))))
    sel = weight[::step, ::step] > 0.5
    rgb = linear_rgb(np.ascontiguousarray(image[::step, ::step]), linear)
    px = rgb[sel] if sel.any() else rgb.reshape(-1, 3)
    c = np.median(px, axis=0).astype(np.float32)
    return c / max(float(LUMA_WEIGHTS @ c), 1e-6)


def diffuse_projection(colour: np.ndarray) -> np.ndarray:
    """The row vector giving a pixel's diffuse luminance from its linear RGB, (3,) float32.

    Each pixel is modelled as ``D * colour + S * (1, 1, 1)`` (dichromatic reflection with the
    skin's colour and a white flash) and ``D`` is solved by least squares: a fixed linear
    projection. ``colour`` has unit luminance, so ``D`` is the diffuse luminance.
    """
    basis = np.stack([np.asarray(colour, dtype=np.float64), np.ones(3)], axis=1)
    return np.linalg.pinv(basis)[0].astype(np.float32)


def log_chroma(image: np.ndarray) -> np.ndarray:
    """``(log((R+1)/(G+1)), log((B+1)/(G+1)))`` of an RGB photo's code values (read on a 0-255
    scale whatever the dtype), ``(H, W, 2)`` float32. Shading scales the three channels alike and a
    gamma curve scales their logarithms alike, so a crease under a white flash leaves it unchanged
    (up to sRGB's linear toe and a specular highlight's white); the skin's texture moves it."""
    img = np.asarray(image)[..., :3]
    to_255 = {np.dtype(np.uint8): 1.0, np.dtype(np.uint16): 255.0 / 65535.0}.get(img.dtype, 255.0)
    c = img.astype(np.float32) * np.float32(to_255) + np.float32(1.0)
    lg = np.log(c[..., 1])
    return np.stack([np.log(c[..., 0]) - lg, np.log(c[..., 2]) - lg], axis=-1)


def chroma_feature(neutral: np.ndarray, weight: np.ndarray):
    """The function from a photo to its :func:`log_chroma` projected on the neutral photo's main
    axis of chromatic variation where ``weight > 0.5``: one texture image that follows the skin, as
    :func:`wrinkles.warp.refine.refine_map` wants."""
    step = max(1, int(np.sqrt(weight.size / MEDIAN_SAMPLES)))
    sel = weight[::step, ::step] > 0.5
    px = log_chroma(np.ascontiguousarray(np.asarray(neutral)[::step, ::step]))
    px = px[sel] if sel.sum() >= 16 else px.reshape(-1, 2)
    _, vecs = np.linalg.eigh(np.cov((px - px.mean(axis=0)).T))
    axis = vecs[:, -1].astype(np.float32)

    def feature(image: np.ndarray) -> np.ndarray:
        return np.ascontiguousarray(log_chroma(image) @ axis)

    return feature


def specular_estimate(
    image: np.ndarray, colour: np.ndarray, linear: bool, sigma: float, clip: bool = True
) -> np.ndarray:
    """The white specular part of a photo's linear luminance, smoothed, (H, W) float32; at least 0
    with ``clip`` (:func:`specular_estimates` gives both).

    The estimate ``Y`` less the diffuse luminance (:func:`diffuse_projection`) is noisy, since it comes from the colour channels' small
    differences (and JPEG keeps colour at half resolution, in blocks of 16 px), so it is blurred by
    ``sigma`` (``RobustParams.specular_sigma``). Being smooth, it is blurred at ``1 / int(sigma / 4)``
    of the resolution.
    """
    clipped, raw = specular_estimates(image, colour, linear, sigma=sigma, both=not clip)
    return clipped if clip else raw  # type: ignore[return-value]


def specular_estimates(
    image: np.ndarray, colour: np.ndarray, linear: bool = False, *, sigma: float, both: bool = True
) -> tuple[np.ndarray, np.ndarray | None]:
    """:func:`specular_estimate` clipped at 0 and, with ``both``, not clipped, from one estimate.

    The estimate is taken per pixel in linear light and only then averaged down: the average of
    gamma-encoded values depends on how much fine texture the pixels hold, which the expression's
    resampling changes, so the two photos' estimates of one skin would differ by the texture's
    contrast."""
    img = np.asarray(image)
    h, w = img.shape[:2]
    row = (LUMA_WEIGHTS - diffuse_projection(colour)).reshape(1, 3).astype(np.float32)
    f = max(1, int(sigma / 4))
    rgb = img if img.shape[2] == 3 else np.ascontiguousarray(img[..., :3])
    per_pixel = np.empty((h, w), np.float32)

    def block(r0, r1):
        per_pixel[r0:r1] = cv2.transform(linear_rgb(rgb[r0:r1], linear), row)

    for_row_blocks(h, block)
    if f > 1 and min(h, w) >= 2 * f:
        small = cv2.resize(per_pixel, (w // f, h // f), interpolation=cv2.INTER_AREA)
        del per_pixel
        spec = blur(small, float(np.sqrt(sigma * sigma - f * f / 4.0)) / f)
        raw = cv2.resize(spec, (w, h), interpolation=cv2.INTER_LINEAR) if both else None
        np.maximum(spec, 0.0, out=spec)  # (clipped before it is scaled up)
        return cv2.resize(spec, (w, h), interpolation=cv2.INTER_LINEAR), raw
    spec = blur(per_pixel, sigma)
    return np.maximum(spec, 0.0), (spec if both else None)


def remove_specular(image: np.ndarray, colour: np.ndarray, linear: bool, sigma: float) -> np.ndarray:
    """Linear luminance of a photo less its :func:`specular_estimate`, at least 0, (H, W) float32."""
    y = luminance(image, linear)
    np.subtract(y, specular_estimate(image, colour, linear, sigma), out=y)
    np.maximum(y, 0.0, out=y)
    return y


def shared_specular_ratio(
    y_expression: np.ndarray,
    y_neutral: np.ndarray,
    spec_expression: np.ndarray,
    spec_neutral: np.ndarray,
    raw: np.ndarray,
    weight: np.ndarray,
    valid: np.ndarray | None = None,
    *,
    share_limit: float,
) -> np.ndarray:
    """Eq. 1 on the luminances less one specular estimate shared by both photos, (H, W) float32.

    ``y_*``: each photo's luminance less its own :func:`specular_estimate`; ``spec_*``: the same
    estimates not clipped (the expression's warped to the neutral, all);
    ``raw``: their ratio (:func:`ratio_image`). The shared estimate is the mean of the two, the
    expression's divided by the exposure between the shots (``raw``'s median where ``weight >
    0.5``). A skin's broad highlight moves with it, so it is one highlight seen twice; each photo's
    estimate of it has its own noise (the colour channels' JPEG noise, blurred), and subtracted
    from each photo that noise stays in the ratio: on the suite's realistic pairs it is half of the
    ratio's noise at a crease's scale. Subtracted alike, it cancels on flat skin. Where the two
    differ by more than noise (``share_limit`` times their difference's robust spread: hair
    that moved, a highlight the expression moved), each photo keeps its own, smoothly. What it does
    not follow either is the highlight a crease's walls lose, which the expression's estimate sees
    only blurred.
    """
    e = np.float32(max(weighted_median(raw, weight), EPS))
    inv_e, zero = np.float32(1.0 / e), np.float32(0.0)
    step = max(1, int(np.sqrt(raw.size / MEDIAN_SAMPLES)))  # their difference's spread, subsampled
    d_sub = spec_expression[::step, ::step] * inv_e - spec_neutral[::step, ::step]
    sel = weight[::step, ::step] > 0.5
    limit = np.float32(share_limit * max(1.4826 * float(np.median(np.abs(d_sub[sel]))) if sel.any() else 0.0, 1e-6))
    out = np.empty(raw.shape, np.float32)

    def block(r0, r1):
        s_e, s_n = spec_expression[r0:r1], spec_neutral[r0:r1]
        d = s_e * inv_e - s_n  # their difference: noise, or what moved between the shots
        w = np.square(d / limit)
        np.exp(np.float32(-0.5) * w, out=w)
        d *= np.float32(0.5) * w  # the neutral's estimate's move toward the shared one
        # (at most a pixel's worth off where the clipped estimates were clipped before being scaled up)
        num = y_expression[r0:r1] + np.maximum(s_e, zero) - np.maximum(s_e - e * d, zero)
        den = y_neutral[r0:r1] + np.maximum(s_n, zero) - np.maximum(s_n + d, zero)
        np.maximum(num, zero, out=num)
        out[r0:r1] = _guarded_quotient(num, den, None if valid is None else valid[r0:r1])

    for_row_blocks(raw.shape[0], block)
    return out


def _guarded_quotient(num: np.ndarray, den: np.ndarray, valid: np.ndarray | None) -> np.ndarray:
    """``num / den``, 1 where ``den`` is black (under :data:`EPS`) or not ``valid``."""
    r = np.divide(num, np.maximum(den, EPS), dtype=np.float32)
    bad = den < EPS
    if valid is not None:
        bad |= ~valid
    r[bad] = 1.0
    return r


def ratio_image(warped_expression: np.ndarray, neutral: np.ndarray, valid: np.ndarray | None = None) -> np.ndarray:
    """Eq. 1, ``R = I'_d / I``, guarded: 1 where the neutral is black or the warp left the photo."""
    out = np.empty(neutral.shape, np.float32)

    def block(r0, r1):
        out[r0:r1] = _guarded_quotient(
            warped_expression[r0:r1], neutral[r0:r1], None if valid is None else valid[r0:r1]
        )

    for_row_blocks(neutral.shape[0], block)
    return out


def weighted_median(values: np.ndarray, weights: np.ndarray, threshold: float = 0.5) -> float:
    """Median of ``values`` where ``weights > threshold`` (subsampled on large images); 1 if empty."""
    step = max(1, int(np.sqrt(values.size / MEDIAN_SAMPLES)))
    v = values[::step, ::step]
    sel = v[weights[::step, ::step] > threshold]
    if sel.size == 0:
        return 1.0
    return float(np.median(sel))


def spread(ratio: np.ndarray, weights: np.ndarray, threshold: float = 0.5) -> float:
    """Median absolute deviation of the ratio from 1 where ``weights > threshold`` (subsampled)."""
    step = max(1, int(np.sqrt(ratio.size / MEDIAN_SAMPLES)))
    v = ratio[::step, ::step]
    sel = v[weights[::step, ::step] > threshold]
    return float(np.median(np.abs(sel - 1.0))) if sel.size else 0.0


def blur(image: np.ndarray, sigma: float) -> np.ndarray:
    """Gaussian blur with standard deviation ``sigma`` pixels (0: unchanged)."""
    if sigma <= 0:
        return image
    return cv2.GaussianBlur(image, (0, 0), float(sigma), borderType=cv2.BORDER_REFLECT)


def smooth_blur(image: np.ndarray, sigma: float) -> np.ndarray:
    """A wide Gaussian blur computed at reduced resolution (the result is smooth anyway).

    For ``sigma >= 4`` the image is halved (area average), blurred with ``sigma / 2`` and scaled
    back up bilinearly: about eight times cheaper than the full-resolution blur and within a small
    fraction of its smallest features.
    """
    if sigma < 4:
        return blur(image, sigma)
    h, w = image.shape[:2]
    small = cv2.resize(image, (max(1, w // 2), max(1, h // 2)), interpolation=cv2.INTER_AREA)
    small = blur(small, float(np.sqrt(max(sigma * sigma - 1.0, 1.0)) / 2.0))
    return cv2.resize(small, (w, h), interpolation=cv2.INTER_LINEAR)


def shading_lowpass(ratio: np.ndarray, weight: np.ndarray, sigma: float, crease_margin: float = 0.02) -> np.ndarray:
    """The ratio's broad shading level, ignoring the wrinkles themselves.

    A first low-pass gives the local level; pixels darker than it by more than ``crease_margin``
    (creases) are then left out of a second one, so wrinkles do not pull the level down and get
    flattened away with the shading. Both passes run on a copy reduced so that ``sigma`` is about
    4 of its pixels; the level is scaled back up once.
    """
    return shading_levels(ratio, weight, sigma, crease_margin)[0]


def shading_levels(
    ratio: np.ndarray,
    weight: np.ndarray,
    sigma: float,
    crease_margin: float = 0.02,
    trim: tuple[float, float] | None = None,
    margin_noise: float | None = None,
) -> tuple[np.ndarray, np.ndarray | None]:
    """:func:`shading_lowpass`'s level and, with ``trim``, a second one that leaves out every pixel
    whose ratio (blurred by ``trim[1]`` pixels) is more than ``trim[0]``
    noise levels from the first pass's level, either way: the weakest creases as well, which the
    block-averaged ``crease_margin`` cannot see. That level's flat skin sits at 1 without bias;
    ``crease_margin``'s sits a touch above. With ``margin_noise``, the margin is at most that many
    noise levels of the ratio reduced to the level's blocks (its median absolute deviation from the
    first pass): a clean photo's blocks spread far less than 2 %. Both ``(H, W)`` float32 (the
    second None without ``trim``).
    """
    h, w = ratio.shape
    factor = max(1, int(sigma / 4))
    sh, sw = max(1, h // factor), max(1, w // factor)
    wt = weight.astype(np.float32, copy=False)
    s = sigma / factor

    def level_of(keep: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        small_k = cv2.resize(keep, (sw, sh), interpolation=cv2.INTER_AREA)
        small_rk = cv2.resize(ratio * keep, (sw, sh), interpolation=cv2.INTER_AREA)
        small_r = np.where(small_k > 1e-3, small_rk / np.maximum(small_k, 1e-3), 1.0).astype(np.float32)
        return _normalised_blur(small_r, small_k, s), small_r, small_k

    first, small_r, small_w = level_of(wt)
    if margin_noise is not None:  # no wider than this many of the reduced ratio's noise levels
        sel = small_w > 0.5
        dev = small_r[sel] / np.maximum(first[sel], np.float32(1e-3))
        if dev.size:
            crease_margin = min(crease_margin, margin_noise * 1.4826 * float(np.median(np.abs(dev - np.median(dev)))))
    keep = (small_w * (small_r > first * np.float32(1.0 - crease_margin))).astype(np.float32)
    level = cv2.resize(_normalised_blur(small_r, keep, s), (w, h), interpolation=cv2.INTER_LINEAR)
    if trim is None:
        return level, None
    trim_levels, trim_blur = trim
    dev = blur(ratio, trim_blur)
    dev /= np.maximum(cv2.resize(first, (w, h), interpolation=cv2.INTER_LINEAR), np.float32(1e-3))
    noise = max(1.4826 * spread(dev, wt), 1e-5)
    kept = (wt * (np.abs(dev - np.float32(1.0)) < np.float32(trim_levels * noise))).astype(np.float32)
    del dev
    trimmed = level_of(kept)[0]
    return level, cv2.resize(trimmed, (w, h), interpolation=cv2.INTER_LINEAR)


def _normalised_blur(image: np.ndarray, weight: np.ndarray, sigma: float) -> np.ndarray:
    num, den = blur(image * weight, sigma), blur(weight, sigma)
    return np.where(den > 1e-3, num / np.maximum(den, 1e-3), blur(image, sigma)).astype(np.float32)


@dataclass
class CleanRatio:
    """The ratio image after normalisation and clean-up, ready for Eq. 2-3.

    Attributes
    ----------
    tilt : (H, W) float32
        The ratio the tilt is read from (robust: replaced by the normals' z once they are made).
    noise : float
        Robust spread of ``tilt`` over the mask (1.4826 x MAD).
    median : float
        The ratio's median over the mask before normalisation (the exposure between the shots).
    region_medians : dict of str to float
        Each wrinkle zone's median, where the zones normalised the ratio (robust).
    azimuth : ((H, W), (H, W)) float32 or None
        (robust) where each normal leans: toward the valley's centre line, not unit.
    fade : (H, W) float32 or None
        (robust) 1 inside the valleys detected against the noise, 0 outside.
    darkening : (H, W) float32 or None
        (robust) in the valleys as detected, their darkening smoothed along the crease; 0 elsewhere.
    nearby : (H, W) float32 or None
        (robust) in the ring the growing added, the darkening of the valley beside it; 0 elsewhere.
    """

    tilt: np.ndarray
    noise: float
    median: float
    region_medians: dict[str, float]
    azimuth: tuple[np.ndarray, np.ndarray] | None = None
    fade: np.ndarray | None = None
    darkening: np.ndarray | None = None
    nearby: np.ndarray | None = None


def normalize_by_regions(
    ratio: np.ndarray, zones: dict[str, np.ndarray], valid: np.ndarray
) -> tuple[np.ndarray, dict[str, float]]:
    """Divide each wrinkle zone of ``ratio`` by its own median (in place); returns it and the medians.

    Skin shading and exposure differ across the face; zones with fewer than 50 pixels are left out.
    """
    num = np.zeros(ratio.shape, np.float32)
    den = np.zeros(ratio.shape, np.float32)
    medians: dict[str, float] = {}
    for name, z in zones.items():
        zm = z * valid
        if (zm > 0.5).sum() < 50:
            continue
        medians[name] = weighted_median(ratio, zm)
        num += zm * np.float32(medians[name])
        den += zm
    level = np.where(den > 1e-3, num / np.maximum(den, 1e-3), 1.0).astype(np.float32)
    ratio /= level
    return ratio, medians


def normalised(
    ratio: np.ndarray,
    mask: np.ndarray,
    normalize: bool,
    zones: dict[str, np.ndarray] | None = None,
    valid: np.ndarray | None = None,
) -> tuple[np.ndarray, float, dict[str, float]]:
    """``ratio`` over its median in the mask and, with ``zones`` (and ``valid``), each zone's, in
    place; it, the median and the zones' medians. Nothing with ``normalize`` False."""
    med = weighted_median(ratio, mask) if normalize else 1.0
    if normalize and med > 0:
        ratio *= np.float32(1.0 / med)
    region_medians: dict[str, float] = {}
    if normalize and zones:
        assert valid is not None
        ratio, region_medians = normalize_by_regions(ratio, zones, valid)
    return ratio, float(med), region_medians
