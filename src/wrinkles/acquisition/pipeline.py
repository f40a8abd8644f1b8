"""The acquisition pipeline: two photos and their landmarks to a wrinkle normal map (section 3.1).

Steps: register the expression onto the neutral with a thin-plate warp (neutral pixel -> where to
sample the expression), take the ratio of linear luminances (Eq. 1), normalise and clean it, and
turn it into normals (Eq. 2, 3) inside a feathered mask.
"""

from __future__ import annotations

import os
import time
from dataclasses import dataclass, field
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
from .ratio import (
    luminance,
    ratio_image,
    remove_specular,
    shading_lowpass,
    skin_colour,
    smooth_blur,
    spread,
    weighted_median,
)

METHODS = ("robust", "literal")
# Defaults chosen by measurement on the ground-truth pairs (benchmarks/ground_truth.py).
DEFAULT_BLUR = 1.5
DEFAULT_DIRECTION_BLUR = 6.0
DEFAULT_FLATTEN = 32.0
DEFAULT_GRADIENT_FLOOR = 3e-4
DETECTED_SMOOTHING = 0.1  # lowest leave-one-out residual on real pairs (benchmarks/real_pairs.py)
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
    landmarks_neutral=None,
    landmarks_expression=None,
    *,
    mask=None,
    regions=None,
    blur: float | None = None,
    nz: float | np.ndarray | str | os.PathLike = 1.0,
    sign: str = "valley",
    linear: bool = False,
    normalize: bool = True,
    smoothing: float | None = None,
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
    landmarks_neutral, landmarks_expression : (N, 2) array of (x, y), a landmark file path, or None
        Corresponding points on the two photos (JSON, ``.pts``, ``.tem`` or CSV files). Both None:
        detected on both photos (MediaPipe's 478-point face mesh).
    mask : (H, W) array in [0, 1], a grey image path, or None
        Where details are extracted (feathered). None: the wrinkle regions when the landmarks were
        detected, else the neutral landmarks' convex hull.
    regions : "all", a list or comma-separated names of wrinkle regions, or None
        Build the mask from these regions of the face mesh (needs detected or 478-point landmarks);
        the ratio is then also normalised by its median in each region.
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
        Thin-plate regularisation (0 interpolates the landmarks exactly); default 0 for given
        landmarks, 0.1 for detected ones (whose points jitter by a pixel or two between photos).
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
    pts_n, pts_e = check_landmark_pair(pts_n, pts_e, "neutral landmarks", "expression landmarks")
    if region_names and len(pts_n) != 478:
        raise WrinklesError(
            f"regions need the 478 MediaPipe landmarks, the landmark files have {len(pts_n)} points "
            "(leave the landmark files out to detect them)"
        )
    shape = img_n.shape[:2]
    user_mask = None if mask is None else _load_plane(mask, "mask", shape)
    if isinstance(nz, (int, float)):
        if not (0.0 < float(nz) <= 1.0):
            raise WrinklesError(f"nz must be in (0, 1], got {nz}")
        nz_v: float | np.ndarray = float(nz)
    else:
        nz_v = np.clip(_load_plane(nz, "nz map", shape), 0.0, 1.0)
    t = lap("read", t0)

    if smoothing is None:
        smoothing = DETECTED_SMOOTHING if detected else 0.0
    say(f"registering ({len(pts_n)} landmarks, thin-plate spline)")
    tps = fit_tps(pts_n, pts_e, smoothing=smoothing)
    map_x, map_y = dense_map(tps, shape, grid_step)
    valid = inside(map_x, map_y, img_e.shape)
    t = lap("register", t)

    zones = None
    if region_names:
        from ..landmarks.regions import region_masks

        zones = region_masks(pts_n, shape, region_names)
        m = np.maximum.reduce(list(zones.values())).astype(np.float32)
    elif user_mask is not None:
        m = _masks.feather_mask(user_mask, feather if feather is not None else 0.01 * min(shape))
    else:
        m = _masks.hull_mask(pts_n, shape, feather)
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
    region_medians = {}
    if normalize and zones and not literal:
        # each region to its own median: skin shading and exposure differ across the face
        num = np.zeros(shape, np.float32)
        den = np.zeros(shape, np.float32)
        for name, z in zones.items():
            zm = z * valid
            if (zm > 0.5).sum() < 50:
                continue
            region_medians[name] = weighted_median(r, zm)
            num += zm * np.float32(region_medians[name])
            den += zm
        level = np.where(den > 1e-3, num / np.maximum(den, 1e-3), 1.0).astype(np.float32)
        r /= level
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
    n = normals_from_ratio(
        r_tilt, r_dir, nz=nz_v, sign=SIGNS[sign], gradient_floor=floor, mask=m, shrink=NOISE_SHRINK * noise
    )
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
            "mask": "regions" if region_names else "user" if user_mask is not None else "landmark hull",
            "regions": region_names,
            "landmarks": "detected (mediapipe-478)" if detected else "given",
        },
        "warnings": notes,
        "ratio": {
            "median_before_normalization": med,
            "noise": float(noise),
            "region_medians": {k: round(v, 5) for k, v in region_medians.items()},
            "masked_fraction": float(np.mean(m > 0.5)),
            "warp_outside_expression_fraction": float(1.0 - valid.mean()),
        },
        "seconds": times,
    }
    return AcquisitionResult(
        normals=n, ratio=r_tilt, mask=m, report=report, warp=tps, _expression=img_e, _maps=(map_x, map_y)
    )
