"""`wrinkles curve` (issue 36): the modulation curve captured from a sequence, on synthetic
sequences whose creases deepen along a known curve of the progress, with the head moving."""

import json
from dataclasses import replace

import numpy as np
import pytest

from helpers import one_line_error
from wrinkles.cli import main
from wrinkles.io import read_image, write_png
from wrinkles.synthetic.sequence import SequenceConfig, progress, truth_curve, write_sequence

pytestmark = [pytest.mark.slow]


def _curve(folder, *extra, out="c.json"):
    argv = ["curve", str(folder / "frames"), "--landmarks-dir", str(folder / "landmarks"), "--mask",
            str(folder / "mask.png"), "-o", str(folder / out), "-q", "--workers", "1", *extra]  # fmt: skip
    assert main(argv) == 0
    return json.loads((folder / out).read_text())


@pytest.fixture(scope="module")
def power(tmp_path_factory):
    d = tmp_path_factory.mktemp("power")
    truth = write_sequence(SequenceConfig(frames=32, truth="power:2.5"), d)
    return d, truth, _curve(d, "--plot", str(d / "c.png"))


def _sequence(tmp_path_factory, truth, frames=32, **kw):
    d = tmp_path_factory.mktemp(truth.replace(":", "-"))
    cfg = SequenceConfig(frames=frames, truth=truth)
    if kw:
        cfg = replace(cfg, skin=replace(cfg.skin, **kw))
    write_sequence(cfg, d)
    return d, _curve(d)


def _error(doc, truth):
    x, y = np.array(doc["x"]), np.array(doc["y"])
    return float(np.abs(y - truth_curve(truth)(x)).max())


def test_the_curve_follows_the_known_one(power):
    d, _, doc = power
    assert _error(doc, "power:2.5") < 0.05  # the bound (docs/guide/curve.md: other seeds)
    assert doc["fit"]["name"] == "power" and 2.2 < doc["fit"]["params"]["p"] < 2.8, doc["fit"]
    assert doc["frames"] == 32 and doc["skipped"] == [] and doc["full"] != "0000"
    y = np.array(doc["y"])
    assert np.all(np.diff(y) >= 0) and y[0] == 0 and y[-1] == 1
    assert read_image(d / "c.png").shape[2] == 3


def test_eq6_is_read_back_as_eq6(tmp_path_factory):
    _, doc = _sequence(tmp_path_factory, "theta", seed=3)
    assert _error(doc, "theta") < 0.05 and doc["fit"]["name"] == "theta", doc["fit"]


def test_a_curve_of_no_fitted_family_keeps_its_shape(tmp_path_factory):
    """Two stages and a plateau, which no candidate follows: the table keeps what the samples show
    (the best fit, a power near 1, is 0.15 off the truth at the plateau)."""
    _, doc = _sequence(tmp_path_factory, "two-stage", frames=40, seed=2)
    x = np.array(doc["x"])
    from wrinkles.animate.curve_fit import curve_of

    assert np.abs(curve_of(doc["fit"])(x) - truth_curve("two-stage")(x)).max() > 0.12
    assert _error(doc, "two-stage") < 0.07  # measured 0.046


def test_progress_is_the_known_one_and_monotone(power):
    _, truth, doc = power
    x = np.array(doc["measured"]["x"])
    known = np.array([f.progress for f in truth[1:]])
    assert np.abs(x - known).max() < 0.03  # Eq. 4 on the landmarks, the head's motion taken out
    assert np.all(np.diff(x) >= -0.02)


def test_the_curve_drives_render_and_export(power, demo_face_glb, tmp_path):
    d, _, _ = power
    from wrinkles.demo.build import write_crease_poses

    poses = write_crease_poses(tmp_path, 64)
    out = tmp_path / "r.png"
    argv = ["render", str(demo_face_glb), "--poses", str(poses), "--expression", "surprise", "--size", "64", "-q"]
    assert main([*argv, "--curve", str(d / "c.json"), "-o", str(out)]) == 0
    glb = tmp_path / "e.glb"
    assert (
        main(["export", str(demo_face_glb), "--poses", str(poses), "--curve", str(d / "c.json"), "-o", str(glb), "-q"])
        == 0
    )
    from wrinkles.rig import load_character
    from wrinkles.rig.export import curve_from_extras

    carried = curve_from_extras(load_character(glb))
    assert isinstance(carried, dict) and carried["x"][:3] == json.loads((d / "c.json").read_text())["x"][:3]


def test_frames_and_video_give_the_same_curve(power, tmp_path):
    from wrinkles.io.sequence import open_sequence
    from wrinkles.render.video import write_mp4

    d, _, doc = power
    seq = open_sequence(d / "frames")
    video = tmp_path / "s.mp4"
    write_mp4(video, (f.image for f in seq.frames()), 24, seq.size)
    lm = tmp_path / "landmarks"
    lm.mkdir()
    for i, f in enumerate(sorted((d / "landmarks").iterdir())):
        (lm / f"{i:05d}.json").write_text(f.read_text())  # a video's frames are named by number
    argv = ["curve", str(video), "--landmarks-dir", str(lm), "--mask", str(d / "mask.png"), "-o", str(tmp_path / "v.json"),
            "-q", "--workers", "1"]  # fmt: skip
    assert main(argv) == 0
    other = json.loads((tmp_path / "v.json").read_text())
    assert np.abs(np.array(other["y"]) - np.array(doc["y"])).max() < 0.02  # H.264 at CRF 15, 4:2:0


def test_head_motion_alone_shows_no_wrinkle(tmp_path):
    """A sequence whose creases never come (the truth stays 0 until the last frame): every frame but
    the last reads near 0 though the head moves all along."""
    d = tmp_path
    write_sequence(SequenceConfig(frames=16, truth="power:60"), d)
    doc = _curve(d)
    x, y = np.array(doc["measured"]["x"]), np.array(doc["measured"]["y"])
    assert (x < 0.9).sum() > 8 and y[x < 0.9].max() < 0.1, y  # measured 0.03 at most


def test_bad_sequences_get_one_line(tmp_path, capsys):
    empty = tmp_path / "empty"
    empty.mkdir()
    q = ["-q"]
    one_line_error(capsys, ["curve", str(empty), "-o", str(tmp_path / "c.json"), *q], "no frames")
    one = tmp_path / "one"
    one.mkdir()
    write_png(one / "0000.png", np.zeros((8, 8, 3), np.uint8))
    one_line_error(capsys, ["curve", str(one), "-o", str(tmp_path / "c.json"), *q], "one frame")
    write_png(one / "0001.png", np.zeros((8, 9, 3), np.uint8))
    one_line_error(capsys, ["curve", str(one), "-o", str(tmp_path / "c.json"), *q], "0001.png")
    (tmp_path / "broken.mp4").write_bytes(b"not a video at all" * 10)
    one_line_error(
        capsys, ["curve", str(tmp_path / "broken.mp4"), "-o", str(tmp_path / "c.json"), *q], "cannot be read"
    )
    blank = tmp_path / "blank"
    blank.mkdir()
    for i in range(3):
        write_png(blank / f"{i:04d}.png", np.full((64, 64, 3), 128, np.uint8))
    one_line_error(capsys, ["curve", str(blank), "-o", str(tmp_path / "c.json"), *q], "no face found in frame 0")
    one_line_error(capsys, ["curve", str(blank), "-o", str(blank / "c.json"), *q], "inside the sequence's folder")
    one_line_error(capsys, ["curve", str(tmp_path / "broken.mp4"), "-o", str(tmp_path / "broken.mp4"), *q], "")
    assert not (tmp_path / "c.json").exists()


def test_the_synthetic_progress_holds_and_ramps():
    p = progress(SequenceConfig(frames=10, hold=2))
    assert p[:3].tolist() == [0.0, 0.0, 0.0] and p[-2:].tolist() == [1.0, 1.0] and np.all(np.diff(p) >= 0)


def test_track_writes_every_frames_map_as_a_video_beside_the_frame(power, tmp_path, capsys):
    from wrinkles.io.sequence import open_sequence

    d, _, _ = power
    out = tmp_path / "t.mp4"
    argv = ["track", str(d / "frames"), "--landmarks-dir", str(d / "landmarks"), "--mask", str(d / "mask.png"),
            "--maps", str(tmp_path / "maps"), "--size", "120", "-q", "--workers", "1"]  # fmt: skip
    assert main([*argv, "-o", str(out)]) == 0
    video = open_sequence(out)
    assert video.count == 32 and video.size[1] == 120 and video.size[0] > 2 * 120
    maps = sorted((tmp_path / "maps").iterdir())
    assert len(maps) == 32 and maps[0].name == "0000.png"
    last = read_image(maps[-1]).astype(int)
    assert (np.abs(last - (128, 128, 255)).max(axis=2) > 20).mean() > 0.01  # the creases, at full depth
    assert not list(tmp_path.glob(".t.*"))  # no temporary file left
    one_line_error(capsys, [*argv, "-o", str(tmp_path / "t.avi")], ".mp4")
    one_line_error(capsys, [*argv, "-o", str(d / "frames" / "t.mp4")], "inside the sequence's folder")


def test_each_reference_pose_may_have_its_own_curve(power, demo_face_glb, tmp_path, capsys):
    """A poses file gives brows_up the captured curve and frown Eq. 6: the renderer eases each by its
    own table (transform feedback against NumPy), and the exported glb carries both."""
    from helpers import transform_feedback
    from wrinkles.animate import theta
    from wrinkles.animate.curves import PoseCurves, load_curve
    from wrinkles.demo.build import write_crease_poses
    from wrinkles.render import Renderer, offscreen_context
    from wrinkles.rig import WrinkleRig, load_character, load_poses
    from wrinkles.rig.export import poses_from_extras

    d, _, _ = power
    path = write_crease_poses(tmp_path, 32)
    doc = json.loads(path.read_text())
    doc["reference_poses"][0]["curve"] = str(d / "c.json")
    doc["reference_poses"][1]["curve"] = "theta"
    path.write_text(json.dumps(doc))
    poses = load_poses(path)
    ch = load_character(demo_face_glb)
    rig = WrinkleRig.build(ch, poses)
    captured = load_curve(d / "c.json")
    curves = PoseCurves([captured, theta])
    pose = poses.expression("surprise").resolve(ch, "s")
    want = rig.coefficients(pose, curve=curves)
    assert not np.allclose(want[:, 0], rig.coefficients(pose)[:, 0])  # the captured curve is not Eq. 6
    ctx = offscreen_context()
    maps = [r.read_map() for r in poses.reference_poses]
    with ctx, Renderer(ctx, ch, rig, maps, size=(32, 32), curve=curves) as r:
        ((_, beta),) = transform_feedback(r, pose)
    ctx.release()
    assert np.abs(beta[:, :2] - want).max() < 2e-3
    glb = tmp_path / "e.glb"
    assert main(["export", str(demo_face_glb), "--poses", str(path), "-o", str(glb), "-q"]) == 0
    carried = poses_from_extras(load_character(glb))
    assert (
        carried is not None
        and isinstance(carried.reference_poses[0].curve, dict)
        and carried.reference_poses[1].curve == "theta"
    )
    doc["reference_poses"][0]["curve"] = "wobbly"
    path.write_text(json.dumps(doc))
    one_line_error(
        capsys,
        ["coefficients", str(demo_face_glb), "--poses", str(path), "--expression", "joy"],
        "unknown curve 'wobbly'",
    )


def test_the_skin_under_frame_0s_highlight_is_left_out():
    """specular_weights: a white highlight added to half of a skin-coloured frame takes that half's
    weight to about 0 and leaves the other near 1; a grey frame keeps every weight."""
    from wrinkles.video.measure import specular_weights

    rng = np.random.default_rng(0)
    skin = np.array([0.62, 0.36, 0.26])
    lin = skin * rng.uniform(0.9, 1.1, (96, 128, 1))
    lin[:, 64:] += 0.06  # the flash's white specular on the right half
    from wrinkles.conventions import linear_to_srgb

    frame = (linear_to_srgb(np.clip(lin, 0, 1)) * 255 + 0.5).astype(np.uint8)
    w = specular_weights(frame, np.ones((96, 128), np.float32))
    assert np.median(w[:, :48]) > 0.5 and np.median(w[:, 80:]) < 0.05
    grey = np.repeat(frame.mean(axis=2, keepdims=True).astype(np.uint8), 3, axis=2)
    assert np.all(specular_weights(grey, np.ones((96, 128), np.float32)) == 1)


def test_the_red_channel_reads_shiny_frames_closer(tmp_path_factory):
    """--red: on frames with the realistic camera (its specular lobe, which a crease's walls lose as
    they tilt, bends the luminance's curve), the red channel's table lies closer to the truth."""
    d, lum = _sequence(tmp_path_factory, "theta", frames=32, exposure=0.82, flash_offset_deg=3.0, specular=0.05,
                       noise=0.004, jpeg_quality=90)  # fmt: skip
    red = _curve(d, "--red", out="red.json")
    assert _error(red, "theta") < _error(lum, "theta") - 0.01, (_error(red, "theta"), _error(lum, "theta"))
