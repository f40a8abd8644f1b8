"""Section 3.2: normal maps warped into another frame turn their tangent-space x, y with the warp."""

import numpy as np

from wrinkles.adapt import adapt_normal_map, jacobian_rotation
from wrinkles.warp import dense_map, fit_tps


def _points(n=40, size=200, seed=0):
    return np.random.default_rng(seed).uniform(10, size - 10, (n, 2))


def test_a_quarter_turn_turns_the_normals():
    size, c = 200, np.array([99.5, 99.5])
    normals = np.zeros((size, size, 3), np.float32)
    normals[...] = (0.5, 0.0, np.sqrt(0.75))  # tilted toward image right
    photo = _points()
    d = photo - c
    uv = c + np.stack([d[:, 1], -d[:, 0]], axis=1)  # the photo turned a quarter counter-clockwise
    out = adapt_normal_map(normals, photo, uv, (size, size))
    centre = out[80:120, 80:120].reshape(-1, 3)
    assert np.allclose(centre, [0.0, 0.5, np.sqrt(0.75)], atol=1e-3)  # now tilted toward image up (y up)


def test_a_pure_scale_keeps_the_normals_and_the_rotation_is_read_off_the_jacobian():
    photo = _points()
    tps = fit_tps(photo * 2.0, photo)  # output (twice the size) -> input
    mx, my = dense_map(tps, (400, 400))
    cos, sin = jacobian_rotation(mx, my)
    assert np.allclose(cos[50:350, 50:350], 1, atol=1e-4) and np.allclose(sin[50:350, 50:350], 0, atol=1e-4)
    rng = np.random.default_rng(1)
    n = rng.normal(size=(200, 200, 3)).astype(np.float32) * [0.2, 0.2, 0.05] + [0, 0, 1]
    n /= np.linalg.norm(n, axis=2, keepdims=True)
    out = adapt_normal_map(n, photo, photo * 2.0, (400, 400))
    assert np.allclose(np.linalg.norm(out, axis=2), 1, atol=1e-5)
    # at output pixel 2x + 0.5 the input pixel x is sampled: the same normal, nothing turned
    assert np.allclose(out[100:300:2, 100:300:2][..., 2].mean(), n[50:150, 50:150][..., 2].mean(), atol=0.01)


def test_outside_the_photo_the_map_is_flat():
    photo = _points()
    n = np.zeros((200, 200, 3), np.float32)
    n[...] = (0.3, 0.3, np.sqrt(0.82))
    out = adapt_normal_map(n, photo, photo + 150, (400, 400))  # the photo lands in the lower right
    assert np.allclose(out[:100, :100], [0, 0, 1])
