"""The scene as the renderer and the web page draw it, without GL: views, vertex arrays, materials,
textures as uploaded, the wrinkle maps packed two poses a layer, and the points the camera frames.

Shared by :mod:`.renderer` (moderngl) and :mod:`wrinkles.web` (WebGL 2); nothing here needs a GL
context.
"""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np

from .. import choices
from ..conventions import srgb_to_linear
from ..errors import WrinklesError
from ..limits import MAX_TEXTURE_SIZE
from ..rig.skeleton import descendants
from .geometry import tangents_from_uvs, vertex_normals

SHADER = "face.glsl"  # the one shader file both renderers draw with
MAX_JOINTS = 128
MAX_POSES = 4
VIEWS = {name: i for i, name in enumerate(choices.VIEWS)}  # the shader's VIEW define
BLENDS = {name: i for i, name in enumerate(choices.BLENDS)}  # the shader's BLEND define
FLAT_RGB = np.array([[[128, 128, 255]]], np.uint8)
PLACEHOLDER_SIZE = 4  # a texture this small or smaller on both sides is a placeholder
PLACEHOLDER_SKIN = (0.80, 0.64, 0.56)  # sRGB of the neutral skin shown in its place


@dataclass
class View:
    """What the fragment shader shows: a view name, the bone of ``weights``, the pose of ``coefficients``."""

    name: str
    bone: str | None = None
    pose: int = 0  # coefficients:K, 0-based


def parse_view(text: str, bones: list[str] | None = None, n_poses: int = MAX_POSES) -> View:
    """``shaded | normals | influence | weights:BONE | coefficients:K`` (K from 1).

    Parameters
    ----------
    text : str
        The view as the CLI takes it.
    bones : list of str, optional
        The skeleton's joint names, to check ``weights:BONE``.
    n_poses : int
        The reference poses there are, to check ``coefficients:K``.

    Returns
    -------
    View

    Raises
    ------
    WrinklesError
        An unknown view, bone or pose number.
    """
    name, _, arg = text.partition(":")
    if name not in VIEWS or (name == "photo" and arg):
        raise WrinklesError(f"unknown view {text!r} (use shaded, normals, influence, weights:BONE or coefficients:K)")
    if name == "weights":
        if not arg:
            raise WrinklesError("the weights view needs a bone: weights:BONE")
        if bones is not None and arg not in bones:
            raise WrinklesError(f"unknown bone {arg!r} for the weights view")
        return View(name, bone=arg)
    if name == "coefficients":
        try:
            k = int(arg)
        except ValueError:
            raise WrinklesError(
                f"the coefficients view needs a reference pose number: coefficients:K, not {text!r}"
            ) from None
        if not 1 <= k <= max(n_poses, 1):
            raise WrinklesError(f"coefficients:{k}: there are {n_poses} reference poses")
        return View(name, pose=k - 1)
    if arg:
        raise WrinklesError(f"unknown view {text!r}")
    return View(name)


def rgba8(img: np.ndarray) -> np.ndarray:
    """A grey, RGB or RGBA image as RGBA uint8 (opaque where it had no alpha), as textures are uploaded."""
    img = np.asarray(img)
    if img.ndim == 2:
        img = np.repeat(img[..., None], 3, axis=2)
    if img.shape[2] == 3:
        img = np.concatenate([img, np.full((*img.shape[:2], 1), 255, img.dtype)], axis=2)
    return img.astype(np.uint8)


def pack_wrinkle_maps(maps: list[np.ndarray], max_size: int | None = None) -> np.ndarray:
    """Unit normal maps ``(H, W, 3)`` to texture-array layers ``(L, H, W, 4)`` uint8: two poses per
    layer, x and y of each (z is rebuilt from the unit length in the shader). The layers take the
    first map's size, shrunk to ``max_size`` on its long side when larger."""
    h, w = maps[0].shape[:2]
    if max_size is not None and max(h, w) > max_size:
        s = max_size / max(h, w)
        h, w = max(1, round(h * s)), max(1, round(w * s))
    layers = np.full(((len(maps) + 1) // 2, h, w, 4), 128, np.uint8)
    for k, m in enumerate(maps):
        if m.shape[:2] != (h, w):
            m = cv2.resize(m.astype(np.float32), (w, h), interpolation=cv2.INTER_AREA)
            m = m / np.maximum(np.linalg.norm(m, axis=2, keepdims=True), 1e-6)
        xy = np.clip((m[..., :2] + 1.0) * 127.5 + 0.5, 0, 255).astype(np.uint8)
        layers[k // 2, :, :, 2 * (k % 2) : 2 * (k % 2) + 2] = xy
    return layers


WHITE_RGB = np.full((1, 1, 3), 255, np.uint8)
ATTRIBUTES = {  # the vertex attributes face.glsl reads, and their moderngl formats
    "in_position": "3f", "in_normal": "3f", "in_tangent": "4f", "in_uv": "2f", "in_joints": "4i", "in_weights": "4f",
}  # fmt: skip


def texture_image(character, index, srgb: bool, fallback: np.ndarray) -> tuple[np.ndarray, str | None]:
    """The image the renderer uses for texture ``index`` (``fallback`` for None), and a note when a
    placeholder (Rocketbox's glb carries 1x1 ones) is replaced by a neutral texture; shrunk to
    ``MAX_TEXTURE_SIZE``."""
    img = fallback if index is None else character.textures[index].decode()
    h, w = img.shape[:2]
    note = None
    if index is not None and max(h, w) <= PLACEHOLDER_SIZE:
        note = f"{'base-colour' if srgb else 'normal'} texture {index} is a {w}x{h} placeholder; a neutral one is used instead"
        img = (np.array(PLACEHOLDER_SKIN) * 255).astype(np.uint8).reshape(1, 1, 3) if srgb else fallback
        h, w = img.shape[:2]
    if max(h, w) > MAX_TEXTURE_SIZE:  # shrunk on the CPU, in its own 8 bits
        s = MAX_TEXTURE_SIZE / max(h, w)
        img = cv2.resize(img, (max(1, round(w * s)), max(1, round(h * s))), interpolation=cv2.INTER_AREA)
    return img, note


def primitive_arrays(character, p) -> dict[str, np.ndarray]:
    """The vertex attributes (:data:`ATTRIBUTES`, float32 / int32) and ``indices`` (uint32) of a
    primitive as drawn: normals and tangents made where the file has none."""
    if p.uvs is None:
        raise WrinklesError(
            f"{character.path.name}: mesh {p.mesh!r} has no UVs (TEXCOORD_0); it cannot be normal-mapped"
        )
    normals = p.normals if p.normals is not None else vertex_normals(p.positions, p.triangles)
    tangents = p.tangents if p.tangents is not None else tangents_from_uvs(p.positions, normals, p.uvs, p.triangles)
    arrays = (p.positions, normals, tangents, p.uvs, p.joints, p.weights)
    out = {
        name: np.ascontiguousarray(a, dtype="i4" if fmt.endswith("i") else "f4")
        for (name, fmt), a in zip(ATTRIBUTES.items(), arrays, strict=True)
    }
    out["indices"] = np.ascontiguousarray(p.triangles, dtype="u4")
    return out


@dataclass
class MaterialParams:
    """What a primitive's material gives the shader: texture indices (None: the fallback), factors."""

    base: int | None
    normal: int | None
    factor: tuple[float, float, float, float]
    normal_scale: float
    double_sided: bool


def has_real_texture(character) -> bool:
    """Any texture larger than ``PLACEHOLDER_SIZE`` texels on a side (Rocketbox's are 1x1)."""
    from ..io.images import open_image

    for t in character.textures:
        im = open_image(t.data, "texture", decode=False)
        if im.width > PLACEHOLDER_SIZE or im.height > PLACEHOLDER_SIZE:
            return True
    return False


def untextured_white(character, p) -> bool:
    """A primitive of a character with no real texture whose material is plain white (or missing):
    drawn in the neutral skin, as a placeholder texture is (a scanned or sculpted head, bare)."""
    mats = character.materials
    mat = mats[p.material] if p.material is not None and p.material < len(mats) else None
    white = mat is None or (mat.base_color_texture is None and np.allclose(mat.base_color_factor[:3], 1.0))
    return white and not has_real_texture(character)


def material_params(character, p, plain_color=None) -> MaterialParams:
    """A primitive's material as drawn; ``plain_color`` replaces the base colour (its normal map kept).
    A plain white material of a character with no real texture is drawn in the neutral skin."""
    mats = character.materials
    mat = mats[p.material] if p.material is not None and p.material < len(mats) else None
    factor = tuple(float(v) for v in (mat.base_color_factor if mat else (1, 1, 1, 1)))
    base = mat.base_color_texture if mat else None
    if plain_color is None and untextured_white(character, p):
        plain_color = tuple(float(c) for c in srgb_to_linear(np.array(PLACEHOLDER_SKIN)))
    if plain_color is not None:
        base, factor = None, (*plain_color, 1.0)
    return MaterialParams(
        base, mat.normal_texture if mat else None, factor,  # type: ignore[arg-type]
        float(mat.normal_scale) if mat else 1.0, bool(mat.double_sided) if mat else False,
    )  # fmt: skip


def focus_points(character, rig=None, points: np.ndarray | None = None) -> np.ndarray:
    """The rest-pose points of the head when there is one (vertices weighted mostly to it and the
    bones below it), else ``points`` (default: every vertex at rest)."""
    every = np.concatenate(character.skinned_positions(character.skeleton.rest_pose())) if points is None else points
    try:
        head = rig.head if rig is not None else character.find_head()
    except WrinklesError:
        return every
    below = descendants(character.skeleton.parents, head)
    joints, weights = character.all_joints_weights()
    share = (weights * np.isin(joints, below)).sum(axis=1)
    pts = every[share > 0.5]
    return pts if len(pts) > 10 else every
