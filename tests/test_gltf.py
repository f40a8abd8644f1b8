"""glTF loading: the sample models, and small files with hand-computed values."""

import json

import numpy as np
import pytest

from gltf_builder import FLOAT, UBYTE, USHORT, Builder, two_bone_strip
from helpers import similarity_residual
from wrinkles import WrinklesError
from wrinkles.io.gltf import load_gltf, top4
from wrinkles.rig import load_character, sample_animation
from wrinkles.rig.summary import summarize
from wrinkles.rig.transforms import axis_angle_quat, slerp

# Counts from each folder's SOURCE.txt / the Khronos sample model pages.
MODELS = {
    ("khronos_skinned", "SimpleSkin", "SimpleSkin.gltf"): (10, 8, 2, 1, 1),
    ("khronos_skinned", "RiggedSimple", "RiggedSimple.glb"): (160, 188, 2, 1, 1),
    ("khronos_skinned", "RiggedFigure", "RiggedFigure.glb"): (370, 256, 19, 1, 1),
    ("khronos_skinned", "CesiumMan", "CesiumMan.glb"): (3273, 4672, 19, 1, 1),
    ("khronos_skinned", "Fox", "Fox.glb"): (1728, 576, 24, 1, 3),
    ("robot_expressive", "RobotExpressive.glb"): (7214, None, 86, 2, 14),
    ("rocketbox_face_rig", "Female_Adult_01.glb"): (5438, 8732, 80, 1, 0),
}


@pytest.mark.parametrize("parts", sorted(MODELS), ids=lambda p: p[-1])
def test_sample_models_load_with_their_counts(data, parts):
    v, t, j, s, a = MODELS[parts]
    info = summarize(data(*parts))
    assert (info["vertices"], info["joints"], info["skins"], info["animations"]) == (v, j, s, a)
    if t is not None:
        assert info["triangles"] == t
    assert all(isinstance(info[k], int) for k in ("vertices", "triangles", "joints", "skins", "animations"))
    lo, hi = np.array(info["bounding_box"]["min"]), np.array(info["bounding_box"]["max"])
    assert (hi >= lo).all() and (hi > lo).sum() >= 2


@pytest.mark.parametrize("parts", sorted(MODELS), ids=lambda p: p[-1])
def test_the_bind_pose_skins_back_onto_the_bind_positions(data, parts):
    ch = load_character(data(*parts))
    assert ch.primitives, "no skinned primitive"
    bind = ch.bind_pose()
    for prim, pos in zip(ch.primitives, ch.skinned_positions(bind), strict=False):
        if prim.skin == 0:
            assert similarity_residual(prim.positions, pos) < 1e-4
    # the rest pose of the files is their bind pose, but for RobotExpressive's
    rest = ch.skinned_positions(ch.skeleton.rest_pose())
    worst = max(similarity_residual(p.positions, q) for p, q in zip(ch.primitives, rest, strict=False))
    if parts[0] == "robot_expressive":
        assert worst > 0.05
    else:
        assert worst < 1e-4


def test_external_buffers_and_textures_match_the_glb(data):
    a = load_gltf(data("khronos_skinned", "CesiumMan", "CesiumMan.glb"))
    b = load_gltf(data("khronos_skinned", "CesiumMan", "glTF", "CesiumMan.gltf"))
    assert np.array_equal(a.meshes[0].primitives[0].positions, b.meshes[0].primitives[0].positions)
    assert b.textures[0].source.endswith("CesiumMan_img0.jpg") and a.textures[0].source == "embedded"
    assert b.textures[0].decode().shape == a.textures[0].decode().shape
    assert a.materials[0].base_color_texture == 0


def test_rocketbox_materials_and_data_uri_textures(data):
    d = load_gltf(data("rocketbox_face_rig", "Female_Adult_01.glb"))
    names = [m.name for m in d.materials]
    assert "f001_head" in names
    head = d.materials[names.index("f001_head")]
    assert head.normal_texture is not None and d.textures[head.normal_texture].mime == "image/png"
    assert d.textures[head.base_color_texture].decode().shape[:2] == (1, 1)


def test_strides_normalised_integers_sparse_second_weight_set_and_strips(tmp_path):
    b = Builder()
    # interleaved POSITION + NORMAL, 24-byte stride
    pos = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [1, 1, 0]], np.float32)
    nrm = np.array([[0, 0, 1]] * 4, np.float32)
    inter = np.concatenate([pos, nrm], axis=1).astype(np.float32).tobytes()
    view = b.view(inter, stride=24)
    a_pos = b.accessor(pos, view=view, offset=0)
    a_nrm = b.accessor(nrm, view=view, offset=12)
    # UVs as normalised uint16, weights as normalised uint8
    a_uv = b.accessor(np.array([[0, 0], [65535, 0], [0, 65535], [65535, 65535]]), USHORT, normalized=True)
    j0 = b.accessor(np.array([[0, 1, 2, 3]] * 4), UBYTE)
    w0 = b.accessor(np.array([[100, 50, 20, 0]] * 4), UBYTE, normalized=True)
    j1 = b.accessor(np.array([[4, 5, 0, 0]] * 4), UBYTE)
    w1 = b.accessor(np.array([[80, 10, 0, 0]] * 4), UBYTE, normalized=True)
    # a sparse accessor: zeros with element 2 replaced
    idx_view = b.view(np.array([2], np.uint16).tobytes())
    val_view = b.view(np.array([7, 8, 9], np.float32).tobytes())
    b.doc["accessors"].append(
        {
            "componentType": FLOAT,
            "count": 4,
            "type": "VEC3",
            "sparse": {
                "count": 1,
                "indices": {"bufferView": idx_view, "componentType": USHORT},
                "values": {"bufferView": val_view},
            },
        }
    )
    a_sparse = len(b.doc["accessors"]) - 1
    strip = b.accessor(np.array([0, 1, 2, 3], np.uint16), USHORT)
    b.doc["meshes"].append(
        {
            "primitives": [
                {
                    "attributes": {
                        "POSITION": a_pos,
                        "NORMAL": a_nrm,
                        "TEXCOORD_0": a_uv,
                        "JOINTS_0": j0,
                        "WEIGHTS_0": w0,
                        "JOINTS_1": j1,
                        "WEIGHTS_1": w1,
                    },
                    "indices": strip,
                    "mode": 5,
                },
                {"attributes": {"POSITION": a_sparse}},
            ]
        }
    )
    b.node(name="m", mesh=0, matrix=[2, 0, 0, 0, 0, 2, 0, 0, 0, 0, 2, 0, 5, 6, 7, 1])
    b.doc["scenes"][0]["nodes"] = [0]
    d = load_gltf(b.write_gltf(tmp_path / "t.gltf"))
    p, q = d.meshes[0].primitives
    assert np.array_equal(p.positions, pos) and np.array_equal(p.normals, nrm)
    assert np.allclose(p.uvs, [[0, 0], [1, 0], [0, 1], [1, 1]])
    # the four largest of 100, 50, 20, 0, 80, 10 (/255): joints 0, 4, 1, 2, renormalised
    assert p.joints[0].tolist() == [0, 4, 1, 2]
    assert np.allclose(p.weights[0], np.array([100, 80, 50, 20]) / 250.0)
    assert p.triangles.tolist() == [[0, 1, 2], [2, 1, 3]]  # strip, winding kept
    assert q.positions.tolist() == [[0, 0, 0], [0, 0, 0], [7, 8, 9], [0, 0, 0]]
    assert len(q.triangles) == 1  # non-indexed: vertices 0, 1, 2 (the fourth is left over)
    assert np.allclose(d.nodes[0].matrix, [[2, 0, 0, 5], [0, 2, 0, 6], [0, 0, 2, 7], [0, 0, 0, 1]])


def test_top4_renormalises():
    j, w = top4(np.array([[1, 2, 3, 4, 5]]), np.array([[0.1, 0.4, 0.05, 0.3, 0.15]]))
    assert j.tolist() == [[2, 4, 5, 1]] and np.allclose(w, np.array([[0.4, 0.3, 0.15, 0.1]]) / 0.95)


def _animated(tmp_path, interpolation, path, times, values):
    b = two_bone_strip()
    a_t = b.accessor(np.asarray(times, np.float32))
    a_v = b.accessor(np.asarray(values, np.float32))
    b.doc["animations"] = [
        {
            "name": "a",
            "samplers": [{"input": a_t, "output": a_v, "interpolation": interpolation}],
            "channels": [{"sampler": 0, "target": {"node": 1, "path": path}}],
        }
    ]
    return load_character(b.write_glb(tmp_path / f"{interpolation}-{path}.glb"))


def test_linear_translation_and_scale(tmp_path):
    ch = _animated(tmp_path, "LINEAR", "translation", [0, 2], [[0, 1, 0], [2, 1, 4]])
    p = ch.pose_at("a", 0.5)
    assert np.allclose(p.translation[1], [0.5, 1, 1])
    assert np.allclose(ch.pose_at("a", 5).translation[1], [2, 1, 4])  # clamped past the end
    assert np.allclose(ch.pose_at("a", -1).translation[1], [0, 1, 0])
    ch = _animated(tmp_path, "LINEAR", "scale", [1, 3], [[1, 1, 1], [3, 1, 2]])
    assert np.allclose(ch.pose_at("a", 2.5).scale[1], [2.5, 1, 1.75])


def test_linear_rotation_is_a_slerp(tmp_path):
    q0 = axis_angle_quat([0, 0, 1], 0.0)
    q1 = axis_angle_quat([0, 0, 1], 120.0)
    ch = _animated(tmp_path, "LINEAR", "rotation", [0, 1], [q0, q1])
    q = ch.pose_at("a", 0.25).rotation[1]
    assert np.allclose(q, axis_angle_quat([0, 0, 1], 30.0), atol=1e-6)  # a lerp would give 26.3 degrees
    assert np.allclose(slerp(q0, -q1, 0.5), axis_angle_quat([0, 0, 1], 60.0), atol=1e-6)  # short way round


def test_step(tmp_path):
    ch = _animated(tmp_path, "STEP", "translation", [0, 1, 2], [[0, 1, 0], [5, 1, 0], [9, 1, 0]])
    assert np.allclose(ch.pose_at("a", 0.99).translation[1], [0, 1, 0])
    assert np.allclose(ch.pose_at("a", 1.0).translation[1], [5, 1, 0])
    assert np.allclose(ch.pose_at("a", 1.7).translation[1], [5, 1, 0])


def test_cubic_spline(tmp_path):
    # keys at t = 0 and 2 with values 0 and 1, out-tangent 3 at the first, in-tangent -1 at the second
    # (in-tangent, value, out-tangent) per key, on x; y and z stay 1 and 0
    vals = [[0, 1, 0], [0, 1, 0], [3, 0, 0], [-1, 0, 0], [1, 1, 0], [0, 0, 0]]
    ch = _animated(tmp_path, "CUBICSPLINE", "translation", [0, 2], vals)
    # u = 0.5, dt = 2: (2u^3 - 3u^2 + 1) 0 + dt (u^3 - 2u^2 + u) 3 + (-2u^3 + 3u^2) 1 + dt (u^3 - u^2) (-1)
    expected = 2 * (0.125 - 0.5 + 0.5) * 3 + (-0.25 + 0.75) * 1 + 2 * (0.125 - 0.25) * -1
    assert np.allclose(ch.pose_at("a", 1.0).translation[1], [expected, 1, 0])
    assert np.allclose(ch.pose_at("a", 2.0).translation[1], [1, 1, 0])


def test_animation_skins_the_strip_as_computed_by_hand(tmp_path):
    ch = _animated(
        tmp_path, "LINEAR", "rotation", [0, 1], [axis_angle_quat([0, 0, 1], 0), axis_angle_quat([0, 0, 1], 90)]
    )
    pos = ch.skinned_positions(ch.pose_at("a", 1.0))[0]
    # the child turns 90 degrees about z at (0, 1): the top vertices (-0.5, 2) and (0.5, 2) go to (-1, 0.5), (-1, 1.5)
    assert np.allclose(pos[4], [-1, 0.5, 0]) and np.allclose(pos[5], [-1, 1.5, 0])
    # the middle row is half on each bone: the average of staying and turning
    assert np.allclose(pos[2], (np.array([-0.5, 1, 0]) + np.array([0, 0.5, 0])) / 2)
    assert np.allclose(pos[0], [-0.5, 0, 0])


def _expect(tmp_path, fn, words):
    with pytest.raises(WrinklesError, match=words):
        fn()


def test_bad_gltf_files(tmp_path):
    (tmp_path / "a.glb").write_bytes(b"not a glb at all")
    _expect(tmp_path, lambda: load_gltf(tmp_path / "a.glb"), "not a glTF file")
    (tmp_path / "b.gltf").write_text("{ this is not json")
    _expect(tmp_path, lambda: load_gltf(tmp_path / "b.gltf"), "not a glTF file")
    (tmp_path / "c.gltf").write_text(json.dumps({"hello": 1}))
    _expect(tmp_path, lambda: load_gltf(tmp_path / "c.gltf"), "not a glTF file")
    glb = two_bone_strip().write_glb(tmp_path / "d.glb").read_bytes()
    (tmp_path / "e.glb").write_bytes(glb[: len(glb) - 40])
    _expect(tmp_path, lambda: load_gltf(tmp_path / "e.glb"), "truncated")
    two_bone_strip().write_gltf(tmp_path / "f.gltf", external=True)
    (tmp_path / "f.bin").unlink()
    _expect(tmp_path, lambda: load_gltf(tmp_path / "f.gltf"), "missing")
    b = two_bone_strip()
    b.doc["images"] = [{"uri": "skin.png"}]
    b.doc["textures"] = [{"source": 0}]
    b.doc["materials"] = [{"pbrMetallicRoughness": {"baseColorTexture": {"index": 0}}}]
    b.write_gltf(tmp_path / "g.gltf")
    _expect(tmp_path, lambda: load_gltf(tmp_path / "g.gltf"), "texture image 0 'skin.png' is missing")
    _expect(tmp_path, lambda: load_gltf(tmp_path / "none.glb"), "no such file")


def test_animation_sampling_on_the_fox(data):
    ch = load_character(data("khronos_skinned", "Fox", "Fox.glb"))
    walk = ch.animation("Walk")
    a, b = sample_animation(walk, 0.1, ch.skeleton.rest_pose()), sample_animation(walk, 0.4, ch.skeleton.rest_pose())
    assert not np.allclose(a.rotation, b.rotation)
    assert np.allclose(np.linalg.norm(a.rotation, axis=1), 1)
    with pytest.raises(WrinklesError, match="no animation 'Dance'"):
        ch.animation("Dance")


def test_nodes_given_as_matrices_take_part_in_fk(tmp_path):
    b = two_bone_strip()
    # put the whole rig under a node given as a matrix: scale 2, then shift by (1, 2, 3)
    b.doc["nodes"].append(
        {"name": "placed", "matrix": [2, 0, 0, 0, 0, 2, 0, 0, 0, 0, 2, 0, 1, 2, 3, 1], "children": [0]}
    )
    b.doc["scenes"][0]["nodes"] = [3, 2]
    ch = load_character(b.write_glb(tmp_path / "m.glb"))
    world = ch.skeleton.rest_pose().world()
    assert np.allclose(world[1][:3, 3], [1, 4, 3])  # the child joint at (0, 1, 0) under the matrix
    pos = ch.skinned_positions(ch.skeleton.rest_pose())[0]
    # the IBMs were made for the unplaced rig, so skinning carries the vertices with the placement
    assert np.allclose(pos[5], np.array([0.5, 2, 0]) * 2 + [1, 2, 3])


@pytest.mark.parametrize(
    "damage, words",
    [
        (lambda d: d.update(scene=5), "'scene' is 5, out of range"),
        (lambda d: d["skins"][0]["joints"].__setitem__(0, -1), r"skins\[0\].joints is -1, out of range"),
        (lambda d: d["meshes"][0]["primitives"][0].update(mode=99), r"mode is 99"),
        (lambda d: d["nodes"][0].update(translation=[0, 1]), r"translation must be a list of 3 finite numbers"),
        (lambda d: d["nodes"][0].update(children="1"), r"children must be a list"),
        (lambda d: d["accessors"][0].update(componentType=1234), r"componentType is 1234"),
        (lambda d: d["bufferViews"][0].update(byteOffset=-4), r"byteOffset must be an integer >= 0"),
        (lambda d: d["nodes"].__setitem__(0, "node"), r"nodes\[0\] must be an object"),
    ],
)
def test_malformed_fields_are_named_before_anything_is_decoded(tmp_path, damage, words):
    """Each of these escaped as an IndexError or was silently accepted before the explicit checks."""
    b = two_bone_strip()
    damage(b.doc)
    path = b.write_glb(tmp_path / "bad.glb")
    with pytest.raises(WrinklesError, match=words):
        load_gltf(path)


def test_uris_outside_the_asset_folder_are_refused_unless_allowed(tmp_path):
    b = two_bone_strip()
    (tmp_path / "asset").mkdir()
    (tmp_path / "outside").mkdir()
    gltf = b.write_gltf(tmp_path / "asset" / "rig.gltf", external=True)
    doc = json.loads(gltf.read_text())
    bin_name = doc["buffers"][0]["uri"]
    (tmp_path / "asset" / bin_name).rename(tmp_path / "outside" / "x.bin")
    for uri in ("../outside/x.bin", str(tmp_path / "outside" / "x.bin"), "..%2Foutside%2Fx.bin"):
        doc["buffers"][0]["uri"] = uri
        gltf.write_text(json.dumps(doc))
        with pytest.raises(WrinklesError, match="outside the asset's folder"):
            load_gltf(gltf)
        assert len(load_gltf(gltf, allow_outside_uris=True).meshes) == 1  # the user's own, trusted asset
    # a symlink inside the folder that points outside is outside too
    (tmp_path / "asset" / "link.bin").symlink_to(tmp_path / "outside" / "x.bin")
    doc["buffers"][0]["uri"] = "link.bin"
    gltf.write_text(json.dumps(doc))
    with pytest.raises(WrinklesError, match="outside the asset's folder"):
        load_gltf(gltf)
    doc["buffers"][0]["uri"] = "http://example.com/x.bin"
    gltf.write_text(json.dumps(doc))
    with pytest.raises(WrinklesError, match="only relative paths and data: URIs"):
        load_gltf(gltf, allow_outside_uris=True)


def test_a_deep_node_chain_is_walked_in_linear_time(tmp_path):
    import time

    b = two_bone_strip()
    start = len(b.doc["nodes"])
    depth = 990
    for k in range(depth):
        b.doc["nodes"].append({"name": f"c{k}", "children": [start + k + 1]})
    b.doc["nodes"][-1]["children"] = list(b.doc["scenes"][0]["nodes"])
    b.doc["scenes"][0]["nodes"] = [start]
    t = time.perf_counter()
    ch = load_character(b.write_glb(tmp_path / "deep.glb"))
    ch.skinned_positions(ch.skeleton.rest_pose())
    assert len(ch.skeleton.levels) == depth + 2  # the chain, then root and strip, then child
    assert time.perf_counter() - t < 5  # it took 3 s at depth 1000 when the walk was quadratic
