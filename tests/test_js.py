"""The three.js module's maths (``js/src/maths.js``) against the Python library's: this test exports
fixtures from ``wrinkles.animate`` and ``wrinkles.rig`` on the exported demo face (bone positions in
the head frame, Eq. 4 for its expressions, Eq. 5 in both modes and with every curve, Eq. 7-8) and
runs ``node --test js/test/`` on them; every value within 1e-5."""

from __future__ import annotations

import json
import os
import shutil
import subprocess

import numpy as np
import pytest

from helpers import ROOT
from wrinkles.animate import bone_influence, vertex_coefficients
from wrinkles.animate.blend import blend_normals
from wrinkles.animate.curves import ANALYTIC, load_curve, table_curve

JS = ROOT / "js"


def _node_or_skip():
    if shutil.which("node") is None:
        if os.environ.get("CI"):
            pytest.fail("node is missing (the machine's Node.js runs the three.js module's tests)")
        pytest.skip("node is not installed")


def _fixtures(exported) -> dict:
    from wrinkles.rig import WrinkleRig, load_character
    from wrinkles.rig.bones import bone_positions, tail_offsets
    from wrinkles.rig.export import poses_from_extras

    ch = load_character(exported)
    poses = poses_from_extras(ch)
    assert poses is not None
    rig = WrinkleRig.build(ch, poses)
    out: dict = {"positions": [], "alpha": [], "coefficients": [], "curves": [], "blend": []}
    joints, weights = ch.all_joints_weights()
    sel = np.linspace(0, len(joints) - 1, 400).astype(int)  # a spread of the face's vertices
    tails = tail_offsets(ch.skeleton)
    for name in sorted(poses.expressions):
        pose = poses.expression(name).resolve(ch, name)
        world = pose.world()
        for mode in ("origin", "tail"):
            out["positions"].append(
                {
                    "name": f"{name} {mode}",
                    "worlds": world.transpose(0, 2, 1).reshape(-1).tolist(),  # column-major, as three.js
                    "head_world": world[rig.head].T.reshape(-1).tolist(),
                    "mode": mode,
                    "tails": tails.reshape(-1).tolist(),
                    "expected": bone_positions(world, rig.head, mode, tails).reshape(-1).tolist(),
                }
            )
        current = rig.positions(pose)
        alpha = bone_influence(rig.neutral_positions, current, rig.reference_positions)
        assert np.array_equal(alpha, rig.alpha(pose))
        out["alpha"].append(
            {
                "name": name,
                "neutral": rig.neutral_positions.reshape(-1).tolist(),
                "reference": [r.reshape(-1).tolist() for r in rig.reference_positions],
                "current": current.reshape(-1).tolist(),
                "expected": alpha.tolist(),
            }
        )
        if alpha.max() > 0.05:  # an expression that reaches a reference pose
            table = {"x": [0.0, 0.3, 0.7, 1.0], "y": [0.0, 0.1, 0.8, 1.0]}
            for mode in ("paper", "weighted"):
                for curve in ("theta", "smoothstep", table):
                    fn = table_curve(curve, "table") if isinstance(curve, dict) else load_curve(curve)
                    beta = vertex_coefficients(alpha, joints[sel], weights[sel], mode, fn)
                    out["coefficients"].append(
                        {
                            "name": name,
                            "mode": mode,
                            "curve": curve,
                            "alpha": alpha.tolist(),
                            "joints": joints[sel].reshape(-1).tolist(),
                            "weights": weights[sel].astype(np.float64).reshape(-1).tolist(),
                            "expected": beta.T.astype(np.float64).tolist(),
                        }
                    )
    xs = np.linspace(-0.2, 1.2, 57)
    for curve in [*ANALYTIC, {"x": [0.0, 0.5, 1.0], "y": [0.0, 0.9, 1.0]}]:
        fn = table_curve(curve, "table") if isinstance(curve, dict) else ANALYTIC[curve]
        out["curves"].append({"curve": curve, "x": xs.tolist(), "expected": np.asarray(fn(xs), float).tolist()})
    rng = np.random.default_rng(7)

    def unit(n):
        v = rng.normal(size=(n, 3)) * [0.4, 0.4, 1.0] + [0, 0, 1.5]
        return v / np.linalg.norm(v, axis=1, keepdims=True)

    base, maps = unit(50), np.stack([unit(50), unit(50)])
    coef = rng.uniform(-0.2, 1.2, (2, 50))
    for method in ("whiteout", "rnm"):
        out["blend"].append(
            {
                "method": method,
                "base": base.tolist(),
                "maps": maps.tolist(),
                "coefficients": coef.tolist(),
                "expected": blend_normals(base, maps, coef, method=method).tolist(),
            }
        )
    out["curve_names"] = list(ANALYTIC)
    return out


def _morph_fixtures(glb, tmp_path) -> list[dict]:
    """Eq. 4 for morphs on the ICT head: each primitive's coefficients ``c_kuv``, regions and morph
    term for an expression, from the targets' deltas (a spread of vertices for the term)."""
    from wrinkles.io.normalmaps import write_normal_map
    from wrinkles.render.morphs import morph_attributes, pack_coefficients
    from wrinkles.rig import WrinkleRig, load_character, load_poses

    flat = np.dstack([np.zeros((4, 4, 2)), np.ones((4, 4))])
    write_normal_map(tmp_path / "flat.png", flat)
    refs = [{"name": "brows", "wrinkle_map": "flat.png", "morphs": {"browInnerUp_L": 1, "browInnerUp_R": 0.8}},
            {"name": "jaw", "wrinkle_map": "flat.png", "morphs": {"jawOpen": 1}}]  # fmt: skip
    doc = {"reference_poses": refs, "expressions": {"a": {"morphs": {"jawOpen": 0.6, "browInnerUp_L": 0.3}}}}
    (tmp_path / "morph-poses.json").write_text(json.dumps(doc))
    ch = load_character(glb)
    poses = load_poses(tmp_path / "morph-poses.json")
    rig = WrinkleRig.build(ch, poses)
    pose = poses.expression("a").resolve(ch, "a")
    assert rig.morph is not None
    names = ch.skeleton.morph_names[0]
    tops = np.linalg.norm(np.einsum("ku,uvc->kvc", rig.morph.reference, rig.target_deltas()), axis=2).max(axis=1)
    beta = rig.morph_coefficients(pose)
    out, start = [], 0
    for i, p in enumerate(ch.primitives[:2]):
        n = len(p.positions)
        # the module's axis U is the mesh's every target, the rig's the used ones: map them
        used = {m: u for u, (_, m) in enumerate(rig.morph_targets)}
        reference = [[float(rig.morph.reference[k, used[m]]) if m in used else 0.0 for m in range(len(names))]
                     for k in range(len(refs))]  # fmt: skip
        coef = pack_coefficients(rig, i, n, 16384)
        assert coef is not None
        out.append(
            {
                "name": f"ICT primitive {i}",
                "deltas": [p.morph_positions[m].astype(np.float64).reshape(-1).tolist() for m in range(len(names))],
                "reference": reference,
                "tops": tops.tolist(),
                "pairs": [[k, rig.morph_targets[u][1]] for k, u in coef.pairs],
                "c": coef.texels.reshape(-1)[: len(coef.pairs) * n].astype(np.float64).tolist(),
                "region": morph_attributes(rig, i, n)["in_morph_region"].astype(np.float64).reshape(-1).tolist(),
                "offsets": [float(pose.morphs[0][m] - ch.skeleton.morph_defaults[0][m]) for m in range(len(names))],
                "expected": beta[start : start + n].T.astype(np.float64).tolist(),
            }
        )
        start += n
    return out


def test_the_modules_maths_is_the_python_librarys(demo_face_exported, tmp_path, data):
    _node_or_skip()
    fixtures = _fixtures(demo_face_exported[2])
    fixtures["morphs"] = _morph_fixtures(data("ict_facekit", "ict_face_morphs.glb"), tmp_path)
    assert len(fixtures["coefficients"]) >= 6 and len(fixtures["alpha"]) >= 6  # expressions that move bones
    path = tmp_path / "fixtures.json"
    path.write_text(json.dumps(fixtures))
    r = subprocess.run(
        ["node", "--test", "--test-reporter=tap", str(JS / "test")],
        capture_output=True,
        text=True,
        timeout=120,
        env={**os.environ, "WRINKLES_FIXTURES": str(path)},
    )
    assert r.returncode == 0, r.stdout[-3000:] + r.stderr[-2000:]
    assert "# fail 0" in r.stdout and "# skipped 0" in r.stdout, r.stdout[-2000:]
