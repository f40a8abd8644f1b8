"""Warping normal maps with the thin-plate machinery, rotating their tangent-space xy with the warp.

A normal map is not an ordinary image: where the warp rotates or shears a neighbourhood, the
normals' (x, y) must turn with it (paper section 3.2; the project notes, ``shared/paper/NOTES.md`` beside the repository, fix how). Convention: maps go output -> input in
pixel coordinates (y down); normals are in the OpenGL frame (y up), so the local Jacobian is taken
into the y-up frame before its rotation is applied.
"""

from __future__ import annotations

import numpy as np

from ..warp import dense_map, fit_tps, inside, warp_image


def jacobian_rotation(map_x: np.ndarray, map_y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Cosine and sine of the rotation part (polar decomposition) of the map's local Jacobian, in
    the y-up frame. The map sends output pixels to input pixels."""
    map_x, map_y = map_x.astype(np.float32, copy=False), map_y.astype(np.float32, copy=False)
    dxdu = np.gradient(map_x, axis=1)
    dxdv = np.gradient(map_x, axis=0)
    dydu = np.gradient(map_y, axis=1)
    dydv = np.gradient(map_y, axis=0)
    # y up in both frames: flip the sign of the terms that mix one y
    a, b, c, d = dxdu, -dxdv, -dydu, dydv
    # rotation of [[a, b], [c, d]]: the direction of (a + d, c - b)
    cos, sin = (a + d).astype(np.float32), (c - b).astype(np.float32)
    r = np.sqrt(cos * cos + sin * sin)
    ok = r > 1e-12
    cos = np.divide(cos, r, out=np.ones_like(cos), where=ok)
    sin = np.divide(sin, r, out=np.zeros_like(sin), where=ok)
    return cos, sin


def warp_normals(normals: np.ndarray, map_x: np.ndarray, map_y: np.ndarray, rotate: bool = True) -> np.ndarray:
    """Resample a unit normal map through an output -> input map; flat where the map leaves it."""
    src = np.ascontiguousarray(normals, dtype=np.float32)
    out = warp_image(src, map_x, map_y, fill=0.0)
    ok = inside(map_x, map_y, src.shape)
    out[~ok] = (0.0, 0.0, 1.0)
    if rotate:
        cos, sin = jacobian_rotation(map_x, map_y)
        # the input frame is the output frame turned by R: v_out = R^T v_in
        x, y = out[..., 0].copy(), out[..., 1].copy()
        out[..., 0] = cos * x + sin * y
        out[..., 1] = -sin * x + cos * y
    return _unit(out)


def _unit(v: np.ndarray) -> np.ndarray:
    """Normalise ``(H, W, 3)`` vectors in place (float32); a vanishing one becomes ``(0, 0, 1)``."""
    n = np.sqrt(np.einsum("ijk,ijk->ij", v, v))
    small = n <= 1e-6
    n[small] = 1.0
    v /= n[..., None]
    v[small] = (0.0, 0.0, 1.0)
    return v


def adapt_normal_map(
    normals: np.ndarray,
    points_photo: np.ndarray,
    points_uv: np.ndarray,
    out_size: tuple[int, int],
    smoothing: float = 0.0,
) -> np.ndarray:
    """A photo-frame normal map into the UV frame of a texture of ``out_size`` (W, H).

    ``points_photo`` and ``points_uv`` are corresponding pixel positions (x right, y down) in the
    photo and in the texture (for a glTF texture, ``(u * W - 0.5, v * H - 0.5)``: V grows downward
    in both, so no flip is needed here; where V grows upward, flip it before calling).
    """
    tps = fit_tps(points_uv, points_photo, smoothing=smoothing)
    mx, my = dense_map(tps, (out_size[1], out_size[0]))
    return warp_normals(normals, mx, my)
