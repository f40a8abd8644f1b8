"""Each stage of the acquisition pipeline on its own, and the options that drive them."""

from dataclasses import asdict, replace

import numpy as np
import pytest

from wrinkles import AcquisitionOptions, WrinklesError, acquire
from wrinkles.acquisition import inputs as I
from wrinkles.acquisition import literal as L
from wrinkles.acquisition import params as PARAMS
from wrinkles.acquisition import ratio as R
from wrinkles.acquisition import registration as G
from wrinkles.acquisition import robust as P
from wrinkles.acquisition import specular as S
from wrinkles.synthetic import CLEAN


@pytest.fixture(scope="module")
def pair(synthetic_pair):
    return synthetic_pair(CLEAN, 0)


@pytest.fixture(scope="module")
def inputs(pair):
    return I.read_inputs(pair.neutral, pair.expression, pair.landmarks_neutral, pair.landmarks_expression)


def test_options_resolve_to_the_methods_defaults():
    robust = AcquisitionOptions().resolved(detected=False)
    assert (robust.blur, robust.direction_blur, robust.flatten, robust.specular, robust.smoothing) == (
        PARAMS.DEFAULTS.tilt_blur,
        PARAMS.DEFAULTS.direction_blur,
        PARAMS.DEFAULTS.flatten,
        True,
        0.0,
    )
    assert AcquisitionOptions().resolved(detected=True).smoothing == PARAMS.DETECTED_SMOOTHING
    literal = AcquisitionOptions(method="literal", flatten=10).resolved(detected=False)
    assert (literal.blur, literal.direction_blur, literal.flatten, literal.specular) == (
        PARAMS.LITERAL_BLUR,
        0.0,
        0.0,
        False,
    )
    assert AcquisitionOptions(blur=2.5).resolved(False).blur == 2.5
    with pytest.raises(WrinklesError, match="unknown method"):
        AcquisitionOptions(method="magic")
    with pytest.raises(TypeError):  # a misspelt knob is a programming error, not bad input
        replace(AcquisitionOptions(), blurr=1)


def test_options_are_frozen_and_written_back_to_the_report(pair):
    opts = AcquisitionOptions(blur=2.0, flatten=0)
    with pytest.raises(AttributeError):
        opts.blur = 3.0  # type: ignore[misc]
    res = acquire(pair.neutral, pair.expression, pair.landmarks_neutral, pair.landmarks_expression, options=opts)
    params = res.report["parameters"]
    assert {k: params[k] for k in asdict(opts)} == asdict(opts.resolved(detected=False))
    # keyword knobs override the options object
    res2 = acquire(
        pair.neutral, pair.expression, pair.landmarks_neutral, pair.landmarks_expression, options=opts, blur=1.0
    )
    assert res2.report["parameters"]["blur"] == 1.0 and res2.report["parameters"]["flatten"] == 0.0


def test_read_inputs_checks_and_reads(pair, inputs):
    assert inputs.neutral.shape == pair.neutral.shape and not inputs.detected
    assert np.array_equal(inputs.points_neutral, pair.landmarks_neutral) and inputs.regions == []
    with pytest.raises(WrinklesError, match="both photos, or for neither"):
        I.read_inputs(pair.neutral, pair.expression, pair.landmarks_neutral, None)
    with pytest.raises(WrinklesError, match="nz must be"):
        I.read_inputs(pair.neutral, pair.expression, pair.landmarks_neutral, pair.landmarks_expression, nz=2)


def test_register_maps_the_neutral_onto_the_expression(pair, inputs):
    reg = G.register(
        inputs.points_neutral, inputs.points_expression, pair.neutral.shape[:2], pair.expression.shape, 0.0
    )
    x, y = inputs.points_neutral[:, 0].round().astype(int), inputs.points_neutral[:, 1].round().astype(int)
    mapped = np.stack([reg.map_x[y, x], reg.map_y[y, x]], axis=1)
    truth = pair.true_map(np.stack([x, y], axis=1).astype(float))
    assert np.abs(mapped - truth).max() < 0.5  # the landmark motion, at the landmarks' own pixels
    assert reg.valid.dtype == bool and reg.valid.mean() > 0.9


def test_detail_mask_is_the_landmark_hull_inside_the_valid_warp(pair, inputs):
    valid = np.ones(pair.neutral.shape[:2], bool)
    valid[:, :50] = False
    m, zones = G.detail_mask(inputs, valid, None)
    assert zones is None and m.dtype == np.float32 and m.min() >= 0 and m.max() <= 1
    assert m[:, :50].max() == 0
    cx, cy = inputs.points_neutral.mean(axis=0).astype(int)
    assert m[cy, cx] == 1


def test_luminances_without_specular_are_the_rec709_luminance(pair):
    y_n, y_e, colour, _ = S.luminances(
        pair.neutral, pair.expression, np.ones(pair.neutral.shape[:2], np.float32), False, False, sigma=16.0
    )
    assert colour is None and y_n.shape == pair.neutral.shape[:2]
    from wrinkles.acquisition import luminance

    assert np.array_equal(y_n, luminance(pair.neutral)) and np.array_equal(y_e, luminance(pair.expression))
    _, _, colour, _ = S.luminances(
        pair.neutral, pair.expression, np.ones(pair.neutral.shape[:2], np.float32), True, False, sigma=16.0
    )
    assert colour is not None and colour.shape == (3,)


def test_clean_ratio_normalises_to_a_median_of_one():
    rng = np.random.default_rng(0)
    raw = (0.8 + 0.01 * rng.normal(size=(120, 160))).astype(np.float32)
    mask = np.ones_like(raw)
    flat = np.full(raw.shape, 1.0, np.float32)  # the neutral's luminance: the ratio is the expression's
    _, r = L.literal_normals(flat, raw.copy(), mask > 0, mask, 1.0, sigma=PARAMS.LITERAL_BLUR)
    assert r.median == pytest.approx(0.8, abs=0.002)
    assert np.median(r.tilt) == pytest.approx(1.0, abs=0.002) and r.azimuth is None and r.fade is None
    # the noise level is the robust spread of the blurred ratio: about 0.01 / 0.8 / (2 sqrt(pi) 1.5)
    assert r.noise == pytest.approx(0.0125 / (2 * np.sqrt(np.pi) * 1.5), rel=0.25)
    robust = P.clean_ratio(raw.copy(), mask, mask > 0, None, AcquisitionOptions().resolved(False))
    assert robust.fade is not None and robust.fade.shape == raw.shape and robust.azimuth is not None
    assert robust.fade.mean() < 0.05  # pure noise: hardly any pixel is clearly darker than it


def test_normalize_by_regions_gives_each_zone_its_own_median():
    ratio = np.ones((100, 100), np.float32)
    ratio[:, 50:] = 1.2
    left, right = np.zeros_like(ratio), np.zeros_like(ratio)
    left[:, :50], right[:, 50:] = 1, 1
    out, med = R.normalize_by_regions(ratio.copy(), {"l": left, "r": right}, np.ones_like(ratio, bool))
    assert med == {"l": pytest.approx(1.0), "r": pytest.approx(1.2)}
    assert np.allclose(out, 1.0)


def test_both_methods_make_flat_normals_of_a_flat_ratio():
    flat = np.ones((64, 64), np.float32)
    ratio = R.CleanRatio(flat.copy(), 0.0, 1.0, {}, (np.ones_like(flat), np.zeros_like(flat)), np.ones_like(flat))
    n = P.robust_normals(ratio, np.ones_like(flat), 1.0, AcquisitionOptions().resolved(False))
    assert np.allclose(n, [0, 0, 1])
    n, _ = L.literal_normals(flat, flat.copy(), flat > 0, flat, 1.0, sigma=1.5)
    assert np.allclose(n, [0, 0, 1])


def test_robust_normals_lean_along_the_azimuth_by_the_tilt_faded():
    r = np.full((8, 8), np.cos(np.radians(20.0)), np.float32)
    fade = np.full_like(r, 0.5)
    for sign, lean in (("valley", 1.0), ("bulge", -1.0)):
        ratio = R.CleanRatio(r.copy(), 0.0, 1.0, {}, (np.zeros_like(r), np.full_like(r, 2.0)), fade)
        n = P.robust_normals(ratio, np.ones_like(r), 1.0, AcquisitionOptions(sign=sign).resolved(False))
        assert np.allclose(n[..., 1], lean * np.sin(np.radians(10.0)), atol=1e-5) and np.allclose(n[..., 0], 0)
        assert np.allclose(ratio.tilt, np.cos(np.radians(10.0)), atol=1e-5)  # the ratio shows the faded tilt


def test_build_report_has_the_sections(pair, inputs):
    res = acquire(pair.neutral, pair.expression, pair.landmarks_neutral, pair.landmarks_expression)
    assert set(res.report) == {"neutral", "expression", "landmarks", "parameters", "warnings", "ratio", "seconds"}
    assert res.report["parameters"]["mask"] == "landmark hull"
    assert res.report["seconds"]["total"] >= sum(v for k, v in res.report["seconds"].items() if k != "total") - 1e-3


@pytest.mark.slow
def test_the_skin_test_masks_out_hair_that_moves_over_the_skin():
    """A band of greyish-brown hair over the skin in the expression shot only (hair that fell over the
    temple): without the skin test its darkness reads as deep creases; with it the band is left out,
    and the creases elsewhere are read about as before (within 0.4 degree: the mask's feathered edge
    keeps some of the moved hair, which raises the tilt ratio's noise level, 0.0084 against 0.0021,
    and the posterior tilt reads the valleys' faint pixels with it: 3.88 degrees against 4.21)."""
    from wrinkles.conventions import linear_to_srgb
    from wrinkles.synthetic import CLEAN, render_pair
    from wrinkles.synthetic.evaluate import angular_error_deg

    pair = render_pair(CLEAN)
    hair = (linear_to_srgb(np.array([0.06, 0.05, 0.045])) * 255 + 0.5).astype(np.uint8)
    expression = pair.expression.copy()
    band = np.zeros(expression.shape[:2], bool)
    band[:, 40:90] = True
    expression[band] = hair
    args = (pair.neutral, expression, pair.landmarks_neutral, pair.landmarks_expression)
    with_test, without = acquire(*args), acquire(*args, skin=False)
    tilt = lambda n: np.degrees(np.arccos(np.clip(n[..., 2], -1, 1)))  # noqa: E731
    inner = band.copy()
    inner[:, 40:58] = inner[:, 76:90] = False  # the head moves up to 11 px between the shots
    inner[:40], inner[-40:] = False, False
    assert tilt(without.normals)[inner].mean() > 20  # the band reads as deep creases
    assert with_test.mask[inner].max() < 0.05 and tilt(with_test.normals)[inner].max() < 1e-3
    assert with_test.report["parameters"]["skin_test"] and not without.report["parameters"]["skin_test"]
    clean = acquire(pair.neutral, pair.expression, pair.landmarks_neutral, pair.landmarks_expression)
    elsewhere = pair.crease_pixels(3.0, 16)
    elsewhere[:, 40 - 12 : 90 + 12] = False  # the band, and as far as the head moves
    err = lambda n: angular_error_deg(n, pair.true_normals)[elsewhere].mean()  # noqa: E731
    assert err(with_test.normals) == pytest.approx(err(clean.normals), abs=0.4)


def test_a_shared_specular_estimate_cancels_its_noise_and_each_photo_keeps_its_own_where_they_differ():
    """Flat skin with a broad highlight, the expression 20 % darker, each photo's specular estimate
    off by its own smooth noise: taken off each photo, the noise stays in the ratio; shared
    (``shared_specular_ratio``), it cancels. Where the two estimates differ by far more than their
    noise (hair that moved: the expression's estimate 0.05 higher over a patch), each photo keeps
    its own, so the ratio there is the per-photo one."""
    import cv2

    from wrinkles.acquisition.ratio import ratio_image, shared_specular_ratio

    rng = np.random.default_rng(3)
    h, w, e = 200, 240, np.float32(0.8)

    def field(level, amplitude):  # smooth random field: level + amplitude * (unit spread)
        a = cv2.GaussianBlur(rng.normal(size=(h, w)).astype(np.float32), (0, 0), 8.0)
        return np.float32(level) + np.float32(amplitude) * a / a.std()

    diffuse, highlight = field(0.3, 0.02), field(0.04, 0.01)
    y_full_n, y_full_e = diffuse + highlight, e * (diffuse + highlight)
    s_n, s_e = highlight + field(0.0, 0.004), e * (highlight + field(0.0, 0.004))
    moved = np.zeros((h, w), bool)
    moved[60:100, 150:200] = True
    s_e[moved] += np.float32(0.05)
    y_n, y_e = y_full_n - np.maximum(s_n, 0), y_full_e - np.maximum(s_e, 0)
    raw = ratio_image(y_e, y_n)
    weight = np.ones((h, w), np.float32)
    shared = shared_specular_ratio(y_e, y_n, s_e, s_n, raw, weight, share_limit=PARAMS.DEFAULTS.share_limit)
    calm = ~cv2.dilate(moved.view(np.uint8), np.ones((31, 31), np.uint8)).view(bool)
    own_spread, shared_spread = np.std(raw[calm] / e), np.std(shared[calm] / e)
    assert shared_spread < 0.3 * own_spread, (shared_spread, own_spread)  # measured 0.0034 against 0.0199
    inner = np.zeros((h, w), bool)
    inner[70:90, 160:190] = True
    # the patch reads 0.12 darker per photo; shared, half of it would move: here at most 0.0015 does
    assert np.abs(shared[inner] - raw[inner]).max() < 0.003
    assert raw[inner].mean() < e - 0.1


def test_every_robust_parameter_is_documented_and_recorded(pair):
    """Each field of RobustParams has its line of meaning in the class's docstring, and report.json
    records the whole object (a changed field shows there)."""
    from dataclasses import fields

    from wrinkles.acquisition.params import RobustParams, describe

    assert all(len(describe(f.name)) > 20 for f in fields(RobustParams))
    tuned = AcquisitionOptions(robust=replace(RobustParams(), detect_grow=5))
    res = acquire(pair.neutral, pair.expression, pair.landmarks_neutral, pair.landmarks_expression, options=tuned)
    recorded = res.report["parameters"]["robust"]
    assert set(recorded) == {f.name for f in fields(RobustParams)} and recorded["detect_grow"] == 5
    with pytest.raises(ValueError, match="finite"):
        RobustParams(flatten=float("nan"))
