"""Skeletons, FK, LBS, bone positions, poses files, and the wrinkle rig on the Rocketbox face."""

import json

import numpy as np
import pytest

from gltf_builder import two_bone_strip
from helpers import BROWS, ROCKETBOX, poses_file
from wrinkles import WrinklesError
from wrinkles.rig import WrinkleRig, lbs, load_character, load_poses
from wrinkles.rig.bones import bone_positions, tail_offsets
from wrinkles.rig.transforms import axis_angle_quat, quat_to_matrix, trs_to_matrix


def _fk_recursive(sk, local):
    world = [None] * len(sk)

    def get(i):
        if world[i] is None:
            p = sk.parents[i]
            world[i] = local[i] if p < 0 else get(p) @ local[i]
        return world[i]

    return np.stack([get(i) for i in range(len(sk))])


def _random_pose(ch, rng, degrees=25):
    pose = ch.skeleton.rest_pose()
    for j in ch.joint_nodes:
        q = axis_angle_quat(rng.normal(size=3), rng.uniform(-degrees, degrees))
        pose.set(int(j), rotation=q, translation=pose.translation[j] + rng.normal(scale=0.01, size=3))
    return pose


@pytest.mark.parametrize(
    "parts",
    [("khronos_skinned", "CesiumMan", "CesiumMan.glb"), ROCKETBOX, ("robot_expressive", "RobotExpressive.glb")],
    ids=lambda p: p[-1],
)
def test_fk_and_lbs_against_an_independent_computation(data, parts):
    ch = load_character(data(*parts))
    pose = _random_pose(ch, np.random.default_rng(0))
    local = np.stack(
        [trs_to_matrix(t, r, s) for t, r, s in zip(pose.translation, pose.rotation, pose.scale, strict=False)]
    )
    ref_world = _fk_recursive(ch.skeleton, local)
    assert np.allclose(pose.world(), ref_world, atol=1e-9)
    for prim, pos in zip(ch.primitives, ch.skinned_positions(pose), strict=False):
        skin = ch.skins[prim.skin]
        for v in np.random.default_rng(1).choice(len(prim.positions), 50):
            acc = np.zeros(3)
            for j, w in zip(prim.joints[v], prim.weights[v], strict=False):
                m = ref_world[skin.joints[j]] @ skin.inverse_bind[j]
                acc += w * (m[:3, :3] @ prim.positions[v] + m[:3, 3])
            assert np.allclose(pos[v], acc, atol=1e-6)


def test_lbs_with_identity_matrices_is_the_identity():
    p = np.random.default_rng(2).normal(size=(30, 3))
    j = np.zeros((30, 4), int)
    w = np.tile([1.0, 0, 0, 0], (30, 1))
    assert np.allclose(lbs(p, j, w, np.eye(4)[None]), p)


def test_quaternion_matrix_is_a_rotation():
    q = axis_angle_quat([1, 2, 3], 73.0)
    m = quat_to_matrix(q)
    assert np.allclose(m @ m.T, np.eye(3)) and np.linalg.det(m) == pytest.approx(1)
    axis = np.array([1, 2, 3]) / np.sqrt(14)
    assert np.allclose(m @ axis, axis)


def test_tails_follow_the_child_joint(tmp_path):
    ch = load_character(two_bone_strip().write_glb(tmp_path / "s.glb"))
    tails = tail_offsets(ch.skeleton)
    assert np.allclose(tails[0], [0, 1, 0])  # root's tail: the child
    assert np.allclose(tails[1], [0, 1, 0])  # the leaf: along +Y, its own length
    pose = ch.skeleton.rest_pose().set(0, rotation=axis_angle_quat([0, 0, 1], 90))
    # in the root's own frame nothing moves; in a fixed frame (node 2, the mesh node) the tail turns
    pos = bone_positions(pose.world(), 2, "tail", tails)
    assert np.allclose(pos[0], [-1, 0, 0]) and np.allclose(bone_positions(pose.world(), 2)[0], [0, 0, 0])


# --- the Rocketbox face ---------------------------------------------------------------------


@pytest.fixture
def rocketbox(data, tmp_path):
    ch = load_character(data(*ROCKETBOX))
    poses = load_poses(poses_file(tmp_path))
    return ch, poses, WrinkleRig.build(ch, poses)


def test_the_head_bone_is_found(rocketbox):
    ch, _, rig = rocketbox
    assert ch.skeleton.names[rig.head] == "Bip01 Head"


def test_a_rigid_head_motion_gives_alpha_zero(rocketbox):
    ch, poses, rig = rocketbox
    turn = poses.expression("head_turn").resolve(ch, "head_turn")
    assert np.abs(rig.alpha(turn)).max() < 1e-9
    neck = ch.skeleton.rest_pose().set("Bip01 Neck", rotation=axis_angle_quat([1, 1, 0], 40))
    neck.set("Bip01 Pelvis", translation=[0.3, 1.0, -0.2])
    assert np.abs(rig.alpha(neck)).max() < 1e-9
    assert np.abs(rig.coefficients(neck)).max() == 0


def test_moving_the_brows_raises_that_pose_and_the_forehead_only(rocketbox):
    ch, poses, rig = rocketbox
    half = poses.expression("surprise").resolve(ch, "surprise")  # halfway to brows_up
    alpha = rig.alpha(half)
    brows = [ch.skeleton.index(b) for b in BROWS]
    assert np.allclose(alpha[0, brows], 0.5, atol=1e-6)
    others = np.setdiff1d(np.arange(alpha.shape[1]), brows)
    assert np.abs(alpha[0, others]).max() < 1e-9
    # the frown pose moves the inner brows inward and down: the raise projects negatively, so 0
    assert alpha[1].max() == pytest.approx(0.0, abs=1e-9)
    coef = rig.coefficients(half)
    assert coef[:, 1].max() == 0
    raised = coef[:, 0] > 0
    assert raised.sum() > 20
    assert np.allclose(coef[raised, 0].min(), 0.5, atol=1e-6)  # theta(0.5) = 0.5, summed then clamped
    # where are they: above the eyes, on the front of the head
    rest = np.concatenate(ch.skinned_positions(ch.skeleton.rest_pose()))
    world = ch.skeleton.rest_pose().world()
    eye_y = world[[ch.skeleton.index("Bip01 LEye"), ch.skeleton.index("Bip01 REye")], 1, 3].mean()
    mouth_y = world[ch.skeleton.index("Bip01 MUpperLip"), 1, 3]
    assert rest[raised, 1].min() > mouth_y
    assert np.median(rest[raised, 1]) > eye_y
    assert np.mean(rest[raised, 1] > eye_y - 0.01) > 0.9


def test_weighted_mode_and_tail_positions(rocketbox):
    ch, poses, _ = rocketbox
    half = poses.expression("surprise").resolve(ch, "surprise")
    rig = WrinkleRig.build(ch, poses, bone_position="tail")
    assert rig.alpha(half)[0].max() > 0.3
    w = WrinkleRig.build(ch, poses).coefficients(half, mode="weighted")
    p = WrinkleRig.build(ch, poses).coefficients(half, mode="paper")
    assert (w <= p + 1e-12).all() and w.max() > 0


@pytest.mark.parametrize(
    "change, words",
    [
        (
            lambda d: d["reference_poses"][1]["pose"].update({"Bip01 Nonexistent": {"offset": [0, 0, 0.1]}}),
            "Nonexistent",
        ),
        (
            lambda d: d["reference_poses"].extend([dict(d["reference_poses"][1], name=f"p{i}") for i in range(3)]),
            "at most 4",
        ),
        (lambda d: d["reference_poses"][1].update({"wrinkle_map": "missing.png"}), "missing"),
        (lambda d: d["reference_poses"][1].update({"wrinkle_map": "photo.png"}), "not a normal map"),
        (lambda d: d["reference_poses"][2]["pose"]["Bip01 LInnerEyebrow"].update({"spin": 1}), "unknown key 'spin'"),
        (
            lambda d: d["reference_poses"][2]["pose"]["Bip01 LInnerEyebrow"].update({"offset": [1, 2]}),
            "list of 3 numbers",
        ),
        (lambda d: d.update({"bone_position": "middle"}), "bone_position"),
    ],
)
def test_bad_poses_files(data, tmp_path, change, words):
    from wrinkles.io import write_png

    path = poses_file(tmp_path)
    write_png(tmp_path / "photo.png", np.random.default_rng(0).integers(0, 255, (16, 16, 3), dtype=np.uint8))
    doc = json.loads(path.read_text())
    change(doc)
    path.write_text(json.dumps(doc))
    ch = load_character(data(*ROCKETBOX))
    with pytest.raises(WrinklesError, match=words):
        WrinkleRig.build(ch, load_poses(path))


def test_malformed_poses_json(tmp_path):
    (tmp_path / "p.json").write_text('{"reference_poses": [')
    with pytest.raises(WrinklesError, match="malformed JSON"):
        load_poses(tmp_path / "p.json")


def test_reference_pose_from_an_animation(data, tmp_path):
    ch = load_character(data("khronos_skinned", "Fox", "Fox.glb"))
    path = poses_file(
        tmp_path,
        refs=[{"name": "survey", "wrinkle_map": "forehead.png", "animation": "Survey", "time": 1.0}],
        extra={"head_bone": "b_Head_05"},
    )
    rig = WrinkleRig.build(ch, load_poses(path))
    assert ch.skeleton.names[rig.head] == "b_Head_05"
    same = ch.pose_at("Survey", 1.0)
    a = rig.alpha(same)
    moved = np.linalg.norm(rig.reference_positions[0] - rig.neutral_positions, axis=1) > 1e-4
    assert moved.any() and np.allclose(a[0, moved], 1.0)
