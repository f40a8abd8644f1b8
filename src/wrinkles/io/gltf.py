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

import os
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .gltf_container import _bad, _Obj, _read_document, _Reader
from .gltf_validate import ARRAYS, validate_document

TRIANGLES, TRIANGLE_STRIP, TRIANGLE_FAN = 4, 5, 6  # primitive modes
SINGULAR = 1e-24  # |det| of an inverse bind matrix's 3x3 below this: no bind pose it inverts (scale 1e-8 a side)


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
    # morph targets: (M, V, 3) float32 deltas per target (zeros where a target leaves the attribute out)
    morph_positions: np.ndarray | None = None
    morph_normals: np.ndarray | None = None
    morph_tangents: np.ndarray | None = None


@dataclass
class Mesh:
    """A glTF mesh: its name, primitives and, where it has morph targets, their names and default weights."""

    name: str
    primitives: list[Primitive]
    target_names: list[str] = field(default_factory=list)  # extras.targetNames, else target0, target1, ...
    weights: np.ndarray | None = None  # (M,) float32: the mesh's default morph weights (0 where not given)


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
    _morph_targets(r, p, prim, path)
    return prim


def _morph_targets(r: _Reader, p, prim: Primitive, path: Path) -> None:
    """The primitive's morph targets' deltas (their counts and types checked by the validator)."""
    targets = p.targets or []
    if not targets:
        return
    n = len(prim.positions)
    for attr, field_name in (
        ("POSITION", "morph_positions"),
        ("NORMAL", "morph_normals"),
        ("TANGENT", "morph_tangents"),
    ):
        if all(getattr(t, attr, None) is None for t in targets):
            continue
        out = np.zeros((len(targets), n, 3), np.float32)
        for k, t in enumerate(targets):
            acc = getattr(t, attr, None)
            if acc is not None:
                out[k] = _finite(
                    path, r.accessor(acc).astype(np.float32)[:, :3], f"morph target {k}'s {attr} accessor {acc}"
                )
        setattr(prim, field_name, out)


def _mesh(i: int, m, primitives: list[Primitive], path: Path) -> Mesh:
    """A mesh, with its morph targets' names (``extras.targetNames``) and default weights checked."""
    name = m.name or f"mesh{i}"
    count = len(m.primitives[0].targets or []) if m.primitives else 0
    if not count:
        return Mesh(name, primitives)
    extras = m.extras if isinstance(m.extras, _Obj) else None
    names = extras.targetNames if extras is not None else None
    if names is None:
        names = [f"target{k}" for k in range(count)]
    elif not isinstance(names, list) or not all(isinstance(x, str) for x in names):
        raise _bad(path, f"mesh {name!r}: extras.targetNames is not a list of names")
    elif len(names) != count:
        raise _bad(
            path, f"mesh {name!r} names {len(names)} morph targets (extras.targetNames), its primitives have {count}"
        )
    weights = np.zeros(count, np.float32)
    if m.weights is not None:
        w = m.weights
        if (
            not isinstance(w, list)
            or len(w) != count
            or not all(isinstance(x, (int, float)) and not isinstance(x, bool) for x in w)
        ):
            raise _bad(path, f"mesh {name!r}: weights must be {count} numbers, one per morph target")
        weights = _finite(path, np.asarray(w, np.float32), f"mesh {name!r}'s weights")
    return Mesh(name, primitives, list(names), weights)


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


def load_gltf(path: str | os.PathLike, allow_outside_uris: bool = False) -> GltfData:
    """Read a ``.gltf`` or ``.glb`` file; raises :class:`WrinklesError` on a bad file.

    The JSON is parsed once and checked explicitly (:func:`validate_document`) before anything is
    decoded; an exception other than :class:`WrinklesError` from here on is a bug of the loader.
    External buffers and images are read only from the file's folder unless ``allow_outside_uris``.

    Parameters
    ----------
    path : str or path
        A glTF 2.0 file.
    allow_outside_uris : bool
        Let external buffers and images come from outside the file's folder.

    Returns
    -------
    GltfData
        Meshes and their primitives, nodes, skins, animations, materials and textures, as NumPy
        (glTF's own frame and units).
    """
    path = Path(path)
    doc, blob = _read_document(path)
    validate_document(doc, lambda why: _bad(path, why))
    g = _Obj({**doc, **{k: doc.get(k) or [] for k in ARRAYS}})
    r = _Reader(g, path, blob, allow_outside_uris)
    r.check_buffers()
    meshes = [_mesh(i, m, [_primitive(r, p, path) for p in m.primitives or []], path) for i, m in enumerate(g.meshes)]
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
    det = np.abs(np.linalg.det(ibm[:, :3, :3])) if len(ibm) else np.zeros(0)
    if (det < SINGULAR).any():
        k = int(np.flatnonzero(det < SINGULAR)[0])
        raise _bad(r.path, f"skin {i}: the inverse bind matrix of joint {k} is singular (it must invert a bind pose)")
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
