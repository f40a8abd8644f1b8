"""Writing a skinned character as a binary glTF 2.0 (``.glb``), textures embedded."""

from __future__ import annotations

import json
import os
import struct
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .atomic import atomic_write_bytes

FLOAT, USHORT, UINT = 5126, 5123, 5125


@dataclass
class SkinnedMeshData:
    """One skinned mesh and its skeleton, as :func:`glb_bytes` writes them."""

    positions: np.ndarray  # (V, 3)
    normals: np.ndarray  # (V, 3)
    tangents: np.ndarray  # (V, 4)
    uvs: np.ndarray  # (V, 2)
    joints: np.ndarray  # (V, 4) indices into the joint list
    weights: np.ndarray  # (V, 4)
    triangles: np.ndarray  # (T, 3)
    joint_names: list[str]
    joint_parents: list[int]  # -1 for the root
    joint_translations: np.ndarray  # (J, 3) local rest translations (rest rotations are identity)
    base_color_png: bytes
    normal_png: bytes
    name: str = "face"
    # morph targets: (name, position deltas (V, 3), normal deltas (V, 3)), written with extras.targetNames
    targets: list[tuple[str, np.ndarray, np.ndarray]] = field(default_factory=list)


class _Bin:
    def __init__(self):
        self.data = bytearray()
        self.views: list[dict] = []
        self.accessors: list[dict] = []

    def add(self, arr: np.ndarray, ctype: int, kind: str, target: int | None = None, minmax: bool = False) -> int:
        while len(self.data) % 4:
            self.data.append(0)
        raw = np.ascontiguousarray(arr).tobytes()
        view = {"buffer": 0, "byteOffset": len(self.data), "byteLength": len(raw)}
        if target:
            view["target"] = target
        self.data.extend(raw)
        self.views.append(view)
        acc = {"bufferView": len(self.views) - 1, "componentType": ctype, "count": len(arr), "type": kind}
        if minmax:
            acc["min"] = np.asarray(arr).min(axis=0).astype(float).tolist()
            acc["max"] = np.asarray(arr).max(axis=0).astype(float).tolist()
        self.accessors.append(acc)
        return len(self.accessors) - 1

    def image(self, png: bytes) -> int:
        while len(self.data) % 4:
            self.data.append(0)
        self.views.append({"buffer": 0, "byteOffset": len(self.data), "byteLength": len(png)})
        self.data.extend(png)
        return len(self.views) - 1


def glb_bytes(m: SkinnedMeshData) -> bytes:
    """A glTF 2.0 binary (``.glb``) of one skinned mesh with its skeleton, textures and material."""
    b = _Bin()
    attrs = {
        "POSITION": b.add(m.positions.astype(np.float32), FLOAT, "VEC3", 34962, minmax=True),
        "NORMAL": b.add(m.normals.astype(np.float32), FLOAT, "VEC3", 34962),
        "TANGENT": b.add(m.tangents.astype(np.float32), FLOAT, "VEC4", 34962),
        "TEXCOORD_0": b.add(m.uvs.astype(np.float32), FLOAT, "VEC2", 34962),
        "JOINTS_0": b.add(m.joints.astype(np.uint16), USHORT, "VEC4", 34962),
        "WEIGHTS_0": b.add(m.weights.astype(np.float32), FLOAT, "VEC4", 34962),
    }
    indices = b.add(m.triangles.astype(np.uint32).reshape(-1), UINT, "SCALAR", 34963)
    targets = [
        {"POSITION": b.add(dp.astype(np.float32), FLOAT, "VEC3", 34962, minmax=True),
         "NORMAL": b.add(dn.astype(np.float32), FLOAT, "VEC3", 34962)}
        for _, dp, dn in m.targets
    ]  # fmt: skip
    world = np.zeros((len(m.joint_names), 3))
    for j, p in enumerate(m.joint_parents):
        world[j] = m.joint_translations[j] + (world[p] if p >= 0 else 0)
    ibm = np.tile(np.eye(4), (len(world), 1, 1))
    ibm[:, :3, 3] = -world
    ibm_acc = b.add(ibm.transpose(0, 2, 1).reshape(-1, 16).astype(np.float32), FLOAT, "MAT4")
    img_base, img_normal = b.image(m.base_color_png), b.image(m.normal_png)
    nj = len(m.joint_names)
    nodes = []
    for j, name in enumerate(m.joint_names):
        node: dict[str, object] = {"name": name, "translation": [float(v) for v in m.joint_translations[j]]}
        kids = [k for k, p in enumerate(m.joint_parents) if p == j]
        if kids:
            node["children"] = kids
        nodes.append(node)
    nodes.append({"name": m.name, "mesh": 0, "skin": 0})
    roots = [j for j, p in enumerate(m.joint_parents) if p < 0]
    doc = {
        "asset": {"version": "2.0", "generator": "wrinkles"},
        "scene": 0,
        "scenes": [{"nodes": [*roots, nj]}],
        "nodes": nodes,
        "meshes": [_mesh(m, attrs, indices, targets)],
        "skins": [{"name": "face", "joints": list(range(nj)), "inverseBindMatrices": ibm_acc, "skeleton": roots[0]}],
        "materials": [
            {
                "name": "skin",
                "pbrMetallicRoughness": {
                    "baseColorTexture": {"index": 0},
                    "metallicFactor": 0.0,
                    "roughnessFactor": 0.6,
                },
                "normalTexture": {"index": 1},
            }
        ],
        "textures": [{"source": 0, "sampler": 0}, {"source": 1, "sampler": 0}],
        "samplers": [{"magFilter": 9729, "minFilter": 9987, "wrapS": 33071, "wrapT": 33071}],
        "images": [
            {"bufferView": img_base, "mimeType": "image/png"},
            {"bufferView": img_normal, "mimeType": "image/png"},
        ],
        "accessors": b.accessors,
        "bufferViews": b.views,
        "buffers": [{"byteLength": len(b.data)}],
    }
    return glb_container(doc, bytes(b.data))


def _mesh(m: SkinnedMeshData, attrs: dict, indices: int, targets: list[dict]) -> dict:
    prim: dict = {"attributes": attrs, "indices": indices, "material": 0}
    mesh: dict = {"name": m.name, "primitives": [prim]}
    if targets:
        prim["targets"] = targets
        mesh["weights"] = [0.0] * len(targets)
        mesh["extras"] = {"targetNames": [t[0] for t in m.targets]}
    return mesh


def glb_container(doc: dict, blob: bytes) -> bytes:
    """A GLB file (glTF 2.0 spec, section 4.4): the JSON chunk padded with spaces, the BIN chunk with
    zeros, each to 4 bytes. NaN and Infinity are refused: they are not JSON."""
    js = json.dumps(doc, separators=(",", ":"), allow_nan=False).encode()
    js += b" " * (-len(js) % 4)
    binary = blob + b"\0" * (-len(blob) % 4)
    total = 12 + 8 + len(js) + 8 + len(binary)
    return (
        b"glTF"
        + struct.pack("<II", 2, total)
        + struct.pack("<I", len(js))
        + b"JSON"
        + js
        + struct.pack("<I", len(binary))
        + b"BIN\0"
        + binary
    )


def write_skinned_glb(path: str | os.PathLike, mesh: SkinnedMeshData) -> Path:
    """Write ``mesh`` as a ``.glb`` atomically."""
    return atomic_write_bytes(path, glb_bytes(mesh))
