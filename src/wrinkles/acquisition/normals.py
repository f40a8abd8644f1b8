"""From the ratio image to normals (Eq. 2 and 3).

Convention: normals ``(H, W, 3)`` float32, unit, OpenGL tangent frame (x right, y up, z out).
"""

from __future__ import annotations

import math
from functools import cache

import cv2
import numpy as np

from ..choices import SIGNS as SIGN_NAMES
from ..conventions import image_to_normal_frame
from .blocks import for_row_blocks

SIGNS = dict(zip(SIGN_NAMES, (-1.0, 1.0), strict=True))  # s in Eq. 3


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
    mask: np.ndarray | None = None,
) -> np.ndarray:
    """Normals from a ratio image.

    ``N'z = clamp(R * Nz, 0, 1)`` (Eq. 2 with the flash on the view axis) from ``ratio_tilt``;
    ``N'xy = sign * G * sqrt(1 - N'z^2)`` (Eq. 3) with ``G`` the unit gradient of
    ``ratio_direction`` (``ratio_tilt`` itself when None, as in the paper).

    Where the gradient is weak the azimuth is unreliable: the tilt is faded out smoothly by
    ``|g|^2 / (|g|^2 + gradient_floor^2)``, so a vanishing gradient gives the flat normal. With a
    ``mask`` the tilt is also scaled by the mask (flat where it is 0).

    Parameters
    ----------
    ratio_tilt, ratio_direction : (H, W) float32
    nz : float or (H, W) float32
        The neutral normal's z (1: skin parallel to the image plane).
    sign : float
        -1 for valleys (the default: a crease photographs dark and its walls face it), +1 bulges.
    mask : (H, W) float32 in [0, 1], optional

    Returns
    -------
    (H, W, 3) float32, unit, never NaN.
    """
    rt = np.asarray(ratio_tilt, dtype=np.float32)
    rd = rt if ratio_direction is None else np.asarray(ratio_direction, dtype=np.float32)
    h = rt.shape[0]
    out = np.empty((*rt.shape, 3), dtype=np.float32)
    floor2 = np.float32(gradient_floor) ** 2
    sgn = np.float32(sign)
    scalar = np.isscalar(nz)
    nz_map = None if scalar else np.asarray(nz, dtype=np.float32)
    nz_val = np.float32(float(nz)) if scalar else np.float32(1.0)

    def block(r0: int, r1: int) -> None:
        a, b = max(r0 - 1, 0), min(r1 + 1, h)  # one halo row for the central differences
        gx, gy = gradient(rd[a:b])
        gx, gy = gx[r0 - a : r0 - a + (r1 - r0)], gy[r0 - a : r0 - a + (r1 - r0)]
        nzp = rt[r0:r1].copy()
        np.minimum(nzp, 1.0, out=nzp)
        nzp *= nz_map[r0:r1] if nz_map is not None else nz_val
        np.clip(nzp, 0.0, 1.0, out=nzp)
        sin = np.sqrt(np.maximum(1.0 - nzp * nzp, 0.0))
        mag2 = gx * gx + gy * gy
        # sign * sin * fade / |g| with fade = |g|^2 / (|g|^2 + floor^2)
        scale = sin * np.sqrt(mag2) / np.maximum(mag2 + floor2, np.float32(1e-30)) * sgn
        if mask is not None:
            scale *= mask[r0:r1]
        nx, ny = gx * scale, gy * scale
        o = out[r0:r1]
        o[..., 0], o[..., 1] = nx, ny
        o[..., 2] = np.sqrt(np.maximum(1.0 - nx * nx - ny * ny, 0.0))

    for_row_blocks(h, block)
    return out


def normals_from_axis(
    ratio_tilt: np.ndarray,
    axis_x: np.ndarray,
    axis_y: np.ndarray,
    nz: float | np.ndarray = 1.0,
    fade: np.ndarray | None = None,
    mask: np.ndarray | None = None,
) -> np.ndarray:
    """Normals whose tilt comes from the ratio (Eq. 2) and whose azimuth is given.

    The tilt is ``acos(clamp(R * Nz, 0, 1))``, scaled by ``fade`` and ``mask`` (both in [0, 1],
    optional); the normal leans along the vector ``(axis_x, axis_y)``, of any length (normal frame,
    y up; a zero vector gives the flat normal).

    Returns
    -------
    (H, W, 3) float32, unit, never NaN.
    """
    rt = np.asarray(ratio_tilt, dtype=np.float32)
    out = np.empty((*rt.shape, 3), dtype=np.float32)
    scalar = np.isscalar(nz)
    nz_map = None if scalar else np.asarray(nz, dtype=np.float32)
    nz_val = np.float32(float(nz)) if scalar else np.float32(1.0)

    def block(r0: int, r1: int) -> None:
        o = out[r0:r1]
        ux, uy = axis_x[r0:r1], axis_y[r0:r1]
        norm = np.sqrt(ux * ux + uy * uy)
        c = rt[r0:r1] * (nz_map[r0:r1] if nz_map is not None else nz_val)
        np.clip(c, 0.0, 1.0, out=c)
        keep = None  # how much of the tilt is kept: fade times mask
        if fade is not None:
            keep = fade[r0:r1].copy()
        if mask is not None:
            keep = mask[r0:r1].copy() if keep is None else np.multiply(keep, mask[r0:r1], out=keep)
        none = norm < 1e-12  # no direction: flat
        if keep is not None:
            none |= keep <= 0.0
        c[none] = 1.0
        sin = np.sqrt(np.maximum(1.0 - c * c, 0.0))  # the whole tilt: no trigonometry
        if keep is not None:
            part = (keep < 1.0) & ~none  # a faded tilt: through the angle
            if part.any():
                tilt = np.arccos(c[part]) * keep[part]
                sin[part], c[part] = np.sin(tilt), np.cos(tilt)
        norm[none] = 1.0
        k = sin / norm
        o[..., 0] = ux * k
        o[..., 1] = uy * k
        o[..., 2] = c

    for_row_blocks(rt.shape[0], block)
    return out


POSTERIOR_Z = 12.0  # the posterior table's reach, in noise levels either side of no darkening


@cache
def _posterior_table() -> tuple[np.ndarray, np.ndarray]:
    """``z`` and ``E[sqrt(X)]^2`` for ``X ~ N(z, 1)`` kept to ``X >= 0`` (a truncated Gaussian)."""
    z = np.linspace(-POSTERIOR_Z, POSTERIOR_Z, 481)
    u = np.linspace(0.0, np.sqrt(POSTERIOR_Z + 8.0), 4001)  # x = u^2: fine near 0, where sqrt is steep
    p = np.exp(-0.5 * (u[None, :] ** 2 - z[:, None]) ** 2 + 0.5 * np.minimum(z, 0.0)[:, None] ** 2) * u
    return z, (p @ u / p.sum(axis=1)) ** 2


def posterior_ratio(
    ratio_tilt: np.ndarray, noise: float, where: np.ndarray, prior: np.ndarray | None = None
) -> np.ndarray:
    """The ratio whose tilt is the mean tilt a pixel can have, given its reading, where ``where``.

    A valley's pixel darkens by ``d = 1 - cos(tilt)``, at least 0; the ratio reads ``1 - d`` plus
    Gaussian noise of spread ``noise`` (the tilt ratio's, :attr:`CleanRatio.noise`). ``acos`` of the
    reading clamped to 1 reads every pixel the noise lightens as flat. Here the tilt is the mean of
    ``sqrt(2 d)`` over what the reading leaves possible. ``prior``: the darkening each pixel is
    expected to have (an exponential prior of that mean, the most even spread a positive quantity of
    known mean can have; the acquisition gives the valley's darkening smoothed along the crease);
    None: only that ``d >= 0`` (a flat prior). Either way the darkening is then a Gaussian about the
    reading less ``noise^2 / prior`` (nothing, flat), cut at 0: read ``z = (1 - R) / noise - noise /
    prior`` noise levels dark, it is ``noise * g(z)``, ``g(z) = E[sqrt(X)]^2`` for ``X ~ N(z, 1)``
    cut at 0 (:func:`_posterior_table`): ``z - 1 / (4 z)`` well above the noise, ``0.67`` (the mean
    of ``sqrt`` of a half-normal, squared) at no darkening, toward 0 below, and, far below, about
    the prior's mean. Returns a copy, changed only where ``where`` is true.
    """
    out = np.array(ratio_tilt, dtype=np.float32, copy=True)
    if not where.any():
        return out
    sig = max(float(noise), 1e-6)
    z = (1.0 - out[where].astype(np.float64)) / sig
    if prior is not None:
        z -= sig / np.maximum(prior[where].astype(np.float64), 1e-3 * sig)
    zs, gs = _posterior_table()
    g = np.where(z > zs[-1], z - 0.25 / np.maximum(z, 1.0), np.interp(z, zs, gs))
    out[where] = (1.0 - sig * g).astype(np.float32)
    return out


@cache
def _normal_cdf_table() -> tuple[np.ndarray, np.ndarray]:
    """``z`` and the standard normal's cumulative distribution at ``z``, for :func:`crease_probability`."""
    z = np.linspace(-POSTERIOR_Z - 8.0, POSTERIOR_Z + 8.0, 4001)
    return z, 0.5 * (1.0 + np.array([math.erf(v / math.sqrt(2.0)) for v in z]))


def crease_probability(ratio_tilt: np.ndarray, noise: float, darkening: np.ndarray, prior: float) -> np.ndarray:
    """How likely each pixel reading ``ratio_tilt`` is a crease's wall rather than flat skin, (N,) float64.

    Flat skin reads ``1`` plus Gaussian noise of spread ``noise``; a wall reads ``1 - d`` plus the same
    noise, its darkening ``d`` anywhere from 0 to ``darkening`` (the valley's beside it) with equal
    odds; ``prior``: the probability of a wall before the reading. Read ``z = (1 - R) / noise`` noise
    levels dark and ``D = darkening / noise``, a wall is ``(Phi(z) - Phi(z - D)) / (D phi(z))`` times as
    likely as flat skin: about ``prior`` at no darkening when ``D`` is small, toward 0 for a pixel
    lighter than flat skin, toward 1 for one as dark as the valley. Arrays of pixels in, 1-D."""
    sig = max(float(noise), 1e-6)
    z = (1.0 - np.asarray(ratio_tilt, dtype=np.float64)) / sig
    big_d = np.maximum(np.asarray(darkening, dtype=np.float64) / sig, 1e-3)
    zs, cdf = _normal_cdf_table()
    wall = (np.interp(z, zs, cdf) - np.interp(z - big_d, zs, cdf)) / big_d
    flat = np.exp(-0.5 * np.minimum(z * z, 1400.0)) / math.sqrt(2.0 * math.pi)
    a, b = prior * wall, (1.0 - prior) * flat
    return a / np.maximum(a + b, 1e-300)


def base_gradient(base_normals: np.ndarray, min_z: float = 0.1) -> np.ndarray:
    """The large-scale surface's height gradient ``(H, W, 2)`` (normal frame) from its unit normals
    ``(H, W, 3)``: ``-n_xy / n_z``, with ``n_z`` held at ``min_z`` or more (a surface seen edge-on)."""
    n = np.asarray(base_normals, dtype=np.float32)
    z = np.maximum(n[..., 2], np.float32(min_z))
    return np.stack([-n[..., 0] / z, -n[..., 1] / z], axis=-1).astype(np.float32)


def flash_slope(offset_deg: tuple[float, float]) -> np.ndarray:
    """The uniform slope ``(2,)`` float32 (normal frame) a flash off the lens axis acts as.

    ``offset_deg``: where the flash is, seen from the face, against the lens: degrees toward the
    image's right and top. Under a light along ``l``, a crease wall of height gradient ``c`` on
    flat skin reads ``(1 - c . l_xy / l_z) / sqrt(1 + |c|^2)``; on a surface of gradient ``b``
    under a flash on the axis it reads ``sqrt(1 + |b|^2) / sqrt(1 + |b + c|^2)``. The two agree to
    second order when ``b = l_xy / l_z``, so the flash's offset is added to the base's slope
    (:func:`ratio_on_base`, :func:`~wrinkles.acquisition.valleys.read_up_slope`): the wall facing
    away from the flash darkens more than it is steep, as the wall facing down a slope does.
    """
    right, up = (math.radians(float(a)) for a in offset_deg)
    return np.array([math.tan(right), math.tan(up)], dtype=np.float32)


def surface_slope(
    base: np.ndarray | None, offset_deg: tuple[float, float], shape: tuple[int, int]
) -> np.ndarray | None:
    """The slope the creases are read on ``(H, W, 2)``: the base's height gradient (or none) plus
    the flash's offset (:func:`flash_slope`); None when there is neither."""
    if not any(offset_deg):
        return base
    t = flash_slope(offset_deg)
    if base is None:
        return np.broadcast_to(t, (*shape, 2)).copy()
    return (base + t).astype(np.float32)


def ratio_on_base(
    ratio_tilt: np.ndarray,
    lean_x: np.ndarray,
    lean_y: np.ndarray,
    base: np.ndarray,
    max_slope: float,
) -> tuple[np.ndarray, np.ndarray]:
    """The ratio a crease would give on flat skin, from the one it gives on a sloped surface.

    Under a flash on the view axis the ratio is ``n_z / n0_z``: the expression's normal over the
    neutral's. On a surface of height gradient ``b`` (``base``, ``(H, W, 2)``: :func:`base_gradient`),
    a crease wall of slope ``t`` leaning along the unit vector ``l`` (toward the crease's centre
    line) has the gradient ``b - t l``, so ``R = sqrt(1 + |b|^2) / sqrt(1 + |b - t l|^2)``: the wall
    facing down the slope reads darker than it is steep, the other lighter, and ``acos(R)`` is not
    the crease's tilt. Solved for ``t``: ``t^2 - 2 t (b . l) - Q = 0``, with
    ``Q = (1 + |b|^2) / R^2 - 1 - |b|^2``. Where ``Q < 0`` (a wall brighter than the surface) the
    smaller of the two roots is taken; where there is none (brighter than any slope makes it: noise)
    ``t = b . l``, the slope of the brightest wall, or 0 if that is negative. Where there is no lean
    (``l`` zero; elsewhere it need not be unit) the tilt is ``acos(R)`` as on flat skin; ``b = 0``
    gives exactly that everywhere.

    A wall darker than the surface while leaning up its slope (``b . l > 0``) must be steeper than
    ``2 b . l``; where that is steeper than ``max_slope`` (a gradient:
    ``RobustParams.max_wall_slope``), the lean is taken to be the wrong way round: the wall leans down the
    slope, ``t`` is the root for ``-l``, and the pixel is flagged. Where the slope is gentler
    (flat skin, a base map's 8-bit rounding), nothing is.

    Returns the ratio ``cos(atan t)`` (float32), to be read as on flat skin, and where the lean is
    to be reversed (bool).
    """
    r = np.clip(np.asarray(ratio_tilt, dtype=np.float32), 1e-3, None)
    bx, by = base[..., 0], base[..., 1]
    b2 = bx * bx + by * by
    q = (1.0 + b2) / (r * r) - 1.0 - b2
    norm = np.sqrt(lean_x * lean_x + lean_y * lean_y)
    lean = norm > 1e-12
    gam = (bx * lean_x + by * lean_y) / np.where(lean, norm, np.float32(1.0))
    disc = gam * gam + q
    root = np.sqrt(np.maximum(disc, 0.0))
    t = np.where(q >= 0.0, gam + root, np.maximum(gam - root, 0.0))  # (root 0 where there is none)
    # darker, yet leaning up the slope: only a wall steeper than twice the slope does that; where
    # twice the slope is steeper than any crease wall believed, the lean is the wrong way round
    most = np.float32(max_slope)
    flip = lean & (q >= 0.0) & (2.0 * gam > most)
    t = np.where(flip, root - gam, t)
    flat = np.sqrt(np.maximum(1.0 / (r * r) - 1.0, 0.0))  # no lean: read as on flat skin
    t = np.where(lean, t, flat)
    return (1.0 / np.sqrt(1.0 + t * t)).astype(np.float32), flip
