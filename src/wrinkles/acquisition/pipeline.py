"""The acquisition pipeline: two photos and their landmarks to a wrinkle normal map (section 3.1).

Steps: register the expression onto the neutral with a thin-plate warp (neutral pixel -> where to
sample the expression), take the ratio of linear luminances (Eq. 1), normalise and clean it, and
turn it into normals (Eq. 2, 3) inside a feathered mask.
"""

from __future__ import annotations

import os
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable

import numpy as np

from ..errors import WrinklesError
from ..io.images import read_grey, read_image
from ..io.landmarks import read_landmark_file
from ..warp import dense_map, fit_tps, inside, warp_image
from ..warp.tps import ThinPlateSpline, check_landmark_pair
from . import masks as _masks
from .normals import SIGNS, normals_from_ratio
from .ratio import blur as _blur
from .ratio import luminance, ratio_image, remove_specular, shading_lowpass, skin_colour, smooth_blur, spread, weighted_median

METHODS = ("robust", "literal")
# Defaults chosen by measurement on the ground-truth pairs (benchmarks/ground_truth.py).
DEFAULT_BLUR = 1.0
DEFAULT_DIRECTION_BLUR = 6.0
DEFAULT_FLATTEN = 32.0
DEFAULT_GRADIENT_FLOOR = 3e-4
NOISE_SHRINK = 1.5  # in units of the ratio noise (robust spread), measured on the ground truth

ImageLike = "np.ndarray | str | os.PathLike"


@dataclass
class AcquisitionResult:
    """What :func:`acquire` returns.

    Attributes
    ----------
    normals : (H, W, 3) float32
        Unit wrinkle normals in the neutral photo's frame (OpenGL tangent frame).
    ratio : (H, W) float32
        The ratio image after normalisation and clean-up, the one whose values give the tilt.
    warped : (H, W, 3) or (H, W), the expression's dtype
        The expression photo registered onto the neutral.
    mask : (H, W) float32
        The soft mask used (1: details kept), including where the warp left the expression photo.
    report : dict
        Parameters, landmark residuals and time per stage, as written to ``report.json``.
    """

    normals: np.ndarray
    ratio: np.ndarray
    mask: np.ndarray
    report: dict = field(default_factory=dict)
    warp: ThinPlateSpline | None = None
    _expression: np.ndarray | None = field(default=None, repr=False)
    _maps: tuple | None = field(default=None, repr=False)
    _warped: np.ndarray | None = field(default=None, repr=False)

    @property
    def warped(self) -> np.ndarray:
        """The expression photo registered onto the neutral (computed on first use)."""
        if self._warped is None:
            self._warped = warp_image(self._expression, *self._maps)
            self._expression = self._maps = None
        return self._warped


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
    if arr.shape != tuple(shape):
        raise WrinklesError(
            f"{what} is {arr.shape[1] if arr.ndim > 1 else '?'}x{arr.shape[0]}, "
            f"the neutral photo is {shape[1]}x{shape[0]}; they must be the same size"
        )
    if not np.all(np.isfinite(arr)):
        raise WrinklesError(f"{what} has NaN or infinite values")
    return arr.astype(np.float32)


def acquire(
    neutral,
    expression,
    landmarks_neutral,
    landmarks_expression,
    *,
    mask=None,
    blur: float | None = None,
    nz: float | np.ndarray | str | os.PathLike = 1.0,
    sign: str = "valley",
    linear: bool = False,
    normalize: bool = True,
    smoothing: float = 0.0,
    method: str = "robust",
    direction_blur: float | None = None,
    specular: bool | None = None,
    flatten: float | None = None,
    feather: float | None = None,
    grid_step: int | None = None,
    progress: Callable[[str], None] | None = None,
) -> AcquisitionResult:
    """Two photos of one face, neutral and with an expression, to a wrinkle normal map.

    Parameters
    ----------
    neutral, expression : (H, W, 3) or (H, W) array, or a path
        The photos (uint8 / uint16 code values or floats in [0, 1]); they may differ in size. The
        output has the neutral's size.
    landmarks_neutral, landmarks_expression : (N, 2) array of (x, y), or a landmark file path
        Corresponding points on the two photos (JSON, ``.pts``, ``.tem`` or CSV files).
    mask : (H, W) array in [0, 1], a grey image path, or None
        Where details are extracted (feathered). None: the neutral landmarks' convex hull.
    blur : float
        Gaussian sigma in pixels applied to the ratio before the tilt is read from it.
    nz : float, (H, W) array or grey image path
        The neutral normal's z (Eq. 2); 1 = skin parallel to the image plane.
    sign : "valley" or "bulge"
        Valleys tilt the normal toward the darker side (s = -1), bulges away from it.
    linear : bool
        The photos are already linear light (no sRGB decoding).
    normalize : bool
        Divide the ratio by its median over the mask (exposure differences between the shots).
    smoothing : float
        Thin-plate regularisation (0 interpolates the landmarks exactly).
    method : "robust" or "literal"
        ``literal`` is section 3.1 as written (one blur, the azimuth from the same ratio);
        ``robust`` adds the shading flattening and the two-scale azimuth described in the README.
    direction_blur : float
        (robust) sigma of the ratio whose gradient gives the azimuth.
    specular : bool
        (robust, default on) take the white specular reflection off both photos before the ratio,
        by a per-pixel dichromatic split against the skin's median colour.
    flatten : float
        (robust) sigma of the low-pass the ratio is divided by, removing shading changes broader
        than wrinkles (exposure gradients, a flash off the lens axis, head motion); 0 turns it off.
    feather : float
        Feather width of the mask border in pixels (default: 4 % of the landmark hull's size).
    grid_step : int
        Spacing of the coarse grid the warp is evaluated on (default: about 256 cells a side).
    progress : callable
        Called with a short message as each stage starts.
    """
    say = progress or (lambda msg: None)
    times: dict[str, float] = {}
    t0 = time.perf_counter()

    def lap(name: str, start: float) -> float:
        now = time.perf_counter()
        times[name] = round(now - start, 4)
        return now

    if method not in METHODS:
        raise WrinklesError(f"unknown method {method!r} (use one of: {', '.join(METHODS)})")
    if sign not in SIGNS:
        raise WrinklesError(f"unknown sign {sign!r} (use one of: {', '.join(SIGNS)})")
    for name, v in (("blur", blur), ("direction_blur", direction_blur), ("flatten", flatten), ("feather", feather)):
        if v is not None and (not np.isfinite(v) or v < 0):
            raise WrinklesError(f"{name} must be a number >= 0, got {v}")
    blur = DEFAULT_BLUR if blur is None else float(blur)
    literal = method == "literal"
    direction_blur = 0.0 if literal else (DEFAULT_DIRECTION_BLUR if direction_blur is None else float(direction_blur))
    specular = (not literal) if specular is None else bool(specular)
    flatten = 0.0 if literal else (DEFAULT_FLATTEN if flatten is None else float(flatten))

    say("reading photos")
    img_n, src_n = _load_image(neutral, "neutral photo")
    img_e, src_e = _load_image(expression, "expression photo")
    pts_n = _load_points(landmarks_neutral, "neutral landmarks", img_n, src_n)
    pts_e = _load_points(landmarks_expression, "expression landmarks", img_e, src_e)
    pts_n, pts_e = check_landmark_pair(pts_n, pts_e, "neutral landmarks", "expression landmarks")
    shape = img_n.shape[:2]
    user_mask = None if mask is None else _load_plane(mask, "mask", shape)
    if isinstance(nz, (int, float)):
        if not (0.0 < float(nz) <= 1.0):
            raise WrinklesError(f"nz must be in (0, 1], got {nz}")
        nz_v: float | np.ndarray = float(nz)
    else:
        nz_v = np.clip(_load_plane(nz, "nz map", shape), 0.0, 1.0)
    t = lap("read", t0)

    say(f"registering ({len(pts_n)} landmarks, thin-plate spline)")
    tps = fit_tps(pts_n, pts_e, smoothing=smoothing)
    map_x, map_y = dense_map(tps, shape, grid_step)
    valid = inside(map_x, map_y, img_e.shape)
    t = lap("register", t)

    m = user_mask if user_mask is not None else _masks.hull_mask(pts_n, shape, feather)
    if user_mask is not None:
        m = _masks.feather_mask(m, feather if feather is not None else 0.01 * min(shape))
    m *= valid
    t = lap("mask", t)

    colour = None
    if specular and img_n.ndim == 3 and img_e.ndim == 3:
        say("luminance, less the specular")
        colour = skin_colour(img_n, m, linear)
        y_n = remove_specular(img_n, colour, linear)
        y_e = remove_specular(img_e, colour, linear)
    else:
        say("luminance")
        y_n = luminance(img_n, linear)
        y_e = luminance(img_e, linear)
    t = lap("luminance", t)

    say("warping the expression photo")
    y_e = warp_image(y_e, map_x, map_y)
    t = lap("warp", t)

    say("ratio image")
    r = ratio_image(y_e, y_n, valid)
    del y_e, y_n
    med = weighted_median(r, m) if normalize else 1.0
    if normalize and med > 0:
        r *= np.float32(1.0 / med)
    if flatten > 0:
        r /= np.maximum(shading_lowpass(r, m, flatten), np.float32(1e-3))
    r_tilt = _blur(r, blur)
    noise = 0.0
    if not literal and NOISE_SHRINK > 0:
        # soft threshold on the darkening at the ratio's own noise level (robust spread over the mask)
        noise = 1.4826 * spread(r_tilt, m)
    r_dir = smooth_blur(r, direction_blur) if direction_blur > blur else r_tilt
    del r
    t = lap("ratio", t)

    say("normals")
    floor = 1e-6 if literal else DEFAULT_GRADIENT_FLOOR
    n = normals_from_ratio(r_tilt, r_dir, nz=nz_v, sign=SIGNS[sign], gradient_floor=floor, mask=m,
                           shrink=NOISE_SHRINK * noise)
    if noise > 0:
        np.minimum(r_tilt + np.float32(NOISE_SHRINK * noise), np.float32(1.0), out=r_tilt)
    t = lap("normals", t)
    times["total"] = round(t - t0, 4)

    report = {
        "neutral": {"source": src_n, "size": [int(shape[1]), int(shape[0])]},
        "expression": {"source": src_e, "size": [int(img_e.shape[1]), int(img_e.shape[0])]},
        "landmarks": {
            "count": int(len(pts_n)),
            "leave_one_out_residual_px": {
                "mean": float(np.mean(tps.loo_residuals)),
                "median": float(np.median(tps.loo_residuals)),
                "max": float(np.max(tps.loo_residuals)),
            },
            "fit_residual_px_max": float(np.max(tps.fit_residuals)),
        },
        "parameters": {
            "method": method,
            "blur": blur,
            "direction_blur": direction_blur,
            "flatten": flatten,
            "specular_removal": bool(colour is not None),
            "nz": nz_v if isinstance(nz_v, float) else "map",
            "sign": sign,
            "linear": bool(linear),
            "normalize": bool(normalize),
            "smoothing": float(smoothing),
            "mask": "user" if user_mask is not None else "landmark hull",
        },
        "ratio": {
            "median_before_normalization": med,
            "noise": float(noise),
            "masked_fraction": float(np.mean(m > 0.5)),
            "warp_outside_expression_fraction": float(1.0 - valid.mean()),
        },
        "seconds": times,
    }
    return AcquisitionResult(normals=n, ratio=r_tilt, mask=m, report=report, warp=tps, _expression=img_e, _maps=(map_x, map_y))
