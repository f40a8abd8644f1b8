"""The ground-truth suite's generator (wrinkles.synthetic.suite): each crease profile has the wall
slope and width it is asked for, the families hold what they say, the default family is unchanged."""

import math
from dataclasses import replace

import numpy as np
import pytest

from wrinkles.synthetic import CLEAN, PROFILES, Crease, crease_height, render_pair
from wrinkles.synthetic.skin import random_creases
from wrinkles.synthetic.suite import FAMILIES, HELD_OUT_SEEDS, TUNING_SEEDS, family_config, sweep_config


@pytest.mark.parametrize("profile", sorted(PROFILES))
def test_each_profile_has_the_slope_and_width_asked(profile):
    c = Crease(centre=(0.0, 0.0), angle_deg=0.0, half_length=1e9, width=4.0, slope_deg=20.0, profile=profile)
    y = np.linspace(-20, 20, 40001)
    h = crease_height([c], np.zeros_like(y), y)
    slope = np.degrees(np.arctan(np.abs(np.gradient(h, y)).max()))
    assert slope == pytest.approx(20.0, abs=0.2)
    assert h.min() < 0 and h[0] == pytest.approx(0.0, abs=1e-3 * -h.min()) and h[len(y) // 2] == pytest.approx(h.min())
    if profile != "gaussian":  # the walls end at 1.5 half-widths at most
        assert np.all(h[np.abs(y) > 1.5 * 4.0 + 1e-9] == 0)


@pytest.mark.slow
def test_the_default_pair_is_what_it_was():
    """The profile, spacing and base fields default to the generator as it was (Gaussian creases)."""
    p = render_pair(CLEAN)
    assert {c.profile for c in p.creases} == {"gaussian"}
    c = p.creases[0]
    depth = math.tan(math.radians(c.slope_deg)) * c.width * math.exp(0.5)
    assert crease_height([c], np.array([c.centre[0]]), np.array([c.centre[1]]))[0] == pytest.approx(-depth, rel=1e-6)


@pytest.mark.slow
def test_the_families_hold_what_they_say():
    assert not set(TUNING_SEEDS) & set(HELD_OUT_SEEDS)

    def creases(cfg):  # what render_pair draws first from its seed
        return random_creases(cfg, np.random.default_rng(cfg.seed))

    for family in FAMILIES:
        spread, tight = creases(family_config(family, 100)), creases(family_config(family, 101))
        widths = [c.width for c in spread]
        assert 1.5 <= min(widths) and max(widths) <= 8.0
        ys = sorted(c.centre[1] for c in tight)
        assert 8.0 <= np.diff(ys).min() and np.diff(ys).max() <= 15.0
        if family in PROFILES:
            assert {c.profile for c in spread} == {family}
    assert len({c.profile for c in creases(family_config("mixed", 101))}) > 1
    assert creases(family_config("mixed", 100)) == render_pair(family_config("mixed", 100)).creases
    assert render_pair(family_config("flat", 100)).tilt_deg.max() == 0.0
    assert {c.slope_deg for c in creases(sweep_config(5.0, 100))} == {5.0}


def _tuned(**tuning):
    """Options with the robust tuning's fields ``tuning`` changed (an ablation)."""
    from wrinkles import AcquisitionOptions
    from wrinkles.acquisition import RobustParams

    return AcquisitionOptions(robust=replace(RobustParams(), **tuning))


def _acquire(pair, **kw):
    from wrinkles import acquire

    return acquire(pair.neutral, pair.expression, pair.landmarks_neutral, pair.landmarks_expression, **kw).normals


def _flat_error(pair, normals, border=40):
    from wrinkles.synthetic.evaluate import angular_error_deg

    flat = pair.tilt_deg < 0.5
    flat[:border], flat[-border:], flat[:, :border], flat[:, -border:] = False, False, False, False
    return float(angular_error_deg(normals, pair.true_normals)[flat].mean())


@pytest.mark.slow
@pytest.mark.parametrize("realistic", [False, True], ids=["clean", "realistic"])
def test_the_default_holds_on_a_held_in_case_of_each_family(realistic):
    """One tuning seed per family (benchmarks/ground_truth.py has the whole table, four seeds): no
    family above 14 degrees on the suite, so no single case above 15 (one realistic flat-U case is
    14.2 where its family's mean is 11.2), the mean of the five profiles at most 8 clean and 10.5 realistic, flat-skin false
    detail at most 0.8 degrees, and the default below literal on every family."""
    from wrinkles.synthetic.evaluate import crease_error
    from wrinkles.synthetic.suite import PROFILE_FAMILIES

    errors = {}
    for family in (*FAMILIES, "flat"):
        pair = render_pair(family_config(family, 100, realistic))
        robust = _acquire(pair)
        assert _flat_error(pair, robust) <= 0.8, family
        if family == "flat":
            continue
        errors[family] = crease_error(pair, robust)
        assert errors[family] <= 15.0, family
        assert errors[family] < crease_error(pair, _acquire(pair, method="literal")), family
    assert np.mean([errors[f] for f in PROFILE_FAMILIES]) <= (10.5 if realistic else 8.0)


@pytest.mark.slow
@pytest.mark.parametrize("realistic", [False, True], ids=["clean", "realistic"])
def test_the_depth_sweep_rises_with_the_true_tilt(realistic):
    """Measured tilt against true tilt on creases whose walls are 5 to 30 degrees steep: it rises
    with the truth (clean), and is within 25 % of it from 10 degrees on; at 5 degrees this seed
    reads 0.74 clean and 1.02 realistic (docs/validation.md's figure, over the first two seeds of each set,
    is 0.77 clean)."""
    ratios = []
    for slope in (5.0, 10.0, 20.0, 30.0):
        pair = render_pair(sweep_config(slope, 100, realistic))
        sel = pair.crease_pixels(3.0, 16)
        measured = np.degrees(np.arccos(np.clip(_acquire(pair)[..., 2], -1, 1)))
        ratios.append(measured[sel].mean() / pair.tilt_deg[sel].mean())
    if not realistic:  # realistic: 1.18 at 20 degrees, 1.14 at 30 (the highlight's loss left)
        assert np.all(np.diff(ratios) > 0), ratios
    assert all(0.75 <= r <= 1.25 for r in ratios[1:]), ratios
    assert 0.7 <= ratios[0] <= 1.25, ratios  # shallow creases kept whole (the old noise fade: 0.32)


def _half(pair):
    """The pair at half its size (area average), its landmarks and true normals with it."""
    import cv2

    from wrinkles.conventions import normalize

    h, w = pair.neutral.shape[:2]
    size = (w // 2, h // 2)
    shrink = [cv2.resize(x, size, interpolation=cv2.INTER_AREA) for x in (pair.neutral, pair.expression)]
    truth = normalize(cv2.resize(pair.true_normals, size, interpolation=cv2.INTER_AREA))
    return (*shrink, (pair.landmarks_neutral + 0.5) / 2 - 0.5, (pair.landmarks_expression + 0.5) / 2 - 0.5), truth


def _error_on(normals, truth, border):
    from wrinkles.synthetic.evaluate import angular_error_deg

    tilt = np.degrees(np.arccos(np.clip(truth[..., 2], -1, 1)))
    m = tilt > 3.0
    m[:border], m[-border:], m[:, :border], m[:, -border:] = False, False, False, False
    return float(angular_error_deg(normals, truth)[m].mean())


@pytest.mark.slow
def test_a_face_at_half_the_size_reads_like_the_full_one():
    """Blurs tied to the face's size: a pair shrunk to half (its landmarks spanning about 200 px,
    under two thirds of the reference) is read with every blur scaled to it, and scores about as
    the full pair does (each profile family, two seeds, clean and realistic); with the reference's
    pixels it scores worse (measured: 8.61 against 8.65 full and 9.24 with the reference's)."""
    from wrinkles import acquire
    from wrinkles.acquisition.masks import face_span
    from wrinkles.acquisition.multiscale import scale_of
    from wrinkles.acquisition.params import DEFAULTS as P

    assert scale_of(1024.0, P) == 2.0 and scale_of(400.0, P) == 1.0
    assert scale_of(256.0, P) == pytest.approx(0.5) and scale_of(10.0, P) == P.min_scale
    from wrinkles.synthetic.suite import PROFILE_FAMILIES

    full, tied, fixed = [], [], []
    cases = [(f, s, r) for f in PROFILE_FAMILIES for s in TUNING_SEEDS[:2] for r in (False, True)]
    for family, seed, realistic in cases:
        pair = render_pair(family_config(family, seed, realistic))
        full.append(_error_on(_acquire(pair), pair.true_normals, 16))
        args, truth = _half(pair)
        assert scale_of(face_span(args[2]), P) < P.small_face
        tied.append(_error_on(acquire(*args).normals, truth, 8))
        fixed.append(_error_on(acquire(*args, options=_tuned(small_face=0.0, min_scale=1.0)).normals, truth, 8))
    assert np.mean(tied) <= np.mean(full) + 0.5, (full, tied)
    assert np.mean(tied) < np.mean(fixed) - 0.3, (tied, fixed)


def _enlarged(pair, k):
    """The pair ``k`` times bigger (bicubic), its landmarks and true normals with it."""
    import cv2

    from wrinkles.conventions import normalize

    h, w = pair.neutral.shape[:2]
    size = (w * k, h * k)
    big = [cv2.resize(x, size, interpolation=cv2.INTER_CUBIC) for x in (pair.neutral, pair.expression)]
    truth = normalize(cv2.resize(pair.true_normals, size, interpolation=cv2.INTER_LINEAR))
    lm = [(p + 0.5) * k - 0.5 for p in (pair.landmarks_neutral, pair.landmarks_expression)]
    return (*big, *lm), truth


@pytest.mark.slow
@pytest.mark.parametrize("realistic", [False, True])
def test_a_big_face_read_on_reduced_photos_scores_like_its_own_pixels(realistic):
    """A face 5 times the suite's (4 times the reference) is read on its photos reduced 4 times
    (``work_factor``) and its normals scaled back up: it scores no more than half a degree worse than
    the same method on the photos' own pixels (it scores better), and its normals are unit."""
    from wrinkles import acquire

    pair = render_pair(family_config("mixed", 100, realistic))
    args, truth = _enlarged(pair, 5)
    reduced = acquire(*args)
    assert reduced.report["parameters"]["work_factor"] == 4
    assert reduced.normals.shape == truth.shape and reduced.ratio.shape == reduced.mask.shape == truth.shape[:2]
    assert np.abs(np.linalg.norm(reduced.normals, axis=-1) - 1.0).max() < 1e-4
    # the registered photo at full size, from the reduced map scaled up: as the photo's own warp
    from wrinkles.warp import dense_map, warp_image

    direct = warp_image(args[1], *dense_map(reduced.warp, truth.shape[:2]))
    inner = np.s_[80:-80, 80:-80]
    assert reduced.warped.shape == args[1].shape
    assert np.abs(reduced.warped[inner].astype(float) - direct[inner]).mean() < 0.5
    own = acquire(*args, options=_tuned(work_reduction=1e9))
    assert own.report["parameters"]["work_factor"] == 1
    e_reduced, e_own = _error_on(reduced.normals, truth, 80), _error_on(own.normals, truth, 80)
    assert e_reduced < e_own + 0.5, (e_reduced, e_own)
    # measured: 4.54 against 5.07 clean, 6.95 against 7.38 realistic
    assert e_own < 14.0  # and the reading itself is sound at that size


@pytest.mark.slow
def test_the_specular_a_crease_loses_is_taken_off_inside_the_valleys():
    """Realistic pairs lose the highlight on a crease's walls, a few pixels wide, which the 16 px
    specular estimate leaves in the ratio as tilt: with the fine estimate inside the valleys
    (``RobustParams.specular_fine_sigma``) the 20 degree sweep pair reads nearer the truth (measured
    1.13 against 1.21 on seed 100, inside the depth sweep's 25 %), and a clean pair, which has no
    specular, is read as without it (within 0.05 degree)."""

    def ratio_of(pair, **kw):
        sel = pair.crease_pixels(3.0, 16)
        measured = np.degrees(np.arccos(np.clip(_acquire(pair, **kw)[..., 2], -1, 1)))
        return measured[sel].mean() / pair.tilt_deg[sel].mean()

    shiny, clean = render_pair(sweep_config(20.0, 100, True)), render_pair(sweep_config(20.0, 100, False))
    fine = ratio_of(shiny), _acquire(clean)
    off = _tuned(specular_fine_sigma=0.0)
    coarse = ratio_of(shiny, options=off), _acquire(clean, options=off)
    assert abs(fine[0] - 1.0) < abs(coarse[0] - 1.0) - 0.05, (fine[0], coarse[0])
    assert 0.75 <= fine[0] <= 1.25, (fine[0], coarse[0])
    assert np.degrees(np.arccos(np.clip((fine[1] * coarse[1]).sum(-1), -1, 1))).mean() < 0.05


@pytest.mark.slow
def test_the_valleys_are_detected_on_a_specular_shared_by_both_photos():
    """Each photo's own specular estimate has its own noise, and it is half of a realistic pair's
    noise at a crease's scale; detected on the ratio less one estimate shared by both photos
    (``RobustParams.shared_specular_detection``), the valleys take in more of the shallow creases, and flat skin
    shows less: the realistic 5 degree sweep pair reads 1.02 of the truth against 0.83, the flat
    pair 0.27 degree against 0.73 (seed 100)."""

    def read(shared):
        opts = _tuned(shared_specular_detection=shared)
        sel = sweep.crease_pixels(3.0, 16)
        measured = np.degrees(np.arccos(np.clip(_acquire(sweep, options=opts)[..., 2], -1, 1)))
        flat_tilt = np.degrees(np.arccos(np.clip(_acquire(flat, options=opts)[40:-40, 40:-40, 2], -1, 1)))
        return measured[sel].mean() / sweep.tilt_deg[sel].mean(), flat_tilt.mean()

    sweep, flat = render_pair(sweep_config(5.0, 100, True)), render_pair(family_config("flat", 100, True))
    (shared, shared_flat), (own, own_flat) = read(True), read(False)
    assert shared > own + 0.1, (shared, own)
    assert shared_flat < own_flat, (shared_flat, own_flat)


def _darkened_disc(pair, centre, radius, factor):
    """The pair's expression photo, ``factor`` darker (linear light) over a disc with a 10 px soft edge."""
    from wrinkles.conventions import linear_to_srgb, srgb_to_linear

    h, w = pair.expression.shape[:2]
    yy, xx = np.mgrid[0:h, 0:w]
    t = np.clip((radius - np.hypot(xx - centre[0], yy - centre[1])) / 10.0, 0.0, 1.0)
    t = t * t * (3.0 - 2.0 * t)
    lin = srgb_to_linear(pair.expression.astype(np.float32) / 255.0) * (1.0 - (1.0 - factor) * t)[..., None]
    return (linear_to_srgb(np.clip(lin, 0.0, 1.0)) * 255.0 + 0.5).astype(np.uint8)


@pytest.mark.slow
def test_a_broad_darkening_reads_flat_and_the_creases_on_it_keep_their_tilt():
    """A shading change broader than any crease (the expression 7 % darker over a disc 120 px
    across, as a cheek rising in a smile or hair moving between the shots) is not a valley: read
    against the ratio's upper envelope there (``RobustParams.broad_radius``), its flat skin reads nearly
    as without it (measured 0.31 degree, against 0.26 without the disc and 10.1 with the envelope
    off), and the creases on it keep their tilt (0.92 of the truth; 0.97 without the disc, 1.27 with
    the envelope off, 0.71 with the envelope, read on the detection's ratio, divided out of the
    tilt's alone, not as the tilt's flattening sees it: ``valley_fields``'s ``transfer``)."""
    pair = render_pair(family_config("mixed", 100, False))
    centre, radius = (256.0, 192.0), 60.0
    dark = replace(pair, expression=_darkened_disc(pair, centre, radius, 0.93))
    h, w = pair.tilt_deg.shape
    yy, xx = np.mgrid[0:h, 0:w]
    core = np.hypot(xx - centre[0], yy - centre[1]) < radius - 15.0
    flat, creases = core & (pair.tilt_deg < 0.5), core & pair.crease_pixels(3.0, 0)
    assert creases.sum() > 300  # the disc holds creases

    def read(p, **kw):
        tilt = np.degrees(np.arccos(np.clip(_acquire(p, **kw)[..., 2], -1, 1)))
        return tilt[flat].mean(), tilt[creases].mean() / pair.tilt_deg[creases].mean()

    plain, envelope = read(pair), read(dark)
    kept = read(dark, options=_tuned(broad_radius=0))
    assert envelope[0] < 1.0, (envelope, plain)
    assert kept[0] > 5.0, kept  # without it, the darkening reads as tilt: the check can fail
    assert 0.8 <= envelope[1] <= 1.1, envelope


@pytest.mark.slow
def test_the_base_normals_are_the_skins_large_scale_shape():
    """``base_normals``: the dome of the curved base reaches its slope at the patch's edge; the flat
    patch's undulation stays within a few degrees; neither holds the creases."""
    curved, flat = render_pair(family_config("curved-base", 100)), render_pair(family_config("gaussian", 100))
    tilt = lambda n: np.degrees(np.arccos(np.clip(n[..., 2], -1, 1)))  # noqa: E731
    edge = tilt(curved.base_normals)[:, [8, -9]]
    assert 18.0 < np.median(edge) < 32.0
    assert np.percentile(tilt(flat.base_normals), 99) < 10.0
    sel = flat.crease_pixels(10.0)
    assert np.median(tilt(flat.base_normals)[sel]) < 5.0


@pytest.mark.slow
def test_without_the_undulation_the_base_is_flat_and_the_creases_stay():
    """``undulation=0`` renders the same creases, pores and motion on skin with no large-scale slope:
    the base normals are (0, 0, 1), the crease truth is the same, and only the shading moves."""
    cfg = sweep_config(5.0, 100)
    plain, still = render_pair(cfg), render_pair(replace(cfg, undulation=0.0))
    assert np.abs(plain.base_normals[..., :2]).max() > 0.02  # the default undulates: the check can fail
    assert np.abs(still.base_normals[..., :2]).max() == 0.0
    np.testing.assert_array_equal(still.true_normals, plain.true_normals)
    np.testing.assert_allclose(still.landmarks_expression, plain.landmarks_expression)
    assert not np.array_equal(still.neutral, plain.neutral)


@pytest.mark.slow
@pytest.mark.parametrize("realistic", [False, True], ids=["clean", "realistic"])
def test_given_the_base_normals_shallow_creases_read_their_true_tilt(realistic):
    """On skin that is not flat, the ratio reads a crease's wall that faces down the slope darker
    than it is steep and the other lighter: on the 5 degree sweep pair, whose undulation slopes 2
    to 4 degrees, the photos alone read 0.74 of the true tilt clean (seed 100). Given the skin's
    large-scale normals (``base``), the tilt is read against them (0.86 clean, 1.08 realistic,
    against 0.74 and 1.02: the realistic pair's walls also lose the highlight, and read darker).
    With the sign read up the slope too, fewer walls are read against the slope the wrong way
    round, which had made them steeper: realistic, the base raises the reading by 0.05 (0.11
    without that)."""
    pair = render_pair(sweep_config(5.0, 100, realistic))
    sel = pair.crease_pixels(3.0, 16)

    def read(**kw):
        n = _acquire(pair, **kw)
        return np.degrees(np.arccos(np.clip(n[..., 2], -1, 1)))[sel].mean() / pair.tilt_deg[sel].mean()

    plain, based = read(), read(base=pair.base_normals)
    assert based > plain + (0.03 if realistic else 0.08), (based, plain)
    assert 0.7 <= based <= 1.25, based
