"""The demo's real chain (demo-data/real-chain.sh, run by `make demo`): FRL 136's smile onto the
Rocketbox rig with the CLI alone, from the files the repository vendors."""

import json
import subprocess
import sys
from pathlib import Path

import cv2
import numpy as np
import pytest

from helpers import validate
from wrinkles.io import read_image, read_normal_map

pytestmark = [pytest.mark.slow, pytest.mark.landmarks, pytest.mark.gl]
SCRIPT = Path(__file__).resolve().parents[1] / "demo-data" / "real-chain.sh"


@pytest.fixture(scope="module")
def real(tmp_path_factory):
    out = tmp_path_factory.mktemp("real")
    r = subprocess.run(["bash", str(SCRIPT), str(out), sys.executable], capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stderr[-2000:]
    return out


def test_the_real_chain_writes_a_valid_glb_that_wrinkles(real):
    doc = json.loads((real / "poses.json").read_text())
    assert [p["name"] for p in doc["reference_poses"]] == ["smile"]
    assert sorted(doc["expressions"]) == ["smile", "smile_half"]
    issues = validate(real / "rb-smile.glb")
    assert issues["numErrors"] == 0 and "ACCESSOR_JOINTS_USED_ZERO_WEIGHT" not in [
        m["code"] for m in issues["messages"]
    ]
    m = read_normal_map(real / "smile.png")
    tilt = np.degrees(np.arccos(np.clip(m[..., 2], -1, 1)))
    assert tilt.max() > 5 and np.mean(tilt > 0.5) < 0.2  # wrinkles in the face's UV region only
    for name in ("smile", "smile_half", "smile-close"):
        on = read_image(real / f"render-{name}.png").astype(int)
        off = read_image(real / f"render-{name}-no-wrinkles.png").astype(int)
        assert (np.abs(on - off).max(axis=2) > 3).sum() > 50, name  # the wrinkles show
    a = np.abs(
        read_image(real / "render-smile.png").astype(int) - read_image(real / "render-smile_half.png").astype(int)
    )
    assert a.max() > 0  # the half smile is another pose
    infl = read_image(real / "render-smile-influence.png").astype(int)
    assert ((infl[..., 0] > 150) & (infl[..., 1] < 100)).sum() > 500  # the smile's influence, red
    fig = read_image(real / "figure.png")
    assert fig.shape[1] > 6 * fig.shape[0]  # seven panels side by side


def test_fit_pose_alone_gives_the_pose_that_poses_fitted(real):
    """`fit-pose` on the landmarks `acquire --intermediates` wrote, with the photos, fits what `poses`
    fitted in memory (the landmark files keep every digit: the optical flow that tracks them turns a
    0.0001 px change into a tenth of a pixel), and draws its preview."""
    alone = json.loads((real / "smile-pose.json").read_text())["pose"]
    chained = json.loads((real / "poses.json").read_text())["reference_poses"][0]["pose"]
    assert sorted(alone) == sorted(chained)
    size = max(np.abs(v["offset"]).max() for v in chained.values())
    for bone, v in chained.items():
        assert np.allclose(alone[bone]["offset"], v["offset"], atol=1e-3 * size), bone
    prev = read_image(real / "fit-pose.png")
    assert prev.shape[1] > 2 * prev.shape[0]  # before and after


def test_the_real_character_wrinkles_in_its_browser_viewer(real):
    from helpers import chromium, open_page

    page = (real / "viewer.html").as_uri()
    with chromium() as browser:
        (on, off), logs, api, message = open_page(browser, page + "?expression=smile&size=256", ({"wrinkles": False},))
    assert logs == [] and api["error"] is None and message == ""
    assert (np.abs(on - off).max(axis=2) > 8).sum() > 50  # the smile's wrinkles show


def test_the_real_character_wrinkles_in_three_js(real, tmp_path):
    """The real chain's glb in the three.js module's example page, with the desktop renderer's camera:
    the smile's wrinkles show, inside the face, about where the desktop draws them; no console error."""
    import shutil

    from helpers import chromium, desktop_camera, page_states, serve
    from wrinkles.cli import main

    shutil.copy(real / "rb-smile.glb", tmp_path / "rb.glb")
    states = [{"expression": "smile"}, {"expression": "smile", "enabled": False}]
    with chromium() as browser, serve(tmp_path) as base:
        (on, off), logs, facts = page_states(browser, base, "rb.glb", desktop_camera(tmp_path / "rb.glb"), states)
    assert logs == [] and facts["error"] is None and facts["wrinkles"]
    three = np.abs(on - off).max(axis=2) > 8
    out = {}
    for name, extra in (("on", []), ("off", ["--no-wrinkles"])):
        out[name] = tmp_path / f"desk-{name}.png"
        assert (
            main(
                [
                    "render",
                    str(tmp_path / "rb.glb"),
                    "--size",
                    "384",
                    "--expression",
                    "smile",
                    "-q",
                    *extra,
                    "-o",
                    str(out[name]),
                ]
            )
            == 0
        )
    d_on, d_off = (read_image(out[k]).astype(int) for k in ("on", "off"))
    desk = np.abs(d_on - d_off).max(axis=2) > 8
    background = np.abs(d_off - d_off[0, 0]).max(axis=2) <= 2
    assert three.sum() > 50 and (three & background).sum() < 0.02 * three.sum()
    near = cv2.dilate(desk.astype(np.uint8), np.ones((9, 9), np.uint8)).astype(bool)  # two lightings, two rasterizers
    assert (three & near).sum() > 0.6 * three.sum(), ((three & near).sum(), three.sum())
