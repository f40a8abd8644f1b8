"""The valley reading of the ratio (wrinkles.acquisition.valleys): the axis across a crease, the sign
toward its centre line on both walls of every profile, tight sets kept at the fine scale, the
smoothing along a crease, and the fade by the noise level."""

import math
from dataclasses import replace

import numpy as np
import pytest

from wrinkles.acquisition import valleys
from wrinkles.acquisition.oriented import oriented_blur, reduced_oriented_blur
from wrinkles.acquisition.params import DEFAULTS as P
from wrinkles.synthetic import PROFILES, Crease, crease_height


def ratio_of(creases, shape=(160, 200)):
    """The co-located flash ratio of a height field of creases: ``n_z`` of the surface."""
    yy, xx = np.mgrid[0 : shape[0], 0 : shape[1]].astype(np.float64)
    h = crease_height(creases, xx, yy)
    gy, gx = np.gradient(h)
    return (1.0 / np.sqrt(1.0 + gx * gx + gy * gy)).astype(np.float32), h


def crease(y, angle=0.0, width=4.0, profile="gaussian", slope=25.0, x=100.0):
    return Crease(centre=(x, y), angle_deg=angle, half_length=1e4, width=width, slope_deg=slope, profile=profile)


@pytest.mark.parametrize("angle", [0.0, 30.0, 90.0, 135.0])
def test_the_axis_is_across_the_crease(angle):
    r, _ = ratio_of([crease(80.0, angle)])
    ax, ay = valleys.crease_axis(r)
    t = math.radians(angle)
    across = np.array([-math.sin(t), -math.cos(t)])  # the normal of the line, normal frame (y up)
    sel = r < 0.97
    cos = np.abs(ax[sel] * across[0] + ay[sel] * across[1])
    assert np.median(cos) > 0.995 and np.mean(np.hypot(ax, ay)) == pytest.approx(1.0, abs=1e-5)


@pytest.mark.parametrize("profile", sorted(PROFILES))
def test_the_sign_points_to_the_centre_line_on_both_walls(profile):
    """Up (y decreasing in the image) on the wall below the centre line, down on the wall above:
    for smooth floors (Gaussian), flat floors (U) and constant walls (V) alike."""
    width = 6.0 if profile in ("gaussian", "flat-u") else 4.0
    r, _ = ratio_of([crease(80.0, width=width, profile=profile)])
    _, sy = valleys.valley_sign(r, 1e-3, 3.5, 1.5)
    tilted = r < 0.97
    rows = np.nonzero(tilted.any(axis=1))[0]
    below, above = rows[rows > 80], rows[rows < 80]
    assert len(below) and len(above)
    assert np.mean(sy[below][tilted[below]] > 0) > 0.97  # y up: from the lower wall toward the line
    assert np.mean(sy[above][tilted[above]] < 0) > 0.97


def test_the_fine_scale_reads_the_walls_of_a_tight_set():
    """Nine V creases 9 px apart merge into one band at the coarse scale; there the fine scale is kept,
    and each crease's walls still face its own centre line."""
    ys = 80.0 + 9.0 * (np.arange(9) - 4)
    r, h = ratio_of([crease(y, width=3.0, profile="v") for y in ys])
    _, sy = valleys.valley_sign(r, 0.01, 3.5, 0.7)
    level = 1.0 - 0.01
    tight = valleys.tight_sets(valleys.blur(r, 0.7) < level, valleys.blur(r, 3.5) < level)
    assert tight[80, 100] and not tight[5, 100]
    gy_img = np.gradient(h, axis=0)  # height along y down: the truth's sign
    walls = np.abs(gy_img) > 0.2
    assert np.mean(np.sign(sy[walls]) == np.sign(gy_img[walls])) > 0.9  # toward the deeper side
    alone, _ = ratio_of([crease(80.0, width=3.0, profile="v")])
    assert not valleys.tight_sets(valleys.blur(alone, 0.7) < level, valleys.blur(alone, 3.5) < level).any()


def test_oriented_blur_averages_noise_along_the_crease_not_across():
    rng = np.random.default_rng(3)
    r, _ = ratio_of([crease(80.0, width=3.0, profile="v")])
    noisy = (r + 0.01 * rng.standard_normal(r.shape)).astype(np.float32)
    ax, ay = valleys.crease_axis(r)
    along = oriented_blur(noisy, ax, ay, 4.0, 1.0, orientations=P.orientations)
    iso = valleys.blur(noisy, 1.0)
    flat_rows = slice(10, 40)
    assert along[flat_rows].std() < 0.5 * iso[flat_rows].std()  # about 1 / sqrt(2 sqrt(pi) 4) less
    profile_along = along[60:100, 20:180].mean(axis=1)
    profile_iso = iso[60:100, 20:180].mean(axis=1)
    assert np.abs(profile_along - profile_iso).max() < 2e-3  # the cross-section is the isotropic one's
    assert profile_along.min() == pytest.approx(valleys.blur(r, 1.0)[60:100, 100].min(), abs=2e-3)


@pytest.mark.parametrize("angle", [0.0, 20.0, 45.0, 100.0])
def test_the_detections_smoothing_on_every_other_pixel_is_the_smoothing(angle):
    """``reduced_oriented_blur`` (the detection's smoothing, on every other pixel): a crease's
    cross-section and the noise left on flat skin are the full smoothing's, and its centre line stays
    where it is, on either parity of pixel."""
    rng = np.random.default_rng(5)
    for y in (80.0, 81.0):
        r, _ = ratio_of([crease(y, angle=angle, width=2.5, profile="sharp-quadratic", slope=15.0)], shape=(160, 200))
        noisy = (r + 0.003 * rng.standard_normal(r.shape)).astype(np.float32)
        ax, ay = valleys.crease_axis(r)
        full = oriented_blur(noisy, ax, ay, 8.0, 2.14, orientations=P.orientations)
        half = reduced_oriented_blur(
            noisy, ax, ay, 8.0, 2.14, 2, pre_blur=P.detect_pre_blur, orientations=P.orientations
        )
        inner = (slice(30, 130), slice(40, 160))
        depth = 1.0 - full[inner].min()
        assert np.abs(half - full)[inner].max() < 0.15 * depth + 3 * 0.003 / 5
        # the darkest line where the full smoothing has it, to a tenth of a pixel, along the column x = 100
        col_f, col_h = 1.0 - full[60:100, 100], 1.0 - half[60:100, 100]
        rows = np.arange(60, 100)
        assert (col_h * rows).sum() / col_h.sum() == pytest.approx((col_f * rows).sum() / col_f.sum(), abs=0.1)
    flat = reduced_oriented_blur(
        noisy[:40], ax[:40], ay[:40], 8.0, 2.14, 2, pre_blur=P.detect_pre_blur, orientations=P.orientations
    )[5:35, 20:180]
    assert flat.std() == pytest.approx(
        oriented_blur(noisy[:40], ax[:40], ay[:40], 8.0, 2.14, orientations=P.orientations)[5:35, 20:180].std(),
        rel=0.15,
    )
    assert np.array_equal(
        reduced_oriented_blur(noisy, ax, ay, 8.0, 2.14, 1, pre_blur=P.detect_pre_blur, orientations=P.orientations),
        full,
    )


def test_detection_keeps_a_clear_and_a_shallow_crease_whole_and_leaves_noise_out():
    """Hysteresis on the ratio smoothed along the creases: a deep crease and one whose darkening is
    about the per-pixel noise are both kept along their length, and noise alone is not."""
    rng = np.random.default_rng(4)
    r, _ = ratio_of([crease(60.0, width=4.0, slope=20.0), crease(130.0, width=4.0, slope=6.0)], shape=(180, 200))
    noisy = (r + 0.004 * rng.standard_normal(r.shape)).astype(np.float32)
    ax, ay = valleys.crease_axis(noisy)
    found = valleys.detected(noisy, np.ones_like(r), ax, ay, 2.5)
    assert found.dtype == bool
    assert found[5:30, 20:180].mean() < 0.02  # noise
    assert found[56:65, 20:180].mean() > 0.95  # the deep crease, whole
    shallow = 1.0 - r[120:141, 100] > 0.001  # where the shallow crease darkens the ratio at all
    assert found[120:141, 40:160][shallow].mean() > 0.9


def test_a_faint_valley_must_stand_out_further_from_the_noise():
    """``RobustParams.faint_valley``: a region that darkens less than 3 % everywhere must reach 5 noise
    levels, not 3. On a clean photo the noise's own valleys are that faint (the second ground
    truth's flat skin: 1.27 degrees of false detail before, 0.65 after); a real photo's valleys,
    against its wider noise, are deeper than that and are kept as they were."""
    assert P.faint_valley == (0.03, 5.0)
    smooth = np.ones((40, 120), np.float32)
    smooth[5:10, 10:30] = 1 - 0.028  # 2.8 %, 3.5 noise levels of 0.008: faint, and not clear enough
    smooth[15:20, 10:30] = 1 - 0.036  # 3.6 %, 4.5 noise levels: deep enough as it is
    for noise, kept in ((0.008, (False, True)), (0.004, (True, True))):  # (at 0.004: 7 and 9 levels)
        plain = valleys._hysteresis(smooth, np.float32(noise), P.detection)
        assert plain[7, 20] and plain[17, 20]
        found = valleys._hysteresis(smooth, np.float32(noise), P.detection, P.faint_valley)
        assert (bool(found[7, 20]), bool(found[17, 20])) == kept, noise
        assert not found[25:].any()  # flat skin stays out either way


def test_a_whole_valley_keeps_the_fine_scale_a_split_one_the_coarse():
    """A V crease is one fine band without holes: the fine scale places its centre line. A wide
    flat-floored U splits into its two walls at the fine scale: the coarse band gives their sign."""
    level = 1.0 - 0.01
    for profile, width, fine_expected in (("v", 4.0, True), ("flat-u", 6.0, False)):
        r, _ = ratio_of([crease(80.0, width=width, profile=profile)])
        fine, coarse = valleys.blur(r, 1.5) < level, valleys.blur(r, 3.5) < level
        assert bool(valleys.fine_valleys(fine, coarse)[80, 100]) == fine_expected, profile
    # a fine band with a hole (a Gaussian whose smooth floor faces the flash, here cut by hand)
    r, _ = ratio_of([crease(80.0, width=6.0, profile="v")])
    fine, coarse = valleys.blur(r, 1.5) < level, valleys.blur(r, 3.5) < level
    fine[79:82, 60:140] = False
    assert not valleys.fine_valleys(fine, coarse)[76, 100]
    fine[79:82, 60:140] = True
    fine[79:82, 60:64] = False  # a hole smaller than HOLE_MIN_PX is noise
    assert valleys.fine_valleys(fine, coarse)[76, 100]


def test_detection_over_the_masks_box_is_detection_over_the_whole_image_inside_it():
    """The detection's oriented smoothing runs over the box around the mask and 48 px more (much
    faster where the mask is a small part of the photo); inside the mask it finds what it finds
    over the whole image."""
    rng = np.random.default_rng(7)
    r, _ = ratio_of(
        [crease(60.0, angle=10.0, slope=15.0), crease(150.0, angle=-5.0, width=3.0, slope=25.0)], shape=(220, 400)
    )
    r = (r + 0.002 * rng.standard_normal(r.shape)).astype(np.float32)
    weight = np.zeros_like(r)
    weight[40:180, 150:300] = 1.0
    ax, ay = valleys.crease_axis(r)
    boxed = valleys.detected(r, weight, ax, ay, 2.5)
    whole = valleys.detected(r, weight, ax, ay, 2.5, params=replace(P, detect_margin=10**6))  # the box: all of it
    inside = weight > 0
    assert np.array_equal(boxed[inside], whole[inside])
    assert boxed[inside].mean() > 0.05  # the creases are found there
    assert not boxed[~inside].any()  # and nothing outside the mask


def test_the_detection_reads_no_ratio_outside_its_box():
    """``detection_box``: where the detection reads the ratio it is given (``valley_fields``'s
    ``detect``). With the ratio outside the box set to anything, here 1 and a broad darkening 10 %
    deep on it, the fields are the same (the acquisition computes that ratio only there)."""
    rng = np.random.default_rng(11)
    r, _ = ratio_of([crease(150.0, angle=10.0, slope=15.0), crease(260.0, angle=-5.0, width=3.0)], shape=(420, 640))
    r = (r + 0.002 * rng.standard_normal(r.shape)).astype(np.float32)
    weight = np.zeros_like(r)
    weight[120:300, 250:420] = 1.0
    box = valleys.detection_box(weight)
    assert box[0].stop - box[0].start < r.shape[0] and box[1].stop - box[1].start < r.shape[1]
    other = np.ones_like(r)
    other[:, :100] = 0.9  # (outside the box)
    other[box] = r[box]
    assert not np.array_equal(other, r)
    a, b = valleys.valley_fields(r, weight, 3.5, detect=r), valleys.valley_fields(r, weight, 3.5, detect=other)
    for x, y in zip(a[:3], b[:3], strict=True):
        assert np.array_equal(x, y)
    assert a[2][weight > 0].mean() > 0.05  # the creases are found


def test_a_tight_set_is_as_wide_as_broad_darkening_but_its_envelope_leaves_it_alone():
    """Nine creases 10 px apart make one darkened region 90 px wide, as broad as a shading change;
    its upper envelope is the flat skin of the ridges between them, so :func:`valleys.broad_level`
    leaves the ratio as it is there (within 0.003), while a broad darkening is its own level."""
    rng = np.random.default_rng(3)
    r, _ = ratio_of([crease(40.0 + 10.0 * k, width=3.0, profile="v", slope=20.0) for k in range(9)], shape=(200, 240))
    noisy = (r + 0.002 * rng.standard_normal(r.shape)).astype(np.float32)
    weight = np.ones_like(noisy)

    def level_of(ratio):
        ax, ay = valleys.crease_axis(ratio)
        return valleys.broad_level(ratio, valleys.detected(ratio, weight, ax, ay, 2.5, grow=False))

    assert valleys._broad_regions(
        valleys.detected(noisy, weight, *valleys.crease_axis(noisy), 2.5, grow=False), P.broad_radius
    ).any()
    level = level_of(noisy)
    assert level is None or np.abs(level - 1.0).max() < 0.003
    yy, xx = np.mgrid[0:200, 0:240]
    disc = np.hypot(xx - 120.0, yy - 100.0) < 60.0
    shaded = (np.where(disc, 0.95, 1.0) + 0.002 * rng.standard_normal(r.shape)).astype(np.float32)
    level = level_of(shaded)
    assert level is not None
    assert abs(float(np.median(level[np.hypot(xx - 120.0, yy - 100.0) < 30.0])) - 0.95) < 0.005


def test_the_broad_darkening_s_level_is_returned_as_the_tilt_s_flattening_sees_it():
    """``valley_fields``'s ``transfer`` (the detection ratio's flattening over the tilt's): the level
    it returns for a broad darkening is the envelope times it there, still 1 away from it, and
    the fields it reads against the envelope are the same with it or without."""
    rng = np.random.default_rng(5)
    yy, xx = np.mgrid[0:200, 0:240]
    disc = np.hypot(xx - 120.0, yy - 100.0) < 60.0
    shaded = (np.where(disc, 0.95, 1.0) + 0.002 * rng.standard_normal(disc.shape)).astype(np.float32)
    weight = np.ones_like(shaded)
    transfer = (1.0 + 0.01 * np.cos(xx / 40.0)).astype(np.float32)
    plain = valleys.valley_fields(shaded, weight, 3.5)
    moved = valleys.valley_fields(shaded, weight, 3.5, transfer=transfer)
    assert plain[3] is not None and moved[3] is not None
    for i in (0, 1, 2, 4, 5):
        assert np.array_equal(plain[i], moved[i])
    core = np.hypot(xx - 120.0, yy - 100.0) < 30.0
    np.testing.assert_allclose(moved[3][core], plain[3][core] * transfer[core], rtol=1e-5)
    away = np.hypot(xx - 120.0, yy - 100.0) > 90.0  # past the region's softened edge
    assert away.sum() > 1000 and np.abs(moved[3][away] - 1.0).max() < 1e-4


def test_a_narrow_faint_crease_has_its_sign_on_both_walls():
    """A sharp crease 2.5 px wide, 15 degrees, at a noise level of 0.004: the fine scale sees its
    middle as one band, the coarse scale nothing. Its middle takes the fine band's centre line (no
    coarse band to defer to) and its walls' outer pixels, just outside the band, lean toward it
    (``NEAR_BAND``); with neither rule half its wall pixels had no sign."""
    r, h = ratio_of([crease(80.0, width=2.5, profile="sharp-quadratic", slope=15.0)])
    level = 1.0 - 0.004
    fine, coarse = valleys.blur(r, 1.5) < level, valleys.blur(r, 3.5) < level
    assert fine[:, 100].sum() >= 2 and not coarse.any()
    truth = np.gradient(h, axis=0)  # the height along y down
    walls = np.abs(truth) > math.tan(math.radians(1.0))
    outside = walls & ~fine
    assert outside.sum() > 100 and (walls & fine).sum() > 100
    _, sy = valleys.valley_sign(r, 0.004, 3.5, 1.5)
    # y up in the normal frame: toward the centre line is against the height's slope along y down
    assert np.mean(np.sign(sy[walls]) == np.sign(truth[walls])) > 0.97
    _, sy = valleys.valley_sign(r, 0.004, 3.5, 1.5, params=replace(P, near_band=0))
    assert np.mean(np.abs(sy[outside]) > 1e-6) < 0.05


def test_the_sign_read_up_the_slope_moves_the_centre_line_down_it():
    """:func:`valleys.read_up_slope`: a band's sign field, read ``slope_shift`` px per unit of slope up
    the skin's slope, turns round that far down the slope; flat skin leaves it as it was, and the
    shift stops at ``slope_shift_max``."""
    h, w = 40, 60
    x = np.arange(w, dtype=np.float32)
    sx = np.broadcast_to(np.where(x < 30, 1.0, -1.0).astype(np.float32), (h, w)).copy()  # centre line x = 29.5
    sy = np.zeros((h, w), np.float32)
    p = replace(P, slope_shift=10.0, slope_shift_max=4.0)

    def turn(bx):
        out = valleys.read_up_slope(sx, sy, np.full((h, w), bx, np.float32), np.zeros((h, w), np.float32), params=p)[0]
        return int(np.argmax(out[h // 2] < 0))  # the first column leaning the other way

    assert turn(0.0) == 30
    assert turn(0.2) == 28  # rising to the right: read 2 px to the right, the turn 2 px to the left
    assert turn(-0.2) == 32
    assert turn(1.0) == 26  # 10 px asked, 4 allowed
