"""`wrinkles uv-landmarks`: a character's landmarks in UV space, through a render and an ID buffer."""

import json

import numpy as np
import pytest

from helpers import ROCKETBOX, one_line_error
from wrinkles.cli import main
from wrinkles.rig import load_character

pytestmark = [pytest.mark.landmarks, pytest.mark.gl]
NOSE_TIP, CHIN = 1, 152
EYE_CORNERS = [33, 133, 362, 263]


def _surface_point(uv_query, uvs, triangles, positions):
    """The mesh point whose UV is ``uv_query`` (brute force over the triangles), or None."""
    a, b, c = (uvs[triangles[:, k]] for k in range(3))
    m = np.stack([b - a, c - a], axis=-1)  # (T, 2, 2)
    det = np.linalg.det(m)
    ok = np.abs(det) > 1e-12
    lam = np.full((len(triangles), 2), -1.0)
    lam[ok] = np.linalg.solve(m[ok], (uv_query - a[ok])[..., None])[..., 0]
    inside = ok & (lam >= -1e-6).all(axis=1) & (lam.sum(axis=1) <= 1 + 1e-6)
    if not inside.any():
        return None
    t = int(np.flatnonzero(inside)[0])
    l1, l2 = lam[t]
    p = positions[triangles[t]]
    return (1 - l1 - l2) * p[0] + l1 * p[1] + l2 * p[2]


def test_uv_landmarks_of_the_demo_face_land_on_its_surface(demo_face_glb, demo_face_uv):
    glb, out = demo_face_glb, demo_face_uv
    assert out.with_suffix(".png").stat().st_size > 0  # the preview
    doc = json.loads(out.read_text())
    assert doc["scheme"] == "mediapipe-478" and len(doc["uv"]) == len(doc["position"]) == 478
    ch = load_character(glb)
    prim = ch.primitives[0]
    rest = ch.skinned_positions(ch.skeleton.rest_pose())[0]
    size = float(np.ptp(rest, axis=0).max())
    found = [i for i, u in enumerate(doc["uv"]) if u is not None]
    assert len(found) > 400
    far = []
    for i in found:
        p = _surface_point(np.array(doc["uv"][i]), prim.uvs, prim.triangles, rest)
        assert p is not None, i
        far.append(np.linalg.norm(p - np.array(doc["position"][i])) / size)
    assert max(far) < 0.01, max(far)  # each UV maps back to the surface point it names
    pos = {i: np.array(doc["position"][i]) for i in found}
    assert all(pos[NOSE_TIP][2] > pos[e][2] for e in EYE_CORNERS)  # the nose in front of the eyes (+Z)
    assert pos[CHIN][1] < pos[NOSE_TIP][1]  # the chin below the nose


def test_uv_landmarks_on_a_rig_with_placeholder_textures_and_bad_inputs(data, tmp_path, capsys):
    out = tmp_path / "rb.json"
    assert main(["uv-landmarks", str(data(*ROCKETBOX)), "-o", str(out), "-q"]) == 0
    assert "plain skin colour" in capsys.readouterr().err
    doc = json.loads(out.read_text())
    uv = np.array([u for u in doc["uv"] if u is not None])
    assert len(uv) > 380 and np.ptp(uv, axis=0).max() < 0.5  # on the face, not out on the mouth's inside
    rs = data("khronos_skinned", "RiggedSimple", "RiggedSimple.glb")
    one_line_error(capsys, ["uv-landmarks", str(rs), "-q", "-o", str(tmp_path / "x.json")], "no UVs")
    fox = data("khronos_skinned", "Fox", "Fox.glb")
    one_line_error(capsys, ["uv-landmarks", str(fox), "-q", "-o", str(tmp_path / "x.json")],
                   "try --yaw")  # fmt: skip
    assert not (tmp_path / "x.json").exists()
