"""The second ground truth (issue 38, begun): each family renders as its description says, and the
acquisition runs on it. Its figures are benchmarks/second_truth.py's."""

import numpy as np
import pytest

from wrinkles import acquire
from wrinkles.acquisition import AcquisitionOptions
from wrinkles.synthetic.evaluate import crease_error
from wrinkles.synthetic.second import (
    CAMERA_PARTS,
    FAMILIES,
    HELD_OUT_SEEDS,
    TUNING_SEEDS,
    VALIDATION_SEEDS,
    SecondConfig,
    render_second,
)


@pytest.mark.parametrize("family", FAMILIES)
def test_each_family_renders_as_described(family):
    clean, real = render_second(SecondConfig(family, 1, False)), render_second(SecondConfig(family, 1, True))
    assert clean.neutral.shape == (384, 512, 3) and clean.neutral.dtype == np.uint8
    assert not np.array_equal(clean.expression, real.expression)  # the realistic camera
    assert np.array_equal(clean.true_normals, real.true_normals)  # one skin, two cameras
    tilt = clean.tilt_deg
    if family == "flat":
        assert tilt.max() < 1e-3
        return
    assert clean.crease_pixels().mean() > 0.01
    steepest = 25.0 if family == "folds" else 40.0  # the steepest wall the description allows
    assert np.percentile(tilt[tilt > 3], 99.9) < steepest + 3
    # the expression differs from the neutral by the motion and the creases: landmarks moved a little
    moved = np.linalg.norm(clean.landmarks_expression - clean.landmarks_neutral, axis=1)
    assert 0.2 < np.median(moved) < 15


def test_the_cameras_parts_switch_one_at_a_time_on_the_same_draws():
    """``parts`` keeps some of the realistic camera: all of them is the realistic pair itself, none
    of them the clean camera on the same skin and motion, and the flash alone is the same flash."""
    real = render_second(SecondConfig("gaussian", 1, True))
    every = render_second(SecondConfig("gaussian", 1, True, parts=CAMERA_PARTS))
    assert np.array_equal(real.expression, every.expression) and np.array_equal(real.neutral, every.neutral)
    bare = render_second(SecondConfig("gaussian", 1, True, parts=()))
    flash = render_second(SecondConfig("gaussian", 1, True, parts=("flash",)))
    assert bare.flash_offset_deg == (0.0, 0.0) and flash.flash_offset_deg == real.flash_offset_deg
    assert 2.0 <= np.hypot(*real.flash_offset_deg) <= 6.0
    # the same motion: the landmarks do not depend on the camera
    assert np.array_equal(bare.landmarks_expression, real.landmarks_expression)
    # the noise and JPEG roughen the photo from pixel to pixel
    rough = [float(np.abs(np.diff(p.neutral[100:140, 100:140, 1].astype(float), axis=1)).mean()) for p in (bare, real)]
    assert rough[1] > rough[0]
    with pytest.raises(ValueError, match="unknown camera part"):
        SecondConfig("gaussian", 1, True, parts=("bloom",))


def test_the_acquisition_reads_a_folds_pair():
    pair = render_second(SecondConfig("folds", 2, True))
    n = acquire(pair.neutral, pair.expression, pair.landmarks_neutral, pair.landmarks_expression,
                options=AcquisitionOptions()).normals  # fmt: skip
    assert np.isfinite(crease_error(pair, n)) and n.shape == pair.true_normals.shape


def test_the_walls_are_read_on_the_face_like_base():
    """The base slopes as described (issue 38: about 7 degrees on average, 11 at the 95th
    percentile), and the clean ratio follows the
    creases read on it, ``cos(total) / cos(base)``, better than Eq. 2's ``cos(tilt)`` on flat skin:
    the wall facing down the slope darkens more than the other (benchmarks/second_truth.py --where)."""
    from wrinkles.acquisition.ratio import luminance

    pair = render_second(SecondConfig("gaussian", 1, False))
    base_tilt = np.degrees(np.arccos(np.clip(pair.base_normals[..., 2], -1, 1)))
    assert 5.5 < base_tilt.mean() < 9.5 and 9.0 < np.percentile(base_tilt, 95) < 14.5
    res = acquire(pair.neutral, pair.expression, pair.landmarks_neutral, pair.landmarks_expression)
    whole = pair.crease_pixels(3.0, 16) & (res.mask > 0.99)
    ratio = luminance(res.warped) / np.maximum(luminance(pair.neutral), 1e-3)
    ratio = ratio / np.median(ratio[res.mask > 0.99])
    on_base = pair.sloped_ratio()
    flat = np.corrcoef(ratio[whole], pair.true_normals[..., 2][whole])[0, 1]
    sloped = np.corrcoef(ratio[whole], on_base[whole])[0, 1]
    assert sloped > flat + 0.1 and sloped > 0.7


def test_given_the_base_the_sign_is_read_up_its_slope():
    """With the skin's base normals given (as from a scan), each valley's sign is read up the slope
    (``RobustParams.slope_shift``): its centre line moves off the darker wall onto the floor. Without
    that, the base given reads worse than no base at all (the lean it is read along is the wrong way
    round on a quarter of the crease pixels)."""
    from wrinkles.acquisition import RobustParams

    pair = render_second(SecondConfig("flat-u", 1, False))
    args = (pair.neutral, pair.expression, pair.landmarks_neutral, pair.landmarks_expression)
    alone = crease_error(pair, acquire(*args).normals)
    read_up = crease_error(pair, acquire(*args, base=pair.base_normals).normals)
    unshifted = AcquisitionOptions(robust=RobustParams(slope_shift=0.0))
    as_before = crease_error(pair, acquire(*args, base=pair.base_normals, options=unshifted).normals)
    assert read_up < as_before - 1.0 and read_up < alone - 0.8


def test_given_where_the_flash_is_a_realistic_pair_reads_closer():
    """A flash off the lens axis acts on a crease's walls as a slope does: the wall facing away
    from it darkens more than it is steep. Given where the flash is (``flash_offset``, as the
    camera's user knows it), the creases are read on that slope: closer to the truth, and the
    opposite offset reads further from it (the convention's sign: degrees right and up)."""
    pair = render_second(SecondConfig("gaussian", 1, True))
    right, up = pair.flash_offset_deg
    assert 2.0 <= np.hypot(right, up) <= 6.0  # as the description says
    args = (pair.neutral, pair.expression, pair.landmarks_neutral, pair.landmarks_expression)
    alone = crease_error(pair, acquire(*args).normals)
    given = crease_error(pair, acquire(*args, flash_offset=(right, up)).normals)
    opposite = crease_error(pair, acquire(*args, flash_offset=(-right, -up)).normals)
    assert given < alone - 0.8 and opposite > alone + 0.8


def test_the_clean_flat_skin_shows_less_false_detail_with_faint_valleys_held_to_more():
    """The clean flat family has no crease; the noise's valleys there are faint (under 3 % darker)
    and most reach fewer than 5 noise levels, which ``RobustParams.faint_valley`` then asks of them:
    seed 1 reads 0.63 degree of mean tilt against 1.40 without it, and a wall steeper than 1 degree
    on 12 % of the skin against 29 %."""
    from wrinkles.acquisition import RobustParams

    pair = render_second(SecondConfig("flat", 1, False))
    args = (pair.neutral, pair.expression, pair.landmarks_neutral, pair.landmarks_expression)

    def tilt(faint):
        n = acquire(*args, options=AcquisitionOptions(robust=RobustParams(faint_valley=faint))).normals
        return np.degrees(np.arccos(np.clip(n[40:-40, 40:-40, 2], -1, 1)))

    held, plain = tilt(RobustParams().faint_valley), tilt(None)
    assert held.mean() < 0.8 < plain.mean() - 0.4
    assert (held > 1).mean() < 0.6 * (plain > 1).mean()


def test_the_tuning_validation_and_held_out_seeds_are_apart():
    sets = [set(TUNING_SEEDS), set(VALIDATION_SEEDS), set(HELD_OUT_SEEDS)]
    assert all(len(a) == 4 for a in sets)
    assert not (sets[0] & sets[1] or sets[0] & sets[2] or sets[1] & sets[2])


def _bounds_module(monkeypatch):
    import importlib.util
    from pathlib import Path

    folder = Path(__file__).resolve().parents[1] / "benchmarks"
    monkeypatch.syspath_prepend(str(folder))  # (it imports its neighbours, as a script does)
    path = folder / "second_truth_bounds.py"
    spec = importlib.util.spec_from_file_location("second_truth_bounds", path)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def test_given_its_slope_an_asymmetric_valley_is_solved_from_its_ratio_and_not_given_the_opposite(monkeypatch):
    """benchmarks/second_truth_bounds.py's valley solution: an asymmetric fold (4 and 10 px walls,
    13 degrees at the steepest, tapered ends) on a sloped plane, from the ratio a frontal flash
    gives (exact). Given the true slope, its normals come back within a few degrees (the floor's
    line is placed to a pixel or two); given the slope turned round, far worse."""
    mod = _bounds_module(monkeypatch)
    h, w = 96, 128
    yy, xx = np.mgrid[0:h, 0:w].astype(np.float64)
    u = xx - 60.0
    sigma = np.where(u < 0, 4.0, 10.0)
    height = -1.5 * np.exp(-0.5 * (u / sigma) ** 2) * np.exp(-0.5 * ((yy - 48.0) / 30.0) ** 2)
    gy_img, gx_img = np.gradient(height)
    g = np.array([0.12, 0.05])  # the plane's slope, normal frame (y up)
    total = np.stack([g[0] + gx_img, g[1] - gy_img], -1)
    ratio = np.sqrt((1 + g @ g) / (1 + (total**2).sum(-1)))
    truth = mod.normals_of(height)
    walls = np.degrees(np.arccos(truth[..., 2])) > 3.0
    inside = np.zeros((h, w), bool)
    inside[4:-4, 4:-4] = np.abs(height[4:-4, 4:-4]) > 1e-3
    err = {}
    for name, slope in (("true", g), ("turned round", -g)):
        field = np.ascontiguousarray(np.broadcast_to(slope, (h, w, 2)))
        n = mod.normals_of(mod.valley_height(ratio, field, inside))
        err[name] = float(np.degrees(np.arccos(np.clip((n * truth).sum(-1), -1, 1)))[walls].mean())
    assert err["true"] < 2.5, err
    assert err["turned round"] > 3 * err["true"], err
