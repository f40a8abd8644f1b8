"""Reading creases as valleys: their axis, which way is down, and how clearly they stand out of noise.

The ratio image gives each pixel's tilt but not its azimuth. The literal method takes the azimuth
from the ratio's gradient, which points the wrong way wherever a wall's tilt falls toward the floor
(the inner half of every smooth valley) and is undefined on a wall of constant slope (a V). Here the
azimuth is split in two:

- the **axis** across the crease, from the structure tensor of the ratio (the gradient's direction
  up to sign, averaged over a few pixels): right on both walls of any profile;
- the **sign**, toward the valley's centre line: away from the nearest flat skin, from the distance
  transform of the darkened region at a fine scale. A valley whose own floor is flat (or whose
  smooth floor faces the flash) splits in two there, so the region is also taken at a coarser
  scale, where each valley is one band. The coarse band gives the sign where it holds two fine
  bands, or one with a hole (the walls of one valley, split by its floor); the fine scale where it
  holds one without holes (it places a sharp valley's centre line best) or three or more (a tight
  set of creases, merged at the coarse scale), and where no coarse band holds it. Just outside
  both (a wall's shallow end, or the lighter wall of a crease on sloping skin), toward the nearest
  fine band. Where the surface's slope is known (base normals or a flash's offset given), the sign
  is read a little up it (:func:`read_up_slope`): the darkened band is then mostly the wall facing
  down the slope.

Noise: a valley is kept or left out whole, not faded pixel by pixel (:func:`detected`). It is
found in the ratio smoothed along the creases (:func:`.oriented.oriented_blur`), by hysteresis: a
connected region darker than the noise by ``detection[0]`` noise levels that somewhere reaches
``detection[1]``, grown by ``detect_grow`` pixels to take in its walls' shallow ends. Inside, the tilt is the ratio's,
with nothing taken off: the mean tilt its noisy reading allows
(:func:`wrinkles.acquisition.normals.posterior_ratio`, a flat prior on the darkening), and in the
ring the growing added, that times how likely the pixel is a wall's shallow end rather than flat
skin (:func:`wrinkles.acquisition.normals.crease_probability`, against the darkening of the valley
beside it, which ``valley_fields`` gives); outside, the normal is flat. The tilt is read from the
ratio smoothed along the crease (``along_blur``) and only a little across it (the acquisition's
``blur``), which keeps a shallow crease's darkening where it is and still averages the noise away.
The acquisition detects them on a ratio of its own (``valley_fields``'s ``detect``): the same, less a
specular estimate shared by both photos, whose noise cancels on flat skin, and flattened by a level
whose margin is no wider than ``detection_margin_noise`` noise levels.

Broad darkening: a darkened region wider than any crease (``2 * broad_radius``) is shading or hair
that moved, not a valley. :func:`broad_level` gives the ratio's upper envelope there; the valleys
are detected again against it, and the acquisition divides the tilt's ratio by it (as that ratio's
flattening sees it: ``valley_fields``'s ``transfer``): the darkening reads flat, the creases on it as
deep as they are against the skin between them.

All functions are arrays in, arrays out; images ``(H, W)`` float32; vectors in the normal frame
(x right, y up), as :func:`wrinkles.acquisition.normals.gradient` gives them. Every tuning value
named here is a field of :class:`~wrinkles.acquisition.params.RobustParams`, passed as ``params``.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import cv2
import numpy as np

from .normals import gradient
from .oriented import reduced_oriented_blur
from .params import DEFAULTS, RobustParams
from .ratio import blur, spread


class ValleyFields(NamedTuple):
    """What :func:`valley_fields` reads from the ratio besides the tilt.

    Attributes
    ----------
    ax, ay : (H, W) float32
        Where each normal leans for a valley: across the crease, toward its centre line (zero where
        no valley is near; not unit).
    fade : (H, W) float32
        1 in the detected valleys (grown), 0 elsewhere.
    level : (H, W) float32 or None
        The broad darkening's level the tilt's ratio must be divided by; None where there is none.
    dark : (H, W) float32
        In the valleys as detected (not grown), their darkening smoothed along the crease; 0 elsewhere.
    near : (H, W) float32
        In the ring the growing adds, the darkening of the valley beside it; 0 elsewhere.
    """

    ax: np.ndarray
    ay: np.ndarray
    fade: np.ndarray
    level: np.ndarray | None
    dark: np.ndarray
    near: np.ndarray


def valley_fields(
    ratio: np.ndarray,
    weight: np.ndarray,
    coarse: float,
    tilt_blur: float = 1.5,
    shape: tuple[int, int] | None = None,
    detect: np.ndarray | None = None,
    transfer: np.ndarray | None = None,
    slope: tuple[np.ndarray, np.ndarray] | None = None,
    *,
    params: RobustParams = DEFAULTS,
) -> ValleyFields:
    """What the robust method reads from the ratio besides the tilt: the direction each normal leans
    for a valley, across the crease (:func:`crease_axis`) toward its centre line (:func:`valley_sign`;
    zero where no valley is near; not unit), the fade: 1 in the valleys :func:`detected` on the
    ratio blurred by ``tilt_blur`` (the tilt's blur) and 2 px more, 0 elsewhere; the level of
    its broad darkening (:func:`broad_level`; None where there is none), which the fields are read
    against and the tilt's ratio must be divided by; and, in the valleys as detected, before they
    are grown by ``params.detect_grow`` (where a valley is known to be), the darkening of the ratio the
    detection smoothed along the crease (0 elsewhere, and where the envelope lowered the level); and
    in the ring the growing adds around them, the darkening of the valley beside it (``dark``'s
    largest within ``params.detect_grow`` px; 0 elsewhere): how dark a wall's shallow end there can be
    (:func:`wrinkles.acquisition.normals.crease_probability`).

    ``ratio`` and ``weight`` are at the reference face's resolution (a big photo's ratio reduced by
    the acquisition first: the fields are smooth at the scale of a crease's width); with ``shape``
    the fields are scaled up to it. ``detect``: the ratio the valleys are detected on, and their
    broad darkening's level read, if not ``ratio`` (the same, less a specular estimate shared by both
    photos: :func:`wrinkles.acquisition.ratio.shared_specular_ratio`); the axis and the sign are
    ``ratio``'s. ``transfer``: where the tilt's ratio is flattened by another level than ``detect``
    (or ``ratio``), that one's level over the tilt's, at ``ratio``'s resolution: the broad
    darkening's level returned is then the envelope times it, the envelope as the tilt's ratio sees
    it (the fields are still read against the envelope alone). ``slope``: the surface's height
    gradient (x, y; normal frame) at ``ratio``'s resolution, where base normals or a flash's offset
    were given; the sign is then read up it (:func:`read_up_slope`).
    """
    detect = ratio if detect is None else detect
    ax, ay = crease_axis(ratio, params=params)
    # detected on the ratio blurred as the tilt will be, and 2 px more across the crease
    smooth, smooth_noise = smoothed_along(detect, weight, ax, ay, float(np.hypot(tilt_blur, 2.0)), params=params)
    found = _hysteresis(smooth, smooth_noise, params.detection, params.faint_valley)
    env = broad_envelope(detect, found, params=params)
    level = None if env is None else _level(detect.shape, *env)
    if level is not None:  # read again against the envelope of the broad darkening (smooth, so the
        ratio = ratio / level  # smoothing along the creases commutes with it, and the axis stays)
        smooth /= level
        found = _hysteresis(smooth, smooth_noise, params.detection, params.faint_valley)
    tilt_level = None if env is None or transfer is None else _level(detect.shape, *env, transfer)
    del detect, env
    dark = np.where(found, np.float32(1.0) - smooth, np.float32(0.0)).astype(np.float32)
    del smooth
    grown = _grown(found, weight, params.detect_grow)
    noise = 1.4826 * spread(blur(ratio, params.fine_scale), weight)
    if level is not None:  # not where the envelope lowered the level: shading or hair, read against it
        dark[level < np.float32(1.0 - params.dark_threshold * noise)] = 0.0
    near = _nearby(dark, grown & ~found, params.detect_grow)
    found = grown
    del grown
    sx, sy = valley_sign(ratio, noise, coarse, params=params)
    if slope is not None and params.slope_shift > 0:
        sx, sy = read_up_slope(sx, sy, *slope, params=params)
    none = (sx == 0) & (sy == 0)
    fallback = none & found  # a valley too shallow for the sign's darkened regions: its own region's
    if fallback.any():
        gx, gy = _toward_centre(found)
        sx[fallback], sy[fallback] = gx[fallback], gy[fallback]
        none &= ~fallback
        del gx, gy
    away = (ax * sx + ay * sy) < 0
    ax[away] *= -1.0
    ay[away] *= -1.0
    ax[none] = 0.0  # no valley near: no direction
    ay[none] = 0.0
    del sx, sy, away, none, fallback
    fade = found.astype(np.float32)
    if shape is not None and shape != ratio.shape:
        size = (shape[1], shape[0])
        how = cv2.INTER_AREA if shape[0] < ratio.shape[0] else cv2.INTER_LINEAR
        ax, ay, fade = (cv2.resize(a, size, interpolation=how) for a in (ax, ay, fade))
        dark, near = (cv2.resize(a, size, interpolation=cv2.INTER_NEAREST) for a in (dark, near))
        if level is not None:
            level = cv2.resize(level if tilt_level is None else tilt_level, size, interpolation=cv2.INTER_LINEAR)
    elif tilt_level is not None:
        level = tilt_level
    return ValleyFields(ax, ay, fade, level, dark, near)


def _nearby(dark: np.ndarray, ring: np.ndarray, grow: int) -> np.ndarray:
    """In the ``ring`` the growing added around the valleys, the darkening of the valley beside it
    (``dark``'s largest within ``grow`` px); 0 elsewhere."""
    near = np.zeros_like(dark)
    if ring.any() and grow > 0:
        near[ring] = cv2.dilate(np.maximum(dark, np.float32(0.0)), _disc(grow))[ring]
    return near


def crease_axis(ratio: np.ndarray, *, params: RobustParams = DEFAULTS) -> tuple[np.ndarray, np.ndarray]:
    """Unit vectors across the creases (sign arbitrary), from the ratio's structure tensor."""
    gx, gy = gradient(blur(ratio, params.axis_gradient_blur))
    k = params.axis_scale
    jxx, jxy, jyy = blur(gx * gx, k), blur(gx * gy, k), blur(gy * gy, k)
    del gx, gy
    return leading_axis(jxx, jxy, jyy)


def leading_axis(jxx: np.ndarray, jxy: np.ndarray, jyy: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The unit leading eigenvector of the 2x2 tensor ``[[jxx, jxy], [jxy, jyy]]`` per pixel (sign
    arbitrary; where it has none, the larger diagonal's axis)."""
    # without trigonometry: (d + sqrt(d^2 + 4 b^2), 2 b), d = jxx - jyy
    d = jxx - jyy
    vx = d + np.sqrt(d * d + 4.0 * jxy * jxy)
    vy = 2.0 * jxy
    norm = np.sqrt(vx * vx + vy * vy)
    flat = norm < 1e-20
    norm[flat] = 1.0
    vx /= norm
    vy /= norm
    vx[flat & (d < 0)] = 0.0  # d <= 0 and no cross term: the y axis (or no gradient at all)
    vy[flat & (d < 0)] = 1.0
    vx[flat & (d >= 0)] = 1.0
    return vx, vy


def _distance_and_gradient(region: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Each pixel's distance to the nearest pixel outside ``region`` (bool) and the gradient of that
    distance, blurred 1 px: the direction away from it."""
    d = cv2.distanceTransform(region.view(np.uint8), cv2.DIST_L2, cv2.DIST_MASK_PRECISE)
    return (d, *gradient(blur(d, 1.0)))


def _toward_centre(dark: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Direction away from the nearest pixel outside ``dark``: the gradient of its distance."""
    return _distance_and_gradient(dark)[1:]


def _fine_bands(fine: np.ndarray, coarse: np.ndarray, fraction: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The bands of ``coarse`` (labels, areas) and how many bands of ``fine`` each holds, counting
    those at least ``fraction`` of it."""
    n_c, lab_c, stats_c, _ = cv2.connectedComponentsWithStats(coarse.view(np.uint8), connectivity=8)
    n_f, lab_f, stats_f, _ = cv2.connectedComponentsWithStats(fine.view(np.uint8), connectivity=8)
    both = (lab_f > 0) & (lab_c > 0)
    owner = np.zeros(n_f, np.int32)  # each fine band's coarse band (the largest label it touches)
    np.maximum.at(owner, lab_f[both], lab_c[both])
    area_c = stats_c[:, cv2.CC_STAT_AREA]
    counted = (owner > 0) & (stats_f[:, cv2.CC_STAT_AREA] >= fraction * area_c[owner])
    counted[0] = False
    return lab_c, area_c, np.bincount(owner[counted], minlength=n_c)


def tight_sets(fine: np.ndarray, coarse: np.ndarray, *, params: RobustParams = DEFAULTS) -> np.ndarray:
    """Where a band of ``coarse`` (bool) holds ``params.tight_set`` or more bands of ``fine`` (bool):
    creases so close that the coarse scale merges them."""
    lab_c, _, per_band = _fine_bands(fine, coarse, params.fine_band_fraction)
    tight = per_band >= params.tight_set
    tight[0] = False
    return tight[lab_c]


def _holed(fine: np.ndarray, coarse: np.ndarray, lab_c: np.ndarray, min_px: int) -> np.ndarray:
    """Per band of ``coarse``: whether its fine part has a hole of ``min_px`` or more (a
    piece of the band outside ``fine`` that does not reach the band's outer edge)."""
    holed = np.zeros(int(lab_c.max()) + 1, bool)
    n_h, lab_h, stats_h, _ = cv2.connectedComponentsWithStats((coarse & ~fine).view(np.uint8), connectivity=4)
    if n_h < 2:
        return holed
    owner = np.zeros(n_h, np.int32)
    sel = lab_h > 0
    np.maximum.at(owner, lab_h[sel], lab_c[sel])
    rim = cv2.dilate(coarse.view(np.uint8), np.ones((3, 3), np.uint8)).astype(bool) & ~coarse
    outer = np.zeros(n_h, bool)  # reaches the flat skin around the band: its outer margin
    outer[np.unique(cv2.dilate(lab_h.astype(np.float32), np.ones((3, 3), np.uint8))[rim].astype(np.int32))] = True
    holes = ~outer & (stats_h[:, cv2.CC_STAT_AREA] >= min_px)
    holes[0] = False
    holed[owner[holes]] = True
    return holed


def fine_valleys(fine: np.ndarray, coarse: np.ndarray, *, params: RobustParams = DEFAULTS) -> np.ndarray:
    """Where the fine scale gives the sign: in coarse bands that hold one fine band without holes (a
    valley the fine scale sees whole, whose centre line it places best) or ``params.tight_set`` or more
    (a tight set the coarse scale merged), and in fine bands outside every coarse band (a valley too
    narrow or faint for the coarse scale, which gives no sign there). Two fine bands, or one with a
    hole, are one valley's walls split apart by its floor: the coarse scale gives their sign."""
    lab_c, _, per_band = _fine_bands(fine, coarse, params.fine_band_fraction)
    use = (per_band >= params.tight_set) | ((per_band == 1) & ~_holed(fine, coarse, lab_c, params.hole_min_px))
    use[0] = False
    return use[lab_c] | (fine & (lab_c == 0))


def valley_sign(
    ratio: np.ndarray, noise: float, coarse: float, fine: float | None = None, *, params: RobustParams = DEFAULTS
) -> tuple[np.ndarray, np.ndarray]:
    """Vectors pointing toward the nearest valley's centre line (not unit; zero on flat skin).

    ``noise``: the ratio's noise level (its robust spread); ``coarse``, ``fine``: the two blurs
    (sigma, pixels) at which the darkened region is taken (``fine``: ``params.fine_scale``). Inside the
    regions, toward the centre line of the fine or the coarse one (:func:`fine_valleys`); within
    ``params.near_band`` pixels outside both (a wall's shallow end; the lighter wall of a crease on
    sloping skin or under a flash off the axis, which only the other wall darkens), toward the
    nearest fine band: the crease the pixel is most likely part of.
    """
    fine = params.fine_scale if fine is None else fine
    level = np.float32(1.0 - params.dark_threshold * max(noise, 1e-4))
    dark_f = blur(ratio, fine) < level
    dark_c = blur(ratio, max(coarse, fine)) < level
    fx, fy = _toward_centre(dark_f)
    cx, cy = _toward_centre(dark_c)
    fine_here = fine_valleys(dark_f, dark_c, params=params)
    sx, sy = np.where(fine_here, fx, cx), np.where(fine_here, fy, cy)
    del fx, fy, cx, cy, fine_here
    if params.near_band > 0 and dark_f.any():  # just outside both regions: toward the nearest fine band
        d, gx, gy = _distance_and_gradient(~dark_f)
        near = ~dark_f & ~dark_c & (d <= params.near_band) & ((gx != 0) | (gy != 0))
        sx[near], sy[near] = -gx[near], -gy[near]
    return sx, sy


def read_up_slope(
    sx: np.ndarray, sy: np.ndarray, bx: np.ndarray, by: np.ndarray, *, params: RobustParams = DEFAULTS
) -> tuple[np.ndarray, np.ndarray]:
    """The sign field (:func:`valley_sign`) read a little up the skin's slope ``(bx, by)`` (its
    height gradient, normal frame): ``params.slope_shift`` px per unit of slope, at most
    ``params.slope_shift_max`` px.

    On a slope the wall facing down it darkens more than it is steep and the other less (the
    ratio is ``cos(total) / cos(base)``): the darkened band is mostly the one wall, and the centre
    line the sign turns round on lies inside it, up the slope from the floor. Each pixel taking
    the sign of the point that far up the slope moves that line down it, onto the floor.
    """
    k = np.float32(params.slope_shift)
    dx, dy = k * bx, k * by
    length = np.sqrt(dx * dx + dy * dy)
    over = length > params.slope_shift_max
    if over.any():
        cut = np.float32(params.slope_shift_max) / np.maximum(length, np.float32(1e-6))
        dx, dy = np.where(over, dx * cut, dx), np.where(over, dy * cut, dy)
    h, w = sx.shape
    yy, xx = np.mgrid[0:h, 0:w].astype(np.float32)
    mx, my = (xx + dx).astype(np.float32), (yy - dy).astype(np.float32)  # (normal frame: y up)
    how = dict(interpolation=cv2.INTER_NEAREST, borderMode=cv2.BORDER_REPLICATE)
    return cv2.remap(sx, mx, my, **how), cv2.remap(sy, mx, my, **how)


def _box(inside: np.ndarray, margin: int) -> tuple[slice, slice]:
    """The rows and columns around the true pixels of ``inside``, and ``margin`` more (all of it
    when there are none)."""
    rows, cols = np.nonzero(inside.any(axis=1))[0], np.nonzero(inside.any(axis=0))[0]
    if rows.size == 0:
        return slice(None), slice(None)
    h, w = inside.shape
    return (
        slice(max(0, int(rows[0]) - margin), min(h, int(rows[-1]) + 1 + margin)),
        slice(max(0, int(cols[0]) - margin), min(w, int(cols[-1]) + 1 + margin)),
    )


def detection_box(weight: np.ndarray, factor: float = 1.0, *, params: RobustParams = DEFAULTS) -> tuple[slice, slice]:
    """The rows and columns of an image whose ratio the valleys' detection reads (the box of
    :func:`smoothed_along` and, beyond it, :func:`broad_level`'s), for ``weight`` at ``factor``
    times the resolution the fields are read at: elsewhere its ratio is never read."""
    return _box(weight > 0, math.ceil((params.detect_margin + 2 * params.broad_radius + 2) * factor))


def broad_level(ratio: np.ndarray, found: np.ndarray, *, params: RobustParams = DEFAULTS) -> np.ndarray | None:
    """The ratio's own level over its broad darkening, (H, W) float32, 1 elsewhere; None where there
    is none.

    Broad darkening: the parts of the regions ``found`` (:func:`detected`, not grown) wider than
    ``2 * params.broad_radius`` (:func:`_broad_regions`): a shading change broader than any crease (the
    cheek rising in a smile), or hair moving between the shots. There the level is the ratio's upper
    envelope: its closing (blurred by ``params.envelope_blur``) by a square ``params.broad_radius`` wide, at
    most 1, smoothed. The closing fills what is narrower than the square, the creases, and keeps the
    level of the skin between them: dividing by it leaves those creases as deep as they are, and the
    darkening itself reads flat. A tight set of creases is as wide a region, but its envelope is the
    flat skin of the ridges between them, so it is left as it is."""
    env = broad_envelope(ratio, found, params=params)
    return None if env is None else _level(ratio.shape, *env)


def broad_envelope(
    ratio: np.ndarray, found: np.ndarray, *, params: RobustParams = DEFAULTS
) -> tuple[tuple[slice, slice], np.ndarray, np.ndarray] | None:
    """:func:`broad_level`'s parts: the box around the broad darkening, the envelope in it (smoothed,
    at most 1) and the region's softened edge (0 to 1) it is weighted by; None where there is none."""
    if params.broad_radius <= 0:
        return None
    broad = _broad_regions(found, params.broad_radius)
    if not broad.any():
        return None
    box = _box(broad, 2 * params.broad_radius)
    square = cv2.getStructuringElement(cv2.MORPH_RECT, (params.broad_radius + 1, params.broad_radius + 1))
    env = cv2.morphologyEx(blur(np.ascontiguousarray(ratio[box]), params.envelope_blur), cv2.MORPH_CLOSE, square)
    env = blur(np.minimum(env, np.float32(1.0)), params.broad_radius / 4.0)
    soft = blur(broad[box].astype(np.float32), params.detect_grow + 1.0)  # the region's edge, softened
    return box, env, soft


def _level(
    shape: tuple[int, int],
    box: tuple[slice, slice],
    env: np.ndarray,
    soft: np.ndarray,
    transfer: np.ndarray | None = None,
) -> np.ndarray:
    """The envelope ``env`` (times ``transfer`` in ``box``, if given) where the broad darkening's
    softened region ``soft`` is, 1 away from it; (H, W) float32."""
    env = env * transfer[box] if transfer is not None else env.copy()
    env -= np.float32(1.0)
    env *= soft
    env += np.float32(1.0)
    level = np.ones(shape, np.float32)
    level[box] = np.maximum(env, np.float32(1e-3))
    return level


def _disc(radius: int) -> np.ndarray:
    return cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (2 * radius + 1, 2 * radius + 1))


def _broad_regions(found: np.ndarray, radius: int) -> np.ndarray:
    """The parts of the regions ``found`` (bool) wider than ``2 * radius``: what an opening by a
    disc of that radius keeps (by distance transforms: those within the radius of a pixel that is
    farther than it from the regions' edge), taken at half resolution (the regions are that broad)."""
    h, w = found.shape
    half = cv2.resize(found.view(np.uint8), (max(1, w // 2), max(1, h // 2)), interpolation=cv2.INTER_NEAREST)
    r = radius / 2.0
    inside = cv2.distanceTransform(half, cv2.DIST_L2, cv2.DIST_MASK_PRECISE) > r
    if not inside.any():
        return np.zeros_like(found)
    near = cv2.distanceTransform((~inside).view(np.uint8), cv2.DIST_L2, cv2.DIST_MASK_PRECISE) <= r
    return cv2.resize(near.view(np.uint8), (w, h), interpolation=cv2.INTER_NEAREST).view(bool) & found


def _grown(found: np.ndarray, weight: np.ndarray, grow: int) -> np.ndarray:
    """``found`` grown by ``grow`` pixels inside ``weight > 0``."""
    if grow <= 0:
        return found
    return cv2.dilate(found.view(np.uint8), _disc(grow)).view(bool) & (weight > 0)


def smoothed_along(
    ratio: np.ndarray,
    weight: np.ndarray,
    axis_x: np.ndarray,
    axis_y: np.ndarray,
    sigma: float,
    *,
    params: RobustParams = DEFAULTS,
) -> tuple[np.ndarray, np.float32]:
    """The ratio blurred ``sigma`` across the crease (the axis ``(axis_x, axis_y)``,
    :func:`crease_axis`) and ``params.detect_along`` along it, over the box around ``weight > 0`` and
    ``params.detect_margin`` pixels more (1 beyond: the rest of the photo does not count as darker), and
    its noise level, the robust spread where ``weight > 0.5``. Computed on every
    ``params.detect_reduce``-th pixel (:func:`reduced_oriented_blur`)."""
    rows, cols = _box(weight > 0, params.detect_margin)
    g = max(1, int(params.detect_reduce))
    # (the box starts on a pixel the reduced grid keeps, so that where it starts does not move the grid)
    box = (slice((rows.start or 0) // g * g, rows.stop), slice((cols.start or 0) // g * g, cols.stop))
    r = np.ones_like(ratio)
    r[box] = reduced_oriented_blur(
        np.ascontiguousarray(ratio[box]),
        axis_x[box],
        axis_y[box],
        params.detect_along,
        sigma,
        g,
        pre_blur=params.detect_pre_blur,
        orientations=params.orientations,
    )
    return r, np.float32(max(1.4826 * spread(r, weight), 1e-5))


def _hysteresis(
    smooth: np.ndarray,
    noise: np.float32,
    levels: tuple[float, float],
    faint: tuple[float, float] | None = None,
) -> np.ndarray:
    """The connected regions of ``smooth`` (:func:`smoothed_along`) darker than ``levels``
    [0] noise levels that hold a pixel darker than [1]; with ``faint`` (``RobustParams.faint_valley``),
    a region darker than ``faint[0]`` nowhere must hold one darker than ``faint[1]`` noise levels."""
    lo, hi = levels
    dark = np.float32(1.0) - smooth
    z = dark / noise  # how many noise levels darker
    n, lab = cv2.connectedComponents((z > lo).view(np.uint8), connectivity=8)
    keep = np.zeros(n, bool)
    keep[np.unique(lab[z > hi])] = True
    if faint is not None and n > 1:  # deep enough somewhere, or clear of the noise by more
        sure = np.zeros(n, bool)
        sure[np.unique(lab[(dark >= faint[0]) | (z > faint[1])])] = True
        keep &= sure
    keep[0] = False
    return keep[lab]


def detected(
    ratio: np.ndarray,
    weight: np.ndarray,
    axis_x: np.ndarray,
    axis_y: np.ndarray,
    sigma: float,
    grow: bool = True,
    *,
    params: RobustParams = DEFAULTS,
) -> np.ndarray:
    """Where the valleys are, (H, W) bool: on the ratio :func:`smoothed_along` the creases, the
    connected regions darker than ``params.detection`` [0] noise levels holding a pixel darker than [1]
    (:func:`_hysteresis`), grown by ``params.detect_grow`` pixels inside ``weight > 0`` (``grow``
    False: not grown)."""
    found = _hysteresis(
        *smoothed_along(ratio, weight, axis_x, axis_y, sigma, params=params), params.detection, params.faint_valley
    )
    return _grown(found, weight, params.detect_grow) if grow else found
