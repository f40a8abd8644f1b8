import cv2
import numpy as np
import pytest

from wrinkles import WrinklesError
from wrinkles.acquisition.masks import hull_mask
from wrinkles.synthetic import CLEAN, render_pair
from wrinkles.warp import check_landmark_pair, dense_map, fit_tps, warp_image


def _smooth_map(p):
    return np.stack(
        [
            1.02 * p[:, 0] + 0.01 * p[:, 1] + 3 + 4 * np.sin(p[:, 1] / 120),
            0.99 * p[:, 1] - 0.02 * p[:, 0] - 2 + 3 * np.cos(p[:, 0] / 150),
        ],
        axis=1,
    )


def test_tps_interpolates_and_loo_matches_refits():
    src = np.random.default_rng(1).uniform(0, 500, (40, 2))
    dst = _smooth_map(src)
    tps = fit_tps(src, dst)
    assert np.abs(tps(src) - dst).max() < 1e-6
    for i in (0, 7, 33):
        sub = fit_tps(np.delete(src, i, 0), np.delete(dst, i, 0))
        assert np.linalg.norm(sub(src[i : i + 1])[0] - dst[i]) == pytest.approx(tps.loo_residuals[i], rel=1e-6)


def test_tps_reproduces_affine_maps_exactly():
    src = np.random.default_rng(2).uniform(0, 300, (12, 2))
    a = np.array([[1.1, 0.2], [-0.1, 0.95]])
    tps = fit_tps(src, src @ a.T + [5, -3])
    q = np.random.default_rng(3).uniform(-50, 350, (100, 2))
    assert np.abs(tps(q) - (q @ a.T + [5, -3])).max() < 1e-6


def test_smoothing_relaxes_the_fit():
    rng = np.random.default_rng(4)
    src = rng.uniform(0, 500, (50, 2))
    dst = src + rng.normal(0, 1.0, src.shape)
    assert fit_tps(src, dst, smoothing=1.0).fit_residuals.mean() > 0.1 > fit_tps(src, dst).fit_residuals.max()


@pytest.mark.parametrize("step, tol", [(None, 0.005), (8, 0.01), (16, 0.05)])
def test_dense_map_from_the_coarse_grid_matches_the_spline(step, tol):
    src = np.random.default_rng(1).uniform(0, 500, (40, 2))
    tps = fit_tps(src, _smooth_map(src))
    h, w = 333, 517
    mx, my = dense_map(tps, (h, w), step=step)
    yy, xx = np.mgrid[0:h, 0:w]
    ref = tps(np.stack([xx.ravel(), yy.ravel()], 1).astype(float))
    err = np.hypot(mx.ravel() - ref[:, 0], my.ravel() - ref[:, 1])
    assert err.max() < tol


def test_identity_warp_leaves_the_image_unchanged():
    img = np.random.default_rng(0).random((60, 80)).astype(np.float32)
    pts = np.array([[0, 0], [79, 0], [0, 59], [79, 59], [40, 30]], float)
    mx, my = dense_map(fit_tps(pts, pts), img.shape)
    assert np.abs(warp_image(img, mx, my) - img).max() < 1e-5


def test_bicubic_warp_keeps_a_fine_texture_and_leaves_signed_values_alone():
    # a texture at the pores' scale moved half a pixel each way: bilinear averages four neighbours
    # (its contrast falls by a sixth), bicubic keeps it; next to a sharp edge it overshoots below 0,
    # which the acquisition clips (a luminance), and a signed image keeps
    tex = cv2.GaussianBlur(np.random.default_rng(1).random((80, 100)).astype(np.float32), (0, 0), 0.8)
    yy, xx = np.mgrid[0:80, 0:100].astype(np.float32)
    inner = (slice(4, -4), slice(4, -4))
    lin = warp_image(tex, xx + 0.5, yy + 0.5)[inner].std()
    cub = warp_image(tex, xx + 0.5, yy + 0.5, cubic=True)[inner].std()
    assert lin < 0.9 * tex[inner].std() and abs(cub / tex[inner].std() - 1) < 0.03
    edge = np.zeros((20, 20), np.float32)
    edge[:, 10:] = 1.0
    out = warp_image(edge, xx[:20, :20] + 0.5, yy[:20, :20], cubic=True)
    assert out.min() < -0.05 and out[:, 12:18].min() > 0.99
    assert (
        np.abs(warp_image(edge - 0.5, xx[:20, :20] + 0.5, yy[:20, :20], cubic=True) - (out - 0.5))[:, 2:16].max() < 1e-6
    )


@pytest.mark.slow
def test_known_head_motion_is_recovered_to_a_tenth_of_a_pixel():
    pair = render_pair(CLEAN)
    tps = fit_tps(pair.landmarks_neutral, pair.landmarks_expression)
    h, w = pair.neutral.shape[:2]
    mx, my = dense_map(tps, (h, w))
    inner = hull_mask(pair.landmarks_neutral, (h, w)) > 0.99
    yy, xx = np.mgrid[0:h, 0:w]
    truth = pair.true_map(np.stack([xx[inner], yy[inner]], 1).astype(float))
    err = np.hypot(mx[inner] - truth[:, 0], my[inner] - truth[:, 1])
    assert err.mean() < 0.1 and np.percentile(err, 99) < 0.25


@pytest.mark.parametrize(
    "a, b, words",
    [
        ([[0, 0], [1, 1]], [[0, 0], [1, 1]], "at least 3"),
        ([[0, 0], [1, 1], [2, 2], [5, 5]], [[0, 0], [1, 0], [2, 3], [4, 4]], "collinear"),
        ([[0, 0], [10, 0], [0, 10], [10, 0]], [[0, 0], [10, 1], [0, 10], [9, 0]], "duplicates"),
        ([[0, 0], [10, 0], [np.nan, 10]], [[0, 0], [10, 0], [0, 10]], "NaN"),
        ([[0, 0], [10, 0], [np.inf, 10]], [[0, 0], [10, 0], [0, 10]], "infinite"),
        ([[0, 0], [10, 0], [0, 10]], [[0, 0], [10, 0], [0, 10], [5, 5]], "has 4 points"),
        ([[0, 0], [10, 0], [0, 10]], [[0, 0], [10, 0], [0, np.nan], [5, 5]], "NaN"),
    ],
)
def test_landmark_validation(a, b, words):
    with pytest.raises(WrinklesError, match=words):
        check_landmark_pair(np.array(a, float), np.array(b, float))
