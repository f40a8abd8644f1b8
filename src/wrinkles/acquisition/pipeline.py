"""The acquisition: two photos and their landmarks to a wrinkle normal map (paper section 3.1).

:func:`acquire` reads and checks the inputs (:mod:`.inputs`), reduces a big face's photos
(:mod:`.multiscale`), registers the expression onto the neutral with a thin-plate warp and makes the
detail mask (:mod:`.registration`), splits off the specular (:mod:`.specular`), then runs the
method: :func:`.literal.literal_normals` (section 3.1 as written) or the robust stages
(:mod:`.robust`), and writes the report (:mod:`.report`).
"""

from __future__ import annotations

import os
from collections.abc import Callable
from dataclasses import dataclass, field, replace
from functools import partial

import numpy as np

from ..warp import warp_image
from ..warp.tps import ThinPlateSpline
from . import masks as _masks
from .inputs import Inputs, read_inputs
from .literal import literal_normals
from .multiscale import enlarge_image, enlarge_map, enlarge_normals, reduced_inputs, scale_of, work_factor
from .normals import surface_slope
from .options import METHODS, AcquisitionOptions
from .ratio import CleanRatio
from .registration import Registration, detail_mask, refine_registration, register, skin_test
from .report import Clock, build_report
from .robust import robust_normals, robust_ratio
from .specular import luminances, registered_luminance

__all__ = ["METHODS", "AcquisitionOptions", "AcquisitionResult", "acquire"]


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
            self._ratio = enlarge_image(self._ratio, self._factor, self.normals.shape[:2])
            self._mask = enlarge_image(self._mask, self._factor, self.normals.shape[:2])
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


def _registered(
    inputs: Inputs,
    full: Inputs,
    opts: AcquisitionOptions,
    g: int,
    scale: float,
    clock: Clock,
    say: Callable[[str], None],
) -> tuple[Registration, np.ndarray, dict[str, np.ndarray] | None]:
    """The stages "register" and "mask": the warp, the detail mask and the zones."""
    assert opts.smoothing is not None
    shape = inputs.neutral.shape[:2]
    say(f"registering ({len(inputs.points_neutral)} landmarks, thin-plate spline)")
    step = opts.grid_step if opts.grid_step is None or g == 1 else max(2, round(opts.grid_step / g))
    reg = register(
        full.points_neutral,
        full.points_expression,
        shape,
        inputs.expression.shape,
        smoothing=opts.smoothing,
        grid_step=step,
        factor=g,
    )
    clock.lap("register")
    m, zones = detail_mask(inputs, reg.valid, None if opts.feather is None else opts.feather / g)
    if inputs.skin_tested(opts):
        say("skin test")
        m *= skin_test(inputs, reg, m, opts.linear, opts.robust)
    clock.lap("mask")
    if opts.refine and not opts.literal and inputs.neutral.ndim == 3 == inputs.expression.ndim:
        say("refining the registration (optical flow on chromaticity)")
        reg, m = refine_registration(inputs, reg, m, scale)
    return reg, m, zones


def _literal(
    inputs: Inputs,
    reg: Registration,
    m: np.ndarray,
    opts: AcquisitionOptions,
    scales: tuple[float, float],
    clock: Clock,
    say: Callable[[str], None],
) -> tuple[np.ndarray, CleanRatio, bool]:
    """Section 3.1 as written (stages "luminance", "warp", "ratio"): the luminances (less the
    specular only when asked), the expression registered bilinearly, Eq. 1-3 in one function."""
    assert opts.blur is not None
    say("luminance")
    lum = luminances(
        inputs.neutral, inputs.expression, m, bool(opts.specular), opts.linear, scales, sigma=opts.robust.specular_sigma
    )
    clock.lap("luminance")
    say("warping the expression photo")
    y_e = registered_luminance(lum.expression, reg, cubic=False)
    clock.lap("warp")
    say("ratio image, normals")
    normals, ratio = literal_normals(
        lum.neutral, y_e, reg.valid, m, inputs.nz, sigma=opts.blur, sign=opts.sign, normalize=opts.normalize
    )
    clock.lap("ratio")
    return normals, ratio, lum.colour is not None


def _method(
    inputs: Inputs,
    reg: Registration,
    m: np.ndarray,
    zones: dict[str, np.ndarray] | None,
    opts: AcquisitionOptions,
    scale: float,
    clock: Clock,
    say: Callable[[str], None],
) -> tuple[np.ndarray, CleanRatio, bool]:
    """The method's stages: the normals (reduced photos' size), the clean ratio, and whether the
    specular was split off."""
    scales = (scale, scale_of(_masks.face_span(inputs.points_expression), opts.robust))
    if opts.literal:
        return _literal(inputs, reg, m, opts, scales, clock, say)
    # the slope the creases are read on: the base's, and the one a flash off the axis acts as
    slope = surface_slope(inputs.base, opts.flash_offset, inputs.neutral.shape[:2])
    ratio, split = robust_ratio(inputs, reg, m, zones, opts, scales, clock, say, slope)
    say("normals")
    nz = 1.0 if inputs.base is not None else inputs.nz  # (the normals are then in the base's frame)
    return robust_normals(ratio, m, nz, opts, slope), ratio, split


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

    Parameters
    ----------
    neutral, expression : (H, W, 3) or (H, W) array, or path
        The photos: uint8 / uint16 code values or floats in [0, 1], sRGB unless ``linear``. They may
        differ in size; the map has the neutral's.
    landmarks_neutral, landmarks_expression : (N, 2) array or path, optional
        Corresponding ``(x, y)`` pixels (x right, y down) or landmark files (JSON, ``.pts``,
        ``.tem``, CSV). Both None: detected (MediaPipe's 478-point mesh).
    mask : (H, W) array in [0, 1] or path, optional
        Where details are kept (feathered). None: the wrinkle regions with detected landmarks,
        else the landmarks' convex hull.
    regions : str or list of str, optional
        ``"all"`` or names of wrinkle zones (478-point landmarks), which also normalise the ratio
        zone by zone.
    nz : float, (H, W) array or path
        The neutral normal's z (Eq. 2), in (0, 1].
    base : (H, W, 3) array or path, optional
        The neutral skin's large-scale unit normals (normal frame) or an OpenGL normal map: robust
        reads each crease's tilt against their slope, literal takes their z as ``nz``.
    options : AcquisitionOptions, optional
        The knobs (:class:`AcquisitionOptions`, its robust tuning
        :class:`~wrinkles.acquisition.params.RobustParams`).
    progress : callable, optional
        Called with a short message as each stage starts.
    **knobs
        Fields of ``options`` to override (``method="literal"``).

    Returns
    -------
    AcquisitionResult
        The unit normals ``(H, W, 3)`` float32 in the neutral photo's frame (OpenGL tangent frame),
        the clean ratio, the mask, the registered expression and ``report``.

    Raises
    ------
    WrinklesError
        An input that cannot be used, with a one-line message naming it.
    """
    say = progress or (lambda msg: None)
    opts = replace(options or AcquisitionOptions(), **knobs)
    clock = Clock()
    inputs = read_inputs(
        neutral,
        expression,
        landmarks_neutral,
        landmarks_expression,
        mask=mask,
        regions=regions,
        nz=nz,
        base=base,
        say=say,
    )
    opts = opts.resolved(inputs.detected)
    clock.lap("read")

    full = inputs
    scale = scale_of(_masks.face_span(inputs.points_neutral), opts.robust)
    g = 1 if opts.literal else work_factor(scale, opts.robust)
    if g > 1:
        say(f"reading the photos reduced {g} times (the face is {g} times the reference's size)")
        inputs = reduced_inputs(inputs, g)
        scale = scale_of(_masks.face_span(inputs.points_neutral), opts.robust)
        clock.lap("reduce")

    reg, m, zones = _registered(inputs, full, opts, g, scale, clock, say)
    normals, ratio, split = _method(inputs, reg, m, zones, opts, scale, clock, say)
    if g > 1:
        say(f"scaling the normals up {g} times")
        normals = enlarge_normals(normals, g, full.neutral.shape[:2])
    clock.lap("normals")

    report = build_report(
        full, opts, reg, m, ratio, specular_removed=split, seconds=clock.total(), scale=scale * g, work_factor=g
    )
    maps = (reg.map_x, reg.map_y) if g == 1 else partial(enlarge_map, reg.map_x, reg.map_y, g, full.neutral.shape[:2])
    return AcquisitionResult(
        normals=normals,
        _ratio=ratio.tilt,
        _mask=m,
        report=report,
        warp=reg.tps,
        landmarks_neutral=full.raw_neutral,
        landmarks_expression=full.raw_expression,
        _expression=full.expression,
        _maps=maps,
        _factor=g,
    )
