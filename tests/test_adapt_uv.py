"""Section 3.2 for a character: `wrinkles adapt` and the UV-space machinery under it."""

import json

import numpy as np
import pytest

from helpers import ROCKETBOX, one_line_error
from wrinkles.adapt import adapt_to_uv, jacobian_rotation, pad_gutters, uv_coverage
from wrinkles.cli import main
from wrinkles.io import read_normal_map, write_landmarks, write_normal_map
from wrinkles.warp import dense_map, fit_tps


def _smooth_normals(h, w, seed=0):
    import cv2

    rng = np.random.default_rng(seed)
    xy = cv2.GaussianBlur(rng.normal(size=(h, w, 2)).astype(np.float32), (0, 0), 6) * 6
    n = np.concatenate([xy, np.ones((h, w, 1), np.float32)], axis=2)
    return n / np.linalg.norm(n, axis=2, keepdims=True)


def _angle(a, b):
    return np.degrees(np.arccos(np.clip((a * b).sum(axis=-1), -1, 1)))


def test_a_quarter_turn_and_a_scale_turn_the_map_and_its_normals():
    h = w = 200
    normals = _smooth_normals(h, w)
    rng = np.random.default_rng(1)
    photo = rng.uniform(30, 170, (40, 2))
    # UV texel = centre + 1.5 * R(90 deg) (photo - centre), in image axes (y down): (x, y) -> (-y, x)
    size, c = (400, 400), np.array([100.0, 100.0])
    d = photo - c
    texel = np.array([200.0, 200.0]) + 1.5 * np.stack([-d[:, 1], d[:, 0]], axis=1)
    uv = (texel + 0.5) / size
    res = adapt_to_uv(normals, photo, uv, size)
    # the expected map: each texel samples the photo where the similarity sends it back
    ty, tx = np.mgrid[0:400, 0:400].astype(np.float64)
    dx, dy = (tx - 200) / 1.5, (ty - 200) / 1.5  # inverse: (x, y) = c + R^-1 (t - 200) / 1.5, R^-1: (x, y) -> (y, -x)
    sx, sy = c[0] + dy, c[1] - dx
    import cv2

    sampled = cv2.remap(normals, sx.astype(np.float32), sy.astype(np.float32), cv2.INTER_LINEAR)
    # a turn of +90 degrees in image axes (y down) is -90 degrees in the normal frame (y up)
    expected = np.stack([sampled[..., 1], -sampled[..., 0], sampled[..., 2]], axis=-1)
    inside = (res.face > 0.999) & (sx > 2) & (sx < w - 3) & (sy > 2) & (sy < h - 3)
    assert inside.sum() > 20000
    err = _angle(res.normals[inside], expected[inside] / np.linalg.norm(expected[inside], axis=1, keepdims=True))
    assert err.mean() < 1.5, err.mean()
    # outside the face region the map is flat
    assert np.allclose(res.normals[res.face == 0], [0, 0, 1])


def test_a_shear_turns_the_normals_by_its_polar_rotation():
    a = np.array([[1.0, 0.6], [0.0, 1.0]])  # a shear, photo = A @ texel (image axes)
    texel = np.random.default_rng(2).uniform(0, 100, (30, 2))
    tps = fit_tps(texel, texel @ a.T)
    mx, my = dense_map(tps, (100, 100))
    cos, sin = jacobian_rotation(mx, my)
    # the polar rotation of A in the y-up frame: flip y on both sides
    f = np.diag([1.0, -1.0])
    u, _, vt = np.linalg.svd(f @ a @ f)
    r = u @ vt
    angle = np.arctan2(r[1, 0], r[0, 0])
    assert np.allclose(np.arctan2(sin, cos)[10:-10, 10:-10], angle, atol=1e-3)
    assert abs(angle) > 0.2  # a real turn, not the identity


def test_gutters_take_the_nearest_island_texel():
    n = np.zeros((20, 20, 3), np.float32)
    n[..., 2] = 1
    n[:, :8] = (0.6, 0, 0.8)
    n[:, 12:] = (-0.6, 0, 0.8)
    covered = np.zeros((20, 20), bool)
    covered[:, :8] = covered[:, 12:] = True
    out = pad_gutters(n, covered)
    assert np.allclose(out[:, 8:10], (0.6, 0, 0.8)) and np.allclose(out[:, 10:12], (-0.6, 0, 0.8))
    uv = [np.array([[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]])]
    cover = uv_coverage(uv, [np.array([[0, 1, 2]])], (16, 16))
    assert cover[1, 1] and not cover[14, 14]


@pytest.mark.slow
def test_adapt_cli_on_a_character_and_its_bad_inputs(data, tmp_path, capsys):
    h = w = 120
    write_normal_map(tmp_path / "map.png", _smooth_normals(h, w))
    rng = np.random.default_rng(3)
    photo = rng.uniform(10, 110, (20, 2))
    write_landmarks(tmp_path / "lm.json", photo)
    uv = [[0.3 + 0.4 * x / w, 0.2 + 0.4 * y / h] for x, y in photo]
    uv[0] = None  # hidden: dropped
    uv[1] = list(uv[2])  # coincides with another in UV: merged
    (tmp_path / "uv.json").write_text(json.dumps({"scheme": "test", "uv": uv}))
    rb = str(data(*ROCKETBOX))
    args = [
        "adapt",
        str(tmp_path / "map.png"),
        "--landmarks",
        str(tmp_path / "lm.json"),
        "--uv-landmarks",
        str(tmp_path / "uv.json"),
    ]
    assert main([*args, "--character", rb, "-o", str(tmp_path / "out.png"), "--preview", str(tmp_path / "p.png")]) == 0
    err = capsys.readouterr().err
    assert "1 null pairs dropped, 1 coincident pairs merged" in err
    out = read_normal_map(tmp_path / "out.png")
    assert out.shape == (2048, 2048, 3)  # Rocketbox's textures are 1x1 placeholders
    assert np.allclose(np.linalg.norm(out, axis=2), 1, atol=0.02)
    assert main([*args, "--size", "256x128", "-o", str(tmp_path / "small.png"), "-q"]) == 0
    assert read_normal_map(tmp_path / "small.png").shape == (128, 256, 3)
    one_line_error(capsys, [*args, "--size", "0", "-o", str(tmp_path / "x.png")], "each side must be")
    (tmp_path / "few.json").write_text(json.dumps({"uv": uv[:5] + [None] * 15}))
    few = [*args[:-1], str(tmp_path / "few.json")]
    one_line_error(capsys, [*few, "--size", "64", "-o", str(tmp_path / "x.png")], "at least 8 are needed")
    (tmp_path / "short.json").write_text(json.dumps({"uv": uv[:10]}))
    one_line_error(
        capsys, [*args[:-1], str(tmp_path / "short.json"), "--size", "64", "-o", str(tmp_path / "x.png")], "correspond"
    )
    one_line_error(capsys, [*args, "--size", "64", "-o", str(tmp_path / "map.png")], "is also an input")
    lee = str(data("khronos_skinned", "RiggedSimple", "RiggedSimple.glb"))
    one_line_error(capsys, [*args, "--character", lee, "-o", str(tmp_path / "x.png")], "no mesh with UVs")
    assert not (tmp_path / "x.png").exists()


@pytest.mark.landmarks
def test_acquire_writes_the_landmarks_it_used_for_adapt(data, tmp_path):
    folder = data("frl_london_neutral_smiling")
    assert main(["acquire", str(folder / "136_03.jpg"), str(folder / "136_08.jpg"), "-q", "-o", str(tmp_path / "m.png"),
                 "--intermediates", str(tmp_path)]) == 0  # fmt: skip
    doc = json.loads((tmp_path / "landmarks-neutral.json").read_text())
    assert doc["scheme"] == "mediapipe-478" and len(doc["points"]) == 478 and doc["image_size"] == [1350, 1350]
    expr = json.loads((tmp_path / "landmarks-expression.json").read_text())
    assert len(expr["points"]) == 478 and expr["points"] != doc["points"]
