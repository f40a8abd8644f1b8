"""Ground truth for the acquisition: rendered flash pairs with known crease normals."""

from dataclasses import replace

import numpy as np
import pytest

from wrinkles import AcquisitionOptions, WrinklesError, acquire
from wrinkles.acquisition import RobustParams
from wrinkles.synthetic import CLEAN, REALISTIC, Crease, render_pair
from wrinkles.synthetic.evaluate import angular_error_deg, crease_error

# Stated thresholds (docs/validation.md): measured about 7 (clean) and 9 (realistic); literal 14 and 18.
CLEAN_MAX_DEG = 8.0
REALISTIC_MAX_DEG = 10.5


def run(pair, **kw):
    return acquire(pair.neutral, pair.expression, pair.landmarks_neutral, pair.landmarks_expression, **kw)


@pytest.fixture(scope="module")
def clean_pairs(synthetic_pair):
    return [synthetic_pair(CLEAN, s) for s in range(2)]


@pytest.fixture(scope="module")
def realistic_pairs(synthetic_pair):
    return [synthetic_pair(REALISTIC, s) for s in range(2)]


@pytest.fixture(scope="module")
def clean_pair(synthetic_pair):
    return synthetic_pair(CLEAN, 0)


@pytest.mark.slow
def test_clean_pairs_error_below_threshold_and_well_below_literal(clean_pairs):
    robust = np.mean([crease_error(p, run(p).normals) for p in clean_pairs])
    literal = np.mean([crease_error(p, run(p, method="literal").normals) for p in clean_pairs])
    assert robust < CLEAN_MAX_DEG
    assert robust < 0.6 * literal


@pytest.mark.slow
def test_realistic_pairs_error_below_threshold_and_well_below_literal(realistic_pairs):
    robust = np.mean([crease_error(p, run(p).normals) for p in realistic_pairs])
    literal = np.mean([crease_error(p, run(p, method="literal").normals) for p in realistic_pairs])
    assert robust < REALISTIC_MAX_DEG
    assert robust < 0.6 * literal


def _single_valley():
    crease = Crease(centre=(256, 192), angle_deg=0.0, half_length=160, width=4.0, slope_deg=30.0)
    return render_pair(replace(CLEAN, creases=(crease,), seed=3))


@pytest.mark.slow
def test_a_single_valley_gives_the_right_sign():
    pair = _single_valley()
    right = crease_error(pair, run(pair, sign="valley").normals)
    wrong = crease_error(pair, run(pair, sign="bulge").normals)
    assert right < 6.0 and wrong > 3 * right
    # above the horizontal crease (smaller y) the wall faces down the image, toward the crease:
    # in the OpenGL frame (y up) its normal's y is negative; below the crease, positive.
    n = run(pair).normals
    above, below = n[192 - 5, 200:312, 1], n[192 + 5, 200:312, 1]
    assert (above < -0.1).mean() > 0.9 and (below > 0.1).mean() > 0.9


@pytest.mark.slow
def test_literal_sign_is_the_same_convention():
    pair = _single_valley()
    n = run(pair, method="literal").normals
    # at the steepest wall and beyond, the literal gradient agrees with the valley sign
    assert (n[192 - 6, 200:312, 1] < 0).mean() > 0.9


def test_identical_photos_give_a_flat_map(clean_pair):
    p = clean_pair
    for method in ("robust", "literal"):
        res = acquire(p.neutral, p.neutral, p.landmarks_neutral, p.landmarks_neutral, method=method)
        assert np.abs(res.normals - [0, 0, 1]).max() < 1e-6


def test_outputs_are_unit_and_finite_even_on_noise():
    rng = np.random.default_rng(5)
    a = rng.integers(0, 256, (90, 120, 3), dtype=np.uint8)
    b = rng.integers(0, 256, (100, 110, 3), dtype=np.uint8)
    a[:10] = 0  # black rows: the ratio is guarded there
    lm = np.array([[5, 5], [110, 8], [60, 80], [10, 85], [100, 70]], float)
    res = acquire(a, b, lm, lm * 0.95 + 2)
    n = res.normals
    assert n.shape == (90, 120, 3) and n.dtype == np.float32
    assert np.isfinite(n).all() and np.allclose(np.linalg.norm(n, axis=-1), 1, atol=1e-5)
    assert res.warped.shape == (90, 120, 3) and res.ratio.shape == res.mask.shape == (90, 120)


def test_outside_the_mask_the_normal_is_flat(clean_pair):
    p = clean_pair
    mask = np.zeros(p.neutral.shape[:2], np.float32)
    mask[:, : mask.shape[1] // 2] = 1.0
    n = run(p, mask=mask, feather=4).normals
    right = n[:, mask.shape[1] // 2 + 8 :]
    assert np.abs(right - [0, 0, 1]).max() < 1e-6
    assert angular_error_deg(n[:, : mask.shape[1] // 2 - 8], np.array([0, 0, 1.0])).max() > 10


def test_photos_of_different_sizes(clean_pair):
    p = clean_pair
    big = np.repeat(np.repeat(p.expression, 2, axis=0), 2, axis=1)
    res = acquire(p.neutral, big, p.landmarks_neutral, p.landmarks_expression * 2 + 0.5)
    assert res.normals.shape[:2] == p.neutral.shape[:2]
    assert crease_error(p, res.normals) < CLEAN_MAX_DEG + 2


def test_nz_scales_the_tilt(clean_pair):
    p = clean_pair
    base = run(p, nz=1.0).normals
    low = run(p, nz=0.9).normals  # N'z = R * Nz: a smaller Nz means a larger tilt everywhere it is dark
    sel = p.crease_pixels()
    assert low[..., 2][sel].mean() < base[..., 2][sel].mean()
    nz_map = np.full(p.neutral.shape[:2], 0.9, np.float32)
    assert np.allclose(run(p, nz=nz_map).normals, low, atol=1e-5)


def test_exposure_change_is_normalised_away(clean_pair):
    p = clean_pair
    dim = (p.expression.astype(np.float32) * 0.8).astype(np.uint8)
    a = crease_error(p, run(p).normals)
    b = acquire(p.neutral, dim, p.landmarks_neutral, p.landmarks_expression).normals
    assert crease_error(p, b) < a + 1.5
    no_norm = acquire(p.neutral, dim, p.landmarks_neutral, p.landmarks_expression, normalize=False, method="literal")
    assert crease_error(p, no_norm.normals) > crease_error(p, b) + 5


def test_report_has_residuals_and_stage_times(clean_pair):
    rep = run(clean_pair).report
    assert rep["landmarks"]["count"] == 48
    assert 0 < rep["landmarks"]["leave_one_out_residual_px"]["mean"] < 5
    assert rep["seconds"]["total"] > 0 and {"register", "warp", "ratio", "normals"} <= set(rep["seconds"])


@pytest.mark.parametrize(
    "kw, words",
    [
        ({"method": "magic"}, "unknown method"),
        ({"sign": "up"}, "unknown sign"),
        ({"blur": -1}, "blur must be"),
        ({"nz": 0.0}, "nz must be"),
        ({"mask": np.ones((5, 5))}, "same size"),
    ],
)
def test_bad_arguments(clean_pair, kw, words):
    with pytest.raises(WrinklesError, match=words):
        run(clean_pair, **kw)


def test_linear_photos_match_the_srgb_path(clean_pairs):
    from wrinkles.conventions import srgb_to_linear

    p = clean_pairs[0]
    lin_n, lin_e = srgb_to_linear(p.neutral / 255.0), srgb_to_linear(p.expression / 255.0)
    a = run(p).normals
    b = acquire(lin_n, lin_e, p.landmarks_neutral, p.landmarks_expression, linear=True).normals
    assert angular_error_deg(a, b).mean() < 0.2
    # and treating the sRGB codes as linear (what --linear would do to camera JPEGs) under-estimates
    wrong = acquire(p.neutral, p.expression, p.landmarks_neutral, p.landmarks_expression, linear=True).normals
    sel = p.crease_pixels()
    assert wrong[..., 2][sel].mean() > a[..., 2][sel].mean()


def test_reducing_and_enlarging_keep_the_pixel_centres():
    """A photo reduced ``g`` times and scaled back (:func:`multiscale.reduce_image`,
    :func:`multiscale.enlarge_image`) gives a linear ramp back exactly (away from the last pixels),
    whatever the size's remainder; a point map between reduced photos agrees with the photos' own
    (``ReducedMap``)."""
    from wrinkles.acquisition import multiscale
    from wrinkles.warp import fit_tps

    h, w = 61, 83  # not multiples of 3
    yy, xx = np.mgrid[0:h, 0:w].astype(np.float32)
    ramp = 0.5 * xx + 0.25 * yy
    small = multiscale.reduce_image(ramp, 3)
    assert small.shape == (21, 28)
    assert small[4, 5] == pytest.approx(0.5 * (3 * 5 + 1) + 0.25 * (3 * 4 + 1))  # the block's centre
    back = multiscale.enlarge_image(small, 3, (h, w))
    assert back.shape == (h, w)
    assert np.abs(back[2:-4, 2:-4] - ramp[2:-4, 2:-4]).max() < 1e-4
    rng = np.random.default_rng(3)
    src = rng.uniform(0, 300, (12, 2))
    tps = fit_tps(src, src * 1.01 + rng.normal(0, 2, src.shape))
    q = rng.uniform(0, 90, (5, 2))
    assert np.allclose(multiscale.ReducedMap(tps, 3)(q) * 3 + 1, tps(q * 3 + 1))


def test_the_tilt_read_against_a_sloped_base_is_exact():
    """``ratio_on_base`` inverts ``R = n_z / n0_z`` for a wall of slope ``t`` leaning along ``l`` on a
    surface of gradient ``b``: exact wherever the ratio has one reading (a wall darker than the
    surface, or lighter and less steep than ``b . l``), ``acos(R)`` where ``b = 0`` or there is no lean;
    a lean that would need a wall steeper than ``max_slope`` is reversed."""
    from wrinkles.acquisition.normals import base_gradient, ratio_on_base

    rng = np.random.default_rng(0)
    n = 4000
    b = rng.normal(0, 0.3, (1, n, 2)).astype(np.float32)
    t = rng.uniform(0, 0.6, (1, n)).astype(np.float32)
    a = rng.uniform(0, 2 * np.pi, (1, n))
    lx, ly = np.cos(a).astype(np.float32), np.sin(a).astype(np.float32)
    g = b - t[..., None] * np.stack([lx, ly], -1)
    r = np.sqrt(1 + (b**2).sum(-1)) / np.sqrt(1 + (g**2).sum(-1))
    read, flip = ratio_on_base(r, lx * 2.0, ly * 2.0, b, max_slope=1e9)  # the lean need not be unit
    t_read = np.sqrt(1 / read**2 - 1)
    one_reading = ~((r > 1) & (t > (b[..., 0] * lx + b[..., 1] * ly)))
    assert one_reading.mean() > 0.8
    assert np.abs(t_read - t)[one_reading].max() < 2e-3
    assert not flip.any()
    r0 = np.sqrt(1 + (4 * t) ** 2) ** -1  # walls up to 67 degrees on flat skin: read as they are
    flat, flip = ratio_on_base(r0, lx, ly, np.zeros_like(b), max_slope=1.0)
    assert np.allclose(flat, r0, atol=1e-6) and not flip.any()
    assert np.allclose(ratio_on_base(r, lx * 0, ly * 0, b, max_slope=1.0)[0], np.minimum(r, 1), atol=1e-5)
    normals = np.dstack([-b[..., 0], -b[..., 1], np.ones_like(t)]) / np.sqrt(1 + (b**2).sum(-1))[..., None]
    assert np.allclose(base_gradient(normals), b, atol=1e-5)
    # on a 56 degree slope, a wall leaning down it, given the lean the wrong way round: read as
    # leaning up it, the wall would be steeper than 71 degrees, so the lean is reversed
    steep = np.full((1, n, 2), [1.5, 0.0], np.float32)
    g = steep - t[..., None] * np.array([-1.0, 0.0], np.float32)
    r = np.sqrt(1 + 1.5**2) / np.sqrt(1 + (g**2).sum(-1))
    read, flip = ratio_on_base(r, np.ones_like(t), np.zeros_like(t), steep, max_slope=1.0)
    assert flip.all() and np.abs(np.sqrt(1 / read**2 - 1) - t).max() < 2e-3


def test_a_flash_off_the_axis_reads_as_a_slope():
    """Under a light along ``l`` off the lens axis, a wall of gradient ``c`` on flat skin reads
    ``(1 - c . l_xy / l_z) / sqrt(1 + |c|^2)``; ``flash_slope`` is the surface gradient whose reading
    under a flash on the axis agrees with it to second order in ``c``. What is left is a small part
    of what reading it as flat skin under a flash on the axis leaves: under a sixth for walls of
    slope 0.2, under a twentieth for 0.1. Degrees right and up are the normal frame's +x and +y, and
    ``surface_slope`` adds the offset to a base, or makes a uniform one."""
    from wrinkles.acquisition.normals import flash_slope, surface_slope

    rng = np.random.default_rng(1)
    tau = flash_slope((3.0, 5.0))
    assert tau == pytest.approx([np.tan(np.radians(3.0)), np.tan(np.radians(5.0))], rel=1e-6)
    light = np.array([tau[0], tau[1], 1.0]) / np.hypot(1.0, np.hypot(*tau))
    for scale, part in ((0.2, 1 / 6), (0.1, 1 / 20)):
        c = rng.normal(0, scale, (2000, 2))
        n = np.c_[-c, np.ones(len(c))] / np.sqrt(1 + (c**2).sum(1))[:, None]
        lit = (n @ light) / light[2]  # the ratio, the neutral flat skin reading l_z
        sloped = np.sqrt(1 + tau @ tau) / np.sqrt(1 + ((tau + c) ** 2).sum(1))
        on_axis = n[:, 2]  # the flash taken to be on the axis, the skin flat
        assert np.abs(lit - sloped).mean() < part * np.abs(lit - on_axis).mean()
    assert surface_slope(None, (0.0, 0.0), (3, 4)) is None
    base = rng.normal(0, 0.1, (3, 4, 2)).astype(np.float32)
    assert surface_slope(base, (0.0, 0.0), (3, 4)) is base
    assert np.allclose(surface_slope(base, (3.0, 5.0), (3, 4)), base + tau)
    assert np.allclose(surface_slope(None, (3.0, 5.0), (3, 4)), np.broadcast_to(tau, (3, 4, 2)))


@pytest.mark.parametrize(
    "offset, words",
    [
        ((0.0, 25.0), "off the lens axis"),
        ("4", "two numbers"),
        ((1.0, float("nan")), "two numbers"),
        ((1, 2, 3), "two numbers"),
    ],
)
def test_bad_flash_offsets(offset, words):
    from wrinkles.acquisition import AcquisitionOptions
    from wrinkles.errors import WrinklesError

    with pytest.raises(WrinklesError, match=words):
        AcquisitionOptions(flash_offset=offset)
    with pytest.raises(WrinklesError, match="robust method"):
        AcquisitionOptions(method="literal", flash_offset=(0.0, 3.0))
    assert AcquisitionOptions(method="literal").flash_offset == (0.0, 0.0)


def test_the_posterior_tilt_is_the_mean_the_reading_allows():
    """``posterior_ratio``: given a reading ``z`` noise levels dark, the darkening is a Gaussian about
    it cut at 0, and the tilt is the mean of ``sqrt(2 d)`` over it. Checked against that mean drawn
    by Monte Carlo; the reading as it is where it stands well above the noise; a positive tilt where
    it reads no darkening (a clamp reads flat there); more tilt the darker the reading; nothing
    changed outside ``where``."""
    from wrinkles.acquisition.normals import posterior_ratio

    sigma = 0.004
    z = np.array([-6.0, -2.0, -0.5, 0.0, 0.5, 1.0, 2.0, 4.0, 20.0, 200.0])
    r = (1.0 - sigma * z).astype(np.float32)[None]
    out = posterior_ratio(r, sigma, np.ones_like(r, bool))[0]
    for zi, o in zip(z, out, strict=True):
        # the posterior of the darkening, in noise levels, under a flat prior on d >= 0: a Gaussian
        # about the reading cut at 0, integrated here on a grid finer than the table's
        x = np.linspace(0.0, max(zi, 0.0) + 40.0, 2_000_001)
        p = np.exp(-0.5 * (x - zi) ** 2 + 0.5 * min(zi, 0.0) ** 2)
        mean_tilt = np.sqrt(2 * sigma) * (np.sqrt(x) * p).sum() / p.sum()
        assert np.sqrt(2 * (1 - o)) == pytest.approx(mean_tilt, rel=2e-3), zi
    assert 1 - out[3] == pytest.approx(0.673 * sigma, rel=0.01)  # no darkening read: 0.67 noise levels
    assert np.all(np.diff(out) < 0)  # darker readings, more tilt
    assert (1 - out[-1]) / (sigma * z[-1]) == pytest.approx(1.0, abs=1e-4)  # far above the noise: as read
    where = np.zeros_like(r, bool)
    where[0, ::2] = True
    part = posterior_ratio(r, sigma, where)[0]
    assert np.array_equal(part[1::2], r[0, 1::2]) and np.allclose(part[::2], out[::2])
    # an exponential prior of mean m: the Gaussian about the reading less sigma^2 / m, cut at 0;
    # a prior far above the noise is the flat one, and a reading far below it gives about its mean
    deep = posterior_ratio(r, sigma, np.ones_like(r, bool), np.full_like(r, 1e3 * sigma))[0]
    assert np.allclose(deep, out, atol=2e-3 * sigma)
    m = 0.2 * sigma
    faint = posterior_ratio(r, sigma, np.ones_like(r, bool), np.full_like(r, m))[0]
    shifted = posterior_ratio((r + sigma * sigma / m).astype(np.float32), sigma, np.ones_like(r, bool))[0]
    assert np.allclose(faint, shifted, atol=1e-6)
    d = np.linspace(0.0, 40 * sigma, 400_001)
    for i in (0, 3, 6):  # the posterior under that prior, integrated directly
        p = np.exp(-0.5 * ((d - sigma * z[i]) / sigma) ** 2 - d / m + 0.5 * min(z[i] - sigma / m, 0.0) ** 2)
        assert np.sqrt(2 * (1 - faint[i])) == pytest.approx((np.sqrt(2 * d) * p).sum() / p.sum(), rel=3e-3), i


@pytest.mark.slow
def test_a_shallow_crease_in_noise_reads_less_flat_and_nearer_its_tilt():
    """Two 6 degree creases in realistic noise: clamped to 1, the noise's lighter readings read flat
    inside the valleys; read as the mean the reading allows (``RobustParams.posterior_tilt``), fewer of the
    creases' pixels read flat and their tilt is nearer the truth (measured: 10 % of them flat against
    40 %, the tilt 3.13 degrees off on average against 3.96). Their mean tilt reads 1.25 of the truth
    (a realistic wall also loses the highlight, and reads darker than its tilt makes it; the bound
    is the depth sweep's 25 %), while the skin away from them, which the
    detection leaves flat, stays flat but where the noise made a valley of it (0.20 degree of false
    detail against 0.11)."""
    creases = (
        Crease(centre=(256.0, 130.0), angle_deg=5.0, half_length=170.0, width=4.0, slope_deg=6.0),
        Crease(centre=(256.0, 250.0), angle_deg=-8.0, half_length=170.0, width=3.0, slope_deg=6.0),
    )
    pair = render_pair(replace(REALISTIC, seed=4, creases=creases))
    sel = pair.crease_pixels(3.0, 16)
    import cv2

    skin = (pair.tilt_deg < 0.5).astype(np.uint8)
    far = cv2.distanceTransform(skin, cv2.DIST_L2, 3) > 12  # more than 12 px from the creases
    far[:40], far[-40:], far[:, :40], far[:, -40:] = False, False, False, False

    def read(**tuning):
        n = run(pair, options=AcquisitionOptions(robust=replace(RobustParams(), **tuning))).normals
        tilt = np.degrees(np.arccos(np.clip(n[..., 2], -1, 1)))
        return (tilt[sel] < 0.3).mean(), np.abs(tilt - pair.tilt_deg)[sel].mean(), n

    flat_post, off_post, n_post = read()
    sel_tilt = np.degrees(np.arccos(np.clip(n_post[..., 2], -1, 1)))[sel]
    assert 0.9 < sel_tilt.mean() / pair.tilt_deg[sel].mean() < 1.3
    flat_clamp, off_clamp, n_clamp = read(posterior_tilt=False)
    assert flat_post < flat_clamp - 0.05, (flat_post, flat_clamp)
    assert off_post < off_clamp - 0.5, (off_post, off_clamp)
    moved = np.abs(n_post - n_clamp).max(-1) > 1e-6
    tilt = lambda n: np.degrees(np.arccos(np.clip(n[..., 2], -1, 1)))  # noqa: E731
    assert moved[sel].mean() > 0.2 and moved[far].mean() < 0.05, (moved[sel].mean(), moved[far].mean())
    assert tilt(n_post)[far].mean() < 0.25, (tilt(n_post)[far].mean(), tilt(n_clamp)[far].mean())


@pytest.mark.slow
def test_the_bicubic_registration_leaves_less_texture_in_the_ratio():
    """On skin with no crease that moved between the shots, the ratio's noise is the texture the
    registration's resampling smooths in the expression and not in the neutral: with the true motion,
    the raw ratio's spread is 0.0042 bilinear and 0.0035 bicubic (seeds 100 to 102); end to end, the
    tilt ratio's noise the report gives falls with it (``RobustParams.cubic_warp``)."""
    from wrinkles.acquisition.ratio import luminance, ratio_image
    from wrinkles.synthetic.suite import family_config
    from wrinkles.warp import warp_image

    pair = render_pair(family_config("flat", 100, False))
    h, w = pair.neutral.shape[:2]
    yy, xx = np.mgrid[0:h, 0:w]
    truth = pair.true_map(np.stack([xx.ravel(), yy.ravel()], 1).astype(float)).astype(np.float32)
    mx, my = truth[:, 0].reshape(h, w), truth[:, 1].reshape(h, w)
    y_n, y_e = luminance(pair.neutral), luminance(pair.expression)

    def spread(cubic):
        r = ratio_image(warp_image(y_e, mx, my, cubic=cubic), y_n)[40:-40, 40:-40]
        return 1.4826 * np.median(np.abs(r / np.median(r) - 1))

    assert spread(True) < 0.9 * spread(False), (spread(True), spread(False))
    noise_cubic = run(pair).report["ratio"]["noise"]
    bilinear = AcquisitionOptions(robust=replace(RobustParams(), cubic_warp=False))
    noise_linear = run(pair, options=bilinear).report["ratio"]["noise"]
    assert noise_cubic < 0.95 * noise_linear, (noise_cubic, noise_linear)


def test_the_ring_around_a_valley_is_a_wall_as_far_as_its_reading_says():
    """``crease_probability``: a pixel of the ring grown around a valley is flat skin or a wall's
    shallow end (its darkening up to the valley's). Lighter than flat skin, it is more likely flat
    skin (a wall's end can read 0 as well); twice as dark as the valley, almost surely a wall; at no darkening the odds stay near the prior's
    for a valley a few noise levels deep. It rises with the darkening, and with the prior."""
    from wrinkles.acquisition.normals import crease_probability

    sigma = 0.002
    z = np.linspace(-4.0, 8.0, 49)
    r = 1.0 - z * sigma
    valley = np.full_like(r, 4.0 * sigma)  # a valley four noise levels dark beside the ring
    p = crease_probability(r, sigma, valley, 0.5)
    assert np.all(np.diff(p) > 0)  # darker: more likely a wall
    at_zero = float(p[z == 0.0][0])
    assert p[z == -4.0][0] < at_zero / 4 and p[z == 8.0][0] > 0.99
    assert 0.2 < at_zero < 0.5  # a wall's ends are as likely, but flat skin reads 0 most often
    assert np.all(crease_probability(r, sigma, valley, 0.8) > p)
    # beside a deeper valley a faint reading is less likely a wall (its walls' ends spread wider)
    assert crease_probability(r[z == 1.0], sigma, np.array([40 * sigma]), 0.5)[0] < p[z == 1.0][0]


def test_the_specular_estimate_is_averaged_in_linear_light():
    """The coarse specular estimate is taken per pixel in linear light and then averaged: two photos
    of one textured skin, one of them smoothed (as the registration's resampling smooths the
    expression), give the same estimate. Averaged as code values first, they differed by the texture's
    contrast, which the ratio then kept as low-frequency noise."""
    import cv2

    from wrinkles.acquisition.ratio import specular_estimates

    rng = np.random.default_rng(1)
    tex = np.clip(rng.normal(0.0, 1.0, (256, 256)), -2.5, 2.5).astype(np.float32)
    lin = np.clip(
        np.array([0.62, 0.36, 0.26], np.float32) * (1.0 + 0.15 * tex[..., None] * np.array([1.0, 1.2, 1.3])), 0, 1
    )
    from wrinkles.conventions import linear_to_srgb

    sharp = (linear_to_srgb(lin) * 255 + 0.5).astype(np.uint8)
    soft_lin = cv2.GaussianBlur(lin, (0, 0), 0.7)
    soft = (linear_to_srgb(soft_lin) * 255 + 0.5).astype(np.uint8)
    colour = np.array([0.62, 0.36, 0.26], np.float32)
    colour /= float(np.array([0.2126, 0.7152, 0.0722]) @ colour)
    a = specular_estimates(sharp, colour, sigma=16.0)[1]
    b = specular_estimates(soft, colour, sigma=16.0)[1]
    inner = (slice(48, -48), slice(48, -48))
    assert np.abs(a - b)[inner].max() < 2e-4, np.abs(a - b)[inner].max()


def test_the_detection_level_of_a_clean_ratio_leaves_out_its_shallow_creases():
    """``shading_levels`` with ``margin_noise``: on a clean ratio (noise 0.1 %) a third of whose blocks
    hold shallow creases 1 % dark, the 2 % margin keeps those blocks and its level sinks under the
    flat skin; a margin of 2 noise levels leaves them out and the level stays at the flat skin. On a
    ratio whose blocks spread 2 % (blotches as big as the level's blocks) the 2 % margin is the
    narrower and both levels are the same."""
    from wrinkles.acquisition.ratio import shading_levels

    rng = np.random.default_rng(3)
    h, w = 256, 256
    weight = np.ones((h, w), np.float32)
    flat_skin = np.ones((h, w), bool)
    creased = np.ones((h, w), np.float32)
    for x0 in range(8, w, 24):  # creases 6 px wide every 24 px in the middle third of the rows
        creased[h // 3 : 2 * h // 3, x0 : x0 + 6] = 0.99
        flat_skin[h // 3 - 40 : 2 * h // 3 + 40, x0 - 4 : x0 + 10] = False
    clean = (creased * (1.0 + rng.normal(0, 0.001, (h, w)))).astype(np.float32)
    wide = shading_levels(clean, weight, 32.0)[0]
    narrow = shading_levels(clean, weight, 32.0, margin_noise=2.0)[0]
    skin = float(np.median(clean[flat_skin & (np.arange(h)[:, None] > h // 3) & (np.arange(h)[:, None] < 2 * h // 3)]))
    middle = (slice(h // 3 + 16, 2 * h // 3 - 16), slice(32, -32))
    assert np.median(wide[middle]) < skin - 0.0015, (np.median(wide[middle]), skin)  # the check can fail
    assert abs(np.median(narrow[middle]) - skin) < 0.0005, (np.median(narrow[middle]), skin)
    import cv2

    blotches = cv2.resize(rng.normal(0, 0.02, (32, 32)), (w, h), interpolation=cv2.INTER_NEAREST)
    noisy = (creased * (1.0 + blotches)).astype(np.float32)
    np.testing.assert_array_equal(
        shading_levels(noisy, weight, 32.0)[0], shading_levels(noisy, weight, 32.0, margin_noise=2.0)[0]
    )
