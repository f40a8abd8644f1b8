"""`wrinkles fit-pose`: facial bones fitted to landmark motion, on the demo face with a known pose."""

import json

import numpy as np
import pytest

from helpers import one_line_error
from wrinkles.cli import main
from wrinkles.demo import face as F
from wrinkles.io import write_landmarks
from wrinkles.render import Renderer, offscreen_context
from wrinkles.render.uvlandmarks import project
from wrinkles.rig import load_character
from wrinkles.rig.fitting import _sample, similarity, surface_samples
from wrinkles.rig.poses import parse_pose_spec

pytestmark = [pytest.mark.landmarks, pytest.mark.gl]


def test_similarity_recovers_a_known_one():
    rng = np.random.default_rng(0)
    a = rng.normal(size=(20, 2))
    r = np.array([[np.cos(0.3), -np.sin(0.3)], [np.sin(0.3), np.cos(0.3)]])
    s, rr, t = similarity(a, 1.7 * a @ r.T + (3, -2))
    assert s == pytest.approx(1.7) and np.allclose(rr, r) and np.allclose(t, (3, -2))


@pytest.mark.parametrize("expression", ["surprise"])
def test_fit_pose_recovers_a_known_pose_from_its_landmark_motion(tmp_path, demo_face_glb, demo_face_uv, expression):
    """The landmarks projected exactly from the known pose (head turned and shifted a little, as a
    second photo would be): the fitted pose moves them within 20 % of the known motion."""
    glb = demo_face_glb
    ch = load_character(glb)
    uv_doc = json.loads(demo_face_uv.read_text())["uv"]
    uv = np.array([u if u is not None else [np.nan, np.nan] for u in uv_doc])
    verts, bary, found = surface_samples(ch, uv)
    ctx = offscreen_context()
    with Renderer(ctx, ch, None, [], size=(1024, 1024), samples=1) as r:
        r.set_camera(0.0, margin=1.0)
        cam = r.camera
    ctx.release()
    rest = ch.skeleton.rest_pose()
    known = parse_pose_spec(tmp_path, expression, {"pose": F.EXPRESSIONS[expression]}).resolve(ch, expression)
    p0 = _sample(ch, rest, verts[found], bary[found], 0)
    p1 = _sample(ch, known, verts[found], bary[found], 0)
    n_px, e_px = np.full((478, 2), np.nan), np.full((478, 2), np.nan)
    n_px[found] = project(cam, p0, (1024, 1024))
    turn = np.array([[np.cos(0.02), -np.sin(0.02)], [np.sin(0.02), np.cos(0.02)]])
    e_px[found] = 1.01 * (project(cam, p1, (1024, 1024)) - 512) @ turn.T + 512 + (6, -4)  # the head moved
    write_landmarks(tmp_path / "n.json", n_px)
    write_landmarks(tmp_path / "e.json", e_px)
    args = ["fit-pose", str(glb), "--uv-landmarks", str(demo_face_uv), "--neutral", str(tmp_path / "n.json"),
            "--expression", str(tmp_path / "e.json"), "-q", "-o", str(tmp_path / "pose.json")]  # fmt: skip
    assert main(args) == 0
    fitted = parse_pose_spec(tmp_path, "fit", json.loads((tmp_path / "pose.json").read_text())).resolve(ch, "fit")
    true_motion = (p1 - p0)[:, :2]
    fit_motion = (_sample(ch, fitted, verts[found], bary[found], 0) - p0)[:, :2]
    err = np.linalg.norm(fit_motion - true_motion, axis=1).mean() / np.linalg.norm(true_motion, axis=1).mean()
    assert err < 0.2, err


def _true_motion(ch, known, verts, bary):
    rest = ch.skeleton.rest_pose()
    p0 = _sample(ch, rest, verts, bary, 0)
    return p0, (_sample(ch, known, verts, bary, 0) - p0)[:, :2]


@pytest.fixture(scope="module")
def shots(tmp_path_factory, demo_face_glb):
    """The demo face rendered at rest and in three known poses, the second shot turned 3 degrees,
    scaled 3 % and shifted (as a head moves between photos), with the face mesh detected on each:
    ``{name: (png, landmarks json, resolved pose or None)}``."""
    import cv2

    from wrinkles.io import write_png
    from wrinkles.landmarks import detect_landmarks

    d = tmp_path_factory.mktemp("shots")
    ch = load_character(demo_face_glb)
    poses = {"n": None} | {
        e: parse_pose_spec(d, e, {"pose": F.EXPRESSIONS[e]}).resolve(ch, e) for e in ("surprise", "angry", "joy")
    }
    head = cv2.getRotationMatrix2D((512, 512), 3.0, 1.03)
    head[:, 2] += (25, -15)
    out = {}
    ctx = offscreen_context()
    with Renderer(ctx, ch, None, [], size=(1024, 1024), samples=4) as r:
        r.set_camera(0.0, margin=1.0)
        for name, pose in poses.items():
            img = r.render(ch.skeleton.rest_pose() if pose is None else pose)
            if pose is not None:
                img = cv2.warpAffine(img, head, (1024, 1024), borderValue=(30, 30, 35))
            write_png(d / f"{name}.png", img)
            write_landmarks(d / f"{name}.json", detect_landmarks(img).points)
            out[name] = (str(d / f"{name}.png"), str(d / f"{name}.json"), pose)
    ctx.release()
    return out


@pytest.mark.parametrize("expression", ["surprise", "angry", "joy"])
def test_fit_pose_on_detected_landmarks_of_renders(tmp_path, demo_face_glb, demo_face_uv, shots, expression):
    """Detected on renders of the rest pose and a known pose (the head moved), fitted through the CLI
    with the photos: the fitted pose moves the landmark points within 20 % of the known motion.

    Without the photos (the detected points as they are) the same fit is off by 87 to 267 %
    (`benchmarks/fit_pose.py`): the detector's points slide over the skin; with them fit-pose tracks
    the points by optical flow."""
    import cv2

    ch = load_character(demo_face_glb)
    uv_doc = json.loads(demo_face_uv.read_text())["uv"]
    uv = np.array([u if u is not None else [np.nan, np.nan] for u in uv_doc])
    verts, bary, found = surface_samples(ch, uv)
    (n_png, n_json, _), (e_png, e_json, known) = shots["n"], shots[expression]
    preview = ["--preview", str(tmp_path / "preview.png")] if expression == "surprise" else []
    args = ["fit-pose", str(demo_face_glb), "--uv-landmarks", str(demo_face_uv), "--neutral", n_json,
            "--expression", e_json, "--neutral-photo", n_png, "--expression-photo", e_png, "-q",
            "-o", str(tmp_path / "pose.json"), *preview]  # fmt: skip
    assert main(args) == 0
    fitted = parse_pose_spec(tmp_path, "fit", json.loads((tmp_path / "pose.json").read_text())).resolve(ch, "fit")
    p0, true_motion = _true_motion(ch, known, verts[found], bary[found])
    fit_motion = (_sample(ch, fitted, verts[found], bary[found], 0) - p0)[:, :2]
    err = np.linalg.norm(fit_motion - true_motion, axis=1).mean() / np.linalg.norm(true_motion, axis=1).mean()
    assert err < 0.2, err
    if preview:
        img = cv2.imread(str(tmp_path / "preview.png"))
        assert img.shape[0] == 640 and img.shape[1] > 1280  # two panels, before and after
        assert not np.array_equal(img[:, :640], img[:, -640:])


def test_fit_pose_bad_inputs(tmp_path, capsys, demo_face_glb):
    glb = demo_face_glb
    (tmp_path / "uv.json").write_text(json.dumps({"uv": [[0.5, 0.5]] * 10}))
    write_landmarks(tmp_path / "n.json", np.random.default_rng(1).uniform(0, 100, (10, 2)))
    write_landmarks(tmp_path / "e.json", np.random.default_rng(2).uniform(0, 100, (12, 2)))
    base = [
        "fit-pose",
        str(glb),
        "--uv-landmarks",
        str(tmp_path / "uv.json"),
        "--neutral",
        str(tmp_path / "n.json"),
        "-q",
    ]
    one_line_error(
        capsys, [*base, "--expression", str(tmp_path / "e.json"), "-o", str(tmp_path / "p.json")], "different lengths"
    )
    one_line_error(capsys, [*base, "--expression", str(tmp_path / "n.json"), "--bones", "tail", "-o", str(tmp_path / "p.json")],
                   "no bone 'tail'")  # fmt: skip
    one_line_error(capsys, [*base, "--expression", str(tmp_path / "n.json"), "--neutral-photo", str(tmp_path / "x.png"),
                            "-o", str(tmp_path / "p.json")], "--neutral-photo and --expression-photo")  # fmt: skip
    assert not (tmp_path / "p.json").exists()


def test_the_default_bones_are_the_face_s_without_its_eyeballs(data):
    from helpers import ROCKETBOX
    from wrinkles.rig.fitting import face_bones

    ch = load_character(data(*ROCKETBOX))
    bones = {ch.skeleton.names[j] for k, p in enumerate(ch.primitives)
             for j in face_bones(ch, ch.find_head(), np.arange(len(p.positions)), k)}  # fmt: skip
    assert "Bip01 MJaw" in bones and "Bip01 LEyeBlinkTop" in bones and "Bip01 RInnerEyebrow" in bones
    assert "Bip01 LEye" not in bones and "Bip01 REye" not in bones
