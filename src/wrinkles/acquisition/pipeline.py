"""The acquisition pipeline: two photos and their landmarks to a wrinkle normal map (section 3.1).

Steps: register the expression onto the neutral with a thin-plate warp (neutral pixel -> where to
sample the expression), take the ratio of linear luminances (Eq. 1), normalise and clean it, and
turn it into normals (Eq. 2, 3) inside a feathered mask.
"""

from __future__ import annotations

import os
import time
from collections.abc import Callable
from dataclasses import asdict, dataclass, field, replace
from functools import partial
from typing import NamedTuple

import cv2
import numpy as np

from ..choices import ACQUISITION_METHODS
from ..errors import WrinklesError
from ..io.images import read_grey, read_image
from ..io.landmarks import check_points_on_image, read_landmark_file
from ..warp import dense_map, fit_tps, inside, warp_image
from ..warp.refine import refine_map
from ..warp.tps import ThinPlateSpline, check_landmark_pair, drop_coincident
from . import masks as _masks
from . import valleys
from .blocks import for_row_blocks
from .normals import (
    SIGNS,
    base_gradient,
    crease_probability,
    normals_from_axis,
    normals_from_ratio,
    posterior_ratio,
    ratio_on_base,
)
from .ratio import (
    SPECULAR_SIGMA,
    TRIM_BLUR,
    chroma_feature,
    linear_rgb,
    luminance,
    ratio_image,
    remove_specular,
    shading_levels,
    shading_lowpass,
    shared_specular_ratio,
    skin_colour,
    smooth_blur,
    specular_estimates,
    spread,
    weighted_median,
)
from .ratio import blur as _blur

METHODS = ACQUISITION_METHODS
# Defaults chosen by measurement on the ground-truth suite (benchmarks/ground_truth.py, tuning seeds).
DEFAULT_BLUR = 1.5  # literal's tilt blur (round)
ROBUST_BLUR = 0.75  # robust's, across the creases (along them valleys.ALONG_BLUR); the CLI's --help says both
DEFAULT_DIRECTION_BLUR = 3.5  # the coarse scale at which each valley is one band (valleys.valley_sign)
DEFAULT_FLATTEN = 32.0
FLATTEN_TRIM = 3.0  # the trimmed shading level keeps pixels within this many noise levels of the first
DETECTED_SMOOTHING = 0.1  # lowest leave-one-out residual on real pairs (benchmarks/real_pairs.py)
# a big face is read on its photos reduced by an integer factor, about this many of their pixels to
# a reference pixel (work_factor), then the normals scaled back up; on suite pairs enlarged 3, 4 and
# 6 times, 1 scored as the photos' own pixels or better (within 0.4 degree either way, the README)
WORK_REDUCTION = 1.0
# inside the detected valleys the specular is estimated at this finer blur (pixels of a reference
# face; fine_specular): the highlight a crease's walls lose is a few pixels wide, and at
# SPECULAR_SIGMA it stays in the ratio as tilt (realistic sweep 1.19 of the truth at 20 degrees);
# tuning seeds, five-profile realistic mean 8.88 to 8.38, clean families unchanged, the clean 5 degree
# sweep 0.65 to 0.60 (unclamped, realistic: 2 px 8.53, 4 px 8.52, 6 px 8.59)
SPECULAR_FINE_SIGMA = 4.0
# the valleys are detected (valleys.valley_fields) on the ratio less one specular estimate shared by
# both photos (ratio.shared_specular_ratio), whose noise cancels on flat skin; the tilt and the sign
# keep each photo's own. Validation seeds 200 to 207: realistic 5 degree sweep 0.56 to 0.71, flat-skin
# false detail at most 0.76 to 0.63, five-profile mean 7.39 / 8.65 to 7.39 / 8.62, sharp quadratic
# realistic 7.07 to 7.12 (docs/measurements.md)
SHARED_SPECULAR_DETECTION = True
# inside the valleys as detected, the tilt is the mean the noisy reading allows
# (normals.posterior_ratio), not acos of the reading clamped to 1, under a flat prior on the
# darkening (PRIOR_ALONG: an exponential one, its mean the valley's darkening smoothed along the
# crease, which shifts every reading lighter by noise^2 / mean: a fifth of a clean 5 degree wall's
# darkening). With the specular estimate averaged in linear light and the ring (RING_PRIOR), on
# validation seeds 200 to 207: the clean 5 degree sweep 0.62 to 0.72, the realistic 5 to 30 degrees
# within 0.95 to 1.18, the mean of five 7.03 / 8.38 to 7.07 / 8.50 (docs/measurements.md)
POSTERIOR_TILT = True
PRIOR_ALONG = False
# the ring the detected valleys are grown by (valleys.DETECT_GROW, a wall's shallow end or flat skin)
# is read as in the valleys, its tilt then times how likely it is a wall (normals.crease_probability),
# RING_PRIOR before the reading: even odds (None: the ring's tilt is acos of the reading clamped to 1)
RING_PRIOR: float | None = 0.5
# robust registers the expression's luminance (and its specular estimates) bicubically, not
# bilinearly: bilinear resampling smooths the skin's texture by how far each pixel falls between
# two, which the neutral does not share (texture left in the ratio as noise), and a shallow crease's
# wall with it. Validation seeds 200 to 207: the clean 5 degree sweep 0.59 to 0.62, the mean of five
# 7.00 / 8.34 to 7.03 / 8.38 (docs/measurements.md)
CUBIC_WARP = True
# the valleys are detected on a ratio flattened by a level whose margin (ratio.shading_levels'
# crease_margin, 2 %) is at most this many noise levels of its blocks: a clean photo's blocks spread
# far less than 2 %, and a shallow crease's blocks, kept in at 2 %, sank the level and its own
# darkening under the detection. A broad darkening's envelope still divides the tilt's ratio as the
# 2 % margin's level sees it (valleys.valley_fields' transfer). Tuning / validation seeds 200 to 207,
# the clean 5 degree sweep 0.73 / 0.72 to 0.77 / 0.75 (3 noise levels: 0.75 / 0.74), the mean of five
# on the validation seeds 7.07 / 8.50 to 7.09 / 8.52 (None: 2 %; docs/measurements.md)
DETECTION_MARGIN_NOISE: float | None = 2.0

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
    _ratio: np.ndarray = field(repr=False)
    _mask: np.ndarray = field(repr=False)
    report: dict = field(default_factory=dict)
    warp: ThinPlateSpline | None = None
    landmarks_neutral: np.ndarray | None = None  # (N, 2) as given or detected, before any pair was dropped
    landmarks_expression: np.ndarray | None = None  # (N, 2) likewise, on the expression photo
    _expression: np.ndarray | None = field(default=None, repr=False)
    _maps: tuple | Callable | None = field(default=None, repr=False)
    _warped: np.ndarray | None = field(default=None, repr=False)
    _factor: int = field(default=1, repr=False)  # ratio and mask are the reduced photos' (work_factor)

    @property
    def ratio(self) -> np.ndarray:
        """The clean ratio at the neutral's size (scaled up on first use when it was read reduced)."""
        if self._factor > 1:
            self._ratio = _enlarge(self._ratio, self._factor, self.normals.shape[:2])
            self._mask = _enlarge(self._mask, self._factor, self.normals.shape[:2])
            self._factor = 1
        return self._ratio

    @property
    def mask(self) -> np.ndarray:
        """The soft mask at the neutral's size (scaled up on first use, as :attr:`ratio`)."""
        self.ratio  # noqa: B018 (scales both up)
        return self._mask

    @property
    def warped(self) -> np.ndarray:
        """The expression photo registered onto the neutral (computed on first use)."""
        if self._warped is None:
            assert self._expression is not None and self._maps is not None
            maps = self._maps() if callable(self._maps) else self._maps
            self._warped = warp_image(self._expression, *maps)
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


@dataclass(frozen=True)
class AcquisitionOptions:
    """The tuning knobs of :func:`acquire`; ``None`` means "the default for the method".

    The CLI builds one from its flags; the report writes the resolved one back (``asdict``).

    Attributes
    ----------
    method : "robust" or "literal"
        ``literal`` is section 3.1 as written (one blur, the azimuth from the same ratio);
        ``robust`` adds specular removal, shading flattening, a skin test, the azimuth of a valley
        (across the crease, toward its centre line) and valleys detected whole against the noise (see
        the README).
    blur : float
        Gaussian sigma in pixels applied to the ratio before the tilt is read from it (``robust``:
        across the creases; along them :data:`.valleys.ALONG_BLUR`).
    direction_blur : float
        (robust) the coarse scale (sigma, pixels) at which each valley is one dark band, whose
        centre line the normals lean toward (see :mod:`wrinkles.acquisition.valleys`).
    flatten : float
        (robust) sigma of the low-pass the ratio is divided by, removing shading changes broader
        than wrinkles (exposure gradients, a flash off the lens axis, head motion); 0 turns it off.
    specular : bool
        (robust, default on) take the white specular reflection off both photos before the ratio,
        by a per-pixel dichromatic split against the skin's median colour (inside the detected
        valleys at a finer scale too: :func:`fine_specular`).
    skin : bool
        (robust, default on) leave out what is not skin in either registered photo (hair, eyes,
        lips, background, clothing), by a chromaticity test against the skin's median colour
        (:func:`wrinkles.acquisition.masks.skin_mask`); not with a mask of the user's own.
    refine : bool
        (robust, default off) refine the landmark warp by dense optical flow on the photos'
        chromaticity (:func:`refine_registration`), which follows the skin's texture and not its
        creases; both photos in colour.
    smoothing : float
        Thin-plate regularisation (0 interpolates the landmarks exactly); default 0 for given
        landmarks, 0.1 for detected ones (whose points jitter by a pixel or two between photos).
    feather : float
        Feather width of the mask border in pixels (default: 4 % of the landmark hull's size).
    sign : "valley" or "bulge"
        Valleys tilt the normal toward the darker side (s = -1), bulges away from it.
    linear : bool
        The photos are already linear light (no sRGB decoding).
    normalize : bool
        Divide the ratio by its median over the mask (exposure differences between the shots).
    grid_step : int
        Spacing of the coarse grid the warp is evaluated on (default: about 256 cells a side).
    """

    method: str = "robust"
    blur: float | None = None
    direction_blur: float | None = None
    flatten: float | None = None
    specular: bool | None = None
    skin: bool | None = None
    refine: bool = False
    smoothing: float | None = None
    feather: float | None = None
    sign: str = "valley"
    linear: bool = False
    normalize: bool = True
    grid_step: int | None = None

    def __post_init__(self) -> None:
        if self.method not in METHODS:
            raise WrinklesError(f"unknown method {self.method!r} (use one of: {', '.join(METHODS)})")
        if self.sign not in SIGNS:
            raise WrinklesError(f"unknown sign {self.sign!r} (use one of: {', '.join(SIGNS)})")
        for name in ("blur", "direction_blur", "flatten", "feather"):
            v = getattr(self, name)
            if v is not None and (not np.isfinite(v) or v < 0):
                raise WrinklesError(f"{name} must be a number >= 0, got {v}")

    @property
    def literal(self) -> bool:
        """Section 3.1 as written."""
        return self.method == "literal"

    def resolved(self, detected: bool) -> AcquisitionOptions:
        """Every ``None`` replaced by the method's default (``detected``: landmarks were detected)."""
        lit = self.literal
        return replace(
            self,
            blur=(DEFAULT_BLUR if lit else ROBUST_BLUR) if self.blur is None else float(self.blur),
            direction_blur=0.0
            if lit
            else (DEFAULT_DIRECTION_BLUR if self.direction_blur is None else float(self.direction_blur)),
            specular=(not lit) if self.specular is None else bool(self.specular),
            skin=(not lit) if self.skin is None else bool(self.skin),
            flatten=0.0 if lit else (DEFAULT_FLATTEN if self.flatten is None else float(self.flatten)),
            smoothing=(DETECTED_SMOOTHING if detected else 0.0) if self.smoothing is None else float(self.smoothing),
        )


@dataclass
class Inputs:
    """The photos, their landmarks and the optional planes, read and checked (stage "read")."""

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
    dropped: list[int] = field(default_factory=list)  # landmark pairs left out: coincident points
    raw_neutral: np.ndarray | None = None  # the neutral landmarks before any pair was dropped
    raw_expression: np.ndarray | None = None  # the expression's, likewise
    base: np.ndarray | None = None  # (H, W, 2) the neutral skin's large-scale height gradient, if given

    def skin_tested(self, opts: AcquisitionOptions) -> bool:
        """Whether the skin test applies: asked for, both photos in colour, no mask of the user's."""
        return bool(opts.skin) and self.neutral.ndim == 3 == self.expression.ndim and self.user_mask is None


@dataclass
class Registration:
    """The thin-plate warp and its dense map (neutral pixel -> where to sample the expression)."""

    tps: ThinPlateSpline
    map_x: np.ndarray
    map_y: np.ndarray
    valid: np.ndarray  # (H, W) bool: the map lands inside the expression photo


@dataclass
class CleanRatio:
    """The ratio image after normalisation and clean-up, ready for Eq. 2-3."""

    tilt: np.ndarray  # (H, W) float32: the ratio the tilt is read from
    noise: float  # robust spread of the tilt ratio over the mask
    median: float  # the median over the mask before normalisation
    region_medians: dict[str, float]
    # robust only: the direction each normal leans toward (toward the valley's centre line, not
    # unit) and the fade: 1 inside the valleys detected against the noise, 0 outside
    azimuth: tuple[np.ndarray, np.ndarray] | None = None
    fade: np.ndarray | None = None
    # robust only: in the valleys as detected, before they are grown into the fade, their darkening
    # smoothed along the crease; 0 elsewhere (valleys.valley_fields)
    darkening: np.ndarray | None = None
    # robust only: in the ring the growing added, the darkening of the valley beside it; 0 elsewhere
    nearby: np.ndarray | None = None


class _Clock:
    """Seconds per stage, for the report."""

    def __init__(self) -> None:
        self.t0 = self.t = time.perf_counter()
        self.times: dict[str, float] = {}

    def lap(self, name: str) -> None:
        now = time.perf_counter()
        self.times[name] = round(now - self.t, 4)
        self.t = now

    def total(self) -> dict[str, float]:
        return {**self.times, "total": round(self.t - self.t0, 4)}


def read_inputs(
    neutral,
    expression,
    landmarks_neutral,
    landmarks_expression,
    mask,
    regions,
    nz,
    say: Callable[[str], None],
    base=None,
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
        img_n,
        img_e,
        src_n,
        src_e,
        pts_n,
        pts_e,
        detected,
        region_names,
        user_mask,
        nz_v,
        notes,
        dropped,
        raw_neutral,
        raw_expression,
        grad,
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


def register(
    points_neutral: np.ndarray,
    points_expression: np.ndarray,
    shape: tuple[int, int],
    expression_shape: tuple[int, ...],
    smoothing: float,
    grid_step: int | None = None,
    factor: int = 1,
) -> Registration:
    """Thin-plate warp from the neutral's landmarks to the expression's, as a dense map of ``shape``.

    ``factor``: the photos are read reduced by this integer factor (:func:`reduced_inputs`); the
    landmarks stay in the photos' own pixels, the map (and ``shape``, ``expression_shape``) is the
    reduced photos'."""
    tps = fit_tps(points_neutral, points_expression, smoothing=smoothing)
    map_x, map_y = dense_map(tps if factor == 1 else _Reduced(tps, factor), shape, grid_step)
    return Registration(tps, map_x, map_y, inside(map_x, map_y, (expression_shape[0], expression_shape[1])))


class _Reduced:
    """A point map between photos reduced by ``factor``: reduced pixel ``i`` is the photo's pixels
    ``factor * i`` to ``factor * i + factor - 1``, its centre ``factor * i + (factor - 1) / 2``."""

    def __init__(self, tps: ThinPlateSpline, factor: int) -> None:
        self.tps, self.factor, self.control = tps, factor, tps.control

    def __call__(self, points: np.ndarray) -> np.ndarray:
        g, c = float(self.factor), (self.factor - 1) / 2.0
        return (self.tps(np.asarray(points, dtype=np.float64) * g + c) - c) / g


def work_factor(face_span: float, opts: AcquisitionOptions) -> int:
    """The integer factor the photos are reduced by before the robust method reads them: the face's
    size over the reference's (:func:`.valleys.scale_of`) divided by :data:`WORK_REDUCTION` and
    rounded, 1 for faces under one and a half times the reference. The reduced face is then within
    two thirds and one and a half times the reference, where the defaults were chosen. Every blur
    of the robust method is at least a reference pixel wide (the finest,
    :data:`.valleys.AXIS_GRADIENT_BLUR`), and its valley fields were read at the reference's size
    anyway: the benchmark's 4000x3000 pair (a face 6 times the reference) is read on a 36th of its
    pixels. ``literal`` always reads the photos' own pixels. (:func:`clean_ratio` and
    :func:`wrinkles.warp.refine.refine_map` still reduce a big face themselves when called alone;
    :func:`acquire` hands them the reduced one.)"""
    if opts.literal:
        return 1
    return max(1, round(valleys.scale_of(face_span) / WORK_REDUCTION))


def _reduce(image: np.ndarray, g: int) -> np.ndarray:
    """``image`` averaged over ``g x g`` blocks, its last rows and columns repeated to a multiple of ``g``."""
    h, w = image.shape[:2]
    ph, pw = -h % g, -w % g
    if ph or pw:
        image = cv2.copyMakeBorder(np.ascontiguousarray(image), 0, ph, 0, pw, cv2.BORDER_REPLICATE)
    return cv2.resize(np.ascontiguousarray(image), ((w + pw) // g, (h + ph) // g), interpolation=cv2.INTER_AREA)


def _enlarge(image: np.ndarray, g: int, shape: tuple[int, int]) -> np.ndarray:
    """The inverse of :func:`_reduce`: ``image`` scaled up ``g`` times (bilinear), cropped to ``shape``."""
    h, w = image.shape[:2]
    up = cv2.resize(np.ascontiguousarray(image), (w * g, h * g), interpolation=cv2.INTER_LINEAR)
    return up if up.shape[:2] == tuple(shape) else np.ascontiguousarray(up[: shape[0], : shape[1]])


def reduced_inputs(inputs: Inputs, g: int) -> Inputs:
    """``inputs`` with both photos, the mask and the ``nz`` map reduced ``g`` times (:func:`_reduce`)
    and the landmarks in the reduced photos' pixels."""
    c = (g - 1) / 2.0
    return replace(
        inputs,
        neutral=_reduce(inputs.neutral, g),
        expression=_reduce(inputs.expression, g),
        points_neutral=(inputs.points_neutral - c) / g,
        points_expression=(inputs.points_expression - c) / g,
        user_mask=None if inputs.user_mask is None else _reduce(inputs.user_mask, g),
        nz=inputs.nz if isinstance(inputs.nz, float) else _reduce(inputs.nz, g),
        base=None if inputs.base is None else _reduce(inputs.base, g),
    )


def enlarge_map(reg: Registration, g: int, shape: tuple[int, int]) -> tuple[np.ndarray, np.ndarray]:
    """The map between photos reduced ``g`` times (refined or not) at the photos' ``shape``, in
    their pixels (:func:`_enlarge`)."""
    c = np.float32((g - 1) / 2.0)
    return tuple(_enlarge(m * np.float32(g) + c, g, shape) for m in (reg.map_x, reg.map_y))  # type: ignore[return-value]


def enlarge_normals(normals: np.ndarray, g: int, shape: tuple[int, int]) -> np.ndarray:
    """Normals computed on photos reduced ``g`` times, at the photos' ``shape``: scaled up
    (:func:`_enlarge`), z again from x and y, so that every normal is unit."""
    out = _enlarge(normals, g, shape)

    def block(r0: int, r1: int) -> None:
        o = out[r0:r1]
        x, y = o[..., 0], o[..., 1]
        z = np.float32(1.0) - x * x
        z -= y * y
        np.maximum(z, 0.0, out=z)
        o[..., 2] = np.sqrt(z, out=z)

    for_row_blocks(shape[0], block)
    return out


def detail_mask(
    inputs: Inputs, valid: np.ndarray, feather: float | None
) -> tuple[np.ndarray, dict[str, np.ndarray] | None]:
    """Where details are kept (soft 0..1, 0 where the warp left the photo) and the zones, if any."""
    shape = inputs.neutral.shape[:2]
    zones = None
    if inputs.regions:
        from ..landmarks.regions import region_masks

        zones = region_masks(inputs.points_neutral, shape, inputs.regions)
        m = np.maximum.reduce(list(zones.values())).astype(np.float32)
    elif inputs.user_mask is not None:
        m = _masks.feather_mask(inputs.user_mask, feather if feather is not None else 0.01 * min(shape))
    else:
        m = _masks.hull_mask(inputs.points_neutral, shape, feather)
    m *= valid
    return m, zones


def skin_test(inputs: Inputs, reg: Registration, mask: np.ndarray, linear: bool) -> np.ndarray:
    """:func:`.masks.skin_mask` of the two photos, registered, at about :data:`.masks.SKIN_WORK_SIZE`
    pixels on the long side, scaled up to the neutral's size; ``mask`` says where the skin's colour is
    taken."""
    h, w = inputs.neutral.shape[:2]
    step = max(1, -(-max(h, w) // _masks.SKIN_WORK_SIZE))
    mx, my = reg.map_x[::step, ::step], reg.map_y[::step, ::step]
    size = (mx.shape[1], mx.shape[0])
    neutral = np.ascontiguousarray(inputs.neutral[..., :3])
    if step > 1:
        neutral = cv2.resize(neutral, size, interpolation=cv2.INTER_AREA)
    expression = warp_image(
        np.ascontiguousarray(inputs.expression[..., :3]), np.ascontiguousarray(mx), np.ascontiguousarray(my)
    )
    keep = _masks.skin_mask(linear_rgb(neutral, linear), linear_rgb(expression, linear), mask[::step, ::step])
    return keep if step == 1 else cv2.resize(keep, (w, h), interpolation=cv2.INTER_LINEAR)


def refine_registration(
    inputs: Inputs, reg: Registration, mask: np.ndarray, scale: float
) -> tuple[Registration, np.ndarray]:
    """``reg`` refined by the optical flow of the photos' chromaticity (:func:`.ratio.chroma_feature`,
    :func:`wrinkles.warp.refine.refine_map`) over ``mask``, and the mask less where the refined map
    leaves the expression photo; ``scale``: the face's size over the reference's (the flow runs at
    the reference's resolution)."""
    feature = chroma_feature(inputs.neutral, mask)
    mx, my, _ = refine_map(reg.map_x, reg.map_y, inputs.neutral, inputs.expression, mask, feature, scale)
    refined = Registration(reg.tps, mx, my, reg.valid & inside(mx, my, inputs.expression.shape[:2]))
    return refined, mask * refined.valid


class Luminances(NamedTuple):
    """What :func:`luminances` returns: the two photos' linear luminances (less each one's specular
    estimate, clipped at 0, when split), the skin colour the split used and the two estimates as
    they are, not clipped (None: not split)."""

    neutral: np.ndarray
    expression: np.ndarray
    colour: np.ndarray | None = None
    specular: tuple[np.ndarray, np.ndarray] | None = None


def luminances(
    neutral: np.ndarray,
    expression: np.ndarray,
    mask: np.ndarray,
    specular: bool,
    linear: bool,
    scales: tuple[float, float] = (1.0, 1.0),
) -> Luminances:
    """Linear luminance of both photos, less the specular part when asked (and both are colour).

    ``scales``: each photo's face size over the reference's (:func:`.valleys.scale_of`); the
    specular estimate's blur (:data:`.ratio.SPECULAR_SIGMA`) is multiplied by it.
    """
    y_n, y_e = luminance(neutral, linear), luminance(expression, linear)
    if not (specular and neutral.ndim == 3 and expression.ndim == 3):
        return Luminances(y_n, y_e)
    colour = skin_colour(neutral, mask, linear)
    raw = []
    for y, img, k in ((y_n, neutral, scales[0]), (y_e, expression, scales[1])):
        clipped, spec = specular_estimates(img, colour, linear, SPECULAR_SIGMA * k)
        np.subtract(y, clipped, out=y)
        np.maximum(y, 0.0, out=y)
        raw.append(spec)
    return Luminances(y_n, y_e, colour, (raw[0], raw[1]))  # type: ignore[arg-type]


def _warped_luminance(y: np.ndarray, reg: Registration, cubic: bool) -> np.ndarray:
    """A luminance registered onto the neutral (:func:`.warp.warp_image`); bicubic (``cubic``) kept
    at 0 or more, since it overshoots beside a dark edge."""
    out = warp_image(y, reg.map_x, reg.map_y, cubic=cubic)
    return np.maximum(out, np.float32(0.0), out=out) if cubic else out


def fine_specular(
    inputs: Inputs,
    reg: Registration,
    colour: np.ndarray,
    linear: bool,
    raw: np.ndarray,
    scales: tuple[float, float],
    blur: float,
) -> np.ndarray:
    """The factor that takes the specular of a valley's walls off the ratio ``raw`` (Eq. 1 on the
    luminances less the specular at :data:`.ratio.SPECULAR_SIGMA`): the ratio of the luminances
    less the specular estimated at :data:`SPECULAR_FINE_SIGMA` (times each photo's ``scales``),
    over ``raw``, blurred by ``blur`` (the tilt's blur), and at least 1: a crease's walls, turned from
    the flash, only lose the highlight that the skin around them keeps, so the finer estimate only
    ever brightens the ratio there (what would darken it is the estimate's noise). That estimate is
    noisier (JPEG keeps colour at half resolution), so :func:`_ratio_stages` applies it inside the
    detected valleys only; on flat skin the coarse estimate stands. (H, W) float32, 1 where the warp
    left the photo."""
    f_n = remove_specular(inputs.neutral, colour, linear, SPECULAR_FINE_SIGMA * scales[0])
    f_e = remove_specular(inputs.expression, colour, linear, SPECULAR_FINE_SIGMA * scales[1])
    fine = ratio_image(_warped_luminance(f_e, reg, CUBIC_WARP), f_n, reg.valid)
    del f_n, f_e
    fine /= np.maximum(raw, np.float32(1e-3))
    fine = _blur(fine, blur)
    return np.maximum(fine, np.float32(1.0), out=fine)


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


def _field_factor(scale: float) -> float:
    """How many of a photo's pixels make a pixel of the valley fields (:func:`clean_ratio`): they
    are read where the face is the reference's size (area average, by an integer factor), a face
    smaller than the reference scaled up to it (``scale``: :func:`.valleys.scale_of`)."""
    return float(max(1, round(scale))) if scale >= 1.0 else scale


def _normalised(
    ratio: np.ndarray,
    mask: np.ndarray,
    valid: np.ndarray,
    zones: dict[str, np.ndarray] | None,
    opts: AcquisitionOptions,
) -> tuple[np.ndarray, float, dict[str, float]]:
    """``ratio`` over its median in the mask and, for ``robust`` with zones, each zone's (in place);
    it, the median and the zones' medians."""
    med = weighted_median(ratio, mask) if opts.normalize else 1.0
    if opts.normalize and med > 0:
        ratio *= np.float32(1.0 / med)
    region_medians: dict[str, float] = {}
    if opts.normalize and zones and not opts.literal:
        ratio, region_medians = normalize_by_regions(ratio, zones, valid)
    return ratio, float(med), region_medians


def _detection_ratio(ratio: np.ndarray, weight: np.ndarray, sigma: float) -> tuple[np.ndarray, np.ndarray | None]:
    """The ratio the valleys are detected on, over a shading level (``sigma``) whose margin is at
    most :data:`DETECTION_MARGIN_NOISE` noise levels (:func:`.ratio.shading_levels`); and that level
    over the one of the 2 % margin (None without the noise's margin). The envelope of a broad
    darkening, read on the ratio so flattened, divides the tilt's ratio times that: as the 2 %
    margin's level sees it. Divided by the envelope alone, the tilt's ratio (flattened by a third
    level, the trimmed one) read creases on a broad darkening at 0.71 of their tilt, not 0.92
    (``tests/test_suite.py``)."""
    level = shading_levels(ratio, weight, sigma)[0]
    transfer = None
    if DETECTION_MARGIN_NOISE is not None:
        narrow = shading_levels(ratio, weight, sigma, margin_noise=DETECTION_MARGIN_NOISE)[0]
        transfer = narrow / np.maximum(level, np.float32(1e-3))
        level = narrow
        del narrow
    return ratio / np.maximum(level, np.float32(1e-3)), transfer


def clean_ratio(
    ratio: np.ndarray,
    mask: np.ndarray,
    valid: np.ndarray,
    zones: dict[str, np.ndarray] | None,
    opts: AcquisitionOptions,
    scale: float = 1.0,
    detect: np.ndarray | None = None,
) -> CleanRatio:
    """Normalise the raw ratio (Eq. 1) and clean it: medians, flattening, blurs, noise level; for
    ``robust`` also the valleys' azimuth and where they are (:mod:`.valleys`), the ratio divided by
    the envelope of its broad darkening where there is some (:func:`.valleys.broad_level`).

    ``opts`` must be resolved (:meth:`AcquisitionOptions.resolved`); ``ratio`` is consumed.
    ``scale`` (robust): the face's size over the reference's (:func:`.valleys.scale_of`); every blur
    is multiplied by it. ``detect`` (robust): the raw ratio the valleys are detected on
    (:func:`.ratio.shared_specular_ratio`; None: ``ratio``), normalised alike and flattened as
    :func:`_detection_ratio` says; consumed too.
    """
    assert opts.blur is not None and opts.flatten is not None and opts.direction_blur is not None
    ratio, med, region_medians = _normalised(ratio, mask, valid, zones, opts)
    if opts.literal:
        if opts.flatten > 0:
            ratio /= np.maximum(shading_lowpass(ratio, mask, opts.flatten), np.float32(1e-3))
        r_tilt = _blur(ratio, opts.blur)
        return CleanRatio(r_tilt, 1.4826 * spread(r_tilt, mask), med, region_medians)
    if detect is not None:
        detect = _normalised(detect, mask, valid, zones, opts)[0]
    k = scale
    f = _field_factor(scale)
    h, w = ratio.shape
    size = (max(1, w // round(f)), max(1, h // round(f))) if f >= 1.0 else (round(w / f), round(h / f))
    how = cv2.INTER_AREA if f > 1.0 else cv2.INTER_LINEAR
    mid = cv2.resize(ratio, size, interpolation=how) if f != 1.0 else ratio
    mid_w = cv2.resize(mask.astype(np.float32), size, interpolation=how) if f != 1.0 else mask
    # (without a ratio of its own, the valleys are detected on the tilt's, flattened as detect would be)
    mid_d = mid if detect is None else cv2.resize(detect, size, interpolation=how) if f != 1.0 else detect
    transfer = None
    if opts.flatten > 0:
        # the axis and the sign are read on the ratio flattened as ever (its flat skin a touch above
        # 1, a margin that keeps the darkened regions to the valleys); the valleys are detected on
        # the one a level of a narrower margin flattens (DETECTION_MARGIN_NOISE); the tilt is read on
        # the one flattened by the trimmed level, which no crease pulls down, however weak
        level, trimmed = shading_levels(
            mid, mid_w, opts.flatten * k / f, trim=FLATTEN_TRIM, trim_blur=TRIM_BLUR * k / f
        )
        assert trimmed is not None
        mid = mid / np.maximum(level, np.float32(1e-3))
        del level
        mid_d, transfer = _detection_ratio(mid_d, mid_w, opts.flatten * k / f)
        shape = (ratio.shape[1], ratio.shape[0])
        ratio /= np.maximum(cv2.resize(trimmed, shape, interpolation=cv2.INTER_LINEAR), np.float32(1e-3))
        del trimmed
    del detect
    ax, ay, fade, broad, dark, near = valleys.valley_fields(
        mid, mid_w, opts.direction_blur, opts.blur, ratio.shape, mid_d, transfer
    )
    del transfer
    if broad is not None:  # broad shading or hair: the tilt too against its envelope
        ratio /= broad
        del broad
    del mid, mid_w, mid_d
    if valleys.ALONG_BLUR > opts.blur:
        r_tilt = valleys.oriented_blur(ratio, ax, ay, valleys.ALONG_BLUR * k, opts.blur * k)
    else:
        r_tilt = smooth_blur(ratio, opts.blur * k)
    return CleanRatio(r_tilt, 1.4826 * spread(r_tilt, mask), med, region_medians, (ax, ay), fade, dark, near)


def ratio_to_normals(
    ratio: CleanRatio,
    mask: np.ndarray,
    nz: float | np.ndarray,
    opts: AcquisitionOptions,
    base: np.ndarray | None = None,
) -> np.ndarray:
    """Eq. 2-3 on the clean ratio, inside the mask. For ``robust`` the tilt ratio is then replaced
    (in place) by the normals' z (the faded, masked tilt as a ratio), so that it shows what they show.
    ``base`` (robust): the neutral skin's large-scale height gradient; the tilt is then read against
    it (:func:`.normals.ratio_on_base`) and ``nz`` (its z) is not applied again."""
    if ratio.azimuth is None:
        return normals_from_ratio(ratio.tilt, None, nz=nz, sign=SIGNS[opts.sign], gradient_floor=1e-6, mask=mask)
    ax, ay = ratio.azimuth
    if SIGNS[opts.sign] > 0:  # bulges lean away from the centre line, valleys toward it
        ax, ay = -ax, -ay
    ring = None
    if ratio.darkening is not None and POSTERIOR_TILT:  # in the valleys: the mean tilt the reading allows
        # (read as on flat skin; a base's slope is then read against that)
        leans = ((ax != 0) | (ay != 0)) & (mask > 0)
        where = (ratio.darkening > 0) & leans
        if RING_PRIOR is not None and ratio.nearby is not None:  # and in the ring grown around them
            ring = (ratio.nearby > 0) & leans
            where |= ring
            ring_p = crease_probability(ratio.tilt[ring], ratio.noise, ratio.nearby[ring], RING_PRIOR)
        del leans
        ratio.tilt[...] = posterior_ratio(ratio.tilt, ratio.noise, where, ratio.darkening if PRIOR_ALONG else None)
    if base is not None:  # (ax, ay): where each normal leans, the l of ratio_on_base
        ratio.tilt[...], flip = ratio_on_base(ratio.tilt, ax, ay, base)
        if flip.any():
            ax, ay = np.where(flip, -ax, ax), np.where(flip, -ay, ay)
        nz = 1.0
    fade = mask if ratio.fade is None else np.multiply(ratio.fade, mask, out=ratio.fade)
    if ring is not None and ring.any():  # a wall's shallow end or flat skin: the tilt times how likely a wall
        fade = fade.copy() if fade is mask else fade
        fade[ring] *= ring_p.astype(np.float32)
    n = normals_from_axis(ratio.tilt, ax, ay, nz=nz, fade=fade)
    ratio.tilt[...] = n[..., 2]
    return n


def build_report(
    inputs: Inputs,
    opts: AcquisitionOptions,
    reg: Registration,
    mask: np.ndarray,
    ratio: CleanRatio,
    specular_removed: bool,
    seconds: dict[str, float],
    scale: float = 1.0,
    work_factor: int = 1,
) -> dict:
    """The ``report.json`` of an acquisition: sizes, landmark residuals, parameters, ratio, times."""
    shape, img_e, loo = inputs.neutral.shape, inputs.expression.shape, reg.tps.loo_residuals
    nz = inputs.nz
    mask_kind = "regions" if inputs.regions else "user" if inputs.user_mask is not None else "landmark hull"
    return {
        "neutral": {"source": inputs.source_neutral, "size": [int(shape[1]), int(shape[0])]},
        "expression": {"source": inputs.source_expression, "size": [int(img_e[1]), int(img_e[0])]},
        "landmarks": {
            "count": len(inputs.points_neutral),
            "leave_one_out_residual_px": {
                "mean": float(np.mean(loo)),
                "median": float(np.median(loo)),
                "max": float(np.max(loo)),
            },
            "fit_residual_px_max": float(np.max(reg.tps.fit_residuals)),
            "dropped_coincident": inputs.dropped,
        },
        "parameters": {
            **asdict(opts),
            "specular_removal": specular_removed,
            "nz": nz if isinstance(nz, float) else "map",
            "base_normals": inputs.base is not None,
            "mask": mask_kind,
            "scale": 1.0 if opts.literal else round(scale, 4),
            "work_factor": work_factor,
            "skin_test": inputs.skin_tested(opts),
            "regions": inputs.regions,
            "landmarks": "detected (mediapipe-478)" if inputs.detected else "given",
        },
        "warnings": inputs.warnings,
        "ratio": {
            "median_before_normalization": ratio.median,
            "noise": float(ratio.noise),
            "region_medians": {k: round(v, 5) for k, v in ratio.region_medians.items()},
            "masked_fraction": float(np.mean(mask > 0.5)),
            "warp_outside_expression_fraction": float(1.0 - reg.valid.mean()),
        },
        "seconds": seconds,
    }


def _ratio_stages(
    inputs: Inputs,
    reg: Registration,
    m: np.ndarray,
    zones: dict[str, np.ndarray] | None,
    opts: AcquisitionOptions,
    scale: float,
    clock: _Clock,
    say: Callable[[str], None],
) -> tuple[CleanRatio, np.ndarray | None]:
    """The stages "luminance", "warp" and "ratio" of :func:`acquire`: the clean ratio, and the skin
    colour the specular split used (None: not split)."""
    split = opts.specular and inputs.neutral.ndim == 3 == inputs.expression.ndim
    say("luminance, less the specular" if split else "luminance")
    scales = (scale, valleys.scale_of(_masks.face_span(inputs.points_expression)))
    lum = luminances(inputs.neutral, inputs.expression, m, bool(opts.specular), opts.linear, scales)
    y_n, colour = lum.neutral, lum.colour
    clock.lap("luminance")

    say("warping the expression photo")
    y_e = _warped_luminance(lum.expression, reg, CUBIC_WARP and not opts.literal)
    spec = lum.specular if SHARED_SPECULAR_DETECTION and not opts.literal else None
    box = valleys.detection_box(m, _field_factor(scale))  # (where the detection reads its ratio)
    if spec is not None:
        spec = (spec[0][box], warp_image(spec[1], reg.map_x[box], reg.map_y[box], cubic=CUBIC_WARP))
    del lum
    clock.lap("warp")

    say("ratio image")
    raw = ratio_image(y_e, y_n, reg.valid)
    detect = None
    if spec is not None:  # the valleys are detected on the ratio less a specular shared by both photos
        detect = np.ones_like(raw)
        detect[box] = shared_specular_ratio(y_e[box], y_n[box], spec[1], spec[0], raw[box], m[box], reg.valid[box])
    del y_e, y_n, spec
    fine = None
    if colour is not None and SPECULAR_FINE_SIGMA > 0 and not opts.literal:  # (literal has no valleys)
        assert opts.blur is not None
        fine = fine_specular(inputs, reg, colour, opts.linear, raw, scales, opts.blur * scale)
    ratio = clean_ratio(raw, m, reg.valid, zones, opts, scale, detect)
    del raw, detect
    if fine is not None and ratio.fade is not None:  # in the valleys: the finer specular's ratio
        fine -= np.float32(1.0)
        fine *= ratio.fade
        fine += np.float32(1.0)
        ratio.tilt *= fine
    del fine
    clock.lap("ratio")
    return ratio, colour


def acquire(
    neutral,
    expression,
    landmarks_neutral=None,
    landmarks_expression=None,
    *,
    mask=None,
    regions=None,
    nz: float | np.ndarray | str | os.PathLike = 1.0,
    base: np.ndarray | str | os.PathLike | None = None,
    options: AcquisitionOptions | None = None,
    progress: Callable[[str], None] | None = None,
    **knobs,
) -> AcquisitionResult:
    """Two photos of one face, neutral and with an expression, to a wrinkle normal map.

    ``neutral``, ``expression``: ``(H, W, 3)`` or ``(H, W)`` arrays (uint8 / uint16 code values or
    floats in [0, 1]) or paths; they may differ in size, the output has the neutral's size.
    ``landmarks_neutral``, ``landmarks_expression``: ``(N, 2)`` arrays of ``(x, y)`` or landmark
    files (JSON, ``.pts``, ``.tem``, CSV); both None: detected (MediaPipe's 478-point mesh).
    ``mask``: ``(H, W)`` in [0, 1] or a grey image path, where details are kept (feathered); None:
    the wrinkle regions with detected landmarks, else the landmarks' convex hull. ``regions``:
    "all" or names of wrinkle zones (478-point landmarks), which also normalise the ratio zone by
    zone. ``nz``: the neutral normal's z (Eq. 2), a number or a map. ``base``: the neutral skin's
    large-scale normals instead, ``(H, W, 3)`` unit normals in the normal frame or an OpenGL normal
    map: ``robust`` reads each crease's tilt against their slope (:func:`.normals.ratio_on_base`),
    ``literal`` takes their z as ``nz``. ``options``: the tuning knobs
    (:class:`AcquisitionOptions`); ``**knobs`` override its fields (``method="literal"``).
    ``progress``: called with a short message as each stage starts.

    The stages, each a function of this module: :func:`read_inputs`, :func:`register`,
    :func:`detail_mask`, :func:`luminances`, the warp, :func:`clean_ratio`,
    :func:`ratio_to_normals`, :func:`build_report`.
    """
    say = progress or (lambda msg: None)
    opts = replace(options or AcquisitionOptions(), **knobs)
    clock = _Clock()
    inputs = read_inputs(neutral, expression, landmarks_neutral, landmarks_expression, mask, regions, nz, say, base)
    opts = opts.resolved(inputs.detected)
    assert opts.smoothing is not None
    clock.lap("read")

    full, g = inputs, work_factor(_masks.face_span(inputs.points_neutral), opts)
    if g > 1:
        say(f"reading the photos reduced {g} times (the face is {g} times the reference's size)")
        inputs = reduced_inputs(inputs, g)
        clock.lap("reduce")

    shape = inputs.neutral.shape[:2]
    say(f"registering ({len(inputs.points_neutral)} landmarks, thin-plate spline)")
    step = opts.grid_step if opts.grid_step is None or g == 1 else max(2, round(opts.grid_step / g))
    reg = register(full.points_neutral, full.points_expression, shape, inputs.expression.shape, opts.smoothing, step, g)
    clock.lap("register")

    m, zones = detail_mask(inputs, reg.valid, None if opts.feather is None else opts.feather / g)
    if inputs.skin_tested(opts):
        say("skin test")
        m *= skin_test(inputs, reg, m, opts.linear)
    clock.lap("mask")

    scale = valleys.scale_of(_masks.face_span(inputs.points_neutral))
    if opts.refine and not opts.literal and inputs.neutral.ndim == 3 == inputs.expression.ndim:
        say("refining the registration (optical flow on chromaticity)")
        reg, m = refine_registration(inputs, reg, m, scale)

    ratio, colour = _ratio_stages(inputs, reg, m, zones, opts, scale, clock, say)

    say("normals")
    normals = ratio_to_normals(ratio, m, inputs.nz, opts, inputs.base)
    if g > 1:
        say(f"scaling the normals up {g} times")
        normals = enlarge_normals(normals, g, full.neutral.shape[:2])
    clock.lap("normals")

    report = build_report(full, opts, reg, m, ratio, colour is not None, clock.total(), scale * g, g)
    lm = (full.raw_neutral, full.raw_expression)
    maps = (reg.map_x, reg.map_y) if g == 1 else partial(enlarge_map, reg, g, full.neutral.shape[:2])
    return AcquisitionResult(normals, ratio.tilt, m, report, reg.tps, *lm, full.expression, maps, None, g)
