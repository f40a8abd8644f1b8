"""The whole chain, CLI only, on the two real morph-target faces as they arrive (issue 34, items 6
and 7): the Rocketbox facial avatar (175 targets and 28 facial bones) with FRL London 136's smile,
and the ICT FaceKit head (7 targets, no skeleton): uv-landmarks, poses, export (the Khronos
validator), render and web; and the demo face's ARKit rig in the browser against the desktop."""

import json
import re
from pathlib import Path

import numpy as np
import pytest

from helpers import chromium, open_page, validate
from wrinkles.cli import main
from wrinkles.io import read_image
from wrinkles.rig.morph_fit import arkit_name

pytestmark = [pytest.mark.slow, pytest.mark.landmarks, pytest.mark.gl]
FACIAL = ("rocketbox_face_rig", "Female_Adult_01_facial.glb")
ICT = ("ict_facekit", "ict_face_morphs.glb")
FRL = "frl_london_neutral_smiling"
SIZE = 320


def _chain(out: Path, glb: Path, pair: tuple[Path, Path], extra=()) -> Path:
    assert main(["uv-landmarks", str(glb), "-o", str(out / "uv.json"), "-q"]) == 0
    assert main(["poses", str(glb), "--uv-landmarks", str(out / "uv.json"), "--pair", "smile", *map(str, pair),
                 "-o", str(out / "poses.json"), "-q", *extra]) == 0  # fmt: skip
    assert main(["export", str(glb), "--poses", str(out / "poses.json"), "-o", str(out / "face.glb"), "-q"]) == 0
    assert main(["web", str(out / "face.glb"), "-o", str(out / "face.html"), "-q"]) == 0
    return out / "face.glb"


def _render(glb: Path, out: Path, *args) -> np.ndarray:
    path = out / f"r{len(list(out.glob('r*.png')))}.png"
    assert main(["render", str(glb), "--size", str(SIZE), "-q", *args, "-o", str(path)]) == 0
    return read_image(path).astype(int)


@pytest.fixture(scope="module")
def facial(tmp_path_factory, data):
    out = tmp_path_factory.mktemp("facial")
    glb = _chain(out, data(*FACIAL), (data(FRL, "136_03.jpg"), data(FRL, "136_08.jpg")))
    return out, glb


@pytest.fixture(scope="module")
def data():
    from conftest import shared_data

    return shared_data


def test_the_fitted_smile_of_the_facial_avatar_is_a_smile_on_both_sides(facial):
    out, _ = facial
    ref = json.loads((out / "poses.json").read_text())["reference_poses"][0]
    weights = ref["morphs"]
    assert ref["pose"], "the facial bones are fitted too"
    assert all(arkit_name(n) for n in weights), "the default targets: the ARKit family only"
    top = sorted(weights, key=lambda n: -weights[n])[:4]
    smile = re.compile(r"(mouthSmile|mouthDimple|cheekSquint)(Left|Right)$")
    assert all(smile.search(arkit_name(n)) for n in top), top
    assert {arkit_name(n).endswith("Left") for n in top} == {True, False}, top  # both sides
    assert all(0.0 <= w <= 1.0 for w in weights.values())


def test_the_facial_avatar_chain_exports_a_valid_glb_that_smiles_and_wrinkles(facial):
    out, glb = facial
    issues = validate(glb)
    assert issues["numErrors"] == 0, [m for m in issues["messages"] if m["severity"] == 0][:3]
    off = _render(glb, out, "--expression", "smile", "--no-wrinkles")
    on = _render(glb, out, "--expression", "smile")
    diff = np.abs(on - off).max(axis=2) > 6
    assert diff.sum() > 100  # the wrinkles show
    ys = np.nonzero(diff)[0]
    face = np.abs(off - off[0, 0]).max(axis=2) > 2
    rows = np.flatnonzero(face.any(axis=1))
    assert np.median(ys) > rows.min() + 0.25 * (rows.max() - rows.min())  # below the forehead: the smile's


def test_the_facial_avatar_plays_in_the_browser_as_on_the_desktop(facial):
    out, glb = facial
    off = _render(glb, out, "--expression", "smile", "--no-wrinkles", "--size", "384")
    on = _render(glb, out, "--expression", "smile", "--size", "384")
    with chromium() as b:
        (w_on, w_off), logs, api, _ = open_page(
            b, (out / "face.html").as_uri() + "?size=384&expression=smile&strength=1", ({"wrinkles": False},)
        )
    assert logs == [] and api["error"] is None
    web = np.abs(w_on - w_off).max(axis=2) > 8
    desk = np.abs(on - off).max(axis=2) > 8
    assert web.sum() > 100
    assert (web & desk).sum() / max((web | desk).sum(), 1) > 0.25  # three.js's lights are not the desktop's


def test_the_ict_head_chain_runs_on_its_morph_targets_alone(tmp_path, data, capsys):
    glb = _chain(tmp_path, data(*ICT), (data(FRL, "136_03.jpg"), data(FRL, "136_08.jpg")))
    ref = json.loads((tmp_path / "poses.json").read_text())["reference_poses"][0]
    assert ref["pose"] == {} and set(ref["morphs"]) <= {
        "browDown_L", "browDown_R", "browInnerUp_L", "browInnerUp_R", "browOuterUp_L", "browOuterUp_R", "jawOpen",
    }  # fmt: skip
    assert validate(glb)["numErrors"] == 0
    capsys.readouterr()
    assert main(["info", str(glb), "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["morph_targets"]["generic_neutral_mesh"][-1] == "jawOpen"
    img = _render(glb, tmp_path, "--expression", "smile")
    assert (np.abs(img - img[0, 0]).max(axis=2) > 10).mean() > 0.1  # the head is drawn


def test_the_demo_faces_arkit_rig_wrinkles_in_the_browser_where_the_desktop_does(demo_out, tmp_path):
    glb = demo_out / "demo-face-arkit.glb"
    desk = _render(glb, tmp_path, "--expression", "surprise", "--view", "influence", "--size", "384")
    with chromium() as b:
        (on, off, infl), logs, api, _ = open_page(
            b, (demo_out / "face-arkit.html").as_uri() + "?size=384&expression=surprise&strength=1",
            ({"wrinkles": False}, {"wrinkles": True, "view": "influence"}),
        )  # fmt: skip
        (joy,), _, _, _ = open_page(
            b, (demo_out / "face-arkit.html").as_uri() + "?size=384&expression=joy&strength=1&view=influence"
        )
    assert logs == [] and api["error"] is None
    red = lambda a: (a[..., 0] > 150) & (a[..., 1] < 100)  # noqa: E731
    assert red(desk).sum() > 300
    assert (red(infl) & red(desk)).sum() / (red(infl) | red(desk)).sum() > 0.8
    assert (np.abs(on - off).max(axis=2) > 8).sum() > 200  # the forehead wrinkles
    assert red(joy).sum() == 0  # a smile lifts the eyelids, but it uses none of the brows' targets


def test_fit_pose_recovers_known_morph_weights_on_the_demo_faces_arkit_rig(tmp_path):
    """Ground truth: the demo face's ARKit rig rendered in a known expression (the second shot turned
    3 degrees, scaled 3 % and shifted), the face mesh detected and tracked, the weights fitted with
    the CLI (no bone): they are the true ones (benchmarks/morph_fit.py does every expression)."""
    import cv2

    from wrinkles.demo import face as F
    from wrinkles.demo.arkit import arkit_targets
    from wrinkles.demo.build import write_face
    from wrinkles.io import write_landmarks, write_png
    from wrinkles.landmarks import detect_landmarks
    from wrinkles.render import Renderer, offscreen_context
    from wrinkles.rig import load_character

    glb = write_face(tmp_path, targets=arkit_targets(load_character(write_face(tmp_path))))
    ch = load_character(glb)
    truth = F.ARKIT_EXPRESSIONS["joy"]
    pose = ch.skeleton.rest_pose()
    for t, w in truth.items():
        pose.set_morph(t, w)
    ctx = offscreen_context()
    with Renderer(ctx, ch, None, [], size=(1024, 1024), samples=4) as r:
        r.set_camera(0.0, margin=1.0)
        neutral, smile = r.render(ch.skeleton.rest_pose()), r.render(pose)
    ctx.release()
    head = cv2.getRotationMatrix2D((512, 512), 3.0, 1.03)
    head[:, 2] += (25, -15)
    smile = cv2.warpAffine(smile, head, (1024, 1024), borderValue=(30, 30, 35))
    for name, img in (("n", neutral), ("e", smile)):
        write_png(tmp_path / f"{name}.png", img)
        write_landmarks(tmp_path / f"{name}.json", detect_landmarks(img).points)
    assert main(["uv-landmarks", str(glb), "-o", str(tmp_path / "uv.json"), "-q"]) == 0
    assert main(["fit-pose", str(glb), "--uv-landmarks", str(tmp_path / "uv.json"), "--neutral", str(tmp_path / "n.json"),
                 "--expression", str(tmp_path / "e.json"), "--neutral-photo", str(tmp_path / "n.png"),
                 "--expression-photo", str(tmp_path / "e.png"), "--bones", "none", "-o", str(tmp_path / "fit.json"),
                 "-q"]) == 0  # fmt: skip
    fit = json.loads((tmp_path / "fit.json").read_text())
    assert fit["pose"] == {}
    err = [abs(fit["morphs"].get(t, 0.0) - truth.get(t, 0.0)) for t in F.ARKIT_TARGETS]
    assert np.mean(err) < 0.05 and max(err) < 0.25, fit["morphs"]
