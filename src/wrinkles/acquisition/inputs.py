"""Reading and checking what the caller gives: the photos, their landmarks, the mask and the base."""

from __future__ import annotations

import os
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from ..errors import WrinklesError
from ..io.images import read_grey, read_image
from ..io.landmarks import check_points_on_image, read_landmark_file
from ..warp.tps import check_landmark_pair, drop_coincident
from .normals import base_gradient
from .options import AcquisitionOptions

ImageLike = "np.ndarray | str | os.PathLike"


@dataclass
class Inputs:
    """The photos, their landmarks and the optional planes, read and checked (stage "read").

    Attributes
    ----------
    neutral, expression : (H, W, 3) or (H, W) arrays
        The photos as read (code values or floats).
    source_neutral, source_expression : str or None
        Their paths, where they were given as paths.
    points_neutral, points_expression : (N, 2) float64
        Corresponding landmarks (x right, y down, pixels), coincident pairs dropped.
    detected : bool
        The landmarks were detected (MediaPipe), not given.
    regions : list of str
        The wrinkle zones that make the mask (empty: none).
    user_mask : (H, W) float32 or None
        The caller's mask, 0..1.
    nz : float or (H, W) float32
        The neutral normal's z (Eq. 2).
    warnings : list of str
        Notes for the user.
    dropped : list of int
        Indices of the landmark pairs left out (coincident points).
    raw_neutral, raw_expression : (N, 2) float64 or None
        The landmarks before any pair was dropped.
    base : (H, W, 2) float32 or None
        The neutral skin's large-scale height gradient, when base normals were given.
    """

    neutral: np.ndarray
    expression: np.ndarray
    source_neutral: str | None
    source_expression: str | None
    points_neutral: np.ndarray
    points_expression: np.ndarray
    detected: bool
    regions: list[str]
    user_mask: np.ndarray | None
    nz: float | np.ndarray
    warnings: list[str] = field(default_factory=list)
    dropped: list[int] = field(default_factory=list)
    raw_neutral: np.ndarray | None = None
    raw_expression: np.ndarray | None = None
    base: np.ndarray | None = None

    def skin_tested(self, opts: AcquisitionOptions) -> bool:
        """Whether the skin test applies: asked for, both photos in colour, no mask of the user's."""
        return bool(opts.skin) and self.neutral.ndim == 3 == self.expression.ndim and self.user_mask is None


def _load_image(x, what: str) -> tuple[np.ndarray, str | None]:
    if isinstance(x, (str, os.PathLike)):
        return read_image(x, what=what), str(x)
    arr = np.asarray(x)
    if arr.ndim not in (2, 3) or (arr.ndim == 3 and arr.shape[2] not in (1, 3, 4)):
        raise WrinklesError(f"{what}: expected an (H, W) or (H, W, 3) image, got shape {arr.shape}")
    if arr.shape[0] < 2 or arr.shape[1] < 2:
        raise WrinklesError(f"{what}: image of {arr.shape[1]}x{arr.shape[0]} pixels is too small")
    if arr.ndim == 3 and arr.shape[2] == 1:
        arr = arr[..., 0]
    return arr, None


def _load_points(x, what: str, image: np.ndarray, source: str | None) -> np.ndarray:
    if isinstance(x, (str, os.PathLike)):
        lm = read_landmark_file(x)
        if lm.image_size is not None:
            w, h = image.shape[1], image.shape[0]
            if tuple(lm.image_size) != (w, h):
                raise WrinklesError(
                    f"{what} {str(x)!r} was made for a {lm.image_size[0]}x{lm.image_size[1]} image, "
                    f"but {source or 'the photo'} is {w}x{h}"
                )
        return lm.points
    return np.asarray(x, dtype=np.float64)


def _load_plane(x, what: str, shape: tuple[int, int]) -> np.ndarray:
    arr = read_grey(x, what=what) if isinstance(x, (str, os.PathLike)) else np.asarray(x, dtype=np.float32)
    if arr.ndim == 3 and arr.shape[2] in (1, 3, 4):
        arr = arr[..., :3].mean(axis=2) if arr.shape[2] >= 3 else arr[..., 0]
    _check_plane(arr, what, shape, ndim=2)
    return arr.astype(np.float32)


def _check_plane(arr: np.ndarray, what: str, shape: tuple[int, int], ndim: int) -> None:
    """A map given with the photos: ``ndim`` axes, the first two the neutral's size; finite."""
    if arr.ndim != ndim or arr.shape[:2] != tuple(shape):
        raise WrinklesError(
            f"{what} is {arr.shape[1] if arr.ndim > 1 else '?'}x{arr.shape[0]}, "
            f"the neutral photo is {shape[1]}x{shape[0]}; they must be the same size"
        )
    if not np.all(np.isfinite(arr)):
        raise WrinklesError(f"{what} has NaN or infinite values")


def read_inputs(
    neutral,
    expression,
    landmarks_neutral,
    landmarks_expression,
    *,
    mask=None,
    regions=None,
    nz=1.0,
    base=None,
    say: Callable[[str], None] = lambda msg: None,
) -> Inputs:
    """Read and check the photos, the landmarks (detected when both are None), the mask, ``nz`` and
    the ``base`` normals (:func:`_load_base`)."""
    from ..landmarks.regions import parse_regions

    region_names = parse_regions(regions)
    if (landmarks_neutral is None) != (landmarks_expression is None):
        raise WrinklesError("give landmarks for both photos, or for neither (then both are detected)")
    if mask is not None and region_names:
        raise WrinklesError("give a mask or regions, not both")
    say("reading photos")
    img_n, src_n = _load_image(neutral, "neutral photo")
    img_e, src_e = _load_image(expression, "expression photo")
    detected = landmarks_neutral is None
    notes: list[str] = []
    if detected:
        from ..landmarks import detect_landmarks

        say("detecting face landmarks (MediaPipe face mesh, 478 points, and iris network)")
        fn = detect_landmarks(img_n, f"the neutral photo {src_n!r}" if src_n else "the neutral photo")
        fe = detect_landmarks(img_e, f"the expression photo {src_e!r}" if src_e else "the expression photo")
        pts_n, pts_e = fn.points, fe.points
        notes = fn.warnings + fe.warnings
        for n in notes:
            say(f"warning: {n}")
        if mask is None and not region_names:
            region_names = parse_regions("all")
    else:
        pts_n = _load_points(landmarks_neutral, "neutral landmarks", img_n, src_n)
        pts_e = _load_points(landmarks_expression, "expression landmarks", img_e, src_e)
    raw_neutral = np.asarray(pts_n, dtype=np.float64).copy()
    raw_expression = np.asarray(pts_e, dtype=np.float64).copy()
    pts_n, pts_e, dropped = drop_coincident(pts_n, pts_e)
    if dropped:
        notes = [
            *notes,
            f"{len(dropped)} landmark pairs dropped: their points coincide with others' "
            f"(indices {', '.join(map(str, dropped[:8]))}{', ...' if len(dropped) > 8 else ''})",
        ]
    pts_n, pts_e = check_landmark_pair(pts_n, pts_e, "neutral landmarks", "expression landmarks")
    if not detected:
        check_points_on_image(pts_n, img_n.shape, "neutral landmarks", src_n)
        check_points_on_image(pts_e, img_e.shape, "expression landmarks", src_e)
    if region_names and len(pts_n) != 478:
        raise WrinklesError(
            f"regions need the 478 MediaPipe landmarks, the landmark files have {len(pts_n)} points "
            "(leave the landmark files out to detect them)"
        )
    shape = img_n.shape[:2]
    user_mask = None if mask is None else _load_plane(mask, "mask", shape)
    nz_v, grad = _load_nz(nz, base, shape)
    return Inputs(
        neutral=img_n,
        expression=img_e,
        source_neutral=src_n,
        source_expression=src_e,
        points_neutral=pts_n,
        points_expression=pts_e,
        detected=detected,
        regions=region_names,
        user_mask=user_mask,
        nz=nz_v,
        warnings=notes,
        dropped=dropped,
        raw_neutral=raw_neutral,
        raw_expression=raw_expression,
        base=grad,
    )


def _load_nz(nz, base, shape: tuple[int, int]) -> tuple[float | np.ndarray, np.ndarray | None]:
    """``nz`` (a number in (0, 1] or a map) and the ``base`` normals (:func:`_load_base`) read and
    checked: the nz, and the base's height gradient (None without one; then its z is the nz)."""
    if isinstance(nz, (int, float)):
        if not (0.0 < float(nz) <= 1.0):
            raise WrinklesError(f"nz must be in (0, 1], got {nz}")
        nz_v: float | np.ndarray = float(nz)
    else:
        nz_v = np.clip(_load_plane(nz, "nz map", shape), 0.0, 1.0)
    if base is None:
        return nz_v, None
    if not isinstance(nz, (int, float)) or float(nz) != 1.0:
        raise WrinklesError("give nz or the base normals, not both (the base normals' z is the nz)")
    grad = _load_base(base, shape)
    return (1.0 / np.sqrt(1.0 + (grad * grad).sum(axis=2))).astype(np.float32), grad


def _load_base(x, shape: tuple[int, int]) -> np.ndarray:
    """The base normals (a normal-map path, OpenGL convention, or unit normals ``(H, W, 3)`` in the
    normal frame) as the large-scale surface's height gradient ``(H, W, 2)``
    (:func:`.normals.base_gradient`)."""
    what = "base normal map"
    if isinstance(x, (str, os.PathLike)):
        from ..io.normalmaps import read_normal_map

        n = read_normal_map(x)
    else:
        n = np.asarray(x, dtype=np.float32)
        if n.ndim != 3 or n.shape[2] != 3:
            raise WrinklesError(f"{what} must be (H, W, 3) normals, got shape {n.shape}")
    _check_plane(n, what, shape, ndim=3)
    if np.any(n[..., 2] <= 0.0):
        raise WrinklesError(f"{what} has normals facing away from the camera (z <= 0)")
    return base_gradient(n / np.linalg.norm(n, axis=2, keepdims=True))
