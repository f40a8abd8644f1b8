"""Small glTF files written by the tests, with values computed by hand."""

from __future__ import annotations

import base64
import json
import struct
from pathlib import Path

import numpy as np

FLOAT, UBYTE, USHORT, UINT = 5126, 5121, 5123, 5125
TYPES = {1: "SCALAR", 2: "VEC2", 3: "VEC3", 4: "VEC4", 16: "MAT4"}


class Builder:
    def __init__(self):
        self.bin = bytearray()
        self.doc = {
            "asset": {"version": "2.0"},
            "buffers": [],
            "bufferViews": [],
            "accessors": [],
            "meshes": [],
            "nodes": [],
            "scenes": [{"nodes": []}],
            "scene": 0,
        }

    def view(self, data: bytes, stride: int | None = None) -> int:
        while len(self.bin) % 4:
            self.bin.append(0)
        v = {"buffer": 0, "byteOffset": len(self.bin), "byteLength": len(data)}
        if stride:
            v["byteStride"] = stride
        self.bin.extend(data)
        self.doc["bufferViews"].append(v)
        return len(self.doc["bufferViews"]) - 1

    def accessor(
        self, arr: np.ndarray, ctype=FLOAT, normalized=False, view=None, offset=0, count=None, minmax=False
    ) -> int:
        arr = np.asarray(arr)
        ncomp = 1 if arr.ndim == 1 else arr.shape[1]
        if view is None:
            view = self.view(
                arr.astype({FLOAT: np.float32, UBYTE: np.uint8, USHORT: np.uint16, UINT: np.uint32}[ctype]).tobytes()
            )
        a = {
            "bufferView": view,
            "byteOffset": offset,
            "componentType": ctype,
            "count": int(count or len(arr)),
            "type": TYPES[ncomp],
        }
        if normalized:
            a["normalized"] = True
        if minmax:
            a["min"] = np.asarray(arr, float).reshape(len(arr), -1).min(0).tolist()
            a["max"] = np.asarray(arr, float).reshape(len(arr), -1).max(0).tolist()
        self.doc["accessors"].append(a)
        return len(self.doc["accessors"]) - 1

    def node(self, **kw) -> int:
        self.doc["nodes"].append(kw)
        return len(self.doc["nodes"]) - 1

    def write_gltf(self, path: Path, external: bool = False) -> Path:
        doc = json.loads(json.dumps(self.doc))
        if external:
            (path.parent / (path.stem + ".bin")).write_bytes(bytes(self.bin))
            doc["buffers"] = [{"uri": path.stem + ".bin", "byteLength": len(self.bin)}]
        else:
            uri = "data:application/octet-stream;base64," + base64.b64encode(bytes(self.bin)).decode()
            doc["buffers"] = [{"uri": uri, "byteLength": len(self.bin)}]
        path.write_text(json.dumps(doc))
        return path

    def write_glb(self, path: Path) -> Path:
        doc = json.loads(json.dumps(self.doc))
        doc["buffers"] = [{"byteLength": len(self.bin)}]
        js = json.dumps(doc).encode()
        js += b" " * (-len(js) % 4)
        binary = bytes(self.bin) + b"\0" * (-len(self.bin) % 4)
        total = 12 + 8 + len(js) + 8 + len(binary)
        path.write_bytes(
            b"glTF"
            + struct.pack("<II", 2, total)
            + struct.pack("<I", len(js))
            + b"JSON"
            + js
            + struct.pack("<I", len(binary))
            + b"BIN\0"
            + binary
        )
        return path


def two_bone_strip(b: Builder | None = None) -> Builder:
    """A strip of 6 vertices along +Y skinned to two joints (root at 0, child at y = 1)."""
    b = b or Builder()
    pos = np.array([[-0.5, 0, 0], [0.5, 0, 0], [-0.5, 1, 0], [0.5, 1, 0], [-0.5, 2, 0], [0.5, 2, 0]], np.float32)
    idx = np.array([0, 1, 2, 1, 3, 2, 2, 3, 4, 3, 5, 4], np.uint16)
    joints = np.array([[0, 1, 0, 0]] * 6, np.uint8)
    weights = np.array(
        [[1, 0, 0, 0], [1, 0, 0, 0], [0.5, 0.5, 0, 0], [0.5, 0.5, 0, 0], [0, 1, 0, 0], [0, 1, 0, 0]], np.float32
    )
    a_pos = b.accessor(pos, minmax=True)
    a_idx = b.accessor(idx, USHORT)
    a_j = b.accessor(joints, UBYTE)
    a_w = b.accessor(weights)
    ibm = np.stack([np.eye(4), np.linalg.inv(_translate(0, 1, 0))]).transpose(0, 2, 1).reshape(2, 16)
    a_ibm = b.accessor(ibm.astype(np.float32))
    b.doc["meshes"].append(
        {
            "name": "strip",
            "primitives": [{"attributes": {"POSITION": a_pos, "JOINTS_0": a_j, "WEIGHTS_0": a_w}, "indices": a_idx}],
        }
    )
    root = b.node(name="root", children=[1])
    b.node(name="child", translation=[0, 1, 0])
    mesh_node = b.node(name="strip", mesh=0, skin=0)
    b.doc["skins"] = [{"joints": [root, 1], "inverseBindMatrices": a_ibm}]
    b.doc["scenes"][0]["nodes"] = [root, mesh_node]
    return b


def _translate(x, y, z):
    m = np.eye(4)
    m[:3, 3] = [x, y, z]
    return m


def _sparse(b, count, index, value):
    """A VEC3 float accessor of ``count`` zeros but element ``index``, stored sparse."""
    iv = b.view(np.array([index], np.uint16).tobytes())
    vv = b.view(np.asarray(value, np.float32).tobytes())
    b.doc["accessors"].append(
        {"componentType": FLOAT, "count": count, "type": "VEC3",
         "sparse": {"count": 1, "indices": {"bufferView": iv, "componentType": USHORT}, "values": {"bufferView": vv}}}
    )  # fmt: skip
    return len(b.doc["accessors"]) - 1


def strip_with_morphs(names=("smile", "frown"), weights=(0.25, 0.0)):
    """The two-bone strip (6 vertices) with two morph targets: ``smile`` moves vertex 5 up by 0.5 (sparse)
    and turns its normals; ``frown`` moves every vertex along -z by 0.1."""
    b = two_bone_strip()
    prim = b.doc["meshes"][0]["primitives"][0]
    smile_pos = _sparse(b, 6, 5, [0.0, 0.5, 0.0])
    smile_nrm = b.accessor(np.tile([0.0, 0.1, 0.0], (6, 1)).astype(np.float32))
    frown_pos = b.accessor(np.tile([0.0, 0.0, -0.1], (6, 1)).astype(np.float32))
    prim["targets"] = [{"POSITION": smile_pos, "NORMAL": smile_nrm}, {"POSITION": frown_pos}]
    mesh = b.doc["meshes"][0]
    if weights is not None:
        mesh["weights"] = list(weights)
    if names is not None:
        mesh["extras"] = {"targetNames": list(names)}
    # an animation of the weights: smile 0 -> 1 over 1 s
    times = b.accessor(np.array([0.0, 1.0], np.float32), minmax=True)
    values = b.accessor(np.array([0.0, 0.0, 1.0, 0.0], np.float32))
    b.doc["animations"] = [
        {"name": "smile", "samplers": [{"input": times, "output": values}],
         "channels": [{"sampler": 0, "target": {"node": 2, "path": "weights"}}]}
    ]  # fmt: skip
    return b
