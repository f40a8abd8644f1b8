"""Fuzz cases of faces with morph targets (issue 34): the demo face's ARKit rig broken in its
targets, and poses naming targets it does not have; and the skin data made as strict as the
README says (joints past the skin, NaN weights, singular inverse bind matrices, a 64 GiB buffer)."""

from __future__ import annotations

import json
import struct
from pathlib import Path

from wrinkles import limits as L

from .glb import element_offset, read_asset


def _targets(doc):
    for m in doc.get("meshes", []):
        for p in m.get("primitives", []):
            if p.get("targets"):
                return m, p
    return None, None


def _target_copy(**changes):
    """The first target's POSITION pointed at a copy of its accessor with ``changes``."""

    def mutate(doc, blob):
        _, p = _targets(doc)
        if p is None:
            return None
        a = dict(doc["accessors"][p["targets"][0]["POSITION"]], **changes)
        a.pop("min", None), a.pop("max", None)
        doc["accessors"].append(a)
        p["targets"][0]["POSITION"] = len(doc["accessors"]) - 1
        return doc, blob

    return mutate


def _target_nan(doc, blob):
    _, p = _targets(doc)
    off = None if p is None else element_offset(doc, p["targets"][0]["POSITION"])
    if off is None or blob is None:
        return None
    struct.pack_into("<f", blob, off, float("nan"))
    return doc, blob


def _names_short(doc, blob):
    m, _ = _targets(doc)
    if m is None or "targetNames" not in m.get("extras", {}):
        return None
    m["extras"]["targetNames"] = m["extras"]["targetNames"][:-1]
    return doc, blob


def _too_many(doc, blob):
    m, p = _targets(doc)
    if m is None:
        return None
    p["targets"] = [p["targets"][0]] * (L.MAX_MORPH_TARGETS + 1)
    m.pop("weights", None), m.pop("extras", None)
    return doc, blob


def _weights_short(doc, blob):
    m, _ = _targets(doc)
    if m is None:
        return None
    m["weights"] = [0.0]
    return doc, blob


def _joint_index(value: int):
    """The first vertex's first joint set to ``value`` (clamped to what its component type holds)."""

    def mutate(doc, blob):
        for m in doc.get("meshes", []):
            for p in m.get("primitives", []):
                a = p.get("attributes", {}).get("JOINTS_0")
                off = None if a is None else element_offset(doc, a)
                if off is None or blob is None:
                    continue
                small = doc["accessors"][a]["componentType"] == 5121
                struct.pack_into("<B" if small else "<H", blob, off, min(value, 255 if small else 65535))
                return doc, blob
        return None

    return mutate


def _ibm_zero(doc, blob):
    skins = [s for s in doc.get("skins", []) if "inverseBindMatrices" in s]
    if not skins or blob is None:
        return None
    a = skins[0]["inverseBindMatrices"]
    off = element_offset(doc, a)
    if off is None:
        return None
    n = doc["accessors"][a]["count"]
    blob[off : off + 64 * n] = bytes(64 * n)
    return doc, blob


HUGE = "huge.bin"  # written beside the asset by the case builder: a sparse file of 64 GiB


def _huge_buffer(doc, blob):
    doc["buffers"].append({"uri": HUGE, "byteLength": 16})
    return doc, blob


MORPH_MUTATIONS = [
    ("target-count-short", _target_copy(count=1), "bad", "must match"),
    ("target-vec2", _target_copy(type="VEC2"), "bad", "VEC3"),
    ("target-nan", _target_nan, "bad", "NaN"),
    ("target-names-short", _names_short, "bad", "targetNames"),
    ("targets-over-limit", _too_many, "bad", "MAX_MORPH_TARGETS"),
    ("mesh-weights-short", _weights_short, "bad", "weights"),
]
SKIN_MUTATIONS = [
    ("joints-past-skin", _joint_index(200), "bad", "the skin has"),
    ("joints-65535", _joint_index(65535), "bad", "the skin has"),
    ("ibm-all-zero", _ibm_zero, "bad", "singular"),
    ("buffer-64gib", _huge_buffer, "bad", "MAX_FILE_BYTES"),
]


def arkit_base(root: Path):
    """The demo face with its ARKit targets, and a poses file of morph reference poses (crease maps)."""
    from wrinkles.demo import face as F
    from wrinkles.demo.arkit import arkit_targets
    from wrinkles.demo.build import write_crease_poses, write_face
    from wrinkles.rig import load_character

    folder = root / "bases" / "arkit"
    folder.mkdir(parents=True, exist_ok=True)
    glb = write_face(folder, targets=arkit_targets(load_character(write_face(folder))))
    write_crease_poses(folder, 64)
    maps = {"brows_up": "w-brows_up.png", "frown": "w-frown.png"}
    doc = {
        "reference_poses": [
            {"name": n, "wrinkle_map": maps[n], "morphs": w} for n, w in F.ARKIT_REFERENCE_POSES.items()
        ],
        "expressions": {
            **{n: {"morphs": w} for n, w in F.ARKIT_EXPRESSIONS.items()},
            "grin": {"morphs": {"mouthGrin": 1}},
        },
    }
    (folder / "poses.json").write_text(json.dumps(doc))
    bad = dict(doc, reference_poses=[{"name": "x", "wrinkle_map": maps["frown"], "morphs": {"browSideways": 1}}])
    (folder / "poses-unknown-target.json").write_text(json.dumps(bad))
    return glb, folder / "poses.json", folder / "poses-unknown-target.json", read_asset(glb)
