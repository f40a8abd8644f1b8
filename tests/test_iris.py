"""The iris refinement's geometry (no model): eye crops, and the limbus fit on drawn eyes."""

import cv2
import numpy as np
import pytest

from wrinkles.landmarks.iris import (
    ACROSS_BLEND,
    apply_affine,
    cut_crops,
    eye_crop_matrix,
    fit_centre,
    fit_centre_along_axis,
    limbus_edges,
    refine_to_limbus,
)


@pytest.mark.parametrize("mirror", [False, True])
def test_eye_crop_matrix_levels_and_centres_the_eye(mirror):
    a, b = np.array([100.0, 220.0]), np.array([160.0, 200.0])  # corners, the eye tilted
    m = eye_crop_matrix(a, b, mirror=mirror, scale=2.3, size=64)
    inv = cv2.invertAffineTransform(m)
    ca, cb = apply_affine(inv, [a, b])
    np.testing.assert_allclose((ca + cb) / 2, [31.5, 31.5], atol=1e-9)  # midpoint: the crop's centre
    np.testing.assert_allclose(ca[1], cb[1], atol=1e-9)  # level
    assert (cb[0] > ca[0]) != mirror  # a -> b runs along +x, or -x when mirrored
    # the square is 2.3 times the larger of |dx| and |dy|: the crop's edge centres are that far apart
    left, right = apply_affine(m, [[-0.5, 31.5], [63.5, 31.5]])
    assert np.linalg.norm(right - left) == pytest.approx(2.3 * 60)


def test_cut_crops_puts_image_points_where_the_matrix_says():
    img = np.zeros((400, 500, 3), np.uint8)
    dot = np.array([212.0, 187.0])
    cv2.circle(img, (212, 187), 4, (255, 255, 255), -1)
    a, b = np.array([180.0, 190.0]), np.array([240.0, 180.0])
    mats = [eye_crop_matrix(a, b, mirror=mir, scale=s) for mir in (False, True) for s in (2.1, 2.5)]
    for m, crop in zip(mats, cut_crops(img, mats), strict=False):
        assert crop.shape == (64, 64, 3) and crop.dtype == np.uint8
        g = crop[..., 0].astype(float)
        yy, xx = np.mgrid[:64, :64]
        seen = np.array([(g * xx).sum(), (g * yy).sum()]) / g.sum()
        np.testing.assert_allclose(seen, apply_affine(cv2.invertAffineTransform(m), dot), atol=0.35)
    # an eye off the picture still gives crops (edge pixels), not an error
    far = [eye_crop_matrix([900.0, 900.0], [960.0, 900.0], mirror=False)]
    assert cut_crops(img, far)[0].shape == (64, 64, 3)


def drawn_eye(centre, radius=19.0, tilt_deg=0.0, size=(160, 200), seed=0):
    """Skin, a white almond of sclera, a darker iris disk with a pupil, the lids over the iris's top
    and bottom; blurred and noisy like a photo. Returns a grey float image."""
    h, w = size
    s = 4  # drawn at 4x, then reduced
    big = np.full((h * s, w * s), 150, np.uint8)
    c = (np.asarray(centre) + 0.5) * s - 0.5
    mid = (round(c[0]), round(c[1]))
    sclera = np.zeros_like(big)
    cv2.ellipse(sclera, mid, (int(3.2 * radius * s), int(0.8 * radius * s)), tilt_deg, 0, 360, 255, -1)
    big[sclera > 0] = 225
    iris = np.zeros_like(big)
    cv2.circle(
        iris,
        (round(c[0] * 16), round(c[1] * 16)),
        round(radius * s * 16),
        255,
        -1,
        lineType=cv2.LINE_AA,
        shift=4,
    )
    inside = (iris > 127) & (sclera > 0)
    big[inside] = 80
    cv2.circle(big, mid, int(0.4 * radius * s), 30, -1)  # the pupil
    img = cv2.resize(big, (w, h), interpolation=cv2.INTER_AREA).astype(np.float32)
    img = cv2.GaussianBlur(img, (0, 0), 0.8)
    return img + np.random.default_rng(seed).normal(0, 3, img.shape).astype(np.float32)


@pytest.mark.parametrize("tilt", [0.0, 8.0])
def test_the_limbus_settles_the_centre_along_the_eye_axis(tilt):
    true = np.array([101.3, 78.6])
    grey = drawn_eye(true, tilt_deg=tilt)
    axis = np.radians(tilt)
    e, n = np.array([np.cos(axis), np.sin(axis)]), np.array([-np.sin(axis), np.cos(axis)])
    start = true + 3.0 * e + 1.5 * n  # the network's answer, off along and across the axis
    edges = limbus_edges(grey, start, 20.0, axis)
    assert len(edges) > 30
    got = refine_to_limbus(grey, start, 20.0, axis)
    assert abs((got - true) @ e) < 0.4  # along the axis: from the edges
    # across it: halfway from the network's answer (1.5 px off) to the limbus circle's centre
    assert (got - true) @ n == pytest.approx(ACROSS_BLEND * 1.5, abs=0.3)
    along = refine_to_limbus(grey, start, 20.0, axis, across=0.0)
    assert abs((along - true) @ e) < 0.4
    assert (along - start) @ n == pytest.approx(0.0, abs=1e-9)  # along the axis only: left as it was


def test_fit_centre_along_axis_is_exact_on_a_circle():
    axis = np.radians(20.0)
    e = np.array([np.cos(axis), np.sin(axis)])
    centre = np.array([50.0, 40.0])
    phi = np.radians(np.r_[np.arange(-40, 41, 5), np.arange(140, 221, 5)]) + axis
    pts = centre + 17.0 * np.stack([np.cos(phi), np.sin(phi)], 1)
    c, r = fit_centre_along_axis(pts, centre - 2.5 * e, 15.0, axis)
    np.testing.assert_allclose(c, centre, atol=1e-6)
    assert r == pytest.approx(17.0, abs=1e-6)


def test_fit_centre_is_exact_on_a_circle_seen_at_its_sides():
    axis = np.radians(-15.0)
    centre = np.array([50.0, 40.0])
    phi = np.radians(np.r_[np.arange(-30, 31, 5), np.arange(150, 211, 5)]) + axis
    pts = centre + 17.0 * np.stack([np.cos(phi), np.sin(phi)], 1)
    np.testing.assert_allclose(fit_centre(pts, centre + [1.5, -2.0], 17.0), centre, atol=1e-6)


def test_no_limbus_leaves_the_centre_alone():
    flat = np.full((120, 120), 128.0, np.float32)
    start = np.array([60.2, 59.7])
    np.testing.assert_array_equal(refine_to_limbus(flat, start, 18.0, 0.0), start)
