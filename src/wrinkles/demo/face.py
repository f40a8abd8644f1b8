"""The demo face, built by code: a procedural head of about 10,000 triangles with 21 bones, UVs,
skinning weights, a neutral normal map with pores, six expressions and two reference poses.

Convention: metres, +Y up, the face looks along +Z (glTF's front). Surface points are written in
spherical parameters: latitude ``t`` (up from -pi/2 to pi/2) and longitude ``p`` (0 at the front,
positive toward the character's left, +X). UVs: ``u = 0.5 + 0.5 sin(p / 2)`` (more texels on the
face than a plain cylinder), ``v = 0.5 - t / pi`` (V grows downward, as glTF textures do).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import cv2
import numpy as np

from ..conventions import linear_to_srgb, normalize, srgb_to_linear

N_LON, N_LAT = 100, 51  # 100 x 49 quads + 2 x 100 pole triangles = 10,000 triangles
RADII = np.array([0.078, 0.105, 0.095])
TEXTURE = 1024


def _g(t, p, t0, p0, st, sp):
    return np.exp(-(((t - t0) / st) ** 2) - ((p - p0) / sp) ** 2)


def relief(t: np.ndarray, p: np.ndarray) -> np.ndarray:
    """Radial offset (metres) of the facial features from the ellipsoid."""
    ap = np.abs(p)
    front = np.clip(np.cos(p), 0, None) ** 2
    r = 0.021 * _g(t, p, -0.06, 0, 0.16, 0.085) * np.clip(1.2 - (t + 0.06) * 2.5, 0, 1.6) / 1.2  # nose
    r += 0.006 * _g(t, ap, 0.29, 0.3, 0.06, 0.35)  # brow ridge
    r -= 0.012 * _g(t, ap, 0.17, 0.38, 0.07, 0.14)  # eye sockets
    r += 0.008 * _g(t, ap, 0.17, 0.38, 0.05, 0.09)  # eyeballs
    r += 0.008 * _g(t, ap, -0.12, 0.5, 0.12, 0.2)  # cheeks
    r += 0.006 * _g(t, p, -0.42, 0, 0.05, 0.25)  # lips
    r -= 0.004 * _g(t, p, -0.42, 0, 0.012, 0.22)  # mouth line
    r += 0.010 * _g(t, p, -0.64, 0, 0.1, 0.25)  # chin
    return r * front


def surface(t: np.ndarray, p: np.ndarray) -> np.ndarray:
    """Points of the head surface, ``(..., 3)``."""
    d = np.stack([np.cos(t) * np.sin(p), np.sin(t), np.cos(t) * np.cos(p)], axis=-1)
    pts = d * RADII
    jaw = 1.0 - 0.18 * np.clip(-np.sin(t) - 0.15, 0, None)  # narrower toward the chin
    pts[..., 0] *= jaw
    return pts + d * relief(t, p)[..., None]


def uv_of(t, p):
    """UVs of surface points given by polar angle ``t`` and azimuth ``p`` (more texels on the face)."""
    return np.stack([0.5 + 0.5 * np.sin(p / 2), 0.5 - t / np.pi], axis=-1)


def tp_of_uv(u, v):
    """Inverse of :func:`uv_of`."""
    p = 2 * np.arcsin(np.clip(2 * u - 1, -1, 1))
    t = np.pi * (0.5 - v)
    return t, p


def head_mesh() -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Positions ``(V, 3)``, triangles ``(T, 3)``, UVs ``(V, 2)``."""
    lons = np.linspace(-np.pi, np.pi, N_LON + 1)  # the seam at the back is duplicated for the UVs
    lats = np.linspace(-np.pi / 2, np.pi / 2, N_LAT)[1:-1]  # 49 rings
    tt, pp = np.meshgrid(lats, lons, indexing="ij")
    ring = surface(tt, pp).reshape(-1, 3)
    uv = uv_of(tt, pp).reshape(-1, 2)
    nr, nc = len(lats), N_LON + 1
    idx = np.arange(nr * nc).reshape(nr, nc)
    a, b, c, d = idx[:-1, :-1], idx[:-1, 1:], idx[1:, :-1], idx[1:, 1:]
    # counter-clockwise seen from outside (the normal points out)
    quads = np.concatenate([np.stack([a, b, d], -1).reshape(-1, 3), np.stack([a, d, c], -1).reshape(-1, 3)])
    base = len(ring)
    south = surface(np.full(N_LON, -np.pi / 2), (lons[:-1] + lons[1:]) / 2)
    north = surface(np.full(N_LON, np.pi / 2), (lons[:-1] + lons[1:]) / 2)
    s_uv = uv_of(np.full(N_LON, -np.pi / 2), (lons[:-1] + lons[1:]) / 2)
    n_uv = uv_of(np.full(N_LON, np.pi / 2), (lons[:-1] + lons[1:]) / 2)
    cols = np.arange(N_LON)
    fan_s = np.stack([base + cols, idx[0, cols + 1], idx[0, cols]], -1)
    fan_n = np.stack([base + N_LON + cols, idx[-1, cols], idx[-1, cols + 1]], -1)
    pos = np.concatenate([ring, south, north]).astype(np.float32)
    tri = np.concatenate([quads, fan_s, fan_n]).astype(np.int64)
    uvs = np.concatenate([uv, s_uv, n_uv]).astype(np.float32)
    return pos, tri, uvs


@dataclass(frozen=True)
class Bone:
    """One bone of the demo rig: its name, parent, where it sits and how far its weights reach."""

    name: str
    parent: str | None
    at: tuple  # ("surface", t, p, depth) or ("point", x, y, z)
    radius: float = 0.0  # skinning falloff (0: none of its own)


BONES = [
    Bone("root", None, ("point", 0.0, -0.13, -0.01)),
    Bone("head", "root", ("point", 0.0, -0.02, 0.0)),
    Bone("jaw", "head", ("point", 0.0, -0.035, -0.005)),
    Bone("forehead", "head", ("surface", 0.55, 0.0, 0.004), 0.03),
    Bone("brow_mid", "head", ("surface", 0.3, 0.0, 0.004), 0.016),
    Bone("brow_inner_L", "head", ("surface", 0.3, 0.17, 0.004), 0.02),
    Bone("brow_inner_R", "head", ("surface", 0.3, -0.17, 0.004), 0.02),
    Bone("brow_outer_L", "head", ("surface", 0.29, 0.5, 0.004), 0.022),
    Bone("brow_outer_R", "head", ("surface", 0.29, -0.5, 0.004), 0.022),
    Bone("lid_upper_L", "head", ("surface", 0.21, 0.38, 0.002), 0.011),
    Bone("lid_upper_R", "head", ("surface", 0.21, -0.38, 0.002), 0.011),
    Bone("lid_lower_L", "head", ("surface", 0.12, 0.38, 0.002), 0.01),
    Bone("lid_lower_R", "head", ("surface", 0.12, -0.38, 0.002), 0.01),
    Bone("cheek_L", "head", ("surface", -0.12, 0.5, 0.006), 0.024),
    Bone("cheek_R", "head", ("surface", -0.12, -0.5, 0.006), 0.024),
    Bone("nose", "head", ("surface", -0.1, 0.0, 0.008), 0.016),
    Bone("lip_upper", "head", ("surface", -0.38, 0.0, 0.004), 0.013),
    Bone("lip_corner_L", "head", ("surface", -0.42, 0.22, 0.004), 0.014),
    Bone("lip_corner_R", "head", ("surface", -0.42, -0.22, 0.004), 0.014),
    Bone("lip_lower", "jaw", ("surface", -0.47, 0.0, 0.004), 0.013),
    Bone("chin", "jaw", ("surface", -0.64, 0.0, 0.008), 0.022),
]


def bone_positions_rest() -> dict[str, np.ndarray]:
    """Every bone's rest position in model space, by name."""
    out = {}
    for b in BONES:
        if b.at[0] == "point":
            out[b.name] = np.array(b.at[1:], float)
        else:
            _, t, p, depth = b.at
            s = surface(np.array(t), np.array(p))
            out[b.name] = s - depth * s / np.linalg.norm(s)
    return out


def skin_weights(positions: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Joints and weights ``(V, 4)`` (indices into :data:`BONES`), the four largest, summing to 1."""
    rest = bone_positions_rest()
    p = positions.astype(np.float64)
    t = np.arcsin(np.clip(p[:, 1] / np.linalg.norm(p, axis=1), -1, 1))
    lon = np.arctan2(p[:, 0], p[:, 2])
    front = np.clip((np.cos(lon) - 0.2) / 0.5, 0, 1)
    w = np.zeros((len(p), len(BONES)))
    for j, b in enumerate(BONES):
        if b.radius > 0:
            d2 = np.sum((p - rest[b.name]) ** 2, axis=1)
            w[:, j] = np.exp(-d2 / (2 * b.radius**2)) * front
    jaw = next(i for i, b in enumerate(BONES) if b.name == "jaw")
    below = np.clip((-0.40 - t) / 0.12, 0, 1) * np.clip((np.cos(lon) + 0.3) / 0.6, 0, 1)
    w[:, jaw] = 0.9 * below * (1 - w.sum(axis=1).clip(0, 1))
    total = w.sum(axis=1)
    over = total > 1
    w[over] /= total[over, None]
    head = next(i for i, b in enumerate(BONES) if b.name == "head")
    w[:, head] = np.clip(1 - w.sum(axis=1), 0, 1)
    order = np.argsort(-w, axis=1)[:, :4]
    ww = np.take_along_axis(w, order, axis=1)
    ww[ww < 0.01] = 0
    ww /= ww.sum(axis=1, keepdims=True)
    return order.astype(np.int64), ww.astype(np.float32)


# -- poses: offsets in the head frame (metres) and jaw turns (degrees about x) -----------------
def _brows(dy, inward=0.0, names=("brow_inner_L", "brow_inner_R")):
    out = {}
    for n in names:
        side = 1 if n.endswith("_L") else -1 if n.endswith("_R") else 0
        out[n] = {"offset": [-side * inward, dy, 0.0]}
    return out


def _pair(stem, dx=0.0, dy=0.0, dz=0.0):
    return {f"{stem}_L": {"offset": [dx, dy, dz]}, f"{stem}_R": {"offset": [-dx, dy, dz]}}


def _jaw(deg):
    return {"jaw": {"rotate": [1.0, 0.0, 0.0, deg]}}


REFERENCE_POSES = {
    "brows_up": {
        **_brows(0.010, names=("brow_inner_L", "brow_inner_R", "brow_outer_L", "brow_outer_R", "brow_mid")),
        "forehead": {"offset": [0.0, 0.005, 0.0]},
    },
    "frown": {**_brows(-0.006, inward=0.005), "brow_mid": {"offset": [0.0, -0.005, 0.0]}},
}

EXPRESSIONS = {
    "joy": {
        **_pair("lip_corner", 0.004, 0.008, -0.002),
        **_pair("cheek", 0.0, 0.006, 0.002),
        **_pair("lid_lower", 0.0, 0.002, 0.0),
    },
    "sad": {
        **_brows(0.006, inward=0.001),
        **_pair("lip_corner", 0.0, -0.006, 0.0),
        **_pair("brow_outer", 0.0, -0.002, 0.0),
    },
    "disgust": {
        "nose": {"offset": [0, 0.003, 0]},
        "lip_upper": {"offset": [0, 0.005, 0.002]},
        **_brows(-0.004, inward=0.003),
        "brow_mid": {"offset": [0, -0.003, 0]},
        **_pair("cheek", 0, 0.003, 0),
    },
    "surprise": {
        **_brows(0.008, names=("brow_inner_L", "brow_inner_R", "brow_outer_L", "brow_outer_R", "brow_mid")),
        "forehead": {"offset": [0, 0.004, 0]},
        **_pair("lid_upper", 0, 0.003, 0),
        **_jaw(12),
    },
    "fear": {
        **_brows(0.007, inward=0.003),
        **_pair("brow_outer", 0, 0.003, 0),
        **_pair("lid_upper", 0, 0.003, 0),
        **_pair("lip_corner", 0.005, -0.002, -0.003),
        **_jaw(6),
    },
    "angry": {
        **_brows(-0.006, inward=0.004),
        "brow_mid": {"offset": [0, -0.004, 0]},
        **_pair("brow_outer", 0, -0.002, 0),
        **_pair("lid_upper", 0, -0.002, 0),
        "lip_upper": {"offset": [0, -0.001, 0.001]},
        "lip_lower": {"offset": [0, 0.002, 0.001]},
    },
}


# -- ARKit-named morph targets, baked from bone offsets (demo/arkit.py): the same face driven by
# morph targets alone. Sums of them give the bone reference poses exactly (pure translations
# skin linearly), so the acquired wrinkle maps serve both rigs.
def _one(name, dx=0.0, dy=0.0, dz=0.0):
    return {name: {"offset": [dx, dy, dz]}}


ARKIT_TARGETS = {
    "browInnerUp": {**_brows(0.010, names=("brow_inner_L", "brow_inner_R", "brow_mid")), **_one("forehead", dy=0.005)},
    "browOuterUpLeft": _one("brow_outer_L", dy=0.010),
    "browOuterUpRight": _one("brow_outer_R", dy=0.010),
    "browDownLeft": {**_one("brow_inner_L", -0.005, -0.006), **_one("brow_mid", dy=-0.0025)},
    "browDownRight": {**_one("brow_inner_R", 0.005, -0.006), **_one("brow_mid", dy=-0.0025)},
    "eyeWideLeft": _one("lid_upper_L", dy=0.003),
    "eyeWideRight": _one("lid_upper_R", dy=0.003),
    "cheekSquintLeft": {**_one("cheek_L", dy=0.006, dz=0.002), **_one("lid_lower_L", dy=0.002)},
    "cheekSquintRight": {**_one("cheek_R", dy=0.006, dz=0.002), **_one("lid_lower_R", dy=0.002)},
    "mouthSmileLeft": _one("lip_corner_L", 0.004, 0.008, -0.002),
    "mouthSmileRight": _one("lip_corner_R", -0.004, 0.008, -0.002),
    "mouthFrownLeft": _one("lip_corner_L", dy=-0.006),
    "mouthFrownRight": _one("lip_corner_R", dy=-0.006),
    "noseSneerLeft": {**_one("nose", dy=0.0015), **_one("cheek_L", dy=0.003)},
    "noseSneerRight": {**_one("nose", dy=0.0015), **_one("cheek_R", dy=0.003)},
    "jawOpen": _jaw(12),
}
ARKIT_REFERENCE_POSES = {
    "brows_up": {"browInnerUp": 1.0, "browOuterUpLeft": 1.0, "browOuterUpRight": 1.0},
    "frown": {"browDownLeft": 1.0, "browDownRight": 1.0},
}
ARKIT_EXPRESSIONS = {
    "joy": {"mouthSmileLeft": 1.0, "mouthSmileRight": 1.0, "cheekSquintLeft": 1.0, "cheekSquintRight": 1.0},
    "surprise": {"browInnerUp": 0.8, "browOuterUpLeft": 0.8, "browOuterUpRight": 0.8, "eyeWideLeft": 1.0,
                 "eyeWideRight": 1.0, "jawOpen": 1.0},
    "angry": {"browDownLeft": 1.0, "browDownRight": 1.0, "noseSneerLeft": 0.5, "noseSneerRight": 0.5},
    "sad": {"browInnerUp": 0.6, "mouthFrownLeft": 1.0, "mouthFrownRight": 1.0},
    "jaw_open": {"jawOpen": 1.0},
}  # fmt: skip


# -- textures ---------------------------------------------------------------------------------
def _uv_grid(size=TEXTURE):
    c = (np.arange(size) + 0.5) / size
    u, v = np.meshgrid(c, c)
    return tp_of_uv(u, v)


def base_color(seed: int = 3, size: int = TEXTURE) -> np.ndarray:
    """sRGB uint8 ``(size, size, 3)``: skin with blotches, redder lips, eyebrows, eyes."""
    rng = np.random.default_rng(seed)
    t, p = _uv_grid(size)
    ap = np.abs(p)
    skin = srgb_to_linear(np.array([0.86, 0.68, 0.58]))
    noise = sum(
        a
        * cv2.resize(
            rng.standard_normal((size // s, size // s)).astype(np.float32), (size, size), interpolation=cv2.INTER_CUBIC
        )
        for s, a in ((64, 0.05), (16, 0.04), (4, 0.03))
    )
    col = skin[None, None] * (1 + noise[..., None] * np.array([1.0, 1.2, 1.3]))
    lips = _g(t, p, -0.42, 0, 0.035, 0.2)
    col = col * (1 - 0.5 * lips[..., None]) + 0.5 * lips[..., None] * srgb_to_linear(np.array([0.72, 0.36, 0.36]))
    brows = np.exp(-(((t - 0.31 + 0.02 * (ap - 0.3) ** 2) / 0.025) ** 2)) * ((ap > 0.08) & (ap < 0.62))
    col = col * (1 - 0.85 * brows[..., None]) + 0.85 * brows[..., None] * srgb_to_linear(np.array([0.25, 0.17, 0.12]))
    eye = _g(t, ap, 0.17, 0.38, 0.03, 0.07)
    iris = _g(t, ap, 0.17, 0.38, 0.017, 0.03)
    col = col * (1 - eye[..., None]) + eye[..., None] * np.array([0.8, 0.8, 0.78])
    col = col * (1 - iris[..., None]) + iris[..., None] * srgb_to_linear(np.array([0.3, 0.22, 0.15]))
    return (linear_to_srgb(np.clip(col, 0, 1)) * 255 + 0.5).astype(np.uint8)


def _height_normals(h: np.ndarray, scale: float = 1.0) -> np.ndarray:
    """Tangent-space normals (OpenGL, y up) of a height field in texel units."""
    gy, gx = np.gradient(h * scale)
    return normalize(np.stack([-gx, gy, np.ones_like(gx)], axis=-1).astype(np.float32))


def pore_normals(seed: int = 5, size: int = TEXTURE) -> np.ndarray:
    """The neutral normal map: pores and fine skin grain, ``(size, size, 3)`` unit normals."""
    rng = np.random.default_rng(seed)
    imp = np.zeros((size, size), np.float32)
    n = int(0.02 * size * size)
    imp[rng.integers(0, size, n), rng.integers(0, size, n)] = 1.0
    pores = -cv2.GaussianBlur(imp, (0, 0), 1.0) * 2 * math.pi * 0.6
    grain = cv2.GaussianBlur(rng.standard_normal((size, size)).astype(np.float32), (0, 0), 1.5) * 0.15
    return _height_normals(pores + grain)


def crease_height(kind: str, size: int = TEXTURE) -> np.ndarray:
    """Height (texels, negative = valley) of the true creases a reference pose makes on the skin:
    ``forehead`` lines for raised brows, ``glabella`` lines for a frown."""
    t, p = _uv_grid(size)
    h = np.zeros((size, size))
    px_per_rad_t = size / np.pi
    if kind == "forehead":
        for k, t0 in enumerate(np.linspace(0.40, 0.62, 5)):
            width = 2.8 + 0.5 * (k % 2)
            across = (t - t0 - 0.03 * np.cos(2.2 * p) + 0.015) * px_per_rad_t
            env = np.exp(-((p / (0.42 - 0.03 * k)) ** 6))
            depth = math.tan(math.radians(40)) * width * math.exp(0.5)
            h -= depth * env * np.exp(-0.5 * (across / width) ** 2)
    elif kind == "glabella":
        px_per_rad_p = size * 0.25  # du/dp = cos(p / 2) / 4 near the front
        for p0 in (-0.05, 0.05):
            width = 3.0
            across = (p - p0 - 0.15 * (t - 0.28) * np.sign(p0)) * px_per_rad_p
            env = np.exp(-(((t - 0.27) / 0.07) ** 4))
            depth = math.tan(math.radians(42)) * width * math.exp(0.5)
            h -= depth * env * np.exp(-0.5 * (across / width) ** 2)
    else:
        raise ValueError(kind)
    return h.astype(np.float32)


def crease_normals(kind: str, size: int = TEXTURE) -> np.ndarray:
    """The true crease normal map of one kind (``forehead`` or ``glabella``), ``size`` texels square."""
    return _height_normals(crease_height(kind, size))


@dataclass
class DemoFace:
    """The demo face's mesh, UVs, skin and bones, ready to write as glTF."""

    positions: np.ndarray
    triangles: np.ndarray
    uvs: np.ndarray
    joints: np.ndarray
    weights: np.ndarray
    bone_names: list[str]
    bone_parents: list[int]
    bone_rest: np.ndarray  # (J, 3) world positions (no rest rotations)
    base_color: np.ndarray
    neutral_normals: np.ndarray
    meta: dict = field(default_factory=dict)


def build_face() -> DemoFace:
    """Build the demo face: mesh, UVs, skinning weights, bones and textures."""
    pos, tri, uvs = head_mesh()
    joints, weights = skin_weights(pos)
    rest = bone_positions_rest()
    names = [b.name for b in BONES]
    parents = [names.index(b.parent) if b.parent else -1 for b in BONES]
    return DemoFace(
        pos, tri, uvs, joints, weights, names, parents, np.stack([rest[n] for n in names]), base_color(), pore_normals()
    )
