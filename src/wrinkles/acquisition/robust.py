"""The robust method's stages: from the two registered photos to the clean ratio and its normals.

Each stage is a function returning a named result; every tuning value comes from
``opts.robust`` (:class:`~wrinkles.acquisition.params.RobustParams`). In order:
:func:`luminances` (the specular split), :func:`registered_luminance`, the ratio and the ratio the
valleys are detected on (:func:`detection_input`), :func:`fine_specular`, :func:`clean_ratio` (the
shading flattened, the valley fields, the tilt smoothed along the creases) and
:func:`robust_normals` (the tilt each reading allows, Eq. 2-3 with the valley's azimuth). What each
part buys is in ``docs/method.md``.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import NamedTuple

import cv2
import numpy as np

from ..warp import warp_image
from . import valleys
from .inputs import Inputs
from .multiscale import field_factor
from .normals import SIGNS, crease_probability, normals_from_axis, posterior_ratio, ratio_on_base
from .options import AcquisitionOptions
from .oriented import oriented_blur
from .params import RobustParams
from .ratio import CleanRatio, normalised, ratio_image, shading_levels, shared_specular_ratio, smooth_blur, spread
from .registration import Registration
from .report import Clock
from .specular import Luminances, fine_specular, luminances, registered_luminance


def detection_ratio(
    ratio: np.ndarray, weight: np.ndarray, sigma: float, params: RobustParams
) -> tuple[np.ndarray, np.ndarray | None]:
    """The ratio the valleys are detected on, and how its flattening differs from the tilt's.

    The ratio is divided by a shading level (``sigma``) whose crease margin is at most
    ``params.detection_margin_noise`` noise levels (:func:`.ratio.shading_levels`): a clean photo's
    blocks spread far less than the 2 % margin, which kept a shallow crease's blocks in and sank
    the level with them. Also returned: that level over the 2 % margin's (None without the noise's
    margin), with which a broad darkening's envelope divides the tilt's ratio as that one sees it.
    """
    level = shading_levels(ratio, weight, sigma)[0]
    transfer = None
    if params.detection_margin_noise is not None:
        narrow = shading_levels(ratio, weight, sigma, margin_noise=params.detection_margin_noise)[0]
        transfer = narrow / np.maximum(level, np.float32(1e-3))
        level = narrow
        del narrow
    return ratio / np.maximum(level, np.float32(1e-3)), transfer


def _at_field_resolution(images: list[np.ndarray], f: float) -> list[np.ndarray]:
    """``images`` at the valley fields' resolution (:func:`.multiscale.field_factor` ``f``)."""
    if f == 1.0:
        return images
    h, w = images[0].shape
    size = (max(1, w // round(f)), max(1, h // round(f))) if f >= 1.0 else (round(w / f), round(h / f))
    how = cv2.INTER_AREA if f > 1.0 else cv2.INTER_LINEAR
    return [cv2.resize(a.astype(np.float32, copy=False), size, interpolation=how) for a in images]


def clean_ratio(
    ratio: np.ndarray,
    mask: np.ndarray,
    valid: np.ndarray,
    zones: dict[str, np.ndarray] | None,
    opts: AcquisitionOptions,
    scale: float = 1.0,
    detect: np.ndarray | None = None,
    slope: np.ndarray | None = None,
) -> CleanRatio:
    """Normalise the raw ratio (Eq. 1) and clean it: medians, flattening, the valley fields
    (:func:`.valleys.valley_fields`), the broad darkening's envelope, the tilt's smoothing.

    ``opts`` must be resolved (:meth:`AcquisitionOptions.resolved`); ``ratio`` is consumed.
    ``scale``: the face's size over the reference's (:func:`.multiscale.scale_of`); every blur is
    multiplied by it. ``detect``: the raw ratio the valleys are detected on
    (:func:`.ratio.shared_specular_ratio`; None: ``ratio``), normalised alike and flattened as
    :func:`detection_ratio` says; consumed too. ``slope``: the surface's height gradient ``(H, W, 2)``
    the creases are read on (:func:`.normals.surface_slope`: the base normals', a flash's offset, or
    both; None: neither): the valleys' sign is read up it.
    """
    assert opts.blur is not None and opts.flatten is not None and opts.direction_blur is not None
    p = opts.robust
    ratio, med, region_medians = normalised(ratio, mask, opts.normalize, zones, valid)
    if detect is not None:
        detect = normalised(detect, mask, opts.normalize, zones, valid)[0]
    k, f = scale, field_factor(scale)
    # the fields are read at the reference's resolution; without a ratio of its own, the valleys
    # are detected on the tilt's, flattened as the detection's would be
    field_slope = None
    if slope is not None:  # the surface's slope, which the valleys' sign is read up
        bx, by = _at_field_resolution([np.ascontiguousarray(slope[..., i]) for i in (0, 1)], f)
        field_slope = (bx, by)
    mid, mid_w, *rest = _at_field_resolution([ratio, mask, *([] if detect is None else [detect])], f)
    mid_d = rest[0] if rest else mid
    transfer = None
    if opts.flatten > 0:
        # axis and sign: the ratio flattened as ever; detection: a level of a narrower margin
        # (detection_ratio); tilt: the trimmed level, which no crease pulls down, however weak
        level, trimmed = shading_levels(mid, mid_w, opts.flatten * k / f, trim=(p.flatten_trim, p.trim_blur * k / f))
        assert trimmed is not None
        mid = mid / np.maximum(level, np.float32(1e-3))
        del level
        mid_d, transfer = detection_ratio(mid_d, mid_w, opts.flatten * k / f, p)
        shape = (ratio.shape[1], ratio.shape[0])
        ratio /= np.maximum(cv2.resize(trimmed, shape, interpolation=cv2.INTER_LINEAR), np.float32(1e-3))
        del trimmed
    del detect, rest
    fields = valleys.valley_fields(
        mid, mid_w, opts.direction_blur, opts.blur, ratio.shape, mid_d, transfer, field_slope, params=p
    )
    del transfer, mid, mid_w, mid_d
    if fields.level is not None:  # broad shading or hair: the tilt too against its envelope
        ratio /= fields.level
    ax, ay = fields.ax, fields.ay
    if p.along_blur > opts.blur:
        r_tilt = oriented_blur(ratio, ax, ay, p.along_blur * k, opts.blur * k, orientations=p.orientations)
    else:
        r_tilt = smooth_blur(ratio, opts.blur * k)
    noise = 1.4826 * spread(r_tilt, mask)
    return CleanRatio(r_tilt, noise, med, region_medians, (ax, ay), fields.fade, fields.dark, fields.near)


class DetectionInput(NamedTuple):
    """The photos' specular estimates registered where the valleys' detection reads its ratio.

    Attributes
    ----------
    box : (slice, slice)
        The rows and columns the detection reads (:func:`.valleys.detection_box`).
    neutral, expression : (h, w) float32
        The two estimates there, not clipped; the expression's registered onto the neutral.
    """

    box: tuple[slice, slice]
    neutral: np.ndarray
    expression: np.ndarray


def detection_input(
    lum: Luminances, reg: Registration, mask: np.ndarray, scale: float, params: RobustParams
) -> DetectionInput | None:
    """What the valleys are detected on besides the ratio: each photo's specular estimate over the
    detection's box, to share between them (None: not split, or ``shared_specular_detection`` off)."""
    if lum.specular is None or not params.shared_specular_detection:
        return None
    box = valleys.detection_box(mask, field_factor(scale), params=params)
    s_n, s_e = lum.specular
    return DetectionInput(box, s_n[box], warp_image(s_e, reg.map_x[box], reg.map_y[box], cubic=params.cubic_warp))


def robust_ratio(
    inputs: Inputs,
    reg: Registration,
    mask: np.ndarray,
    zones: dict[str, np.ndarray] | None,
    opts: AcquisitionOptions,
    scales: tuple[float, float],
    clock: Clock,
    say: Callable[[str], None],
    slope: np.ndarray | None = None,
) -> tuple[CleanRatio, bool]:
    """The robust method's stages "luminance", "warp" and "ratio": the clean ratio, and whether the
    specular was split off.

    The luminances less the specular (:func:`.specular.luminances`), the expression's registered
    bicubically; Eq. 1; the valleys detected on the ratio less a specular estimate shared by both
    photos (:func:`detection_input`); the ratio cleaned (:func:`clean_ratio`); inside the valleys,
    the finer specular's correction (:func:`.specular.fine_specular`). ``scales``: the neutral's and
    the expression's face size over the reference's. ``slope``: the surface's height gradient the
    valleys' sign is read up (:func:`.normals.surface_slope`; None: none). Each photo-sized array is
    let go as soon as the next stage no longer needs it.
    """
    p, scale = opts.robust, scales[0]
    split = bool(opts.specular) and inputs.neutral.ndim == 3 == inputs.expression.ndim
    say("luminance, less the specular" if split else "luminance")
    lum = luminances(
        inputs.neutral, inputs.expression, mask, bool(opts.specular), opts.linear, scales, sigma=p.specular_sigma
    )
    y_n, colour = lum.neutral, lum.colour
    clock.lap("luminance")

    say("warping the expression photo")
    y_e = registered_luminance(lum.expression, reg, p.cubic_warp)
    spec = detection_input(lum, reg, mask, scale, p)
    del lum
    clock.lap("warp")

    say("ratio image")
    raw = ratio_image(y_e, y_n, reg.valid)
    detect = None
    if spec is not None:  # the valleys are detected on the ratio less a specular shared by both photos
        b = spec.box
        detect = np.ones_like(raw)
        detect[b] = shared_specular_ratio(
            y_e[b], y_n[b], spec.expression, spec.neutral, raw[b], mask[b], reg.valid[b], share_limit=p.share_limit
        )
    del y_e, y_n, spec
    fine = None
    if colour is not None and p.specular_fine_sigma > 0:
        assert opts.blur is not None
        fine = fine_specular(inputs, reg, colour, opts.linear, raw, scales, opts.blur * scale, p)
    ratio = clean_ratio(raw, mask, reg.valid, zones, opts, scale, detect, slope)
    del raw, detect
    if fine is not None and ratio.fade is not None:  # in the valleys: the finer specular's ratio
        fine -= np.float32(1.0)
        fine *= ratio.fade
        fine += np.float32(1.0)
        ratio.tilt *= fine
    del fine
    clock.lap("ratio")
    return ratio, colour is not None


def robust_normals(
    ratio: CleanRatio,
    mask: np.ndarray,
    nz: float | np.ndarray,
    opts: AcquisitionOptions,
    slope: np.ndarray | None = None,
) -> np.ndarray:
    """Eq. 2-3 on the clean ratio with the valley's azimuth, inside the mask (stage "normals").

    In the valleys the tilt is the mean its noisy reading allows (:func:`.normals.posterior_ratio`),
    in the ring grown around them that times how likely a wall is there
    (:func:`.normals.crease_probability`). ``slope``: the slope the creases are read on, the neutral
    skin's large-scale height gradient and a flash's offset (:func:`.normals.surface_slope`); the
    tilt is then read against it (:func:`.normals.ratio_on_base`). ``nz``: the neutral normal's z
    applied to the result (1 where base normals were given: the normals are then in their frame).
    The tilt ratio is then replaced (in place) by the normals' z, so that it shows what they show.
    """
    assert ratio.azimuth is not None
    p = opts.robust
    ax, ay = ratio.azimuth
    if SIGNS[opts.sign] > 0:  # bulges lean away from the centre line, valleys toward it
        ax, ay = -ax, -ay
    ring = None
    if ratio.darkening is not None and p.posterior_tilt:  # (read as on flat skin; a base's slope then)
        leans = ((ax != 0) | (ay != 0)) & (mask > 0)
        where = (ratio.darkening > 0) & leans
        if p.ring_prior is not None and ratio.nearby is not None:  # and in the ring grown around them
            ring = (ratio.nearby > 0) & leans
            where |= ring
            ring_p = crease_probability(ratio.tilt[ring], ratio.noise, ratio.nearby[ring], p.ring_prior)
        del leans
        ratio.tilt[...] = posterior_ratio(ratio.tilt, ratio.noise, where)
    if slope is not None:  # (ax, ay): where each normal leans, the l of ratio_on_base
        ratio.tilt[...], flip = ratio_on_base(ratio.tilt, ax, ay, slope, p.max_wall_slope)
        if flip.any():
            ax, ay = np.where(flip, -ax, ax), np.where(flip, -ay, ay)
    fade = mask if ratio.fade is None else np.multiply(ratio.fade, mask, out=ratio.fade)
    if ring is not None and ring.any():  # a wall's shallow end or flat skin: the tilt times how likely a wall
        fade = fade.copy() if fade is mask else fade
        fade[ring] *= ring_p.astype(np.float32)
    n = normals_from_axis(ratio.tilt, ax, ay, nz=nz, fade=fade)
    ratio.tilt[...] = n[..., 2]
    return n
