"""Faces driven by morph targets (issue 34): poses set morph weights by name, the NumPy deformation
(morphs, then skinning), Eq. 4 per vertex for morphs and its combination with the bones' term,
``coefficients --per-vertex``."""

import json

import numpy as np
import pytest

from gltf_builder import strip_with_morphs
from helpers import BROWS, one_line_error
from wrinkles.animate import MORPH_REGION, MorphInfluence, theta
from wrinkles.cli import main
from wrinkles.io.normalmaps import write_normal_map
from wrinkles.rig import WrinkleRig, load_character, load_poses
from wrinkles.rig.character import lbs

FACIAL = ("rocketbox_face_rig", "Female_Adult_01_facial.glb")
ICT = ("ict_facekit", "ict_face_morphs.glb")


@pytest.fixture(scope="module")
def ctx():
    from wrinkles.render import offscreen_context

    c = offscreen_context()
    yield c
    c.release()


def _flat(tmp_path):
    flat = np.zeros((8, 8, 3), np.float32)
    flat[..., 2] = 1
    write_normal_map(tmp_path / "m.png", flat)
    return "m.png"


def _poses(tmp_path, refs, exprs=None):
    m = _flat(tmp_path)
    doc = {"reference_poses": [{"wrinkle_map": m, **r} for r in refs], "expressions": exprs or {}}
    (tmp_path / "poses.json").write_text(json.dumps(doc))
    return tmp_path / "poses.json"


def test_a_pose_sets_morph_weights_by_name_and_the_deformation_is_morphs_then_skinning(tmp_path):
    f = strip_with_morphs().write_glb(tmp_path / "m.glb")
    ch = load_character(f)
    p = ch.primitives[0]
    rest = ch.skeleton.rest_pose()
    assert np.allclose(rest.morphs[0], [0.25, 0.0])  # the mesh's default weights
    pose = rest.copy().set_morph("frown", 1.0)
    pose.set(1, rotation=[0, 0, np.sin(0.3), np.cos(0.3)])
    moved = p.positions + 0.25 * p.morph_positions[0] + p.morph_positions[1]
    mats = ch.skin_matrices(pose.world(), p.skin)
    assert np.allclose(ch.skinned_positions(pose)[0], lbs(moved, p.joints, p.weights, mats), atol=1e-6)
    assert pose.morph_weights() == {"smile": 0.25, "frown": 1.0}
    with pytest.raises(Exception, match="no morph target named 'grin'"):
        rest.copy().set_morph("grin", 1.0)


def test_an_animation_of_weights_poses_the_morphs(tmp_path):
    ch = load_character(strip_with_morphs().write_glb(tmp_path / "m.glb"))
    assert np.allclose(ch.pose_at("smile", 0.5).morphs[0], [0.5, 0.0])
    assert np.allclose(ch.pose_at("smile", 2.0).morphs[0], [1.0, 0.0])


def test_morph_influence_counts_each_poses_own_targets_projected_on_its_displacement_within_its_region():
    rng = np.random.default_rng(3)
    deltas = rng.normal(size=(3, 50, 3))
    deltas[:2, :10] *= 1e-3  # a few vertices pose 0 hardly moves: outside its region
    deltas[2] = deltas[0]  # target 2 moves the mesh exactly as target 0 does, but pose 0 does not use it
    reference = np.array([[1.0, 0.5, 0.0], [0.0, 0.0, 1.0]])
    m = MorphInfluence(deltas, reference)
    inside = m.region[0] > 0
    assert inside[10:].mean() > 0.9 and not inside[:10].any()
    assert np.allclose(m.alpha(reference[0])[inside, 0], 1.0)  # at the reference pose: 1
    assert np.allclose(m.alpha(0.5 * reference[0])[inside, 0], 0.5)  # halfway: one half (linear in the weights)
    assert np.allclose(m.alpha(-reference[0])[:, 0], 0.0)  # the other way: clamped
    assert np.allclose(
        m.alpha([0.0, 0.0, 1.0])[:, 0], 0.0
    )  # another pose's target: nothing, as a bone it does not move
    assert np.allclose(m(reference[0])[:10, 0], 0.0)  # outside the region: no coefficient
    own = np.linalg.norm(deltas[2], axis=1)
    rel = own / own.max()
    assert np.all(m.region[1][rel >= MORPH_REGION[1]] == 1.0) and np.all(m.region[1][rel <= MORPH_REGION[0]] == 0)
    assert np.allclose(m(0.5 * reference[1])[:, 1], theta(0.5) * m.region[1], atol=1e-6)


def test_ict_head_morph_poses_wrinkle_their_own_areas_only(tmp_path, data):
    ch = load_character(data(*ICT))
    assert ch.has_morphs and len(ch.primitives) == 12  # no skeleton: each mesh skinned to its node
    poses = load_poses(
        _poses(
            tmp_path,
            [
                {"name": "brows", "morphs": {"browInnerUp_L": 1, "browInnerUp_R": 1}},
                {"name": "jaw", "morphs": {"jawOpen": 1}},
            ],
            {"jaw": {"morphs": {"jawOpen": 0.7}}, "brows": {"morphs": {"browInnerUp_L": 1, "browInnerUp_R": 1}}},
        )
    )
    rig = WrinkleRig.build(ch, poses)
    jaw = rig.coefficients(poses.expression("jaw").resolve(ch, "jaw"))
    assert jaw[:, 0].max() < 0.02, "a jaw-only expression must leave the brow pose alone"
    assert np.isclose(jaw[:, 1].max(), theta(0.7), atol=1e-5) and (jaw[:, 1] > 0.1).sum() > 1000
    brows = rig.coefficients(poses.expression("brows").resolve(ch, "brows"))
    assert brows[:, 1].max() < 1e-5 and np.isclose(brows[:, 0].max(), 1.0) and (brows[:, 0] > 0.5).sum() > 300
    assert rig.coefficients(ch.skeleton.rest_pose()).max() == 0.0


def test_bones_only_morphs_only_and_both_on_the_rocketbox_facial_rig(tmp_path, data):
    ch = load_character(data(*FACIAL))
    bones = {b: {"offset": [0.008, 0, 0]} for b in BROWS}
    morphs = {"AK_03_BrowInnerUp": 1.0}
    poses = load_poses(
        _poses(
            tmp_path,
            [{"name": "bones", "pose": bones}, {"name": "morphs", "morphs": morphs},
             {"name": "both", "pose": bones, "morphs": morphs}],
            {"bones": {"pose": bones}, "morphs": {"morphs": morphs}, "jaw": {"morphs": {"AK_25_JawOpen": 1.0}}},
        )
    )  # fmt: skip
    rig = WrinkleRig.build(ch, poses)
    by_bones = rig.coefficients(poses.expression("bones").resolve(ch, "b"))
    by_morphs = rig.coefficients(poses.expression("morphs").resolve(ch, "m"))
    # a pose that moves only bones: the bone term alone (no morph displacement), and the reverse
    assert (by_bones[:, 0] > 0.5).sum() > 50 and by_bones[:, 1].max() == 0.0
    assert rig.morph_coefficients(poses.expression("bones").resolve(ch, "b")).max() == 0.0
    assert (by_morphs[:, 1] > 0.5).sum() > 10 and np.allclose(by_morphs[:, 0], 0.0)
    # the pose with both: each part alone reaches it where it acts, and it is the larger of the two
    assert np.allclose(by_bones[:, 2], by_bones[:, 0]) and np.allclose(by_morphs[:, 2], by_morphs[:, 1])
    # areas are independent: the jaw opening gives the brow poses nothing
    jaw = rig.coefficients(poses.expression("jaw").resolve(ch, "j"))
    assert jaw.max() < 1e-6


def test_a_reference_pose_naming_an_unknown_target_is_refused(tmp_path, data, capsys):
    f = data(*ICT)
    p = _poses(tmp_path, [{"name": "x", "morphs": {"browInnerUp_L": 1}}], {"bad": {"morphs": {"smirk": 1}}})
    one_line_error(
        capsys, ["coefficients", str(f), "--poses", str(p), "--expression", "bad"], "no morph target named 'smirk'"
    )
    p = _poses(tmp_path, [{"name": "x", "morphs": {"grin": 1}}], {"e": {"morphs": {"jawOpen": 1}}})
    one_line_error(
        capsys, ["coefficients", str(f), "--poses", str(p), "--expression", "e"], "no morph target named 'grin'"
    )
    p = _poses(tmp_path, [{"name": "x", "morphs": {"jawOpen": "1"}}])
    one_line_error(
        capsys, ["coefficients", str(f), "--poses", str(p), "--expression", "e"], "morph 'jawOpen' needs a weight"
    )


def test_coefficients_per_vertex_writes_every_vertex_in_the_files_order(tmp_path, data, capsys):
    f = data(*ICT)
    p = _poses(
        tmp_path, [{"name": "jaw", "morphs": {"jawOpen": 1}}, {"name": "brows", "morphs": {"browInnerUp_L": 1}}],
        {"jaw": {"morphs": {"jawOpen": 0.5}}},
    )  # fmt: skip
    out = tmp_path / "beta.npy"
    assert main(["coefficients", str(f), "--poses", str(p), "--expression", "jaw", "--per-vertex", "-o", str(out)]) == 0
    beta = np.load(out)
    ch = load_character(f)
    assert beta.dtype == np.float32 and beta.shape == (sum(len(q.positions) for q in ch.primitives), 2)
    rig = WrinkleRig.build(ch, load_poses(p))
    expected = rig.coefficients(load_poses(p).expression("jaw").resolve(ch, "jaw"))
    assert np.array_equal(beta, expected)  # one mesh, drawn in its primitives' order: the same rows
    assert main(["coefficients", str(f), "--poses", str(p), "--expression", "jaw", "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["reference_poses"][0]["vertices_above_0.1"] == int((expected[:, 0] > 0.1).sum()) > 1000
    assert doc["reference_poses"][0]["morphs"] == {"jawOpen": 1.0}
    one_line_error(
        capsys,
        ["coefficients", str(f), "--poses", str(p), "--expression", "jaw", "--per-vertex"],
        "--per-vertex goes with -o",
    )


def test_per_vertex_rows_follow_the_files_meshes_not_the_node_order(tmp_path, data):
    ch = load_character(data(*FACIAL))
    poses = load_poses(_poses(tmp_path, [{"name": "m", "morphs": {"AK_03_BrowInnerUp": 1.0}}]))
    rig = WrinkleRig.build(ch, poses)
    tagged = np.concatenate([np.full((len(q.positions), 1), i, np.float32) for i, q in enumerate(ch.primitives)])
    rows = rig.file_order(tagged)[:, 0]
    sizes = [len(q.positions) for m in ch.data.meshes for q in m.primitives]
    assert len(rows) == sum(sizes)
    start = 0
    for mi, m in enumerate(ch.data.meshes):
        for k, q in enumerate(m.primitives):
            drawn = [i for i, d in enumerate(ch.primitives) if (d.mesh_index, d.prim_index) == (mi, k)]
            block = rows[start : start + len(q.positions)]
            assert np.all(block == (drawn[0] if drawn else 0))
            start += len(q.positions)


@pytest.mark.parametrize("which", ["ten", "all"])
def test_gpu_deformation_and_coefficients_match_the_numpy_reference(tmp_path, data, ctx, which):
    from helpers import transform_feedback
    from wrinkles.render import Renderer

    ch = load_character(data(*FACIAL))
    names = ch.skeleton.morph_target_names()
    assert len(names) == 175
    smile = {"AK_44_MouthSmileLeft": 1.0, "AK_45_MouthSmileRight": 1.0}
    brows = {b: {"offset": [0.008, 0, 0]} for b in BROWS}
    poses = load_poses(_poses(tmp_path, [{"name": "smile", "morphs": smile}, {"name": "brows", "pose": brows}]))
    rig = WrinkleRig.build(ch, poses)
    pose = ch.skeleton.rest_pose()
    rng = np.random.default_rng(7)
    chosen = rng.choice(names, 10, replace=False) if which == "ten" else names
    for n in chosen:
        pose.set_morph(str(n), float(rng.uniform(0.1, 0.6)))
    pose.set_morph("AK_44_MouthSmileLeft", 0.7).set_morph("AK_45_MouthSmileRight", 0.5)
    for b in BROWS[:2]:
        pose.set(b, translation=pose.translation[ch.skeleton.index(b)] + [0.005, 0, 0])
    flat = np.dstack([np.zeros((8, 8, 2)), np.ones((8, 8))])
    with ctx, Renderer(ctx, ch, rig, [flat, flat], size=(64, 64)) as r:
        got = transform_feedback(r, pose)
        assert ctx.error == "GL_NO_ERROR"
    want_pos = ch.skinned_positions(pose)
    want_beta = rig.coefficients(pose)
    start = 0
    for (pos, beta), wp, p in zip(got, want_pos, ch.primitives, strict=True):
        n = len(p.positions)
        assert np.abs(pos - wp).max() < 5e-6  # metres, at 1.5 m from the origin: the float32 sum of 175 deltas
        assert np.abs(beta[:, :2] - want_beta[start : start + n]).max() < 2e-3  # the 256-entry curve table
        start += n
    assert want_beta[:, 0].max() > 0.4 and want_beta[:, 1].max() > 0.3  # both terms at work


def test_the_default_fit_targets_are_one_arkit_family_without_what_photos_do_not_show(data):
    from wrinkles.rig.morph_fit import arkit_name, choose_targets, default_targets

    names = load_character(data(*FACIAL)).skeleton.morph_target_names()
    chosen = default_targets(names)
    assert all(n.startswith("AK_") for n in chosen) and len(chosen) == 52 - 8 - 1  # no eye-look, no tongue
    assert "AK_44_MouthSmileLeft" in chosen and not any("EyeLook" in n or "Tongue" in n for n in chosen)
    assert arkit_name("AK_44_MouthSmileLeft") == arkit_name("mouthSmileLeft") == "mouthSmileLeft"
    assert arkit_name("AU_12_LipCornerPuller") is None
    ict = ["browDown_L", "browDown_R", "jawOpen", "eyeLookIn_L", "viseme_aa"]
    assert default_targets(ict) == ["browDown_L", "browDown_R", "jawOpen"]  # not an ARKit rig: all but those
    assert choose_targets(names, "AU_12*, AK_25_JawOpen") == [
        "AU_12_LipCornerPuller", "AU_12_L_LipCornerPuller", "AU_12_R_LipCornerPuller", "AK_25_JawOpen",
    ]  # fmt: skip
    assert choose_targets(names, "none") == []
    with pytest.raises(Exception, match="no morph target matches 'smirk'"):
        choose_targets(names, "smirk")


def test_the_bounded_ridge_solve_meets_its_optimality_conditions():
    from wrinkles.rig.morph_fit import box_ridge

    rng = np.random.default_rng(5)
    a = rng.normal(size=(60, 12))
    a[:, 5] = a[:, 4] + 1e-3 * rng.normal(size=60)  # two near-duplicate columns, as ARKit beside FACS
    b = a @ np.r_[np.full(6, 1.5), rng.normal(size=6)]  # the first weights pushed past their bound
    ridge = np.full(12, 1e-2)
    lo = np.r_[np.zeros(6), np.full(6, -np.inf)]
    hi = np.r_[np.ones(6), np.full(6, np.inf)]
    x = box_ridge(a, b, ridge, lo, hi)
    grad = (a.T @ a + np.diag(ridge)) @ x - a.T @ b
    assert np.all(x >= lo - 1e-12) and np.all(x <= hi + 1e-12)
    free = (x > lo + 1e-9) & (x < hi - 1e-9)
    assert np.abs(grad[free]).max() < 1e-6  # stationary where no bound holds it
    assert np.all(grad[x <= lo + 1e-9] >= -1e-6) and np.all(grad[x >= hi - 1e-9] <= 1e-6)  # a bound holds it
    assert np.isclose(x[:4], 1.0).all()  # pushed past 1, held at 1


def test_an_exported_morph_rig_carries_its_weights_and_animates_them(tmp_path, data, capsys):
    from wrinkles.rig.export import poses_from_extras

    f = data(*ICT)
    p = _poses(
        tmp_path,
        [{"name": "jaw", "morphs": {"jawOpen": 1}}],
        {"yawn": {"morphs": {"jawOpen": 0.8, "browInnerUp_L": 0.3}}},
    )
    out = tmp_path / "ict.glb"
    assert main(["export", str(f), "--poses", str(p), "-o", str(out), "-q"]) == 0
    from helpers import validate

    assert validate(out)["numErrors"] == 0
    ch = load_character(out)
    carried = poses_from_extras(ch)
    assert carried is not None and carried.reference_poses[0].pose.morphs == {"jawOpen": 1.0}
    assert carried.expressions["yawn"].morphs == {"jawOpen": 0.8, "browInnerUp_L": 0.3}
    names = ch.skeleton.morph_names[0]
    mid = ch.pose_at("yawn", 0.5).morphs[0]  # the expression's animation: rest, expression, rest over 1 s
    assert np.isclose(mid[names.index("jawOpen")], 0.8) and np.isclose(mid[names.index("browInnerUp_L")], 0.3)
    assert np.allclose(ch.pose_at("yawn", 1.0).morphs[0], 0.0)
    a = tmp_path / "a.npy"
    b = tmp_path / "b.npy"
    assert main(["coefficients", str(out), "--expression", "yawn", "--per-vertex", "-o", str(a)]) == 0
    assert main(["coefficients", str(f), "--poses", str(p), "--expression", "yawn", "--per-vertex", "-o", str(b)]) == 0
    assert np.array_equal(np.load(a), np.load(b)) and np.load(a).max() > 0.5
