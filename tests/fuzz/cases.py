"""The fuzz cases: mutations of real glTF files, of the demo face, of photos, landmark, poses and
curve files, each run through a command. Seeded and deterministic; built into a folder by
:func:`build`, run by :mod:`runner`.

Each case says what must happen: ``bad`` (exit 2 with one error line), ``ok`` (exit 0 and a
sensible output) or ``any`` (either; a random mutation may leave a file valid).
"""

from __future__ import annotations

import json
import random
import shutil
import struct
import zlib
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from wrinkles import limits as L

from .glb import element_offset, glb_bytes, read_asset
from .morph_cases import HUGE, MORPH_MUTATIONS, SKIN_MUTATIONS, arkit_base

SHARED = Path(__file__).resolve().parents[3] / "shared" / "data"
GLTF_FILES = [
    "rocketbox_face_rig/Female_Adult_01.glb",
    "khronos_skinned/CesiumMan/CesiumMan.glb",
    "khronos_skinned/Fox/Fox.glb",
    "khronos_skinned/RiggedFigure/RiggedFigure.glb",
    "khronos_skinned/RiggedSimple/RiggedSimple.glb",
    "khronos_skinned/SimpleSkin/SimpleSkin.gltf",
    "leeperrysmith_head/LeePerrySmith.glb",
    "robot_expressive/RobotExpressive.glb",
]
FRL = "frl_london_neutral_smiling"


@dataclass
class Case:
    """One command on one (usually broken) input, and what must come of it."""

    name: str
    argv: list[str]
    expect: str  # "bad", "ok" or "any"
    inputs: list[str] = field(default_factory=list)  # must be unchanged afterwards
    output: str | None = None  # must not exist after a failure; must exist after success
    words: str | None = None  # a bad input's message must name this
    quick: bool = False  # part of the quick subset in `make test`


Mutation = Callable[[dict, bytearray], "tuple[dict, bytearray] | None"]


def _set(path: str, value) -> Mutation:
    """Set a member given as ``a.0.b`` (list indices as numbers); None when it does not exist."""

    def mutate(doc, blob):
        keys = [int(k) if k.lstrip("-").isdigit() else k for k in path.split(".")]
        obj = doc
        try:
            for k in keys[:-1]:
                obj = obj[k]
            if isinstance(obj, list) and not -len(obj) <= keys[-1] < len(obj):
                return None
            if isinstance(obj, dict) and keys[-1] not in obj and not path.endswith(("!", "scene")):
                if keys[-1] not in NEW_OK:
                    return None
        except (KeyError, IndexError, TypeError):
            return None
        obj[keys[-1]] = value
        return doc, blob

    return mutate


NEW_OK = {"scene", "extensionsRequired", "byteStride", "mode", "scale", "interpolation", "sparse", "extras"}


def _first(doc, kind: str) -> int | None:
    """The index of the first accessor used as ``kind`` (an attribute name, or IBM, TIME, OUTPUT)."""
    if kind == "IBM":
        return next((s["inverseBindMatrices"] for s in doc.get("skins", []) if "inverseBindMatrices" in s), None)
    if kind in ("TIME", "OUTPUT"):
        for a in doc.get("animations", []):
            for s in a.get("samplers", []):
                return s["input" if kind == "TIME" else "output"]
        return None
    for m in doc.get("meshes", []):
        for p in m.get("primitives", []):
            if kind in p.get("attributes", {}):
                return p["attributes"][kind]
    return None


def _accessor(kind: str, **changes) -> Mutation:
    def mutate(doc, blob):
        i = _first(doc, kind)
        if i is None:
            return None
        doc["accessors"][i].update(changes)
        return doc, blob

    return mutate


def _accessor_copy(kind: str, **changes) -> Mutation:
    """Point ``kind`` at a new accessor: a copy of its own with ``changes``."""

    def mutate(doc, blob):
        for m in doc.get("meshes", []):
            for p in m.get("primitives", []):
                if kind in p.get("attributes", {}):
                    a = dict(doc["accessors"][p["attributes"][kind]], **changes)
                    a.pop("min", None), a.pop("max", None)
                    doc["accessors"].append(a)
                    p["attributes"][kind] = len(doc["accessors"]) - 1
                    return doc, blob
        return None

    return mutate


def _poke(kind: str, fmt: str, value) -> Mutation:
    """Write ``value`` over the first element of the accessor used as ``kind``, in the binary chunk."""

    def mutate(doc, blob):
        i = _first(doc, kind)
        off = None if i is None else element_offset(doc, i)
        if off is None or blob is None or off + struct.calcsize(fmt) > len(blob):
            return None
        blob[off : off + struct.calcsize(fmt)] = struct.pack(fmt, *value)
        return doc, blob

    return mutate


def _times_decrease(doc, blob):
    i = _first(doc, "TIME")
    off = None if i is None else element_offset(doc, i)
    if off is None or blob is None or doc["accessors"][i]["count"] < 2:
        return None
    a, b = struct.unpack("<2f", blob[off : off + 8])
    blob[off : off + 8] = struct.pack("<2f", b + 1.0, a)
    return doc, blob


def _chain(depth: int) -> Mutation:
    """Put the scene under a chain of ``depth`` nodes (the tree ``depth`` levels deeper)."""

    def mutate(doc, blob):
        scene = doc.get("scenes", [{}])[doc.get("scene", 0)]
        start = len(doc["nodes"])
        for k in range(depth):
            doc["nodes"].append({"name": f"chain{k}", "children": [start + k + 1]})
        doc["nodes"][-1]["children"] = list(scene.get("nodes", []))
        scene["nodes"] = [start]
        return doc, blob

    return mutate


def _many_nodes(n: int) -> Mutation:
    def mutate(doc, blob):
        doc["nodes"].extend({"name": f"n{k}"} for k in range(n - len(doc["nodes"])))
        return doc, blob

    return mutate


def _deep_extras(depth: int) -> Mutation:
    """``extras`` nested ``depth`` lists deep (written as text: json.dumps itself would recurse)."""

    def mutate(doc, blob):
        doc["extras"] = f"DEEP_{depth}"
        return doc, blob

    return mutate


def _cycle(doc, blob):
    j = doc.get("skins", [{}])[0].get("joints") if doc.get("skins") else None
    if not j:
        return None
    top = j[0]
    leaf = next((x for x in j if not doc["nodes"][x].get("children")), None)
    if leaf is None or leaf == top:
        return None
    doc["nodes"][leaf]["children"] = [top]
    return doc, blob


def _shared_child(doc, blob):
    parents = [i for i, n in enumerate(doc["nodes"]) if n.get("children")]
    if len(parents) < 2:
        return None
    child = doc["nodes"][parents[0]]["children"][0]
    doc["nodes"][parents[1]].setdefault("children", []).append(child)
    return doc, blob


def _image(uri: str | None = None, data: bytes | None = None) -> Mutation:
    """Give the first material a base-colour image from ``uri``, or from ``data`` in the binary chunk."""

    def mutate(doc, blob):
        img: dict = {"uri": uri} if uri is not None else {}
        if data is not None:
            if blob is None:
                return None
            doc.setdefault("bufferViews", []).append({"buffer": 0, "byteOffset": len(blob), "byteLength": len(data)})
            blob.extend(data + b"\0" * (-len(data) % 4))
            doc["buffers"][0]["byteLength"] = len(blob)
            img = {"bufferView": len(doc["bufferViews"]) - 1, "mimeType": "image/png"}
        doc.setdefault("images", []).append(img)
        doc.setdefault("textures", []).append({"source": len(doc["images"]) - 1})
        mats = doc.setdefault("materials", [{}])
        if not mats:
            mats.append({})
        mats[0].setdefault("pbrMetallicRoughness", {})["baseColorTexture"] = {"index": len(doc["textures"]) - 1}
        for m in doc.get("meshes", []):
            for p in m.get("primitives", []):
                p.setdefault("material", 0)
        return doc, blob

    return mutate


def _buffer_uri(uri: str) -> Mutation:
    def mutate(doc, blob):
        if not doc.get("buffers"):
            return None
        doc["buffers"][0]["uri"] = uri
        return doc, None

    return mutate


def png_header(w: int, h: int) -> bytes:
    """A PNG that claims ``w`` x ``h`` pixels (one row of data at most): for the pixel limit."""
    ihdr = struct.pack(">IIBBBBB", w, h, 8, 2, 0, 0, 0)

    def chunk(kind, body):
        return struct.pack(">I", len(body)) + kind + body + struct.pack(">I", zlib.crc32(kind + body) & 0xFFFFFFFF)

    return b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", ihdr) + chunk(b"IDAT", zlib.compress(b"\0" * 64)) + chunk(b"IEND", b"")


# (name, mutation, expect, words); words name what the one error line must mention
GLTF_MUTATIONS: list[tuple[str, Mutation, str, str | None]] = [
    ("scene-out-of-range", _set("scene", 99), "bad", "out of range"),
    ("node-mesh-negative", _set("nodes.-1.mesh", -1), "bad", "mesh"),
    ("scene-node-negative", _set("scenes.0.nodes.0", -1), "bad", "nodes"),
    ("skin-joint-negative", _set("skins.0.joints.0", -1), "bad", "joints"),
    ("skin-joint-999", _set("skins.0.joints.0", 99999), "bad", "out of range"),
    ("accessor-view-negative", _set("accessors.0.bufferView", -1), "bad", "bufferView"),
    ("view-buffer-negative", _set("bufferViews.0.buffer", -1), "bad", "buffer"),
    ("texture-source-negative", _set("textures.0.source", -1), "bad", "source"),
    ("anim-target-negative", _set("animations.0.channels.0.target.node", -1), "bad", "node"),
    ("anim-sampler-999", _set("animations.0.channels.0.sampler", 999), "bad", "sampler"),
    ("position-vec2", _accessor_copy("POSITION", type="VEC2"), "bad", "POSITION"),
    ("joints-scalar", _accessor_copy("JOINTS_0", type="SCALAR"), "bad", "JOINTS_0"),
    ("weights-vec2", _accessor_copy("WEIGHTS_0", type="VEC2"), "bad", "WEIGHTS_0"),
    ("weights-short", _accessor_copy("WEIGHTS_0", count=1), "bad", "must match"),
    ("normals-short", _accessor_copy("NORMAL", count=1), "bad", "must match"),
    ("uvs-short", _accessor_copy("TEXCOORD_0", count=1), "bad", "must match"),
    ("count-1e9-no-view", _accessor_copy("POSITION", count=10**9, bufferView=None), "bad", "limit"),
    (
        "sparse-count-1e9",
        _accessor(
            "POSITION",
            sparse={"count": 10**9, "indices": {"bufferView": 0, "componentType": 5125}, "values": {"bufferView": 0}},
        ),
        "bad",
        None,
    ),
    ("ibm-count-1e9", _accessor("IBM", count=10**9), "bad", None),
    ("time-count-1e9", _accessor("TIME", count=10**9), "bad", None),
    ("anim-3-times-2-values", _accessor("OUTPUT", count=1), "bad", None),
    ("count-negative", _accessor("POSITION", count=-3), "bad", "count"),
    ("offset-negative", _accessor("POSITION", byteOffset=-4), "bad", "byteOffset"),
    ("stride-too-small", _set("bufferViews.0.byteStride", 4), "any", None),
    ("component-type-1234", _accessor("POSITION", componentType=1234), "bad", "componentType"),
    ("mode-99", _set("meshes.0.primitives.0.mode", 99), "bad", "mode"),
    ("interpolation-quadratic", _set("animations.0.samplers.0.interpolation", "QUADRATIC"), "bad", "interpolation"),
    ("target-path-wobble", _set("animations.0.channels.0.target.path", "wobble"), "bad", "path"),
    ("extension-required", _set("extensionsRequired", ["KHR_teleport"]), "bad", "KHR_teleport"),
    ("asset-version-1", _set("asset.version", "1.0"), "bad", "2.0"),
    ("translation-nan", _set("nodes.0.translation", [float("nan"), 0, 0]), "bad", "finite"),
    ("matrix-inf", _set("nodes.0.matrix", [float("inf")] + [0.0] * 15), "bad", "finite"),
    ("scale-zero", _set("nodes.0.scale", [0, 0, 0]), "any", None),
    ("rotation-zero", _set("nodes.0.rotation", [0, 0, 0, 0]), "bad", "rotation"),
    ("position-nan", _poke("POSITION", "<f", (float("nan"),)), "bad", "NaN"),
    ("weights-inf", _poke("WEIGHTS_0", "<f", (float("inf"),)), "bad", "infinite"),
    ("ibm-nan", _poke("IBM", "<f", (float("nan"),)), "bad", "NaN"),
    ("key-nan", _poke("TIME", "<f", (float("nan"),)), "bad", "NaN"),
    ("keys-decrease", _times_decrease, "bad", "increase"),
    ("node-cycle", _cycle, "bad", None),
    ("shared-child", _shared_child, "bad", "forest"),
    ("depth-at-limit", _chain(L.MAX_HIERARCHY_DEPTH - 20), "any", None),
    ("depth-over-limit", _chain(L.MAX_HIERARCHY_DEPTH + 1), "bad", "MAX_HIERARCHY_DEPTH"),
    ("chain-10000", _chain(10_000), "bad", "MAX_HIERARCHY_DEPTH"),
    ("nodes-over-limit", _many_nodes(L.MAX_NODES + 1), "bad", "MAX_NODES"),
    ("json-depth-over", _deep_extras(L.MAX_JSON_DEPTH + 1), "bad", "MAX_JSON_DEPTH"),
    ("json-100000-deep", _deep_extras(100_000), "bad", "nested"),
    ("image-not-an-image", _image(data=b"this is not a png" * 8), "any", None),
    ("image-40000-px", _image(data=png_header(40000, 40000)), "any", None),
    ("image-uri-outside", _image(uri="../../decoy/secret.png"), "bad", "outside"),
    ("image-uri-absolute", _image(uri="DECOY_ABS_PNG"), "bad", "outside"),
    ("image-uri-encoded", _image(uri="..%2F..%2Fdecoy%2Fsecret.png"), "bad", "outside"),
    ("image-uri-file-scheme", _image(uri="file:///etc/hostname"), "bad", "outside"),
    ("image-uri-http", _image(uri="http://example.com/x.png"), "bad", "only relative paths"),
    ("buffer-uri-outside", _buffer_uri("../../decoy/secret.bin"), "bad", "outside"),
    ("buffer-uri-absolute", _buffer_uri("DECOY_ABS_BIN"), "bad", "outside"),
]


def _all_points(doc, blob):
    for m in doc.get("meshes", []):
        for p in m.get("primitives", []):
            p["mode"] = 0
    return doc, blob


RENDER_ONLY = [("points-only", _all_points, "bad", "no triangles")]  # valid for info and coefficients


def _write_asset(folder: Path, doc: dict, blob, suffix: str, decoy: Path) -> Path:
    text = (
        json.dumps(doc)
        .replace("DECOY_ABS_PNG", str(decoy / "secret.png"))
        .replace("DECOY_ABS_BIN", str(decoy / "secret.bin"))
    )
    for depth in (L.MAX_JSON_DEPTH + 1, 100_000):
        text = text.replace(f'"DEEP_{depth}"', "[" * (depth - 1) + "]" * (depth - 1))
    folder.mkdir(parents=True, exist_ok=True)
    if blob is None and suffix == ".glb":
        suffix = ".gltf"
    path = folder / f"asset{suffix}"
    path.write_bytes(glb_bytes(text.encode(), bytes(blob)) if suffix == ".glb" else text.encode())
    return path


def _flips(data: bytes, rng: random.Random, n: int) -> bytes:
    b = bytearray(data)
    for _ in range(n):
        i = rng.randrange(len(b))
        b[i] ^= 1 << rng.randrange(8)
    return bytes(b)


def _poses_for(doc: dict, folder: Path) -> Path | None:
    """A minimal poses file for a skinned asset: its first joint as head, one empty expression."""
    if not doc.get("skins"):
        return None
    head = doc["nodes"][doc["skins"][0]["joints"][0]].get("name") or "node0"
    path = folder / "poses.json"
    path.write_text(json.dumps({"head_bone": head, "reference_poses": [], "expressions": {"e": {"pose": {}}}}))
    return path


@dataclass
class Base:
    """An asset the glTF mutations start from, and what can be run on it."""

    name: str
    doc: dict
    blob: bytes | None
    suffix: str
    poses: Path | None  # coefficients (and render) need one
    expression: str = "e"
    render: bool = False
    source_folder: Path | None = None  # a .gltf's folder, for its external files


def _commands(base: Base, asset: Path, out: Path) -> list[tuple[str, list[str], str | None]]:
    cmds: list[tuple[str, list[str], str | None]] = [("info", ["info", str(asset), "--json"], None)]
    if base.poses is not None:
        cmds.append(
            (
                "coefficients",
                ["coefficients", str(asset), "--poses", str(base.poses), "--expression", base.expression, "--json"],
                None,
            )
        )
    if base.render:
        png = str(out / "render.png")
        argv = ["render", str(asset), "--poses", str(base.poses), "--expression", base.expression]
        cmds.append(("render", [*argv, "--size", "48", "--samples", "1", "-q", "-o", png], png))
    return cmds


QUICK_RENDER = {"points-only", "image-not-an-image", "image-40000-px", "uvs-short", "scale-zero"}


def _gltf_cases(root: Path, base: Base, decoy: Path, full: bool, quick_base: bool) -> list[Case]:
    """Every mutation of ``base`` through each command that reads it, then truncations and bit flips.

    Without ``full``, only the quick subset: ``quick_base``'s mutations through ``info`` and
    ``coefficients``, and a few through ``render``.
    """
    cases = []
    rng = random.Random(f"wrinkles-fuzz-{base.name}")
    for name, mutate, expect, words in list(GLTF_MUTATIONS) + (RENDER_ONLY if base.render else []):
        res = mutate(json.loads(json.dumps(base.doc)), bytearray(base.blob) if base.blob is not None else None)
        if res is None:
            continue
        folder = root / "cases" / base.name / name
        folder.mkdir(parents=True, exist_ok=True)
        if base.source_folder is not None:
            for f in base.source_folder.iterdir():
                if f.suffix != ".gltf":
                    shutil.copy(f, folder / f.name)
        asset = _write_asset(folder, res[0], res[1], base.suffix, decoy)
        render_only = name in {r[0] for r in RENDER_ONLY}
        for cmd, argv, output in _commands(base, asset, root / "out" / base.name / name):
            quick = (quick_base and cmd != "render") or (cmd == "render" and name in QUICK_RENDER)
            want, named = ("any", None) if render_only and cmd != "render" else (expect, words)
            if full or quick:
                cases.append(Case(f"{base.name}/{name}/{cmd}", argv, want, [str(asset)], output, named, quick))
    data = glb_bytes(base.doc, base.blob) if base.suffix == ".glb" else json.dumps(base.doc).encode()
    for kind in ("truncated", "flipped"):
        for k in range(8 if full else 1):
            folder = root / "cases" / base.name / f"{kind}-{k}"
            folder.mkdir(parents=True, exist_ok=True)
            asset = folder / f"asset{base.suffix}"
            cut = data[: rng.randrange(1, len(data))] if kind == "truncated" else _flips(data, rng, 1 + 3 * k)
            asset.write_bytes(cut)
            for cmd, argv, output in _commands(base, asset, root / "out" / base.name / f"{kind}-{k}"):
                if cmd != "render" or full:
                    cases.append(
                        Case(f"{base.name}/{kind}-{k}/{cmd}", argv, "any", [str(asset)], output, None, quick_base)
                    )
    return cases


def _mutation_cases(root: Path, base: Base, mutations, decoy: Path, render: set[str]) -> list[Case]:
    """``mutations`` of ``base`` through info and coefficients (and render for those in ``render``), all quick."""
    cases = []
    for name, mutate, expect, words in mutations:
        res = mutate(json.loads(json.dumps(base.doc)), bytearray(base.blob) if base.blob is not None else None)
        if res is None:
            continue
        folder = root / "cases" / base.name / name
        asset = _write_asset(folder, res[0], res[1], base.suffix, decoy)
        if any(b.get("uri") == HUGE for b in res[0].get("buffers", [])):
            with open(folder / HUGE, "wb") as f:
                f.truncate(64 << 30)  # sparse: no disk used
        for cmd, argv, output in _commands(base, asset, root / "out" / base.name / name):
            if cmd != "render" or name in render:
                cases.append(Case(f"{base.name}/{name}/{cmd}", argv, expect, [str(asset)], output, words, True))
    return cases


def _arkit_cases(root: Path, decoy: Path) -> list[Case]:
    """The demo face's ARKit rig: its targets broken, its skin data broken, poses naming unknown targets."""
    glb, poses, unknown, (doc, blob) = arkit_base(root)
    base = Base("arkit", doc, blob, ".glb", poses, "joy", render=True)
    cases = _mutation_cases(root, base, MORPH_MUTATIONS + SKIN_MUTATIONS, decoy, {"target-nan", "ibm-all-zero"})
    for name, p, expr, words in (("expression-unknown-target", poses, "grin", "mouthGrin"),
                                 ("reference-unknown-target", unknown, "joy", "browSideways")):  # fmt: skip
        argv = ["coefficients", str(glb), "--poses", str(p), "--expression", expr, "--json"]
        cases.append(Case(f"arkit/{name}/coefficients", argv, "bad", [str(p)], None, words, True))
    return cases


def _limit_cases(root: Path, base: Base) -> list[Case]:
    """Each glTF limit crossed by one (on the JSON alone: nothing is allocated before the check)."""
    out = []

    def add(name, doc, words):
        asset = _write_asset(root / "cases" / "limits" / name, doc, bytearray(base.blob or b""), ".glb", root)
        out.append(Case(f"limits/{name}/info", ["info", str(asset), "--json"], "bad", [str(asset)], None, words, True))

    d = json.loads(json.dumps(base.doc))
    n = L.MAX_ACCESSOR_BYTES // 4 + 1  # one float more than the limit
    d["accessors"].append({"componentType": 5126, "type": "SCALAR", "count": n})
    d["accessors"].append({"componentType": 5126, "type": "VEC3", "count": n})
    k = len(d["accessors"])
    channel = {"sampler": 0, "target": {"node": 0, "path": "translation"}}
    d.setdefault("animations", []).append({"samplers": [{"input": k - 2, "output": k - 1}], "channels": [channel]})
    add("accessor-bytes", d, "MAX_ACCESSOR_BYTES")
    d = json.loads(json.dumps(base.doc))
    _accessor_copy("POSITION", count=L.MAX_VERTICES + 1, bufferView=None)(d, None)
    add("vertices", d, "MAX_VERTICES")
    d = json.loads(json.dumps(base.doc))
    d["skins"][0]["joints"] = [d["skins"][0]["joints"][0]] * (L.MAX_JOINTS + 1)
    d["skins"][0].pop("inverseBindMatrices", None)
    add("joints", d, "MAX_JOINTS")
    big = root / "cases" / "limits" / "file-bytes" / "asset.glb"
    big.parent.mkdir(parents=True, exist_ok=True)
    with open(big, "wb") as f:
        f.write(b"glTF" + struct.pack("<II", 2, L.MAX_FILE_BYTES + 1))
        f.truncate(L.MAX_FILE_BYTES + 1)  # sparse: no disk used
    out.append(Case("limits/file-bytes/info", ["info", str(big)], "bad", [], None, "MAX_FILE_BYTES", True))
    return out


def _file_cases(root: Path, demo: Base, full: bool) -> list[Case]:
    """Photos, landmark, poses and curve files: broken, hostile, over a limit, or large and valid."""
    from wrinkles.io import write_landmarks, write_normal_map, write_png

    d = root / "cases" / "files"
    o = root / "out" / "files"
    d.mkdir(parents=True, exist_ok=True)
    o.mkdir(parents=True, exist_ok=True)
    frl = SHARED / FRL
    photo = frl / "136_03.jpg"
    tem = root / "bases" / "frl136.json"  # detected (the .tem holds coincident points)
    jpeg = photo.read_bytes()
    (d / "truncated.jpg").write_bytes(jpeg[: len(jpeg) // 3])
    (d / "flipped.jpg").write_bytes(_flips(jpeg, random.Random("photo"), 6))
    (d / "bomb40k.png").write_bytes(png_header(40000, 40000))
    (d / "bomb60k.png").write_bytes(png_header(60000, 60000))
    write_png(d / "tiny.png", np.full((2, 2, 3), 128, np.uint8))
    rng = np.random.default_rng(11)
    write_landmarks(d / "lm20000.json", rng.uniform(0, 1300, (20_000, 2)))
    (d / "lm1e6.json").write_text(json.dumps({"points": [[1, 2]] * 1_000_000}))
    (d / "lm-deep.json").write_text("[" * 100_000 + "]" * 100_000)
    with open(d / "lm-huge.pts", "wb") as f:
        f.write(b"version: 1\nn_points: 3\n{\n")
        f.truncate(L.MAX_TEXT_FILE_BYTES + 1)
    mesh = json.loads((root / "bases" / "frl136.json").read_text())
    for tag, value in (("nan", float("nan")), ("1e308", 1e308)):
        pts = [list(p) for p in mesh["points"]]
        pts[10] = [value, value]
        (d / f"lm-{tag}.json").write_text(json.dumps({"points": pts}))
    (d / "poses-deep.json").write_text('{"expressions": ' + "[" * 100_000 + "]" * 100_000 + "}")
    with open(d / "poses-huge.json", "wb") as f:
        f.write(b'{"expressions": {}, "pad": "')
        f.truncate(L.MAX_TEXT_FILE_BYTES + 1)
    (d / "curve-strings.json").write_text(json.dumps({"x": ["a", "b"], "y": [0, 1]}))
    (d / "curve-deep.json").write_text("[" * 5000 + "]" * 5000)
    poses_doc = json.loads(demo.poses.read_text())
    bomb_poses = dict(
        poses_doc, reference_poses=[dict(poses_doc["reference_poses"][0], wrinkle_map=str(d / "bomb40k.png"))]
    )
    (d / "poses-bomb-map.json").write_text(json.dumps(bomb_poses))
    first_map = demo.poses.parent / poses_doc["reference_poses"][0]["wrinkle_map"]
    (d / "truncated-map.png").write_bytes(first_map.read_bytes()[: first_map.stat().st_size // 2])
    cut_poses = dict(
        poses_doc, reference_poses=[dict(poses_doc["reference_poses"][0], wrinkle_map=str(d / "truncated-map.png"))]
    )
    (d / "poses-truncated-map.json").write_text(json.dumps(cut_poses))

    def acquire(name, n, e, ln, le, expect, words, quick=True):
        out = str(o / f"{name}.png")
        argv = [
            "acquire",
            str(n),
            str(e),
            "--landmarks-neutral",
            str(ln),
            "--landmarks-expression",
            str(le),
            "-q",
            "-o",
            out,
        ]
        return Case(f"files/{name}/acquire", argv, expect, [str(n), str(e), str(ln), str(le)], out, words, quick)

    def mask(name, image, lm, expect, words, quick=True):
        out = str(o / f"{name}-mask.png")
        argv = ["mask", str(image), *(["--landmarks", str(lm)] if lm else []), "-q", "-o", out]
        return Case(f"files/{name}/mask", argv, expect, [str(image)] + ([str(lm)] if lm else []), out, words, quick)

    def landmarks(name, image, expect, words, quick=True):
        out = str(o / f"{name}-lm.json")
        return Case(
            f"files/{name}/landmarks",
            ["landmarks", str(image), "-q", "-o", out],
            expect,
            [str(image)],
            out,
            words,
            quick,
        )

    def coefficients(name, poses, expect, words, more=()):
        argv = ["coefficients", str(demo_asset), "--poses", str(poses), "--expression", "joy", "--json", *more]
        return Case(f"files/{name}/coefficients", argv, expect, [str(poses)], None, words, True)

    demo_asset = root / "bases" / "demo" / "demo-face.glb"
    render_out = str(o / "bomb-map.png")
    cases = [
        acquire("truncated-photo", d / "truncated.jpg", photo, tem, tem, "bad", "truncated"),
        acquire("flipped-photo", d / "flipped.jpg", photo, tem, tem, "any", None),
        acquire("bomb40k", d / "bomb40k.png", photo, tem, tem, "bad", "MAX_IMAGE_PIXELS"),
        acquire("bomb60k", photo, d / "bomb60k.png", tem, tem, "bad", "MAX_IMAGE_PIXELS"),
        acquire("tiny-photo", d / "tiny.png", d / "tiny.png", tem, tem, "bad", "outside"),
        acquire("lm20000", photo, photo, d / "lm20000.json", d / "lm20000.json", "bad", "MAX_LANDMARKS"),
        acquire("lm1e6", photo, photo, d / "lm1e6.json", d / "lm1e6.json", "bad", "MAX_LANDMARKS"),
        acquire("lm-deep", photo, photo, d / "lm-deep.json", d / "lm-deep.json", "bad", "nested"),
        acquire("lm-huge", photo, photo, d / "lm-huge.pts", d / "lm-huge.pts", "bad", "MAX_TEXT_FILE_BYTES"),
        acquire("identity-pair", photo, photo, tem, tem, "ok", None),
        landmarks("bomb40k", d / "bomb40k.png", "bad", "MAX_IMAGE_PIXELS"),
        landmarks("truncated-photo", d / "truncated.jpg", "bad", "truncated"),
        mask("bomb40k", d / "bomb40k.png", None, "bad", "MAX_IMAGE_PIXELS"),
        mask("lm-nan", photo, d / "lm-nan.json", "bad", "NaN"),
        mask("lm-1e308", photo, d / "lm-1e308.json", "bad", "outside"),
        acquire("lm-1e308", photo, photo, d / "lm-1e308.json", tem, "bad", "MAX_LANDMARK_COORDINATE"),
        mask("given-landmarks", photo, root / "bases" / "frl136.json", "ok", None),
        coefficients("poses-deep", d / "poses-deep.json", "bad", "nested"),
        coefficients("poses-huge", d / "poses-huge.json", "bad", "MAX_TEXT_FILE_BYTES"),
        coefficients("curve-strings", demo.poses, "bad", "list of numbers", ("--curve", str(d / "curve-strings.json"))),
        coefficients("curve-deep", demo.poses, "bad", "nested", ("--curve", str(d / "curve-deep.json"))),
        Case(
            "files/truncated-map/render",
            [
                "render",
                str(demo_asset),
                "--poses",
                str(d / "poses-truncated-map.json"),
                "--expression",
                "joy",
                "-q",
                "-o",
                str(o / "truncated-map.png"),
            ],
            "bad",
            [str(d / "poses-truncated-map.json")],
            str(o / "truncated-map.png"),
            "truncated",
            True,
        ),
        Case(
            "files/bomb-map/render",
            [
                "render",
                str(demo_asset),
                "--poses",
                str(d / "poses-bomb-map.json"),
                "--expression",
                "joy",
                "-q",
                "-o",
                render_out,
            ],
            "bad",
            [str(d / "poses-bomb-map.json")],
            render_out,
            "MAX_IMAGE_PIXELS",
            True,
        ),
    ]
    if full:
        cases += _large_valid_cases(root, d, o, demo, photo, write_normal_map, write_landmarks)
    return cases


def _large_valid_cases(root, d, o, demo, photo, write_normal_map, write_landmarks) -> list[Case]:
    """Valid but large: a 9400x9400 wrinkle map in render, a 9400x9400 photo in mask, MAX_LANDMARKS points."""
    import cv2

    from wrinkles.io import read_image

    big = 9400
    flat = np.zeros((big, big, 3), np.float32)
    flat[..., 2] = 1
    write_normal_map(d / "map9400.png", flat)
    del flat
    doc = json.loads(demo.poses.read_text())
    for r in doc["reference_poses"]:
        r["wrinkle_map"] = str(d / "map9400.png")
    (d / "poses-map9400.json").write_text(json.dumps(doc))
    img = read_image(photo)
    cv2.imwrite(str(d / "photo9400.jpg"), cv2.cvtColor(cv2.resize(img, (big, big)), cv2.COLOR_RGB2BGR))
    h, w = img.shape[:2]
    pts = np.random.default_rng(5).uniform(20, min(h, w) - 20, (L.MAX_LANDMARKS, 2))
    write_landmarks(d / "lm-max.json", pts)
    render_out, mask_out, acq_out = str(o / "map9400.png"), str(o / "photo9400-mask.png"), str(o / "lm-max.png")
    demo_asset = root / "bases" / "demo" / "demo-face.glb"
    return [
        Case("files/map9400/render", ["render", str(demo_asset), "--poses", str(d / "poses-map9400.json"), "--expression", "joy",
                                      "--size", "64", "-q", "-o", render_out], "ok", [str(d / "map9400.png")], render_out),
        Case("files/photo9400/mask", ["mask", str(d / "photo9400.jpg"), "-q", "-o", mask_out], "ok", [str(d / "photo9400.jpg")], mask_out),
        Case("files/lm-max/acquire", ["acquire", str(photo), str(photo), "--landmarks-neutral", str(d / "lm-max.json"),
                                      "--landmarks-expression", str(d / "lm-max.json"), "-q", "-o", acq_out], "ok", [], acq_out),
    ]  # fmt: skip


def _demo_base(root: Path) -> Base:
    from wrinkles.demo.build import write_crease_poses, write_face

    folder = root / "bases" / "demo"
    folder.mkdir(parents=True, exist_ok=True)
    glb = write_face(folder)
    poses = write_crease_poses(folder, 128)
    d, blob = read_asset(glb)
    return Base("demo", d, blob, ".glb", poses, "joy", render=True)


def build(root: Path, full: bool) -> list[Case]:
    """Write every input under ``root`` and return the cases (the quick subset unless ``full``)."""
    from helpers import poses_file
    from wrinkles.io import read_image, write_landmarks
    from wrinkles.landmarks import detect_landmarks

    decoy = root / "decoy"
    decoy.mkdir(parents=True, exist_ok=True)
    (decoy / "secret.bin").write_bytes(b"\x42" * 4096)
    (decoy / "secret.png").write_bytes(png_header(8, 8))
    (root / "bases").mkdir(exist_ok=True)
    face = detect_landmarks(read_image(SHARED / FRL / "136_03.jpg"))
    write_landmarks(root / "bases" / "frl136.json", face.points)
    demo = _demo_base(root)
    bases = [demo]
    for rel in GLTF_FILES:
        path = SHARED / rel
        doc, blob = read_asset(path)
        name = path.stem
        folder = root / "bases" / name
        folder.mkdir(parents=True, exist_ok=True)
        if name == "Female_Adult_01":
            poses = poses_file(folder)
            bases.append(Base(name, doc, blob, path.suffix, poses, "surprise", render=True))
        else:
            src = path.parent if path.suffix == ".gltf" else None
            bases.append(Base(name, doc, blob, path.suffix, _poses_for(doc, folder), source_folder=src))
    cesium = SHARED / "khronos_skinned/CesiumMan/glTF/CesiumMan.gltf"
    doc, _ = read_asset(cesium)
    bases.append(
        Base("CesiumMan-external", doc, None, ".gltf", _poses_for(doc, root / "bases"), source_folder=cesium.parent)
    )
    cases = []
    for b in bases:
        if full or b.name in ("RiggedSimple", "demo"):
            cases += _gltf_cases(root, b, decoy, full, quick_base=b.name == "RiggedSimple")
    cases += _limit_cases(root, next(b for b in bases if b.name == "RiggedSimple"))
    cases += _arkit_cases(root, decoy)
    rocketbox = next(b for b in bases if b.name == "Female_Adult_01")
    cases += _mutation_cases(root, rocketbox, SKIN_MUTATIONS, decoy, {"ibm-all-zero"})
    cases += _file_cases(root, demo, full)
    return cases if full else [c for c in cases if c.quick]
