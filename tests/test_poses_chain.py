"""The chain on a real pair and a real rig, with the CLI alone: uv-landmarks, poses, export, render."""

import json

import numpy as np
import pytest

from helpers import ROCKETBOX
from wrinkles.cli import main
from wrinkles.io import read_image, read_normal_map

pytestmark = [pytest.mark.slow, pytest.mark.landmarks, pytest.mark.gl]


def test_frl_136s_smile_onto_rocketbox(data, tmp_path):
    rb = str(data(*ROCKETBOX))
    frl = data("frl_london_neutral_smiling")
    assert main(["uv-landmarks", rb, "-q", "-o", str(tmp_path / "uv.json")]) == 0
    poses = tmp_path / "poses.json"
    argv = ["poses", rb, "--uv-landmarks", str(tmp_path / "uv.json"), "--pair", "smile", str(frl / "136_03.jpg"),
            str(frl / "136_08.jpg"), "-q", "-o", str(poses)]  # fmt: skip
    assert main(argv) == 0
    doc = json.loads(poses.read_text())
    assert [r["name"] for r in doc["reference_poses"]] == ["smile"] and sorted(doc["expressions"]) == [
        "smile",
        "smile_half",
    ]
    half, full = doc["expressions"]["smile_half"]["pose"], doc["expressions"]["smile"]["pose"]
    bone = next(b for b in full if "offset" in full[b])
    assert np.allclose(np.array(half[bone]["offset"]) * 2, full[bone]["offset"])
    m = read_normal_map(tmp_path / "smile.png")
    tilt = np.degrees(np.arccos(np.clip(m[..., 2], -1, 1)))
    assert tilt.max() > 5 and np.mean(tilt > 0.5) < 0.2  # wrinkles in the face's UV region, flat elsewhere
    out = tmp_path / "rb-smile.glb"
    assert main(["export", rb, "--poses", str(poses), "-q", "-o", str(out)]) == 0
    on, off = tmp_path / "on.png", tmp_path / "off.png"
    assert main(["render", str(out), "--expression", "smile", "--size", "256", "-q", "-o", str(on)]) == 0
    assert (
        main(["render", str(out), "--expression", "smile", "--no-wrinkles", "--size", "256", "-q", "-o", str(off)]) == 0
    )
    diff = np.abs(read_image(on).astype(int) - read_image(off).astype(int)).max(axis=2)
    assert (diff > 3).sum() > 50  # the wrinkles show on the render
