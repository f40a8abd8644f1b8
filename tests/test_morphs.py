"""Morph targets read from glTF (issue 34, its loading): POSITION, NORMAL and TANGENT deltas of every
primitive (sparse accessors too), the mesh's default weights, the names in ``extras.targetNames``,
animations of ``weights``; checked like the rest; listed by ``info``."""

import json

import numpy as np
import pytest

from gltf_builder import strip_with_morphs
from helpers import one_line_error
from wrinkles.cli import main
from wrinkles.io.gltf import load_gltf
from wrinkles.limits import MAX_MORPH_TARGETS


def test_the_deltas_names_weights_and_weight_animations_are_read(tmp_path):
    f = strip_with_morphs().write_glb(tmp_path / "m.glb")
    d = load_gltf(f)
    m = d.meshes[0]
    assert m.target_names == ["smile", "frown"] and np.allclose(m.weights, [0.25, 0.0])
    p = m.primitives[0]
    assert p.morph_positions.shape == (2, 6, 3) and p.morph_positions.dtype == np.float32
    expected = np.zeros((6, 3), np.float32)
    expected[5] = [0, 0.5, 0]
    assert np.array_equal(p.morph_positions[0], expected)  # the sparse target, element 5 alone
    assert np.allclose(p.morph_positions[1], [0, 0, -0.1])
    assert np.allclose(p.morph_normals[0], [0, 0.1, 0]) and np.array_equal(p.morph_normals[1], np.zeros((6, 3)))
    assert p.morph_tangents is None  # no target has TANGENT
    ch = d.animations[0].channels[0]
    assert ch.path == "weights" and ch.node == 2 and d.animations[0].duration == pytest.approx(1.0)
    assert np.allclose(np.asarray(ch.values).reshape(2, -1), [[0, 0], [1, 0]])  # two weights a key


def test_without_names_the_targets_are_numbered_and_the_weights_default_to_zero(tmp_path):
    d = load_gltf(strip_with_morphs(names=None, weights=None).write_glb(tmp_path / "m.glb"))
    assert d.meshes[0].target_names == ["target0", "target1"] and np.array_equal(d.meshes[0].weights, [0, 0])


def test_info_lists_the_morph_targets(tmp_path, capsys):
    f = strip_with_morphs().write_glb(tmp_path / "m.glb")
    assert main(["info", str(f), "--json"]) == 0
    info = json.loads(capsys.readouterr().out)
    assert info["morph_targets"] == {"strip": ["smile", "frown"]} and info["meshes"][0]["morph_targets"] == 2
    assert main(["info", str(f)]) == 0
    assert "2 morph targets" in capsys.readouterr().out


def _damage(change):
    b = strip_with_morphs()
    change(b.doc, b)
    return b


@pytest.mark.parametrize(
    "what, change, words",
    [
        ("a target of another count", lambda doc, b: doc["meshes"][0]["primitives"][0]["targets"][1].update(
            POSITION=b.accessor(np.zeros((5, 3), np.float32))), "has 5 elements, POSITION 6"),
        ("NaN deltas", lambda doc, b: doc["meshes"][0]["primitives"][0]["targets"][1].update(
            POSITION=b.accessor(np.full((6, 3), np.nan, np.float32))), "NaN"),
        ("names of the wrong length", lambda doc, b: doc["meshes"][0]["extras"].update(targetNames=["smile"]),
         "names 1 morph targets"),
        ("names that are not names", lambda doc, b: doc["meshes"][0]["extras"].update(targetNames=[1, 2]),
         "targetNames is not a list of names"),
        ("weights of the wrong length", lambda doc, b: doc["meshes"][0].update(weights=[0.5]), "weights must be 2 numbers"),
        ("a VEC4 tangent delta", lambda doc, b: doc["meshes"][0]["primitives"][0]["targets"][0].update(
            TANGENT=b.accessor(np.zeros((6, 4), np.float32))), "glTF wants VEC3"),
        ("more targets than the limit", lambda doc, b: doc["meshes"][0]["primitives"][0].update(
            targets=[{"POSITION": doc["meshes"][0]["primitives"][0]["targets"][1]["POSITION"]}] * (MAX_MORPH_TARGETS + 1)),
         "over the limit"),
    ],
)  # fmt: skip
def test_bad_morph_targets_are_one_line_errors(tmp_path, capsys, what, change, words):
    f = _damage(change).write_glb(tmp_path / "bad.glb")
    one_line_error(capsys, ["info", str(f)], words)


def test_primitives_of_one_mesh_must_have_as_many_targets(tmp_path, capsys):
    b = strip_with_morphs()
    prim = b.doc["meshes"][0]["primitives"][0]
    b.doc["meshes"][0]["primitives"].append({**prim, "targets": prim["targets"][:1]})
    one_line_error(
        capsys, ["info", str(b.write_glb(tmp_path / "bad.glb"))], "1 morph targets, primitive 0 of its mesh 2"
    )


def test_the_real_morph_faces_list_their_targets(data, capsys):
    assert main(["info", str(data("rocketbox_face_rig", "Female_Adult_01_facial.glb")), "--json"]) == 0
    rb = json.loads(capsys.readouterr().out)
    (names,) = rb["morph_targets"].values()
    assert len(names) == 175 and names[0].startswith("AA_VI_") and "AK_01_BrowDownLeft" in names
    assert any(n.startswith("AU_") for n in names)
    assert main(["info", str(data("ict_facekit", "ict_face_morphs.glb")), "--json"]) == 0
    ict = json.loads(capsys.readouterr().out)
    (names,) = ict["morph_targets"].values()
    assert len(names) == 7 and "jawOpen" in names and "browInnerUp_L" in names
    d = load_gltf(data("ict_facekit", "ict_face_morphs.glb"))
    moved = [np.abs(p.morph_positions).max() for p in d.meshes[0].primitives if p.morph_positions is not None]
    assert moved and max(moved) > 0  # the deltas are there, not zeros


def test_robot_expressive_keeps_its_three_face_shapes(data, capsys):
    assert main(["info", str(data("robot_expressive", "RobotExpressive.glb")), "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["morph_targets"] == {"Head": ["Angry", "Surprised", "Sad"]}
