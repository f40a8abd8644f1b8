"""`wrinkles export`: one glb with the maps and poses, valid by the Khronos validator, read alone."""

import json

import numpy as np
import pytest

from helpers import ROCKETBOX, one_line_error, poses_file, validate
from wrinkles.cli import main
from wrinkles.demo import face as F
from wrinkles.io import read_image, write_normal_map

pytestmark = pytest.mark.gl


@pytest.fixture(scope="module")
def face(demo_face_exported):
    return demo_face_exported


def test_the_exported_glb_is_valid_gltf(face):
    issues = validate(face[2])
    codes = [m["code"] for m in issues["messages"]]
    assert issues["numErrors"] == 0, issues["messages"][:5]
    assert "ACCESSOR_JOINTS_USED_ZERO_WEIGHT" not in codes


@pytest.mark.slow
def test_the_exported_glb_renders_as_the_glb_and_its_poses_file(face, tmp_path):
    d, glb, out = face
    for expr, view in (("surprise", "shaded"), ("angry", "influence")):
        a, b = tmp_path / f"a-{expr}.png", tmp_path / f"b-{expr}.png"
        more = ["--expression", expr, "--view", view, "--size", "160", "-q"]
        assert main(["render", str(glb), "--poses", str(d / "poses.json"), *more, "-o", str(a)]) == 0
        assert main(["render", str(out), *more, "-o", str(b)]) == 0  # no --poses: the glb carries them
        assert np.array_equal(read_image(a), read_image(b))


def test_info_and_coefficients_read_the_exported_glb_alone(face, capsys):
    out = face[2]
    assert main(["info", str(out), "--json"]) == 0
    info = json.loads(capsys.readouterr().out)
    assert info["animations"] == len(F.EXPRESSIONS) and sorted(info["animation_names"]) == sorted(F.EXPRESSIONS)
    assert all(d == pytest.approx(1.0) for d in info["animation_durations"])
    assert main(["coefficients", str(out), "--expression", "surprise", "--json"]) == 0
    res = json.loads(capsys.readouterr().out)
    assert [r["name"] for r in res["reference_poses"]] == ["brows_up", "frown"]
    # the animation of an expression reaches it at half time
    assert main(["coefficients", str(out), "--animation", "surprise", "--time", "0.5", "--json"]) == 0
    anim = json.loads(capsys.readouterr().out)
    assert anim["reference_poses"][0]["vertices_above_0.1"] == res["reference_poses"][0]["vertices_above_0.1"]


def test_export_of_a_real_rig_is_valid_and_bad_inputs(data, tmp_path, capsys):
    poses = poses_file(tmp_path)
    out = tmp_path / "rb.glb"
    assert main(["export", str(data(*ROCKETBOX)), "--poses", str(poses), "-q", "-o", str(out)]) == 0
    capsys.readouterr()  # the placeholder warnings
    issues = validate(out)
    assert issues["numErrors"] == 0 and "ACCESSOR_JOINTS_USED_ZERO_WEIGHT" not in [
        m["code"] for m in issues["messages"]
    ]
    (tmp_path / "none.json").write_text(json.dumps({"reference_poses": [], "expressions": {}}))
    one_line_error(capsys, ["export", str(data(*ROCKETBOX)), "--poses", str(tmp_path / "none.json"), "-q",
                            "-o", str(tmp_path / "x.glb")], "no reference poses")  # fmt: skip
    one_line_error(capsys, ["export", str(out), "--poses", str(poses), "-q", "-o", str(out)], "is also an input")
    one_line_error(capsys, ["render", str(data(*ROCKETBOX)), "--expression", "x", "-q", "-o", str(tmp_path / "x.png")],
                   "carries no wrinkles poses")  # fmt: skip
    assert not (tmp_path / "x.glb").exists()


def test_placeholder_textures_warn_and_base_color_replaces_them(data, tmp_path, capsys):
    poses = poses_file(tmp_path)
    rb = str(data(*ROCKETBOX))
    out = tmp_path / "rb.glb"
    assert main(["export", rb, "--poses", str(poses), "-q", "-o", str(out)]) == 0
    assert "1x1 placeholder" in capsys.readouterr().err
    png = tmp_path / "r.png"
    assert main(["render", str(out), "--expression", "surprise", "--frame", "face", "--zoom", "1.5", "--size", "96", "-q",
                 "-o", str(png)]) == 0  # fmt: skip
    assert "a neutral one is used instead" in capsys.readouterr().err
    img = read_image(png)
    assert abs(int(img[48, 48, 0]) - int(img[48, 48, 2])) > 20  # a skin tone, not the placeholders' yellow or grey
    tex = np.zeros((64, 64, 3), np.uint8)
    tex[..., 1] = 200
    from wrinkles.io import write_png

    write_png(tmp_path / "green.png", tex)
    green = tmp_path / "green.glb"
    assert (
        main(["export", rb, "--poses", str(poses), "--base-color", str(tmp_path / "green.png"), "-q", "-o", str(green)])
        == 0
    )
    assert "placeholder" not in capsys.readouterr().err
    assert (
        main(
            ["render", str(green), "--expression", "surprise", "--frame", "face", "--size", "96", "-q", "-o", str(png)]
        )
        == 0
    )
    g = read_image(png)[40:56, 40:56].astype(int)
    assert (g[..., 1] > g[..., 0] + 20).all()  # the replaced texture shows
    assert validate(green)["numErrors"] == 0


@pytest.mark.parametrize(
    "parts",
    [
        ("khronos_skinned", "SimpleSkin", "SimpleSkin.gltf"),  # four buffers in data URIs, merged into one
        ("khronos_skinned", "CesiumMan", "glTF", "CesiumMan.gltf"),  # an external buffer and image
        ("robot_expressive", "RobotExpressive.glb"),  # 478 validator errors of its own: weights not summing to 1
        ("khronos_skinned", "Fox", "Fox.glb"),
    ],
)
def test_export_of_the_sample_rigs_is_valid(data, tmp_path, parts):
    from wrinkles.io.gltf import load_gltf

    src = data(*parts)
    g = load_gltf(src)
    joints = [g.nodes[j].name for j in g.skins[0].joints]
    n = np.zeros((16, 16, 3), np.float32)
    n[..., 2] = 1
    write_normal_map(tmp_path / "m.png", n)
    doc = {"head_bone": joints[0], "reference_poses": [{"name": "r", "wrinkle_map": "m.png",
           "pose": {joints[-1]: {"offset": [0.01, 0, 0]}}}], "expressions": {"e": {"pose": {joints[-1]: {"rotate": [1, 0, 0, 10]}}}}}  # fmt: skip
    (tmp_path / "p.json").write_text(json.dumps(doc))
    out = tmp_path / "out.glb"
    assert main(["export", str(src), "--poses", str(tmp_path / "p.json"), "-q", "-o", str(out)]) == 0
    issues = validate(out)
    assert issues["numErrors"] == 0, [m["code"] for m in issues["messages"]][:5]
    assert "ACCESSOR_JOINTS_USED_ZERO_WEIGHT" not in [m["code"] for m in issues["messages"]]
