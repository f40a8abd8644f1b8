"""The three.js module in a browser: ``js/examples/basic.html`` served over localhost (three.js from
the pinned npm install), in Debian's headless Chromium on SwiftShader, with the glbs ``wrinkles
export`` writes; drawn with the desktop renderer's camera, so that the two can be compared."""

from __future__ import annotations

import json
import shutil

import numpy as np
import pytest

from helpers import chromium, desktop_camera, page_states, serve
from wrinkles.cli import main
from wrinkles.io import read_image

pytestmark = [pytest.mark.gl, pytest.mark.slow]
SIZE = 384


def desktop(tmp_path, glb, *args):
    out = tmp_path / f"desk-{len(list(tmp_path.iterdir()))}.png"
    assert main(["render", str(glb), "--size", str(SIZE), "-q", *args, "-o", str(out)]) == 0
    return read_image(out).astype(int)


@pytest.fixture(scope="module")
def browser():
    with chromium() as b:
        yield b


@pytest.fixture(scope="module")
def demo(browser, demo_face_exported, tmp_path_factory):
    """The exported demo face: surprise with wrinkles, without, the influence view, and its
    animation at its start and at its expression frame."""
    d = tmp_path_factory.mktemp("three")
    shutil.copy(demo_face_exported[2], d / "face.glb")
    states = [
        {"expression": "surprise", "amount": 1},
        {"expression": "surprise", "amount": 1, "enabled": False},
        {"expression": "surprise", "amount": 1, "view": "influence"},
        {"animation": "surprise", "time": 0.0},
        {"animation": "surprise", "time": 0.0, "enabled": False},
        {"animation": "surprise", "time": 0.5},
        {"animation": "surprise", "time": 0.5, "enabled": False},
    ]
    with serve(d) as base:
        return page_states(browser, base, "face.glb", desktop_camera(d / "face.glb"), states)


def test_the_example_loads_the_exported_face_with_no_console_error(demo):
    images, logs, facts = demo
    assert logs == [] and facts["error"] is None and facts["wrinkles"]
    assert "surprise" in facts["expressions"] and "surprise" in facts["animations"]
    assert (np.abs(images[0] - images[0][0, 0]).max(axis=2) > 10).mean() > 0.1  # a face, not a blank canvas


def test_the_wrinkles_lie_inside_the_face_where_the_desktop_draws_them(demo, demo_face_exported, tmp_path):
    (on, off, *_), _, _ = demo
    glb = demo_face_exported[2]
    d_on, d_off = (
        desktop(tmp_path, glb, "--expression", "surprise"),
        desktop(tmp_path, glb, "--expression", "surprise", "--no-wrinkles"),
    )
    background = np.abs(d_off - d_off[0, 0]).max(axis=2) <= 2  # the desktop's silhouette of the face
    three_diff = np.abs(on - off).max(axis=2) > 8
    desk_diff = np.abs(d_on - d_off).max(axis=2) > 8
    assert three_diff.sum() > 200
    assert (three_diff & background).sum() < 0.01 * three_diff.sum()  # inside the face
    rows = np.flatnonzero(~background.all(axis=1))
    assert np.median(np.nonzero(three_diff)[0]) < rows.min() + 0.45 * (rows.max() - rows.min())  # the forehead
    overlap = (three_diff & desk_diff).sum() / max((three_diff | desk_diff).sum(), 1)
    assert overlap > 0.4, overlap


def test_the_influence_view_is_red_where_the_desktop_renderers_is(demo, demo_face_exported, tmp_path):
    img = demo[0][2]
    ref = desktop(tmp_path, demo_face_exported[2], "--expression", "surprise", "--view", "influence")
    red = lambda a: (a[..., 0] > 120) & (a[..., 1] < 90) & (a[..., 0] > 1.6 * a[..., 2])  # noqa: E731
    assert red(ref).sum() > 300
    assert (red(img) & red(ref)).sum() / (red(img) | red(ref)).sum() > 0.6


def test_the_glbs_own_animation_brings_the_wrinkles_on_and_off(demo):
    """The exported clip (rest, expression, rest over 1 s) played by an AnimationMixer: at its start
    the wrinkles change nothing, at its expression frame they show; only update() is called."""
    start, start_off, peak, peak_off = demo[0][3:7]
    assert (np.abs(start - start_off).max(axis=2) > 8).sum() == 0
    assert (np.abs(peak - peak_off).max(axis=2) > 8).sum() > 200


def _break_extras(src, dst, change):
    """A copy of the glb ``src`` whose JSON chunk's ``extras.wrinkles`` went through ``change``."""
    import struct

    data = src.read_bytes()
    n = struct.unpack_from("<I", data, 12)[0]
    doc = json.loads(data[20 : 20 + n])
    change(doc["extras"]["wrinkles"])
    text = json.dumps(doc).encode()
    text += b" " * (-len(text) % 4)
    rest = data[20 + n :]
    dst.write_bytes(
        struct.pack("<4sII", b"glTF", 2, 20 + len(text) + len(rest))
        + struct.pack("<I4s", len(text), b"JSON")
        + text
        + rest
    )


def test_a_glb_without_wrinkles_loads_as_it_is_and_malformed_extras_warn_once(browser, demo_face_exported, tmp_path):
    """No extras.wrinkles: the plugin does nothing, userData.wrinkles is undefined. Malformed extras:
    one console warning naming the problem, and the scene loads without wrinkles."""
    shutil.copy(demo_face_exported[1], tmp_path / "plain.glb")  # the demo face before export
    _break_extras(
        demo_face_exported[2], tmp_path / "bad.glb", lambda w: w["reference_poses"][0]["wrinkle_map"].update(image=99)
    )
    with serve(tmp_path) as base:
        plain, logs, facts = page_states(browser, base, "plain.glb", "", [{}])
        assert (np.abs(plain[0] - plain[0][0, 0]).max(axis=2) > 10).mean() > 0.05
        assert logs == [] and facts["error"] is None and facts["wrinkles"] is False
        bad, logs, facts = page_states(browser, base, "bad.glb", "", [{}])
    assert facts["error"] is None and facts["wrinkles"] is False
    assert len(logs) == 1 and "warning" in logs[0] and "wrinkle_map has no valid image index" in logs[0], logs
    assert (np.abs(bad[0] - bad[0][0, 0]).max(axis=2) > 10).mean() > 0.05  # the face is drawn


def test_four_reference_poses_two_to_a_texture(browser, demo_face_exported, tmp_path):
    """Four reference poses, the third and fourth in the second packed texture: poses 1 and 4 both
    brows-up (the forehead map), 2 and 3 both frown. The surprise then lights the forehead map twice
    (poses 1 and 4): the page compiles, draws with no error, and its wrinkles are stronger there than
    with two poses."""
    d, plain, two = demo_face_exported
    doc = json.loads((d / "poses.json").read_text())
    brows, frown = doc["reference_poses"]
    for key in ("wrinkle_map",):
        brows[key], frown[key] = str(d / brows[key]), str(d / frown[key])
    doc["reference_poses"] = [brows, frown, {**frown, "name": "frown_2"}, {**brows, "name": "brows_up_2"}]
    (tmp_path / "poses4.json").write_text(json.dumps(doc))
    assert (
        main(["export", str(plain), "--poses", str(tmp_path / "poses4.json"), "-q", "-o", str(tmp_path / "four.glb")])
        == 0
    )
    shutil.copy(two, tmp_path / "two.glb")
    states = [{"expression": "surprise"}, {"expression": "surprise", "enabled": False}]
    with serve(tmp_path) as base:
        (on4, off4), logs4, facts4 = page_states(
            browser, base, "four.glb", desktop_camera(tmp_path / "two.glb"), states
        )
        (on2, off2), _, _ = page_states(browser, base, "two.glb", desktop_camera(tmp_path / "two.glb"), states)
    assert logs4 == [] and facts4["error"] is None and facts4["wrinkles"]
    assert np.array_equal(off4, off2)  # the same pose, no wrinkles: the same picture
    d4, d2 = np.abs(on4 - off4).sum(), np.abs(on2 - off2).sum()
    assert d4 > 1.2 * d2, (d4, d2)
