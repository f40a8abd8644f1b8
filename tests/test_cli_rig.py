"""`wrinkles info` and `wrinkles coefficients`, and their bad inputs."""

import json

import numpy as np
import pytest

from gltf_builder import Builder, two_bone_strip
from helpers import ROCKETBOX, one_line_error, poses_file
from wrinkles.cli import main


def test_info_json_counts(data, capsys):
    assert main(["info", str(data(*ROCKETBOX)), "--json"]) == 0
    info = json.loads(capsys.readouterr().out)
    assert {k: info[k] for k in ("vertices", "triangles", "joints", "skins", "animations")} == {
        "vertices": 5438,
        "triangles": 8732,
        "joints": 80,
        "skins": 1,
        "animations": 0,
    }
    assert "Bip01 Head" in info["joint_names"] and info["materials"] and info["bounding_box"]


def test_info_text(data, capsys):
    assert main(["info", str(data("khronos_skinned", "Fox", "Fox.glb"))]) == 0
    out = capsys.readouterr().out
    assert "vertices 1728" in out and "Survey" in out


def test_info_counts_each_mesh_once(tmp_path, capsys):
    b = two_bone_strip()
    b.node(name="second instance", mesh=0, skin=0)
    b.doc["scenes"][0]["nodes"].append(3)
    assert main(["info", str(b.write_glb(tmp_path / "two.glb")), "--json"]) == 0
    info = json.loads(capsys.readouterr().out)
    assert info["vertices"] == 6 and info["triangles"] == 4


def test_coefficients_json_and_npy(data, tmp_path, capsys):
    poses = poses_file(tmp_path)
    args = ["coefficients", str(data(*ROCKETBOX)), "--poses", str(poses), "--expression", "surprise"]
    assert main([*args, "--json"]) == 0
    res = json.loads(capsys.readouterr().out)
    brows = res["reference_poses"][0]
    assert brows["name"] == "brows_up" and brows["vertices_above_0.1"] > 20
    assert brows["alpha"]["Bip01 LInnerEyebrow"] == pytest.approx(0.5, abs=1e-5)
    assert res["reference_poses"][1]["vertices_above_0.1"] == 0
    assert main([*args, "-o", str(tmp_path / "alpha.npy")]) == 0
    a = np.load(tmp_path / "alpha.npy")
    assert a.shape == (2, 80) and a.dtype == np.float32 and a.max() == pytest.approx(0.5, abs=1e-5)
    assert main(args) == 0
    assert "brows_up" in capsys.readouterr().out


def test_coefficients_from_a_pose_file_and_an_animation(data, tmp_path, capsys):
    poses = poses_file(tmp_path)
    (tmp_path / "pose.json").write_text(json.dumps({"Bip01 LInnerEyebrow": {"offset": [0.008, 0, 0]}}))
    assert (
        main(
            [
                "coefficients",
                str(data(*ROCKETBOX)),
                "--poses",
                str(poses),
                "--pose",
                str(tmp_path / "pose.json"),
                "--json",
            ]
        )
        == 0
    )
    res = json.loads(capsys.readouterr().out)
    assert res["reference_poses"][0]["alpha"] == {"Bip01 LInnerEyebrow": pytest.approx(1.0)}
    fox_poses = poses_file(
        tmp_path, refs=[{"name": "s", "wrinkle_map": "forehead.png", "animation": "Survey", "time": 1.0}]
    )
    assert (
        main(
            [
                "coefficients",
                str(data("khronos_skinned", "Fox", "Fox.glb")),
                "--poses",
                str(fox_poses),
                "--animation",
                "Survey",
                "--time",
                "1.0",
                "--json",
            ]
        )
        == 0
    )
    res = json.loads(capsys.readouterr().out)
    assert max(res["reference_poses"][0]["alpha"].values()) == pytest.approx(1.0)


def test_bad_inputs(data, tmp_path, capsys):
    poses = poses_file(tmp_path)
    rb = str(data(*ROCKETBOX))
    (tmp_path / "x.glb").write_text("hello")
    one_line_error(capsys, ["info", str(tmp_path / "x.glb")], "not a glTF file")
    glb = (data(*ROCKETBOX)).read_bytes()
    (tmp_path / "t.glb").write_bytes(glb[: len(glb) // 2])
    one_line_error(capsys, ["info", str(tmp_path / "t.glb")], "truncated")
    b = Builder()
    b.doc["meshes"].append({"primitives": [{"attributes": {"POSITION": b.accessor(np.eye(3, dtype=np.float32))}}]})
    b.node(name="m", mesh=0)
    b.doc["scenes"][0]["nodes"] = [0]
    b.write_glb(tmp_path / "noskin.glb")
    one_line_error(
        capsys,
        ["coefficients", str(tmp_path / "noskin.glb"), "--poses", str(poses), "--expression", "x"],
        "no skinned mesh",
    )
    one_line_error(
        capsys, ["coefficients", rb, "--poses", str(poses), "--expression", "joy"], "unknown expression 'joy'"
    )
    one_line_error(capsys, ["coefficients", rb, "--poses", str(poses), "--animation", "Walk"], "needs --time")
    one_line_error(
        capsys,
        ["coefficients", rb, "--poses", str(poses), "--expression", "surprise", "--head-bone", "Bip01 Hat"],
        "no joint named 'Bip01 Hat'",
    )
    one_line_error(
        capsys,
        ["coefficients", rb, "--poses", str(poses), "--expression", "surprise", "--curve", "wiggly"],
        "unknown curve",
    )
    one_line_error(
        capsys,
        ["coefficients", rb, "--poses", str(poses), "--expression", "surprise", "-o", str(poses)],
        "unknown extension",
    )
    (tmp_path / "bad.json").write_text("{")
    one_line_error(
        capsys, ["coefficients", rb, "--poses", str(tmp_path / "bad.json"), "--expression", "s"], "malformed JSON"
    )


@pytest.mark.slow
def test_a_closed_stdout_ends_quietly(data):
    import subprocess
    import sys

    cmd = f"{sys.executable} -m wrinkles info {data(*ROCKETBOX)} --json | head -c 10"
    r = subprocess.run(["bash", "-o", "pipefail", "-c", cmd], capture_output=True, text=True, timeout=60)
    assert r.returncode == 0 and r.stdout == '{\n  "file"' and r.stderr == "", r.stderr
