"""glTF 2.0 reading (``.gltf`` with external buffers or data URIs, and ``.glb``) into plain NumPy.

The JSON and the GLB container are parsed here, once, and every field is checked by
:mod:`wrinkles.io.gltf_validate` before anything is decoded; this module decodes accessors (byte strides,
normalised integers, sparse storage), primitives, the node tree, skins, animations, materials and
their textures. Nothing here knows about skinning maths: that is :mod:`wrinkles.rig`.

Convention: glTF's own. Right-handed, +Y up, metres; quaternions ``(x, y, z, w)``; matrices
column-major in the file, returned as ordinary ``(4, 4)`` arrays (``M @ p`` transforms a column
point); texture coordinates with (0, 0) at the top-left of the image.
"""

from __future__ import annotations

import base64
import json
import os
import re
import struct
import urllib.parse
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..errors import WrinklesError
from ..limits import MAX_ACCESSOR_BYTES, MAX_FILE_BYTES, MAX_JSON_DEPTH
from .gltf_validate import ARRAYS, validate_document
from .jsonfile import text_depth

COMPONENT_DTYPES = {5120: np.int8, 5121: np.uint8, 5122: np.int16, 5123: np.uint16, 5125: np.uint32, 5126: np.float32}
TYPE_SIZES = {"SCALAR": 1, "VEC2": 2, "VEC3": 3, "VEC4": 4, "MAT2": 4, "MAT3": 9, "MAT4": 16}
TRIANGLES, TRIANGLE_STRIP, TRIANGLE_FAN = 4, 5, 6
GLB_MAGIC = b"glTF"
GLB_JSON, GLB_BIN = 0x4E4F534A, 0x004E4942  # chunk types


@dataclass
class Primitive:
    """One drawable primitive; every array has one row per vertex unless noted."""

    positions: np.ndarray  # (V, 3) float32
    triangles: np.ndarray  # (T, 3) int64 vertex indices (empty for points and lines)
    normals: np.ndarray | None = None  # (V, 3)
    tangents: np.ndarray | None = None  # (V, 4), w = handedness
    uvs: np.ndarray | None = None  # (V, 2) TEXCOORD_0
    joints: np.ndarray | None = None  # (V, 4) int, indices into the skin's joint list
    weights: np.ndarray | None = None  # (V, 4) float32, the four largest, summing to 1
    material: int | None = None
    mode: int = TRIANGLES


@dataclass
class Mesh:
    """A glTF mesh: its name and primitives."""

    name: str
    primitives: list[Primitive]


@dataclass
class Node:
    """A glTF node: its local transform (TRS, or a matrix), children, mesh and skin."""

    name: str
    children: list[int]
    translation: np.ndarray  # (3,)
    rotation: np.ndarray  # (4,) x, y, z, w
    scale: np.ndarray  # (3,)
    matrix: np.ndarray | None = None  # (4, 4), when the node is given as a matrix
    mesh: int | None = None
    skin: int | None = None


@dataclass
class Skin:
    """A glTF skin: its joints (node indices) and their inverse bind matrices."""

    name: str
    joints: np.ndarray  # (J,) node indices
    inverse_bind: np.ndarray  # (J, 4, 4)
    skeleton: int | None = None


@dataclass
class Channel:
    """One animated property of one node: key times and values, and how they interpolate."""

    node: int
    path: str  # "translation", "rotation", "scale" (or "weights")
    times: np.ndarray  # (F,)
    values: np.ndarray  # (F, C), or (F, 3, C) for CUBICSPLINE: in-tangent, value, out-tangent
    interpolation: str  # "LINEAR", "STEP", "CUBICSPLINE"


@dataclass
class Animation:
    """A named glTF animation: its channels."""

    name: str
    channels: list[Channel]

    @property
    def duration(self) -> float:
        """The last key time over the channels, in seconds."""
        return max((float(c.times[-1]) for c in self.channels if len(c.times)), default=0.0)


@dataclass
class Texture:
    """An image used by a material: its bytes (embedded or read from a file) and where from."""

    data: bytes
    mime: str | None
    source: str  # "embedded" or the external file's path

    def decode(self) -> np.ndarray:
        """The image as an ``(H, W, 3)`` or ``(H, W, 4)`` uint8 array."""
        from .images import open_image

        with open_image(self.data, f"texture image ({self.source})") as im:
            return np.asarray(im.convert("RGBA" if im.mode in ("RGBA", "LA", "P") else "RGB"))


@dataclass
class Material:
    """What the renderer uses of a glTF material: base colour, its texture, the normal map."""

    name: str
    base_color_factor: np.ndarray  # (4,)
    base_color_texture: int | None = None  # index into GltfData.textures
    normal_texture: int | None = None
    normal_scale: float = 1.0
    double_sided: bool = False


@dataclass
class GltfData:
    """Everything :func:`load_gltf` read from a file, as NumPy arrays and plain dataclasses."""

    path: Path
    meshes: list[Mesh]
    nodes: list[Node]
    scene_roots: list[int]
    skins: list[Skin]
    animations: list[Animation]
    materials: list[Material]
    textures: list[Texture]
    parents: np.ndarray = field(default_factory=lambda: np.zeros(0, int))  # (N,) -1 for roots
    extras: dict | None = None  # the root's extras (wrinkles keeps its poses in extras.wrinkles)
    image_bytes: dict[int, bytes] = field(default_factory=dict)  # the images extras.wrinkles names

    def node_names(self) -> list[str]:
        """The nodes' names, in node order."""
        return [n.name for n in self.nodes]


def _bad(path: Path, why: str) -> WrinklesError:
    return WrinklesError(f"glTF file {str(path)!r}: {why}")


def _read_document(path: Path) -> tuple[dict, bytes | None]:
    """The file's JSON document, parsed once, and the GLB binary chunk (None for ``.gltf``)."""
    if not path.exists():
        raise _bad(path, "no such file")
    if path.is_dir():
        raise _bad(path, "is a folder")
    size = path.stat().st_size
    if size > MAX_FILE_BYTES:
        raise _bad(path, f"is {size} bytes, over the {MAX_FILE_BYTES} limit (MAX_FILE_BYTES)")
    data = path.read_bytes()
    blob = None
    if data[:4] == GLB_MAGIC:
        text, blob = _glb_chunks(path, data)
    elif path.suffix.lower() == ".glb":
        raise _bad(path, "not a glTF file (a .glb must start with 'glTF')")
    else:
        text = data
    try:
        doc = json.loads(text.decode("utf-8"))
    except (UnicodeDecodeError, json.JSONDecodeError) as e:
        raise _bad(path, f"not a glTF file (not glb and not JSON: {str(e)[:60]})") from None
    except RecursionError:
        raise _bad(path, f"its JSON is nested over {MAX_JSON_DEPTH} levels deep (MAX_JSON_DEPTH)") from None
    if text_depth(text) > MAX_JSON_DEPTH:
        raise _bad(path, f"its JSON is nested over {MAX_JSON_DEPTH} levels deep (MAX_JSON_DEPTH)")
    if not isinstance(doc, dict) or "asset" not in doc:
        raise _bad(path, "not a glTF file (JSON without an 'asset' object)")
    version = str(doc["asset"].get("version", "")) if isinstance(doc["asset"], dict) else ""
    if not version.startswith("2"):
        raise _bad(path, f"glTF version {version or '?'}; only glTF 2.0 is supported")
    return doc, blob


def _glb_chunks(path: Path, data: bytes) -> tuple[bytes, bytes | None]:
    """The JSON and BIN chunks of a GLB container (glTF 2.0 spec, section 4.4)."""
    if len(data) < 12:
        raise _bad(path, "truncated glb (no complete header)")
    version, length = struct.unpack("<II", data[4:12])
    if version != 2:
        raise _bad(path, f"glb version {version}; only glTF 2.0 is supported")
    if length > len(data):
        raise _bad(path, f"truncated glb: the header says {length} bytes, the file has {len(data)}")
    chunks, off = [], 12
    while off + 8 <= length:
        size, kind = struct.unpack("<II", data[off : off + 8])
        if off + 8 + size > length:
            raise _bad(path, f"truncated glb: a chunk of {size} bytes runs past the end")
        chunks.append((kind, data[off + 8 : off + 8 + size]))
        off += 8 + size
    if not chunks or chunks[0][0] != GLB_JSON:
        raise _bad(path, "glb without a JSON chunk first")
    blob = next((c for k, c in chunks[1:] if k == GLB_BIN), None)
    return chunks[0][1], blob


URI_SCHEME = re.compile(r"^[A-Za-z][A-Za-z0-9+.-]*:")


class _Reader:
    """Bytes of buffers, buffer views and accessors, read once and checked against their sizes.

    External files are read only inside the asset's folder (after ``..``, percent-decoding and
    symlinks are resolved) unless ``allow_outside_uris``; data URIs always.
    """

    def __init__(self, gltf, path: Path, blob: bytes | None, allow_outside_uris: bool = False):
        self.g, self.path, self.blob = gltf, path, blob
        self.allow_outside = allow_outside_uris
        self._buffers: dict[int, bytes] = {}

    def uri_file(self, uri: str, what: str) -> Path:
        """The file an external uri names, refused (without opening it) outside the asset's folder."""
        hint = " (pass --allow-outside-uris for an asset you trust)"
        if URI_SCHEME.match(uri) and not uri.lower().startswith("file:"):
            raise _bad(
                self.path,
                f"{what}: uri {uri[:60]!r} is not a file in the asset's folder; only relative paths and data: URIs are read",
            )
        rel = urllib.parse.unquote(uri[5:] if uri.lower().startswith("file:") else uri)
        if "\x00" in rel:
            raise _bad(self.path, f"{what}: uri {uri[:60]!r} holds a NUL character")
        folder = self.path.parent.resolve()
        file = (folder / rel).resolve()
        outside = uri.lower().startswith("file:") or os.path.isabs(rel) or not file.is_relative_to(folder)
        if outside and not self.allow_outside:
            raise _bad(self.path, f"{what}: uri {uri[:60]!r} points outside the asset's folder{hint}")
        if not file.is_file():
            raise _bad(self.path, f"{what} {uri[:60]!r} is missing (looked for {str(file)!r})")
        return file

    def _uri_bytes(self, uri: str, what: str, need: int | None = None) -> tuple[bytes, str]:
        """The bytes a uri holds (at most ``need`` of them) and where they came from."""
        if uri.startswith("data:"):
            if len(uri) > MAX_FILE_BYTES * 4 // 3 + 1024:
                raise _bad(self.path, f"{what}: data URI over the {MAX_FILE_BYTES} byte limit (MAX_FILE_BYTES)")
            try:
                header, payload = uri.split(",", 1)
            except ValueError:
                raise _bad(self.path, f"{what}: malformed data URI") from None
            if ";base64" in header:
                try:
                    return base64.b64decode(payload), "embedded"
                except ValueError:
                    raise _bad(self.path, f"{what}: bad base64 in data URI") from None
            return urllib.parse.unquote_to_bytes(payload), "embedded"
        file = self.uri_file(uri, what)
        size = file.stat().st_size
        if need is None and size > MAX_FILE_BYTES:
            raise _bad(
                self.path, f"{what} {uri[:60]!r} is {size} bytes, over the {MAX_FILE_BYTES} limit (MAX_FILE_BYTES)"
            )
        with open(file, "rb") as f:
            return f.read(need if need is not None else size), str(file)

    def buffer(self, i: int) -> bytes:
        """Buffer ``i``'s bytes (the GLB binary chunk, a data URI or a file), checked against its byteLength."""
        if i not in self._buffers:
            b = self.g.buffers[i]
            if b.uri is None:
                if self.blob is None:
                    raise _bad(self.path, f"buffer {i} has no uri and the file has no binary chunk")
                data = self.blob
            else:
                data, _ = self._uri_bytes(b.uri, f"buffer {i}", need=b.byteLength or 0)
            if len(data) < (b.byteLength or 0):
                raise _bad(self.path, f"buffer {i} holds {len(data)} bytes, expected {b.byteLength} (truncated?)")
            self._buffers[i] = data
        return self._buffers[i]

    def view_bytes(self, view_index: int) -> tuple[bytes, int, int, int | None]:
        """A buffer view's buffer, offset, length and stride, the view checked to fit its buffer."""
        v = self.g.bufferViews[view_index]
        data = self.buffer(v.buffer)
        off = v.byteOffset or 0
        if off + v.byteLength > len(data):
            raise _bad(self.path, f"bufferView {view_index} runs past the end of buffer {v.buffer} (truncated?)")
        return data, off, v.byteLength, v.byteStride

    def _raw(self, view_index: int, offset: int, count: int, dtype, ncomp: int) -> np.ndarray:
        data, voff, vlen, stride = self.view_bytes(view_index)
        itemsize = np.dtype(dtype).itemsize * ncomp
        if stride is not None and stride < itemsize:
            raise _bad(
                self.path,
                f"bufferView {view_index}: byteStride {stride} is smaller than its elements ({itemsize} bytes)",
            )
        stride = stride or itemsize
        start = voff + offset
        need = stride * (count - 1) + itemsize if count else 0
        if offset + need > vlen:
            raise _bad(self.path, f"an accessor runs past the end of bufferView {view_index}")
        if count == 0:
            return np.zeros((0, ncomp), dtype)
        if stride == itemsize:
            return np.frombuffer(data, dtype=dtype, count=count * ncomp, offset=start).reshape(count, ncomp).copy()
        rows = np.lib.stride_tricks.as_strided(
            np.frombuffer(data, dtype=np.uint8, count=need, offset=start),
            shape=(count, itemsize),
            strides=(stride, 1),
        )
        return np.ascontiguousarray(rows).view(dtype).reshape(count, ncomp).copy()

    def accessor(self, index: int, *, as_float: bool = True) -> np.ndarray:
        """An accessor's elements, ``(count, components)``; normalised integers become floats."""
        a = self.g.accessors[index]
        dtype = COMPONENT_DTYPES.get(a.componentType)
        if dtype is None or a.type not in TYPE_SIZES:
            raise _bad(self.path, f"accessor {index} has an unknown component type or type")
        n = TYPE_SIZES[a.type]
        size = a.count * n * np.dtype(dtype).itemsize
        if size > MAX_ACCESSOR_BYTES:
            raise _bad(
                self.path,
                f"accessor {index} holds {size} bytes, over the {MAX_ACCESSOR_BYTES} limit (MAX_ACCESSOR_BYTES)",
            )
        if a.sparse is not None and a.sparse.count > a.count:
            raise _bad(self.path, f"accessor {index}: {a.sparse.count} sparse values for {a.count} elements")
        if a.bufferView is not None:
            out = self._raw(a.bufferView, a.byteOffset or 0, a.count, dtype, n)
        else:
            out = np.zeros((a.count, n), dtype)
        if a.sparse is not None and a.sparse.count:
            sp = a.sparse
            idt = COMPONENT_DTYPES[sp.indices.componentType]  # validated: an index type
            idx = self._raw(sp.indices.bufferView, sp.indices.byteOffset or 0, sp.count, idt, 1)[:, 0].astype(np.int64)
            vals = self._raw(sp.values.bufferView, sp.values.byteOffset or 0, sp.count, dtype, n)
            if idx.size and (idx.max() >= a.count or idx.min() < 0):
                raise _bad(self.path, f"accessor {index}: sparse index out of range")
            out = out.copy()
            out[idx] = vals
        if a.normalized and as_float and dtype != np.float32:
            out = _normalised(out)
        return out


def _normalised(a: np.ndarray) -> np.ndarray:
    """glTF normalised integers to floats (spec 3.11): unsigned c / max, signed max(c / max, -1)."""
    info = np.iinfo(a.dtype)
    f = a.astype(np.float32) / np.float32(info.max)
    return np.maximum(f, -1.0) if info.min < 0 else f


def _triangles(indices: np.ndarray, mode: int) -> np.ndarray:
    if mode == TRIANGLES:
        return indices[: len(indices) // 3 * 3].reshape(-1, 3)
    if mode == TRIANGLE_STRIP and len(indices) >= 3:
        i = np.arange(len(indices) - 2)
        tri = np.stack([indices[i], indices[i + 1], indices[i + 2]], axis=1)
        tri[1::2] = tri[1::2][:, [1, 0, 2]]  # keep the winding
        return tri
    if mode == TRIANGLE_FAN and len(indices) >= 3:
        i = np.arange(1, len(indices) - 1)
        return np.stack([np.full_like(i, indices[0]), indices[i], indices[i + 1]], axis=1)
    return np.zeros((0, 3), np.int64)


def top4(joints: np.ndarray, weights: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Keep each vertex's four largest weights, renormalised to sum 1 (zero rows stay zero)."""
    joints, weights = np.asarray(joints), np.asarray(weights, dtype=np.float32)
    if joints.shape[1] > 4:
        order = np.argsort(-weights, axis=1, kind="stable")[:, :4]
        joints = np.take_along_axis(joints, order, axis=1)
        weights = np.take_along_axis(weights, order, axis=1)
    total = weights.sum(axis=1, keepdims=True)
    weights = np.where(total > 0, weights / np.where(total > 0, total, 1), 0).astype(np.float32)
    return joints.astype(np.int64), weights


def _finite(path: Path, arr: np.ndarray, what: str) -> np.ndarray:
    if arr.dtype.kind == "f" and not np.isfinite(arr).all():
        raise _bad(path, f"{what} holds NaN or infinite values")
    return arr


def _primitive(r: _Reader, p, path: Path) -> Primitive:
    attrs = p.attributes or _Obj({})
    if attrs.POSITION is None:
        raise _bad(path, "a primitive has no POSITION")
    pos = _finite(path, r.accessor(attrs.POSITION).astype(np.float32), f"POSITION accessor {attrs.POSITION}")
    mode = TRIANGLES if p.mode is None else int(p.mode)
    idx = r.accessor(p.indices)[:, 0].astype(np.int64) if p.indices is not None else np.arange(len(pos))
    if idx.size and (idx.max() >= len(pos) or idx.min() < 0):
        raise _bad(path, "a primitive's indices point past its vertices")
    prim = Primitive(positions=pos, triangles=_triangles(idx, mode), material=p.material, mode=mode)
    if attrs.NORMAL is not None:
        prim.normals = _finite(path, r.accessor(attrs.NORMAL).astype(np.float32), "a NORMAL accessor")
    if attrs.TANGENT is not None:
        prim.tangents = _finite(path, r.accessor(attrs.TANGENT).astype(np.float32), "a TANGENT accessor")
    if attrs.TEXCOORD_0 is not None:
        prim.uvs = _finite(path, r.accessor(attrs.TEXCOORD_0).astype(np.float32), "a TEXCOORD_0 accessor")
    sets = []
    for js, ws in (("JOINTS_0", "WEIGHTS_0"), ("JOINTS_1", "WEIGHTS_1")):
        ja, wa = getattr(attrs, js, None), getattr(attrs, ws, None)
        if ja is not None and wa is not None:
            weights = _finite(path, r.accessor(wa).astype(np.float32), f"{ws} accessor {wa}")
            if (weights < 0).any():
                raise _bad(path, f"{ws} accessor {wa} holds negative weights")
            sets.append((r.accessor(ja, as_float=False), weights))
    if sets:
        joints = np.concatenate([s[0] for s in sets], axis=1)
        weights = np.concatenate([s[1] for s in sets], axis=1)
        prim.joints, prim.weights = top4(joints, weights)
    return prim


def _texture(r: _Reader, tex_index: int | None, cache: dict, textures: list) -> int | None:
    if tex_index is None:
        return None
    g = r.g
    if g.textures[tex_index].source is None:  # index validated
        return None
    src = g.textures[tex_index].source
    if src in cache:
        return cache[src]
    img = g.images[src]
    if img.bufferView is not None:
        data, off, length, _ = r.view_bytes(img.bufferView)
        tex = Texture(bytes(data[off : off + length]), img.mimeType, "embedded")
    elif img.uri:
        data, where = r._uri_bytes(img.uri, f"texture image {src}")
        mime = img.mimeType
        if mime is None and img.uri.startswith("data:"):
            mime = img.uri[5:].split(";", 1)[0].split(",", 1)[0] or None
        tex = Texture(data, mime, where)
    else:
        return None
    textures.append(tex)
    cache[src] = len(textures) - 1
    return cache[src]


class _Obj:
    """Attribute access over a validated glTF JSON object: ``obj.member``, None when absent.

    Nested objects and lists are wrapped on first access and kept, so looking up ``g.accessors[i]``
    again costs nothing.
    """

    __slots__ = ("_cache", "_d")

    def __init__(self, d: dict):
        self._d: dict = d
        self._cache: dict = {}

    def __getattr__(self, name: str):
        cache = self._cache
        if name not in cache:
            cache[name] = _wrap(self._d.get(name))
        return cache[name]


def _wrap(v):
    if isinstance(v, dict):
        return _Obj(v)
    if isinstance(v, list) and v and isinstance(v[0], (dict, list)):
        return [_wrap(x) for x in v]
    return v


def load_gltf(path: str | os.PathLike, allow_outside_uris: bool = False) -> GltfData:
    """Read a ``.gltf`` or ``.glb`` file; raises :class:`WrinklesError` on a bad file.

    The JSON is parsed once and checked explicitly (:func:`validate_document`) before anything is
    decoded; an exception other than :class:`WrinklesError` from here on is a bug of the loader.
    External buffers and images are read only from the file's folder unless ``allow_outside_uris``.
    """
    path = Path(path)
    doc, blob = _read_document(path)
    validate_document(doc, lambda why: _bad(path, why))
    g = _Obj({**doc, **{k: doc.get(k) or [] for k in ARRAYS}})
    r = _Reader(g, path, blob, allow_outside_uris)
    meshes = [
        Mesh(m.name or f"mesh{i}", [_primitive(r, p, path) for p in m.primitives or []]) for i, m in enumerate(g.meshes)
    ]
    nodes = [_node(i, n) for i, n in enumerate(g.nodes)]
    parents = np.full(len(nodes), -1, dtype=np.int64)
    for i, n in enumerate(nodes):
        for c in n.children:
            if parents[c] != -1 or c == i:
                raise _bad(path, f"node {i} has a shared child {c} (the node tree must be a forest)")
            parents[c] = i
    skins = [_skin(r, i, s) for i, s in enumerate(g.skins)]
    animations = [_animation(r, i, a) for i, a in enumerate(g.animations)]
    textures: list[Texture] = []
    materials = _materials(r, textures)
    if g.scenes:
        roots = list(g.scenes[g.scene or 0].nodes or [])
    else:
        roots = [i for i in range(len(nodes)) if parents[i] < 0]
    extras = doc.get("extras") if isinstance(doc.get("extras"), dict) else None
    image_bytes = {}
    w = extras.get("wrinkles") if extras else None
    if isinstance(w, dict) and isinstance(w.get("reference_poses"), list):
        for ref in w["reference_poses"]:
            k = ref.get("wrinkle_map", {}).get("image") if isinstance(ref, dict) else None
            if isinstance(k, int) and 0 <= k < len(g.images) and g.images[k].bufferView is not None:
                data, off, length, _ = r.view_bytes(g.images[k].bufferView)
                image_bytes[k] = bytes(data[off : off + length])
    return GltfData(path, meshes, nodes, roots, skins, animations, materials, textures, parents, extras, image_bytes)


def _node(i: int, n) -> Node:
    node = Node(
        name=n.name or f"node{i}",
        children=list(n.children or []),
        translation=np.array(n.translation if n.translation is not None else [0, 0, 0], np.float64),
        rotation=np.array(n.rotation if n.rotation is not None else [0, 0, 0, 1], np.float64),
        scale=np.array(n.scale if n.scale is not None else [1, 1, 1], np.float64),
        mesh=n.mesh,
        skin=n.skin,
    )
    if n.matrix is not None and not np.allclose(n.matrix, np.eye(4).ravel()):
        node.matrix = np.array(n.matrix, np.float64).reshape(4, 4).T  # column-major in the file
    return node


def _skin(r: _Reader, i: int, s) -> Skin:
    joints = np.array(s.joints, np.int64)
    if s.inverseBindMatrices is not None:
        acc = r.g.accessors[s.inverseBindMatrices]
        if acc.type != "MAT4":
            raise _bad(r.path, f"skin {i}: inverse bind matrices must be MAT4, not {acc.type}")
        ibm = r.accessor(s.inverseBindMatrices).reshape(-1, 4, 4).transpose(0, 2, 1).astype(np.float64)
        _finite(r.path, ibm, f"skin {i}'s inverse bind matrices")
    else:
        ibm = np.tile(np.eye(4), (len(joints), 1, 1))
    if len(ibm) != len(joints):
        raise _bad(r.path, f"skin {i} has {len(joints)} joints but {len(ibm)} inverse bind matrices")
    return Skin(s.name or f"skin{i}", joints, ibm, s.skeleton)


def _animation(r: _Reader, i: int, a) -> Animation:
    chans = []
    for c in a.channels or []:
        smp = a.samplers[c.sampler]
        if c.target.node is None:
            continue
        times = _finite(r.path, r.accessor(smp.input)[:, 0].astype(np.float64), f"animation {i}'s key times")
        vals = _finite(r.path, r.accessor(smp.output).astype(np.float64), f"animation {i}'s key values")
        interp = smp.interpolation or "LINEAR"
        keys = 3 * len(times) if interp == "CUBICSPLINE" else len(times)
        exact = c.target.path != "weights"  # morph weights: several values per key
        if len(times) == 0 or (len(vals) != keys if exact else len(vals) % keys):
            raise _bad(r.path, f"animation {i}: {len(times)} key times but {len(vals)} values")
        if (np.diff(times) <= 0).any():
            raise _bad(r.path, f"animation {i}: key times must increase")
        if interp == "CUBICSPLINE":
            vals = vals.reshape(len(times), 3, -1)
        elif c.target.path == "weights":
            vals = vals.reshape(len(times), -1)
        chans.append(Channel(c.target.node, c.target.path, times, vals, interp))
    return Animation(a.name or f"animation{i}", chans)


def _materials(r: _Reader, textures: list[Texture]) -> list[Material]:
    cache: dict = {}
    materials = []
    for i, m in enumerate(r.g.materials):
        pbr = m.pbrMetallicRoughness
        factor = np.array(pbr.baseColorFactor if pbr and pbr.baseColorFactor else [1, 1, 1, 1], np.float32)
        base = _texture(r, pbr.baseColorTexture.index if pbr and pbr.baseColorTexture else None, cache, textures)
        normal = _texture(r, m.normalTexture.index if m.normalTexture else None, cache, textures)
        scale = float(m.normalTexture.scale) if m.normalTexture and m.normalTexture.scale is not None else 1.0
        materials.append(Material(m.name or f"material{i}", factor, base, normal, scale, bool(m.doubleSided)))
    return materials
