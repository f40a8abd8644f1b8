"""`wrinkles demo`, built once per run (conftest's ``demo_out``): what its files hold."""

import json

import numpy as np
import pytest

from wrinkles.demo import face as F
from wrinkles.io import read_image, read_landmarks, read_normal_map
from wrinkles.rig import WrinkleRig, load_character, load_poses

pytestmark = [pytest.mark.slow, pytest.mark.gl]


def _tilt(m: np.ndarray) -> np.ndarray:
    return np.degrees(np.arccos(np.clip(m[..., 2], -1, 1)))


def test_the_acquisition_demo_holds_its_pair_map_and_scores(demo_out):
    out = demo_out
    neutral = read_image(out / "neutral.jpg")
    n = read_normal_map(out / "normal-map.png")
    assert n.shape == neutral.shape == (768, 1024, 3)
    for f in ("expression.jpg", "registered.png", "true-normal-map.png"):
        assert read_image(out / f).shape == neutral.shape, f
    assert read_image(out / "ratio.png").shape == read_image(out / "mask.png").shape == neutral.shape[:2]
    assert read_image(out / "preview.png").shape[1] > 3 * neutral.shape[1] // 2  # five panels side by side
    assert len(read_landmarks(out / "landmarks-neutral.json")) == len(read_landmarks(out / "landmarks-expression.json"))
    scores = json.loads((out / "ground-truth.json").read_text())["mean_angular_error_on_crease_pixels_deg"]
    assert scores["robust"] < 10.5 and scores["robust"] < 0.6 * scores["literal"]
    report = json.loads((out / "report.json").read_text())
    assert report["parameters"]["method"] == "robust" and report["output"]["convention"] == "opengl"
    # the map has its detail where the true creases are, and is flat away from them
    truth = read_normal_map(out / "true-normal-map.png")
    crease, flat = _tilt(truth) > 5, _tilt(truth) < 0.5
    assert _tilt(n)[crease].mean() > 5 * _tilt(n)[flat].mean()


def test_the_face_demo_glb_loads_with_its_joints_and_poses(demo_out):
    ch = load_character(demo_out / "demo-face.glb")
    assert 9000 <= len(ch.primitives[0].triangles) <= 11000 and len(ch.joint_nodes) == 21
    assert ch.primitives[0].uvs is not None and {"head", "jaw", "brow_inner_L"} <= set(ch.skeleton.names)
    poses = load_poses(demo_out / "demo-poses.json")  # checks the acquired wrinkle maps are normal maps
    assert [r.name for r in poses.reference_poses] == ["brows_up", "frown"]
    # the glb carries the same maps and poses (written as `wrinkles export` writes it)
    from wrinkles.rig.export import poses_from_extras

    carried = poses_from_extras(ch)
    assert carried is not None and [r.name for r in carried.reference_poses] == ["brows_up", "frown"]
    assert sorted(carried.expressions) == sorted(poses.expressions) and len(ch.animations) == len(poses.expressions)
    a, b = (ref.read_map() for ref in (carried.reference_poses[0], poses.reference_poses[0]))
    assert np.allclose(a, b, atol=1e-5)  # the same PNG, decoded from the glb or from its file
    assert sorted(poses.expressions) == sorted(["joy", "sad", "disgust", "surprise", "fear", "angry"])


def test_the_acquired_maps_have_wrinkles_where_the_coefficients_say(demo_out):
    ch = load_character(demo_out / "demo-face.glb")
    poses = load_poses(demo_out / "demo-poses.json")
    rig = WrinkleRig.build(ch, poses)
    uv = ch.primitives[0].uvs
    for k, ref in enumerate(poses.reference_poses):
        m = read_normal_map(ref.wrinkle_map)
        assert m.shape == (F.TEXTURE, F.TEXTURE, 3)
        # the vertices the reference pose itself drives (its coefficient near 1) against those it leaves
        beta = rig.coefficients(ref.pose.resolve(ch, ref.name))[:, k]
        px = np.clip((uv * F.TEXTURE).astype(int), 0, F.TEXTURE - 1)
        wrinkled = _tilt(m)[px[:, 1], px[:, 0]] > 1.0  # degrees; the 8-bit flat code reads 0.3
        on, off = wrinkled[beta > 0.5].mean(), wrinkled[beta == 0].mean()
        assert on > 0.05 and on > 10 * off, (ref.name, on, off)
    # the expressions' coefficients, as the demo's figure 7 shows them
    expr = {n: rig.coefficients(poses.expression(n).resolve(ch, n)).max(axis=0) for n in ("surprise", "joy")}
    assert expr["surprise"][0] > 0.9 and np.all(expr["joy"] == 0)
    # the forehead map has its detail on the forehead
    m = read_normal_map(demo_out / "wrinkles-brows_up.png")
    grid = np.meshgrid((np.arange(m.shape[1]) + 0.5) / m.shape[1], (np.arange(m.shape[0]) + 0.5) / m.shape[0])
    t, p = F.tp_of_uv(*grid)
    forehead = (t > 0.38) & (t < 0.64) & (np.abs(p) < 0.35)
    assert _tilt(m)[forehead].mean() > 3 * _tilt(m)[~forehead].mean()


def test_the_figures_and_video_have_their_shapes(demo_out):
    fig3, fig6, fig7 = (read_image(demo_out / f"figure{i}.png") for i in (3, 6, 7))
    assert fig3.shape[1] == fig6.shape[1] < fig7.shape[1]  # 3 columns, 3 columns, 6 columns
    assert fig7.shape[0] > fig6.shape[0] > fig3.shape[0]  # 3 rows, 2 rows, 1 row
    for name in ("photo-neutral", "photo-brows_up", "photo-frown", "acquisition-brows_up", "acquisition-frown"):
        assert read_image(demo_out / f"{name}.png").ndim == 3, name
    import imageio_ffmpeg

    frames, seconds = imageio_ffmpeg.count_frames_and_secs(str(demo_out / "expressions.mp4"))
    assert frames == 30 and seconds == pytest.approx(1.0, abs=0.1)


def test_the_demo_index_opens_from_disk_with_the_face_viewer_wrinkling(demo_out):
    """index.html links only files that are there; its face viewer draws from disk with no error, and
    the surprise with wrinkles differs from the same without."""
    import re

    from helpers import chromium, open_page

    text = (demo_out / "index.html").read_text()
    links = set(re.findall(r'(?:src|href)="([^"]+)"', text))
    assert {"face.html", "preview.png", "figure7.png"} <= links
    assert all((demo_out / link).is_file() for link in links)
    with chromium() as browser:
        index = (demo_out / "index.html").as_uri()
        (_, on, off), logs, api, message = open_page(
            browser, index, ({"strengths": {"surprise": 1}}, {"wrinkles": False}), in_frame="face.html"
        )
    assert logs == [] and api["error"] is None and message == "" and api["frames"] >= 6
    assert (np.abs(on - off).max(axis=2) > 8).sum() > 100


def test_the_demo_face_arkit_rig_wrinkles_by_its_morph_targets_alone(demo_out):
    """`make demo`'s morph-driven face: 16 ARKit-named targets, reference poses and expressions as
    morph weights only, the same acquired maps; a valid glb; each expression wrinkles its own area."""
    from helpers import validate

    glb = demo_out / "demo-face-arkit.glb"
    assert validate(glb)["numErrors"] == 0
    ch = load_character(glb)
    assert len(ch.skeleton.morph_target_names()) == 16 and "mouthSmileLeft" in ch.skeleton.morph_target_names()
    doc = json.loads((demo_out / "demo-arkit-poses.json").read_text())
    assert all("pose" not in r and r["morphs"] for r in doc["reference_poses"])
    summary = json.loads((demo_out / "demo-face.json").read_text())["arkit_max_coefficient_per_expression"]
    assert summary["surprise"][0] > 0.85 and summary["surprise"][1] == 0  # brows up, not the frown
    assert summary["angry"][1] == 1.0 and summary["joy"] == [0.0, 0.0] and summary["jaw_open"] == [0.0, 0.0]
    fig = read_image(demo_out / "figure-arkit.png")
    assert fig.shape[1] > 4 * fig.shape[0] / 3  # five expressions a row, three rows
    assert (demo_out / "face-arkit.html").stat().st_size > 100_000
    assert "face-arkit.html" in (demo_out / "index.html").read_text()


def test_the_demo_captures_a_curve_from_its_own_video(demo_out):
    """`make demo` renders sequence.mp4 (the brows coming up, the creases following Eq. 6), captures the
    curve back and tracks the maps, with the CLI."""
    from wrinkles.io.sequence import open_sequence

    assert open_sequence(demo_out / "sequence.mp4").count == 36
    assert open_sequence(demo_out / "tracked.mp4").count == 36
    doc = json.loads((demo_out / "curve.json").read_text())
    assert doc["frames"] == 36 and doc["skipped"] == []
    got = json.loads((demo_out / "demo-face.json").read_text())["curve_from_video"]
    # measured 0.18 from Eq. 6 (docs/guide/curve.md): the captured curve rises earlier than the truth
    assert got["max_distance_from_eq6"] < 0.25, got
    assert read_image(demo_out / "curve.png").ndim == 3
