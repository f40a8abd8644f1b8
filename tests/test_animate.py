"""Property tests for Eq. 4 to 8 and the curves."""

import json

import numpy as np
import pytest

from wrinkles import WrinklesError, bake, blend_normals, bone_influence, load_curve, theta, vertex_coefficients
from wrinkles.conventions import normalize

RNG = np.random.default_rng(42)


def test_theta_is_eq6():
    x = np.linspace(0, 1, 101)
    assert np.allclose(theta(x), (np.cos(np.pi * (1 + x)) + 1) / 2)
    assert theta(0.0) == 0.0 and theta(1.0) == 1.0 and theta(0.5) == pytest.approx(0.5)
    assert np.all(np.diff(theta(x)) >= 0)
    assert theta(-3.0) == 0.0 and theta(7.0) == 1.0


def test_bone_influence_is_the_normalised_projection():
    p0 = RNG.normal(size=(6, 3))
    ac = RNG.normal(size=(2, 6, 3))
    ref = p0[None] + ac
    for t in (0.0, 0.3, 1.0):
        assert np.allclose(bone_influence(p0, p0 + t * ac[0], ref)[0], t)
    # beyond the reference and backward are clamped
    assert np.allclose(bone_influence(p0, p0 + 2 * ac[1], ref)[1], 1.0)
    assert np.allclose(bone_influence(p0, p0 - ac[1], ref)[1], 0.0)
    # a perpendicular move says nothing
    perp = np.cross(ac[0], RNG.normal(size=(6, 3)))
    assert np.allclose(bone_influence(p0, p0 + perp, ref)[0], 0.0, atol=1e-12)
    # projection: dot(AB, AC) / |AC|^2, against a loop
    cur = p0 + RNG.normal(size=(6, 3)) * 0.5
    a = bone_influence(p0, cur, ref)
    for k in range(2):
        for j in range(6):
            v = np.dot(cur[j] - p0[j], ac[k, j]) / np.dot(ac[k, j], ac[k, j])
            assert a[k, j] == pytest.approx(min(1, max(0, v)))
    assert a.shape == (2, 6)


def test_bone_influence_is_zero_where_the_reference_does_not_move_the_bone():
    p0 = np.zeros((3, 3))
    ref = np.zeros((1, 3, 3))
    ref[0, 1] = [0, 1e-7, 0]
    assert np.array_equal(bone_influence(p0, np.ones((3, 3)), ref), np.zeros((1, 3)))


def test_vertex_coefficients_paper_and_weighted():
    alpha = np.array([[0.0, 0.5, 1.0, 0.25], [1.0, 0.0, 0.0, 0.0]])
    joints = np.array([[1, 2, 0, 0], [1, 0, 0, 0], [3, 3, 0, 0], [0, 1, 2, 3]])
    weights = np.array([[0.5, 0.5, 0, 0], [1, 0, 0, 0], [0.6, 0.4, 0, 0], [0.25, 0.25, 0.25, 0.25]])
    c = vertex_coefficients(alpha, joints, weights)
    t = theta(alpha)
    assert c.shape == (4, 2)
    assert c[0, 0] == pytest.approx(min(1, t[0, 1] + t[0, 2]))
    assert c[1, 0] == pytest.approx(t[0, 1])  # zero-weight slots do not count
    assert c[2, 0] == pytest.approx(t[0, 3])  # a joint listed twice counts once
    assert c[3, 1] == pytest.approx(1.0)
    w = vertex_coefficients(alpha, joints, weights, mode="weighted")
    assert w[0, 0] == pytest.approx(0.5 * t[0, 1] + 0.5 * t[0, 2])
    assert w[2, 0] == pytest.approx(t[0, 3])  # 0.6 + 0.4 of the same joint
    lin = vertex_coefficients(alpha, joints, weights, curve=lambda a: a)
    assert lin[1, 0] == pytest.approx(0.5)  # the curve is applied once, to alpha


def test_vertex_coefficients_ranges_on_random_rigs():
    for _ in range(20):
        k, j, v = RNG.integers(1, 5), RNG.integers(2, 40), RNG.integers(1, 200)
        alpha = RNG.uniform(-0.5, 1.5, (k, j))
        joints = RNG.integers(0, j, (v, 4))
        weights = RNG.dirichlet(np.ones(4), v) * (RNG.uniform(size=(v, 4)) > 0.3)
        for mode in ("paper", "weighted"):
            c = vertex_coefficients(alpha, joints, weights, mode=mode)
            assert c.shape == (v, k) and c.min() >= 0 and c.max() <= 1
        assert np.all(vertex_coefficients(np.zeros((k, j)), joints, weights) == 0)


def _random_normals(shape, tilt):
    n = np.concatenate([RNG.normal(size=(*shape, 2)) * tilt, np.ones((*shape, 1))], axis=-1)
    return normalize(n).astype(np.float64)


def test_blend_normals_zero_coefficients_return_the_base():
    base = _random_normals((8, 9), 0.3)
    maps = np.stack([_random_normals((8, 9), 0.5) for _ in range(3)])
    for method in ("whiteout", "rnm"):
        out = blend_normals(base, maps, np.zeros((3, 8, 9)), method=method)
        assert np.allclose(out, base, atol=1e-12)


def test_blend_normals_unit_and_shapes():
    base = _random_normals((5, 7), 0.6)
    maps = np.stack([_random_normals((5, 7), 0.8) for _ in range(4)])
    coef = RNG.uniform(size=(4, 5, 7))
    for method in ("whiteout", "rnm"):
        out = blend_normals(base, maps, coef, method=method)
        assert out.shape == (5, 7, 3)
        assert np.allclose(np.linalg.norm(out, axis=-1), 1) and np.isfinite(out).all()
        if method == "whiteout":
            assert (out[..., 2] > 0).all()  # a product of positive z's


def test_whiteout_is_eq8():
    base = _random_normals((20,), 0.3)
    maps = np.stack([_random_normals((20,), 0.4) for _ in range(2)])
    w = RNG.uniform(size=(2, 20))
    eta = [np.array([0, 0, 1.0]) + w[i][:, None] * (maps[i] - [0, 0, 1.0]) for i in range(2)]
    ref = np.stack(
        [
            base[:, 0] + eta[0][:, 0] + eta[1][:, 0],
            base[:, 1] + eta[0][:, 1] + eta[1][:, 1],
            base[:, 2] * eta[0][:, 2] * eta[1][:, 2],
        ],
        axis=1,
    )
    assert np.allclose(blend_normals(base, maps, w), ref / np.linalg.norm(ref, axis=1, keepdims=True))


def test_full_coefficient_on_a_flat_base_gives_the_wrinkle_map():
    flat = np.tile([0, 0, 1.0], (10, 1))
    m = _random_normals((10,), 0.5)
    for method in ("whiteout", "rnm"):
        assert np.allclose(blend_normals(flat, m[None], np.ones((1, 10)), method), m)


def test_whiteout_and_rnm_agree_for_small_tilts():
    base = _random_normals((100,), 0.02)
    maps = np.stack([_random_normals((100,), 0.02) for _ in range(2)])
    coef = RNG.uniform(size=(2, 100))
    a, b = blend_normals(base, maps, coef, "whiteout"), blend_normals(base, maps, coef, "rnm")
    ang = np.degrees(np.arccos(np.clip(np.sum(a * b, axis=-1), -1, 1)))
    assert ang.max() < 0.05
    base, maps = _random_normals((100,), 0.5), np.stack([_random_normals((100,), 0.5) for _ in range(2)])
    a, b = blend_normals(base, maps, coef, "whiteout"), blend_normals(base, maps, coef, "rnm")
    assert np.degrees(np.arccos(np.clip(np.sum(a * b, axis=-1), -1, 1))).max() > 0.5  # they differ for large ones


def test_curves_by_name_and_table(tmp_path):
    assert load_curve("theta") is theta
    x = np.linspace(0, 1, 11)
    assert np.allclose(load_curve("linear")(x), x)
    for name in ("smoothstep", "ease-in", "ease-out"):
        y = load_curve(name)(x)
        assert y[0] == 0 and y[-1] == pytest.approx(1) and np.all(np.diff(y) >= 0)
    (tmp_path / "c.json").write_text(json.dumps({"x": [0, 0.5, 1], "y": [0, 0.2, 1]}))
    c = load_curve(tmp_path / "c.json")
    assert c(0.25) == pytest.approx(0.1) and c(0.75) == pytest.approx(0.6)
    (tmp_path / "s.json").write_text(json.dumps({"samples": [0, 0.5, 1]}))
    assert load_curve(str(tmp_path / "s.json"))(0.25) == pytest.approx(0.25)
    alpha = np.array([[0.0, 0.3, 0.9]])
    assert np.allclose(
        vertex_coefficients(alpha, np.array([[1, 0, 0, 0]]), np.array([[1.0, 0, 0, 0]]), curve=c), c(0.3)
    )


def test_bake_gives_a_256_entry_table():
    t = bake(theta)
    assert t.shape == (256,) and t.dtype == np.float32
    assert t[0] == 0 and t[-1] == 1 and t[128] == pytest.approx(theta(128 / 255), abs=1e-6)


@pytest.mark.parametrize(
    "content, words",
    [
        ("{", "malformed JSON"),
        ('{"x": [0, 1], "y": [0]}', "at least two"),
        ('{"x": [1, 0], "y": [0, 1]}', "increase"),
        ('{"values": [1]}', "expected"),
    ],
)
def test_bad_curve_files(tmp_path, content, words):
    (tmp_path / "c.json").write_text(content)
    with pytest.raises(WrinklesError, match=words):
        load_curve(tmp_path / "c.json")
    with pytest.raises(WrinklesError, match="unknown curve"):
        load_curve("wiggly")
