import numpy as np

from wrinkles.conventions import decode_normals, encode_normals, linear_to_srgb, normalize, srgb_to_linear
from wrinkles.io import quantize_normals


def test_srgb_round_trip():
    v = np.linspace(0, 1, 1001, dtype=np.float32)
    assert np.allclose(linear_to_srgb(srgb_to_linear(v)), v, atol=1e-5)
    assert srgb_to_linear(np.float32(0.5)) < 0.22  # mid-grey code is ~21 % light


def test_normal_encoding_round_trip_and_frames():
    rng = np.random.default_rng(0)
    n = normalize(rng.normal(size=(100, 3)) * [1, 1, 0.2] + [0, 0, 1])
    for conv in ("opengl", "directx"):
        assert np.allclose(decode_normals(encode_normals(n, conv), conv), n, atol=1e-6)
    up = np.array([[0.0, 0.6, 0.8]], np.float32)  # tilted toward image up
    assert encode_normals(up, "opengl")[0, 1] > 0.5  # green > 0.5 means +Y up (OpenGL)
    assert encode_normals(up, "directx")[0, 1] < 0.5
    flat = quantize_normals(np.array([[[0, 0, 1.0]]], np.float32))
    assert flat.tolist() == [[[128, 128, 255]]]


def test_normalize_zero_vectors_become_flat():
    out = normalize(np.zeros((3, 3), np.float32))
    assert np.array_equal(out, np.tile([0, 0, 1.0], (3, 1)))
