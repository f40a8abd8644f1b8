"""Section 3.2 for a character: a photo-frame wrinkle map into its UV space, by its UV landmarks.

Convention: UV landmarks are glTF texture coordinates (origin at the image's top-left, V down), a
texel ``(i, j)`` of a ``W x H`` map sits at ``((i + 0.5) / W, (j + 0.5) / H)``, so a UV point is
the texel position ``(u W - 0.5, v H - 0.5)``. Photo landmarks are pixels (x right, y down).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import cv2
import numpy as np

from ..acquisition.masks import hull_mask
from ..errors import WrinklesError
from ..io.jsonfile import read_json
from ..warp import dense_map, fit_tps
from ..warp.grid import default_step
from ..warp.tps import drop_coincident
from .normalmap import _unit, warp_normals

MIN_PAIRS = 8  # usable landmark pairs a character's warp needs
FACE_FEATHER = 0.04  # the face region's border, feathered over this share of its size
DEFAULT_SIZE = (2048, 2048)
GUTTER = 16  # texels of padding grown out of each UV island


@dataclass
class UVLandmarks:
    """A character's landmarks in UV space (and, when known, in model space), in landmark order."""

    uv: np.ndarray  # (N, 2) float64, NaN where a landmark is off the mesh or hidden
    position: np.ndarray | None = None  # (N, 3) float64 model-space rest positions, NaN likewise
    scheme: str | None = None


def read_uv_landmarks(path) -> UVLandmarks:
    """``{"scheme": ..., "uv": [[u, v] or null, ...], "position": [[x, y, z] or null, ...]}``.

    Parameters
    ----------
    path : str or path
        The JSON file ``wrinkles uv-landmarks`` writes (or ``{"uv": [...]}`` by hand).

    Returns
    -------
    UVLandmarks
        ``uv`` ``(N, 2)`` float64 (NaN for null), ``position`` ``(N, 3)`` or None, ``scheme``.
    """
    doc = read_json(path, "UV landmark file")
    where = f"UV landmark file {str(path)!r}"
    if not isinstance(doc, dict) or not isinstance(doc.get("uv"), list):
        raise WrinklesError(f'{where}: expected {{"uv": [[u, v] or null, ...]}}')
    uv = _rows(doc["uv"], 2, where, "uv")
    pos = _rows(doc["position"], 3, where, "position") if isinstance(doc.get("position"), list) else None
    if pos is not None and len(pos) != len(uv):
        raise WrinklesError(f"{where}: {len(uv)} uv entries but {len(pos)} positions")
    scheme = doc.get("scheme")
    return UVLandmarks(uv, pos, str(scheme) if scheme is not None else None)


def _rows(items: list, n: int, where: str, name: str) -> np.ndarray:
    out = np.full((len(items), n), np.nan)
    for i, v in enumerate(items):
        if v is None:
            continue
        if not (
            isinstance(v, list)
            and len(v) == n
            and all(isinstance(x, (int, float)) and not isinstance(x, bool) for x in v)
        ):
            raise WrinklesError(f"{where}: {name}[{i}] must be {n} numbers or null")
        out[i] = v
    if not np.isfinite(out[~np.isnan(out).any(axis=1)]).all():
        raise WrinklesError(f"{where}: {name} holds an infinite value")
    return out


@dataclass
class UVAdaptation:
    """The adapted map and what went into it."""

    normals: np.ndarray  # (H, W, 3) float32 unit, OpenGL tangent frame
    face: np.ndarray  # (H, W) float32: the feathered face region that got wrinkles
    pairs: int  # landmark pairs used
    dropped_null: int = 0
    merged: list[int] = field(default_factory=list)  # pairs dropped: coincident in UV or photo


def pair_uv_landmarks(photo_points: np.ndarray, uv: np.ndarray, size: tuple[int, int]):
    """Photo pixels and UV texel positions paired by index; nulls dropped, coincident ones merged."""
    photo = np.asarray(photo_points, dtype=np.float64)
    if len(photo) != len(uv):
        raise WrinklesError(
            f"the photo landmarks have {len(photo)} points, the UV landmarks {len(uv)}; they must correspond one to one"
        )
    ok = np.isfinite(photo).all(axis=1) & np.isfinite(uv).all(axis=1)
    w, h = size
    texel = uv[ok] * (w, h) - 0.5
    photo_ok, texel, merged = drop_coincident(photo[ok], texel, tol=0.5)
    if len(texel) < MIN_PAIRS:
        raise WrinklesError(
            f"{len(texel)} usable landmark pairs after dropping nulls and coincident points; at least {MIN_PAIRS} are needed"
        )
    return photo_ok, texel, int((~ok).sum()), [int(i) for i in np.flatnonzero(ok)[merged]]


def uv_coverage(uvs: list[np.ndarray], triangles: list[np.ndarray], size: tuple[int, int]) -> np.ndarray:
    """Which texels of a ``size`` (W, H) map the mesh's UV triangles cover, ``(H, W)`` bool.

    Parameters
    ----------
    uvs : list of (V, 2) float
        Each primitive's texture coordinates.
    triangles : list of (T, 3) int
        Each primitive's triangles.
    size : (int, int)
        The map's ``(W, H)``.

    Returns
    -------
    (H, W) bool
    """
    w, h = size
    cover = np.zeros((h, w), np.uint8)
    for uv, tri in zip(uvs, triangles, strict=True):
        if len(tri) == 0:
            continue
        px = np.round((uv * (w, h) - 0.5) * 16).astype(np.int32)
        cv2.fillPoly(cover, list(px[tri]), 1, lineType=cv2.LINE_8, shift=4)
    return cover.astype(bool)


def pad_gutters(normals: np.ndarray, covered: np.ndarray, width: int = GUTTER) -> np.ndarray:
    """Texels outside every UV island take the nearest island texel's normal, up to ``width`` texels
    out, so mipmapping never averages an island's edge with what lies across the seam."""
    if covered.all() or not covered.any():
        return normals
    dist, labels = cv2.distanceTransformWithLabels(
        (~covered).astype(np.uint8), cv2.DIST_L2, 5, labelType=cv2.DIST_LABEL_PIXEL
    )
    ys, xs = np.nonzero(covered)
    lut = np.zeros(labels.max() + 1, np.int64)
    lut[labels[ys, xs]] = ys * covered.shape[1] + xs
    near = lut[labels]
    grow = (~covered) & (dist <= width)
    out = normals.copy()
    flat = normals.reshape(-1, 3)
    out[grow] = flat[near[grow]]
    return out


def adapt_to_uv(
    normals: np.ndarray,
    photo_points: np.ndarray,
    uv: np.ndarray,
    size: tuple[int, int] = DEFAULT_SIZE,
    covered: np.ndarray | None = None,
    smoothing: float = 0.0,
) -> UVAdaptation:
    """A photo-frame normal map into a ``size`` (W, H) map of UV space (paper section 3.2).

    A thin-plate warp from UV texels to photo pixels resamples the normals and turns their tangent
    x and y by the warp's local rotation (polar decomposition of its Jacobian). Only the face region
    (the landmarks' UV hull, feathered) gets wrinkles; the rest is flat. ``covered`` (the mesh's UV
    islands, :func:`uv_coverage`) lets the islands be padded into their gutters.

    Parameters
    ----------
    normals : (h, w, 3) float32
        The photo-frame wrinkle map, unit normals (OpenGL tangent frame).
    photo_points : (N, 2) float
        Its landmarks, in the map's pixels.
    uv : (N, 2) float
        The same landmarks in the character's UV space (glTF texture coordinates), NaN where unknown.
    size : (int, int)
        The UV map's ``(W, H)``.
    covered : (H, W) bool, optional
        The texels the mesh's UV triangles cover.
    smoothing : float
        Thin-plate regularisation.

    Returns
    -------
    UVAdaptation
        ``normals`` ``(H, W, 3)`` float32 unit, ``face`` the feathered region that got wrinkles, the
        pairs used, dropped and merged.
    """
    photo, texel, nulls, merged = pair_uv_landmarks(photo_points, uv, size)
    w, h = size
    tps = fit_tps(texel, photo, smoothing=smoothing)
    face = hull_mask(texel, (h, w), FACE_FEATHER * float(np.ptp(texel, axis=0).max()))
    out = np.zeros((h, w, 3), np.float32)
    out[..., 2] = 1.0
    rows, cols = np.nonzero(face.any(axis=1))[0], np.nonzero(face.any(axis=0))[0]
    if len(rows) and len(cols):
        # only the face's bounding box is warped (two texels more, for the Jacobian's differences)
        y0, y1 = max(0, rows[0] - 2), min(h, rows[-1] + 3)
        x0, x1 = max(0, cols[0] - 2), min(w, cols[-1] + 3)
        step = default_step(h, w, len(texel))  # the full map's grid, so the box costs its share
        mx, my = dense_map(lambda p: tps(p + (x0, y0)), (y1 - y0, x1 - x0), step)
        box = warp_normals(normals, mx, my)
        f = face[y0:y1, x0:x1]
        # flat (0, 0, 1) outside the face, blended in over its feathered border
        box *= f[..., None]
        box[..., 2] += 1.0 - f
        out[y0:y1, x0:x1] = _unit(box)
    if covered is not None:
        out = pad_gutters(out, covered)
    return UVAdaptation(out.astype(np.float32), face, len(texel), nulls, merged)
