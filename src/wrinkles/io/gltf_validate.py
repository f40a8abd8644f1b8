"""Explicit checks of a glTF 2.0 document's JSON before anything is decoded from it.

Every place the file can be wrong is checked here, by name: object types, every index (in range
and non-negative), enums, the sizes of fixed-length number arrays. What passes is safe for
:mod:`wrinkles.io.gltf` to read, so an exception there is the loader's own bug, not the file's.
Checks that need the bytes (an accessor running past its buffer) stay with the reader.
"""

from __future__ import annotations

import math
from typing import Any

from ..limits import MAX_HIERARCHY_DEPTH, MAX_JOINTS, MAX_MORPH_TARGETS, MAX_NODES, MAX_VERTICES

COMPONENT_TYPES = (5120, 5121, 5122, 5123, 5125, 5126)
INDEX_COMPONENT_TYPES = (5121, 5123, 5125)
ACCESSOR_TYPES = ("SCALAR", "VEC2", "VEC3", "VEC4", "MAT2", "MAT3", "MAT4")
PRIMITIVE_MODES = range(7)  # POINTS .. TRIANGLE_FAN
INTERPOLATIONS = ("LINEAR", "STEP", "CUBICSPLINE")
TARGET_PATHS = ("translation", "rotation", "scale", "weights")
SUPPORTED_REQUIRED_EXTENSIONS = ("KHR_mesh_quantization",)  # what the reader decodes correctly
FLOAT, UBYTE, USHORT = 5126, 5121, 5123
# attribute -> (types, component types) glTF allows; KHR_mesh_quantization widens the first three
ATTRIBUTE_TYPES = {
    "POSITION": (("VEC3",), (FLOAT,)),
    "NORMAL": (("VEC3",), (FLOAT,)),
    "TANGENT": (("VEC4",), (FLOAT,)),
    "TEXCOORD": (("VEC2",), (FLOAT, UBYTE, USHORT)),
    "JOINTS": (("VEC4",), (UBYTE, USHORT)),
    "WEIGHTS": (("VEC4",), (FLOAT, UBYTE, USHORT)),
}
QUANTIZED = (5120, 5121, 5122, 5123, FLOAT)
SAMPLER_OUTPUT = {"translation": "VEC3", "scale": "VEC3", "rotation": "VEC4", "weights": "SCALAR"}
ARRAYS = (
    "accessors", "animations", "buffers", "bufferViews", "images", "materials", "meshes", "nodes",
    "samplers", "scenes", "skins", "textures",
)  # fmt: skip


class _Checker:
    def __init__(self, doc: dict, bad):
        self.doc, self.bad = doc, bad
        self.quantized = False

    def accessor(self, i: int) -> dict:
        return self.doc["accessors"][i]

    def count(self, array: str) -> int:
        return len(self.doc.get(array) or [])

    def obj(self, value: Any, where: str) -> dict:
        if not isinstance(value, dict):
            raise self.bad(f"{where} must be an object")
        return value

    def index(self, value: Any, array: str, where: str, optional: bool = True) -> None:
        if value is None and optional:
            return
        if not isinstance(value, int) or isinstance(value, bool):
            raise self.bad(f"{where} must be an index (an integer), got {value!r}")
        n = self.count(array)
        if not 0 <= value < n:
            raise self.bad(f"{where} is {value}, out of range: the file has {n} {array}")

    def integer(self, value: Any, where: str, low: int = 0, optional: bool = True) -> None:
        if value is None and optional:
            return
        if not isinstance(value, int) or isinstance(value, bool) or value < low:
            raise self.bad(f"{where} must be an integer >= {low}, got {value!r}")

    def numbers(self, value: Any, where: str, length: int | None = None) -> None:
        if value is None:
            return
        ok = isinstance(value, list) and all(
            isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v) for v in value
        )
        if not ok or (length is not None and len(value) != length):
            size = f"{length} " if length is not None else ""
            raise self.bad(f"{where} must be a list of {size}finite numbers")

    def enum(self, value: Any, allowed, where: str) -> None:
        if value is not None and value not in allowed:
            raise self.bad(f"{where} is {value!r}; glTF allows {', '.join(map(str, allowed))}")

    def items(self, array: str):
        items = self.doc.get(array)
        if items is None:
            return []
        if not isinstance(items, list):
            raise self.bad(f"'{array}' must be a list")
        return [(i, self.obj(item, f"{array}[{i}]")) for i, item in enumerate(items)]


def validate_document(doc: dict, bad) -> None:
    """Check a parsed glTF JSON document; ``bad(why)`` makes the exception raised (a ``WrinklesError``)."""
    c = _Checker(doc, bad)
    for name in ARRAYS:
        c.items(name)
    required = _list(c, doc.get("extensionsRequired"), "'extensionsRequired'")
    for ext in required:
        if ext not in SUPPORTED_REQUIRED_EXTENSIONS:
            raise bad(f"requires the extension {str(ext)[:60]!r}, which wrinkles does not support")
    c.quantized = "KHR_mesh_quantization" in required
    c.index(doc.get("scene"), "scenes", "'scene'")
    for i, s in c.items("scenes"):
        for n in _list(c, s.get("nodes"), f"scenes[{i}].nodes"):
            c.index(n, "nodes", f"scenes[{i}].nodes")
    if c.count("nodes") > MAX_NODES:
        raise bad(f"has {c.count('nodes')} nodes, over the limit of {MAX_NODES} (MAX_NODES)")
    _buffers(c)
    _accessors(c)
    _meshes(c)
    _nodes(c)
    _hierarchy(c)
    _skins(c)
    _animations(c)
    _materials(c)


def _list(c: _Checker, value: Any, where: str) -> list:
    if value is None:
        return []
    if not isinstance(value, list):
        raise c.bad(f"{where} must be a list")
    return value


def _buffers(c: _Checker) -> None:
    for i, b in c.items("buffers"):
        c.integer(b.get("byteLength"), f"buffers[{i}].byteLength")
        if b.get("uri") is not None and not isinstance(b["uri"], str):
            raise c.bad(f"buffers[{i}].uri must be a string")
    for i, v in c.items("bufferViews"):
        w = f"bufferViews[{i}]"
        c.index(v.get("buffer"), "buffers", f"{w}.buffer", optional=False)
        c.integer(v.get("byteOffset"), f"{w}.byteOffset")
        c.integer(v.get("byteLength"), f"{w}.byteLength", optional=False)
        c.integer(v.get("byteStride"), f"{w}.byteStride", low=1)
    for i, im in c.items("images"):
        c.index(im.get("bufferView"), "bufferViews", f"images[{i}].bufferView")
        if im.get("uri") is not None and not isinstance(im["uri"], str):
            raise c.bad(f"images[{i}].uri must be a string")
    for i, t in c.items("textures"):
        c.index(t.get("source"), "images", f"textures[{i}].source")
        c.index(t.get("sampler"), "samplers", f"textures[{i}].sampler")


def _accessors(c: _Checker) -> None:
    for i, a in c.items("accessors"):
        w = f"accessors[{i}]"
        c.index(a.get("bufferView"), "bufferViews", f"{w}.bufferView")
        c.integer(a.get("byteOffset"), f"{w}.byteOffset")
        c.integer(a.get("count"), f"{w}.count", optional=False)
        c.enum(a.get("componentType"), COMPONENT_TYPES, f"{w}.componentType")
        c.enum(a.get("type"), ACCESSOR_TYPES, f"{w}.type")
        if a.get("componentType") is None or a.get("type") is None:
            raise c.bad(f"{w} needs a componentType and a type")
        sp = a.get("sparse")
        if sp is not None:
            sp = c.obj(sp, f"{w}.sparse")
            c.integer(sp.get("count"), f"{w}.sparse.count", optional=False)
            ind = c.obj(sp.get("indices"), f"{w}.sparse.indices")
            val = c.obj(sp.get("values"), f"{w}.sparse.values")
            for part, obj in (("indices", ind), ("values", val)):
                c.index(obj.get("bufferView"), "bufferViews", f"{w}.sparse.{part}.bufferView", optional=False)
                c.integer(obj.get("byteOffset"), f"{w}.sparse.{part}.byteOffset")
            c.enum(ind.get("componentType"), INDEX_COMPONENT_TYPES, f"{w}.sparse.indices.componentType")
            if ind.get("componentType") is None:
                raise c.bad(f"{w}.sparse.indices needs a componentType")


def _meshes(c: _Checker) -> None:
    for i, m in c.items("meshes"):
        prims = _list(c, m.get("primitives"), f"meshes[{i}].primitives")
        for k, p in enumerate(prims):
            w = f"meshes[{i}].primitives[{k}]"
            p = c.obj(p, w)
            attrs = c.obj(p.get("attributes", {}), f"{w}.attributes")
            for name, acc in attrs.items():
                c.index(acc, "accessors", f"{w}.attributes.{name}", optional=False)
            _attributes(c, attrs, w)
            _targets(c, p, attrs, w, i, prims)
            c.index(p.get("indices"), "accessors", f"{w}.indices")
            if p.get("indices") is not None:
                a = c.accessor(p["indices"])
                if a.get("type") != "SCALAR" or a.get("componentType") not in INDEX_COMPONENT_TYPES:
                    raise c.bad(f"{w}.indices must be an unsigned SCALAR accessor")
            c.index(p.get("material"), "materials", f"{w}.material")
            c.enum(p.get("mode"), PRIMITIVE_MODES, f"{w}.mode")


TARGET_TYPES = {"POSITION": "VEC3", "NORMAL": "VEC3", "TANGENT": "VEC3"}  # morph targets: deltas, no w


def _targets(c: _Checker, p: dict, attrs: dict, where: str, mesh: int, prims: list) -> None:
    """A primitive's morph targets: at most MAX_MORPH_TARGETS, as many as the mesh's other
    primitives and its ``targetNames``, each attribute a float VEC3 accessor of the primitive's count."""
    targets = p.get("targets")
    if targets is None:
        return
    targets = _list(c, targets, f"{where}.targets")
    if len(targets) > MAX_MORPH_TARGETS:
        raise c.bad(
            f"{where} has {len(targets)} morph targets, over the limit of {MAX_MORPH_TARGETS} (MAX_MORPH_TARGETS)"
        )
    first = c.obj(prims[0], f"meshes[{mesh}].primitives[0]")
    if len(first.get("targets") or []) != len(targets):
        raise c.bad(
            f"{where} has {len(targets)} morph targets, primitive 0 of its mesh {len(first.get('targets') or [])} (they must match)"
        )
    count = int(c.accessor(attrs["POSITION"]).get("count") or 0) if "POSITION" in attrs else None
    for t, target in enumerate(targets):
        target = c.obj(target, f"{where}.targets[{t}]")
        for name, acc in target.items():
            w = f"{where}.targets[{t}].{name}"
            c.index(acc, "accessors", w, optional=False)
            a = c.accessor(acc)
            if name in TARGET_TYPES and (
                a.get("type") != TARGET_TYPES[name]
                or a.get("componentType") not in (QUANTIZED if c.quantized else (FLOAT,))
            ):
                raise c.bad(
                    f"{w} is {a.get('type')} of component type {a.get('componentType')}; glTF wants {TARGET_TYPES[name]} of {FLOAT}"
                )
            if count is not None and int(a.get("count") or 0) != count:
                raise c.bad(f"{w} has {a.get('count')} elements, POSITION {count} (they must match)")


def _attributes(c: _Checker, attrs: dict, where: str) -> None:
    """Each attribute's accessor of the type glTF gives it, and all of one vertex count."""
    counts = {}
    for name, acc in attrs.items():
        a = c.accessor(acc)
        kind = name.split("_")[0] if name.split("_")[-1].isdigit() else name
        if kind in ATTRIBUTE_TYPES:
            types, comps = ATTRIBUTE_TYPES[kind]
            if c.quantized and kind in ("POSITION", "NORMAL", "TANGENT"):
                comps = QUANTIZED
            if a.get("type") not in types or a.get("componentType") not in comps:
                raise c.bad(
                    f"{where}.attributes.{name} is {a.get('type')} of component type {a.get('componentType')}; "
                    f"glTF wants {'/'.join(types)} of {', '.join(map(str, comps))}"
                )
        counts[name] = int(a.get("count") or 0)
    if counts.get("POSITION", 0) > MAX_VERTICES:
        raise c.bad(f"{where} has {counts['POSITION']} vertices, over the limit of {MAX_VERTICES} (MAX_VERTICES)")
    if "POSITION" in counts and len(set(counts.values())) > 1:
        short = min(counts, key=lambda k: counts[k])
        raise c.bad(f"{where}: {short} has {counts[short]} elements, POSITION {counts['POSITION']} (they must match)")


def _nodes(c: _Checker) -> None:
    for i, n in c.items("nodes"):
        w = f"nodes[{i}]"
        for ch in _list(c, n.get("children"), f"{w}.children"):
            c.index(ch, "nodes", f"{w}.children")
        c.index(n.get("mesh"), "meshes", f"{w}.mesh")
        c.index(n.get("skin"), "skins", f"{w}.skin")
        for key, size in (("translation", 3), ("rotation", 4), ("scale", 3), ("matrix", 16)):
            c.numbers(n.get(key), f"{w}.{key}", size)
        if n.get("rotation") is not None and sum(v * v for v in n["rotation"]) < 1e-12:
            raise c.bad(f"{w}.rotation is not a rotation (a zero quaternion)")
        if n.get("name") is not None and not isinstance(n["name"], str):
            raise c.bad(f"{w}.name must be a string")


def _hierarchy(c: _Checker) -> None:
    """The node tree is a forest (one parent at most, no cycle) no deeper than the limit; linear time."""
    nodes = c.doc.get("nodes") or []
    parent = [-1] * len(nodes)
    for i, n in enumerate(nodes):
        for ch in n.get("children") or []:
            if parent[ch] != -1 or ch == i:
                raise c.bad(f"node {ch} has two parents or is its own child (the node tree must be a forest)")
            parent[ch] = i
    depth = [0] * len(nodes)
    todo = [i for i in range(len(nodes)) if parent[i] < 0]
    seen = len(todo)
    while todo:
        i = todo.pop()
        for ch in nodes[i].get("children") or []:
            depth[ch] = depth[i] + 1
            if depth[ch] > MAX_HIERARCHY_DEPTH:
                raise c.bad(f"the node tree is over {MAX_HIERARCHY_DEPTH} levels deep (MAX_HIERARCHY_DEPTH)")
            todo.append(ch)
            seen += 1
    if seen != len(nodes):
        raise c.bad("the node tree has a cycle")


def _skins(c: _Checker) -> None:
    for i, s in c.items("skins"):
        joints = _list(c, s.get("joints"), f"skins[{i}].joints")
        if not joints:
            raise c.bad(f"skins[{i}] has no joints")
        if len(joints) > MAX_JOINTS:
            raise c.bad(f"skins[{i}] has {len(joints)} joints, over the limit of {MAX_JOINTS} (MAX_JOINTS)")
        for j in joints:
            c.index(j, "nodes", f"skins[{i}].joints")
        c.index(s.get("inverseBindMatrices"), "accessors", f"skins[{i}].inverseBindMatrices")
        if s.get("inverseBindMatrices") is not None:
            a = c.accessor(s["inverseBindMatrices"])
            if a.get("type") != "MAT4" or a.get("componentType") != FLOAT:
                raise c.bad(f"skins[{i}].inverseBindMatrices must be a float MAT4 accessor")
            if a.get("count") != len(joints):
                raise c.bad(f"skins[{i}] has {len(joints)} joints but {a.get('count')} inverse bind matrices")
        c.index(s.get("skeleton"), "nodes", f"skins[{i}].skeleton")


def _animations(c: _Checker) -> None:
    for i, a in c.items("animations"):
        samplers = _list(c, a.get("samplers"), f"animations[{i}].samplers")
        for k, s in enumerate(samplers):
            w = f"animations[{i}].samplers[{k}]"
            s = c.obj(s, w)
            c.index(s.get("input"), "accessors", f"{w}.input", optional=False)
            c.index(s.get("output"), "accessors", f"{w}.output", optional=False)
            c.enum(s.get("interpolation"), INTERPOLATIONS, f"{w}.interpolation")
            inp = c.accessor(s["input"])
            if inp.get("type") != "SCALAR" or inp.get("componentType") != FLOAT:
                raise c.bad(f"{w}.input must be a float SCALAR accessor (key times)")
        for k, ch in enumerate(_list(c, a.get("channels"), f"animations[{i}].channels")):
            w = f"animations[{i}].channels[{k}]"
            ch = c.obj(ch, w)
            smp = ch.get("sampler")
            if not isinstance(smp, int) or isinstance(smp, bool) or not 0 <= smp < len(samplers):
                raise c.bad(f"{w}.sampler is {smp!r}, out of range: the animation has {len(samplers)} samplers")
            target = c.obj(ch.get("target"), f"{w}.target")
            c.index(target.get("node"), "nodes", f"{w}.target.node")
            c.enum(target.get("path"), TARGET_PATHS, f"{w}.target.path")
            out = c.accessor(c.obj(samplers[smp], w)["output"])
            want = SAMPLER_OUTPUT.get(str(target.get("path")))
            if want and out.get("type") != want:
                raise c.bad(f"{w}: a {target.get('path')} channel needs {want} values, not {out.get('type')}")


def _materials(c: _Checker) -> None:
    for i, m in c.items("materials"):
        w = f"materials[{i}]"
        pbr = m.get("pbrMetallicRoughness")
        if pbr is not None:
            pbr = c.obj(pbr, f"{w}.pbrMetallicRoughness")
            c.numbers(pbr.get("baseColorFactor"), f"{w}.pbrMetallicRoughness.baseColorFactor", 4)
            if pbr.get("baseColorTexture") is not None:
                t = c.obj(pbr["baseColorTexture"], f"{w}.pbrMetallicRoughness.baseColorTexture")
                c.index(t.get("index"), "textures", f"{w}.pbrMetallicRoughness.baseColorTexture.index", False)
        if m.get("normalTexture") is not None:
            t = c.obj(m["normalTexture"], f"{w}.normalTexture")
            c.index(t.get("index"), "textures", f"{w}.normalTexture.index", optional=False)
            if t.get("scale") is not None:
                c.numbers([t["scale"]], f"{w}.normalTexture.scale", 1)
