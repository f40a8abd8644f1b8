"""Registration refined by optical flow on chromaticity (``wrinkles.warp.refine``)."""

from __future__ import annotations

import numpy as np
import pytest

from wrinkles import acquire
from wrinkles.acquisition.ratio import chroma_feature, log_chroma
from wrinkles.acquisition.registration import register
from wrinkles.synthetic import render_pair
from wrinkles.synthetic.evaluate import crease_error
from wrinkles.synthetic.suite import family_config
from wrinkles.warp.refine import refine_map


def true_map(pair):
    h, w = pair.neutral.shape[:2]
    yy, xx = np.mgrid[0:h, 0:w]
    return pair.true_map(np.stack([xx.ravel(), yy.ravel()], 1).astype(float)).reshape(h, w, 2)


def map_error(pair, mx, my):
    t = true_map(pair)
    return np.hypot(mx - t[..., 0], my - t[..., 1])


@pytest.mark.slow
@pytest.mark.parametrize("realistic, bound, crease_bound", [(False, 0.2, 0.2), (True, 0.8, 1.2)])
def test_the_chromaticity_flow_recovers_a_2_px_texture_shift_without_moving_a_crease(realistic, bound, crease_bound):
    """The landmark warp is off by 2 px; the flow on chromaticity (the skin's texture, which the
    creases of the expression leave alone) brings it back to the true motion, on the creases as
    well as between them. (Realistic: a specular highlight the creases take away is white, and
    pulls the flow by about a pixel there.)"""
    pair = render_pair(family_config("mixed", 100, realistic))
    h, w = pair.neutral.shape[:2]
    reg = register(pair.landmarks_neutral, pair.landmarks_expression, (h, w), pair.expression.shape, 0.0)
    weight = np.ones((h, w), np.float32)
    off_x = reg.map_x + np.float32(2.0)
    mx, my, flow = refine_map(
        off_x, reg.map_y, pair.neutral, pair.expression, weight, chroma_feature(pair.neutral, weight)
    )
    inner = np.zeros((h, w), bool)
    inner[40:-40, 40:-40] = True
    creases = pair.crease_pixels(3.0, 40)
    before, after = map_error(pair, off_x, reg.map_y), map_error(pair, mx, my)
    assert before[inner].mean() > 1.9
    assert after[inner].mean() < bound
    assert after[creases].mean() < crease_bound
    assert np.isfinite(flow).all()


@pytest.mark.slow
def test_refining_brings_the_acquisition_back_from_landmarks_2_px_off():
    pair = render_pair(family_config("gaussian", 100, False))
    off = pair.landmarks_expression + np.array([2.0, 0.0])
    good = crease_error(
        pair, acquire(pair.neutral, pair.expression, pair.landmarks_neutral, pair.landmarks_expression).normals
    )
    bad = crease_error(pair, acquire(pair.neutral, pair.expression, pair.landmarks_neutral, off).normals)
    fixed = crease_error(pair, acquire(pair.neutral, pair.expression, pair.landmarks_neutral, off, refine=True).normals)
    assert bad > good + 2.0  # 2 px of misregistration costs the creases
    assert fixed < good + 0.5


def test_log_chroma_ignores_shading_and_reads_any_dtype():
    rng = np.random.default_rng(1)
    rgb = rng.uniform(0.2, 0.8, (8, 8, 3)).astype(np.float32)
    a = log_chroma((rgb * 255).astype(np.uint8))
    b = log_chroma(rgb)
    c = log_chroma((rgb * 65535).astype(np.uint16))
    assert np.abs(a - b).max() < 0.02 and np.abs(b - c).max() < 1e-3
    # a shading factor on every channel: unchanged up to the +1 offset of the code values
    assert np.abs(log_chroma(rgb * 0.7) - b).max() < 0.02
