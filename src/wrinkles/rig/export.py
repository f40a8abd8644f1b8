"""One glb that carries it all: the character, its wrinkle maps as images, and its reference
poses, expressions, head bone, bone-position mode and curve in ``extras.wrinkles`` of the glTF
root; each expression also a glTF animation (rest, expression, rest over 1 s).

The ``extras.wrinkles`` schema (version 2; version 1 had no ``morphs`` and is still read)::

    {"version": 2,
     "head_bone": {"node": N, "name": "..."},
     "bone_position": "origin" | "tail",
     "curve": "theta" | {"x": [...], "y": [...]},
     "reference_poses": [{"name": "...", "wrinkle_map": {"image": I},
                          "pose": {"<bone name>": {"node": N, "translation": [3], "rotation": [4], "scale": [3]}},
                          "morphs": {"<morph target name>": weight},
                          "curve": "theta" | {"x": [...], "y": [...]}}],  (its own curve; optional)
     "expressions": {"<name>": {"pose": {...as above...}, "morphs": {...}, "animation": A}}}

Poses are absolute local transforms (rest values where a bone is not named); ``node`` is the
bone's node index, checked against its name on reading. ``morphs`` holds the weights that differ
from the meshes' defaults, by target name; each expression's animation moves them too (a
``weights`` channel per mesh node with morph targets).
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from ..io.gltf_container import COMPONENT_DTYPES, _bad, _Obj, _read_document, _Reader
from ..io.gltf_validate import ARRAYS, validate_document
from ..io.gltf_write import glb_container
from .poses import PosesFile, PoseSpec, ReferencePose, parse_morphs

SCHEMA_VERSION = 2
READ_VERSIONS = (1, 2)
ANIMATION_SECONDS = 1.0


class _Bin:
    """The new binary chunk: the old buffers' bytes, then what the export adds."""

    def __init__(self):
        self.data = bytearray()

    def add(self, raw: bytes) -> tuple[int, int]:
        self.data.extend(b"\0" * (-len(self.data) % 4))
        off = len(self.data)
        self.data.extend(raw)
        return off, len(raw)


def _view(doc: dict, b: _Bin, raw: bytes, target: int | None = None) -> int:
    off, n = b.add(raw)
    view = {"buffer": 0, "byteOffset": off, "byteLength": n}
    if target is not None:
        view["target"] = target
    doc["bufferViews"].append(view)
    return len(doc["bufferViews"]) - 1


def _accessor(doc: dict, b: _Bin, arr: np.ndarray, ctype: int, kind: str, minmax: bool = False, target=None) -> int:
    arr = np.ascontiguousarray(arr.astype(COMPONENT_DTYPES[ctype]))
    acc = {"bufferView": _view(doc, b, arr.tobytes(), target), "componentType": ctype, "count": len(arr), "type": kind}
    if minmax:
        flat = arr.reshape(len(arr), -1)
        acc["min"], acc["max"] = flat.min(0).tolist(), flat.max(0).tolist()
    doc["accessors"].append(acc)
    return len(doc["accessors"]) - 1


def _pose_doc(pose, rest, names: list[str]) -> dict:
    out = {}
    for j, name in enumerate(names):
        same = (np.allclose(pose.translation[j], rest.translation[j]) and np.allclose(pose.rotation[j], rest.rotation[j])
                and np.allclose(pose.scale[j], rest.scale[j]))  # fmt: skip
        if not same:
            out[name] = {"node": j, "translation": pose.translation[j].tolist(), "rotation": pose.rotation[j].tolist(),
                         "scale": pose.scale[j].tolist()}  # fmt: skip
    return out


def _own_curve(ref: ReferencePose, folder: Path) -> dict:
    """A reference pose's own curve for ``extras.wrinkles``: ``{"curve": name or table}`` (none: no key)."""
    from ..animate.curves import ANALYTIC

    c = ref.curve
    if c is None:
        return {}
    if isinstance(c, dict) or c in ANALYTIC:
        return {"curve": c}
    table = json.loads((folder / c).read_text())  # checked when the rig was read
    return {"curve": {"x": table["x"], "y": table["y"]}}


def _morph_doc(pose, rest) -> dict[str, float]:
    """The morph weights of ``pose`` that differ from the rest pose's, by target name."""
    out = {}
    for mesh, names in pose.skeleton.morph_names.items():
        now, base = pose.morphs.get(mesh, rest.morphs[mesh]), rest.morphs[mesh]
        for k, n in enumerate(names):
            if now[k] != base[k]:
                out[n] = float(now[k])
    return out


def _weight_channels(doc: dict, b: _Bin, pose, rest, times: int, channels: list, samplers: list) -> None:
    """A ``weights`` channel (rest, pose, rest) for every mesh node whose morph weights the pose moves."""
    sk = pose.skeleton
    for node, mesh in sk.node_meshes.items():
        if mesh not in sk.morph_names or np.array_equal(pose.morphs.get(mesh, rest.morphs[mesh]), rest.morphs[mesh]):
            continue
        values = np.concatenate([rest.morphs[mesh], pose.morphs[mesh], rest.morphs[mesh]]).astype(np.float32)
        samplers.append({"input": times, "output": _accessor(doc, b, values[:, None], 5126, "SCALAR")})
        channels.append({"sampler": len(samplers) - 1, "target": {"node": int(node), "path": "weights"}})


def _animation(doc: dict, b: _Bin, name: str, pose, rest, times: int) -> int:
    channels: list = []
    samplers: list = []
    _weight_channels(doc, b, pose, rest, times, channels, samplers)
    for j in range(len(pose.translation)):
        for path, a, r in (("translation", pose.translation, rest.translation), ("rotation", pose.rotation, rest.rotation),
                           ("scale", pose.scale, rest.scale)):  # fmt: skip
            if np.allclose(a[j], r[j]):
                continue
            values = np.stack([r[j], a[j], r[j]]).astype(np.float32)
            samplers.append(
                {"input": times, "output": _accessor(doc, b, values, 5126, "VEC3" if path != "rotation" else "VEC4")}
            )
            channels.append({"sampler": len(samplers) - 1, "target": {"node": j, "path": path}})
    doc.setdefault("animations", []).append({"name": name, "samplers": samplers, "channels": channels})
    return len(doc["animations"]) - 1


def _clean_skin_attributes(doc: dict, r: _Reader) -> list[tuple[dict, str, np.ndarray, int]]:
    """Each primitive's JOINTS and WEIGHTS sets rewritten for the validator: the weights renormalised
    to sum 1 over all sets (float), a slot of weight 0 given joint 0. Read before the buffers move;
    returns ``(attributes, name, values, component type)`` to append."""
    out = []
    for mesh in doc.get("meshes", []):
        for prim in mesh.get("primitives", []):
            attrs = prim.get("attributes", {})
            sets = [k for k in range(4) if f"JOINTS_{k}" in attrs and f"WEIGHTS_{k}" in attrs]
            if not sets:
                continue
            weights = [r.accessor(attrs[f"WEIGHTS_{k}"]).astype(np.float64) for k in sets]
            total = np.sum([w.sum(axis=1) for w in weights], axis=0)[:, None]
            for k, w in zip(sets, weights, strict=True):
                w = np.where(total > 0, w / np.where(total > 0, total, 1.0), w)
                joints = np.where(w > 0, r.accessor(attrs[f"JOINTS_{k}"], as_float=False), 0)
                ctype = doc["accessors"][attrs[f"JOINTS_{k}"]]["componentType"]
                out.append((attrs, f"JOINTS_{k}", joints, ctype))
                out.append((attrs, f"WEIGHTS_{k}", w, 5126))
    return out


def _replace_textures(doc: dict, b: _Bin, base_color: bytes | None, normal_map: bytes | None) -> None:
    """Every material's base colour (its factor then white) and normal map replaced by these images."""
    for data, slot in ((base_color, "base"), (normal_map, "normal")):
        if data is None:
            continue
        mime = "image/png" if data[:4] == b"\x89PNG" else "image/jpeg"
        doc["images"].append({"bufferView": _view(doc, b, data), "mimeType": mime})
        doc["textures"].append({"source": len(doc["images"]) - 1})
        t = len(doc["textures"]) - 1
        if not doc["materials"]:
            doc["materials"].append({"name": "wrinkles"})
            for mesh in doc.get("meshes", []):
                for prim in mesh.get("primitives", []):
                    prim.setdefault("material", 0)
        for m in doc["materials"]:
            if slot == "base":
                pbr = m.setdefault("pbrMetallicRoughness", {})
                pbr["baseColorTexture"] = {"index": t}
                pbr["baseColorFactor"] = [1.0, 1.0, 1.0, 1.0]
            else:
                m["normalTexture"] = {"index": t}


def export_glb(character_path: Path, poses: PosesFile, rig, curve_spec: str, maps: list[bytes],
               base_color: bytes | None = None, normal_map: bytes | None = None) -> bytes:  # fmt: skip
    """The character's glb with ``maps`` (PNG bytes, one per reference pose) embedded and the poses in
    ``extras.wrinkles``; each expression also an animation. ``base_color`` and ``normal_map`` (PNG
    or JPEG bytes) replace every material's textures.

    Parameters
    ----------
    character_path : Path
        The character's glTF file.
    poses : PosesFile
        Its reference poses and expressions.
    rig : WrinkleRig
        The rig they make.
    curve_spec : str
        A curve name or a JSON table's path.
    maps : list of bytes
        PNG bytes of each reference pose's wrinkle map.
    base_color, normal_map : bytes, optional
        Replacement textures.

    Returns
    -------
    bytes
        The glb (valid glTF 2.0; the maps as images, ``extras.wrinkles`` as
        ``docs/guide/export.md`` describes).
    """
    doc, blob = _read_document(character_path)
    validate_document(doc, lambda why: _bad(character_path, why))
    for k in ARRAYS:
        doc.setdefault(k, [])
    r = _Reader(_Obj({**doc}), character_path, blob)
    skin_attributes = _clean_skin_attributes(doc, r)
    b = _Bin()
    starts = [b.add(r.buffer(i))[0] for i in range(len(doc["buffers"]))]
    for v in doc["bufferViews"]:
        v["byteOffset"] = starts[v["buffer"]] + v.get("byteOffset", 0)
        v["buffer"] = 0
    for img in doc["images"]:
        if img.get("uri") is not None:
            data, _ = r._uri_bytes(img.pop("uri"), "image")
            img["bufferView"] = _view(doc, b, data)
            img.setdefault("mimeType", "image/png" if data[:4] == b"\x89PNG" else "image/jpeg")
    for attrs, name, values, ctype in skin_attributes:
        attrs[name] = _accessor(doc, b, values, ctype, "VEC4", target=34962)
    _replace_textures(doc, b, base_color, normal_map)
    ch = rig.character
    names, rest = ch.skeleton.names, ch.skeleton.rest_pose()
    refs = []
    for ref, png, local in zip(poses.reference_poses, maps, rig.reference_local, strict=True):
        doc["images"].append(
            {"bufferView": _view(doc, b, png), "mimeType": "image/png", "name": f"wrinkles {ref.name}"}
        )
        refs.append(
            {"name": ref.name, "wrinkle_map": {"image": len(doc["images"]) - 1}, "pose": _pose_doc(local, rest, names),
             "morphs": _morph_doc(local, rest), **_own_curve(ref, poses.path.parent)}
        )  # fmt: skip
    times = _accessor(
        doc, b, np.array([[0.0], [ANIMATION_SECONDS / 2], [ANIMATION_SECONDS]]), 5126, "SCALAR", minmax=True
    )
    exprs = {}
    for name, spec in poses.expressions.items():
        pose = spec.resolve(ch, f"expression {name!r}")
        exprs[name] = {
            "pose": _pose_doc(pose, rest, names), "morphs": _morph_doc(pose, rest),
            "animation": _animation(doc, b, name, pose, rest, times),
        }  # fmt: skip
    curve = curve_spec if not curve_spec.lower().endswith(".json") else json.loads(Path(curve_spec).read_text())
    doc.setdefault("extras", {})
    if not isinstance(doc["extras"], dict):
        doc["extras"] = {"original": doc["extras"]}
    doc["extras"]["wrinkles"] = {
        "version": SCHEMA_VERSION,
        "head_bone": {"node": int(rig.head), "name": names[rig.head]},
        "bone_position": rig.bone_position,
        "curve": curve,
        "reference_poses": refs,
        "expressions": exprs,
    }
    doc["buffers"] = [{"byteLength": len(b.data)}]
    for k in ARRAYS:
        if not doc[k]:
            del doc[k]
    return glb_container(doc, bytes(b.data))


def poses_from_extras(character) -> PosesFile | None:
    """The poses a glb exported by wrinkles carries (``extras.wrinkles``), or None when it has none.

    Parameters
    ----------
    character : Character
        A character read from a glb.

    Returns
    -------
    PosesFile or None
    """
    extras = character.data.extras
    w = extras.get("wrinkles") if isinstance(extras, dict) else None
    if w is None:
        return None
    path = character.path
    if not isinstance(w, dict) or w.get("version") not in READ_VERSIONS:
        raise _bad(path, f"extras.wrinkles is not version {SCHEMA_VERSION} (or 1) of the wrinkles schema")
    names = character.skeleton.names

    def spec(pose: dict, where: str, morphs=None) -> PoseSpec:
        joints = {}
        for name, t in (pose or {}).items():
            if (
                not isinstance(t, dict)
                or t.get("node") is None
                or not 0 <= t["node"] < len(names)
                or names[t["node"]] != name
            ):
                raise _bad(path, f"extras.wrinkles: {where}: bone {name!r} does not match its node index")
            joints[name] = {k: t[k] for k in ("translation", "rotation", "scale") if k in t}
        return PoseSpec(
            joints=joints, morphs=parse_morphs(path, f"extras.wrinkles: {where}", morphs or {}, "glTF file")
        )

    refs = []
    for r in w.get("reference_poses", []):
        img = r.get("wrinkle_map", {}).get("image")
        if not isinstance(img, int) or img not in character.data.image_bytes:
            raise _bad(path, f"extras.wrinkles: reference pose {r.get('name')!r} names no embedded image")
        where = f"reference pose {r['name']!r}"
        own = r.get("curve")
        if own is not None and not isinstance(own, (str, dict)):
            raise _bad(path, f"extras.wrinkles: {where}: 'curve' must be a name or a table")
        refs.append(ReferencePose(str(r["name"]), path, spec(r.get("pose", {}), where, r.get("morphs")),
                                  image=character.data.image_bytes[img], curve=own))  # fmt: skip
    exprs = {
        str(n): spec(e.get("pose", {}), f"expression {n!r}", e.get("morphs"))
        for n, e in w.get("expressions", {}).items()
    }
    head = w.get("head_bone", {}).get("name")
    return PosesFile(path, head, str(w.get("bone_position", "origin")), refs, exprs)


def curve_from_extras(character) -> str | dict | None:
    """The curve an exported glb names (a name or a sampled table), or None.

    Parameters
    ----------
    character : Character
        A character read from an exported glb.

    Returns
    -------
    str, dict or None
        A curve name, a ``{"x", "y"}`` table, or None.
    """
    extras = character.data.extras
    w = extras.get("wrinkles") if isinstance(extras, dict) else None
    return None if w is None else w.get("curve")
