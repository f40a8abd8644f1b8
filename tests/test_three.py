"""The three.js module in a browser: ``js/examples/basic.html`` served over localhost (three.js from
the pinned npm install), in Debian's headless Chromium on SwiftShader, with the glbs ``wrinkles
export`` writes; drawn with the desktop renderer's camera, so that the two can be compared."""

from __future__ import annotations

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
