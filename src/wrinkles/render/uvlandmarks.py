"""A character's landmarks in UV space: render it from the front, detect the face mesh on the render,
and back-project each landmark through an ID buffer onto the visible triangle under it.

Convention: ``uv`` in glTF texture coordinates (origin at the image's top-left); ``position`` in
the character's model space at its rest pose; NaN rows where a landmark is off the mesh or hidden.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import WrinklesError
from . import shaders
from .camera import Camera
from .renderer import Renderer
from .scene import has_real_texture

SKIN = (0.62, 0.42, 0.33)  # linear RGB of a plain skin, for characters without a real texture
RENDER_SIZE = 1024


@dataclass
class UVLandmarkResult:
    """The landmarks on the character, and the render and detection they came from."""

    uv: np.ndarray  # (478, 2) float64, NaN where none
    position: np.ndarray  # (478, 3) float64, NaN where none
    image: np.ndarray  # (H, W, 3) uint8: the render the face mesh was detected on
    points: np.ndarray  # (478, 2) the detected landmarks on the render, pixels
    plain: bool  # rendered with a plain skin colour (no real texture)


def project(camera: Camera, points: np.ndarray, size: tuple[int, int]) -> np.ndarray:
    """Model-space points to image pixels (x right, y down, pixel centres at integers), ``(N, 2)``."""
    w, h = size
    clip = np.c_[points, np.ones(len(points))] @ camera.view_proj.T
    ndc = clip[:, :2] / clip[:, 3:4]
    return np.stack([(ndc[:, 0] + 1) * 0.5 * w - 0.5, (1 - ndc[:, 1]) * 0.5 * h - 0.5], axis=1)


def triangle_ids(renderer: Renderer, positions: list[np.ndarray]) -> np.ndarray:
    """The ID buffer: ``(H, W)`` int64 global triangle index visible at each pixel, -1 for none."""
    import moderngl

    ctx, (w, h) = renderer.ctx, renderer.size
    raw = shaders.program(ctx, "ids.glsl", {})
    tex = ctx.texture((w, h), 1, dtype="f4")
    depth = ctx.depth_renderbuffer((w, h))
    fbo = ctx.framebuffer([tex], depth)
    try:
        fbo.use()
        ctx.viewport = (0, 0, w, h)
        ctx.enable(moderngl.DEPTH_TEST | moderngl.CULL_FACE)
        ctx.front_face = "ccw"
        fbo.clear(0.0, 0.0, 0.0, 0.0, 1.0)
        raw["u_view_proj"].write(renderer.camera.view_proj.T.astype("f4").tobytes())
        first = 0
        for d, pos in zip(renderer.draws, positions, strict=True):
            if d.double_sided:
                ctx.disable(moderngl.CULL_FACE)
            else:
                ctx.enable(moderngl.CULL_FACE)
            vbo = ctx.buffer(pos.astype("f4").tobytes())
            vao = ctx.vertex_array(raw, [(vbo, "3f", "in_position")], index_buffer=d.ibo, index_element_size=4)
            raw["u_first"].value = first
            vao.render(moderngl.TRIANGLES)
            vao.release()
            vbo.release()
            first += len(d.prim.triangles)
        ids = np.frombuffer(fbo.read(components=1, dtype="f4"), np.float32).reshape(h, w)[::-1]
    finally:
        renderer.fbo.use()  # never leave a freed framebuffer bound (see Renderer._release_targets)
        fbo.release()
        depth.release()
        tex.release()
        raw.release()
    return np.rint(ids).astype(np.int64) - 1


MIN_ISLAND_SHARE = 0.1  # a UV island must hold this share of the landmarks to count as the face's


def uv_islands(uvs: np.ndarray, triangles: np.ndarray) -> np.ndarray:
    """Each triangle's UV island (connected through shared UV positions), ``(T,)`` labels."""
    key = np.round(uvs * 1e5).astype(np.int64)
    _, vid = np.unique(key, axis=0, return_inverse=True)
    tri = vid.reshape(-1)[triangles]
    label = np.arange(vid.max() + 1)
    while True:
        low = label[tri].min(axis=1)
        new = label.copy()
        np.minimum.at(new, tri.ravel(), np.repeat(low, 3))
        new = new[new]  # jump: each vertex to its label's label
        if np.array_equal(new, label):
            return label[tri[:, 0]]
        label = new


def back_project(points, ids, renderer: Renderer, positions: list[np.ndarray]) -> tuple[np.ndarray, np.ndarray]:
    """Each image point's UV and model-space position on the visible triangle under it (NaN: none)."""
    h, w = ids.shape
    tris = [d.prim.triangles for d in renderer.draws]
    offsets = np.cumsum([0] + [len(t) for t in tris])
    uv = np.full((len(points), 2), np.nan)
    pos = np.full((len(points), 3), np.nan)
    hits: list[tuple[int, int, int]] = []  # (landmark, primitive, triangle within it)
    for i, (x, y) in enumerate(np.asarray(points, dtype=np.float64)):
        col, row = round(float(x)), round(float(y))
        if 0 <= col < w and 0 <= row < h and ids[row, col] >= 0:
            t = int(ids[row, col])
            k = int(np.searchsorted(offsets, t, side="right") - 1)
            hits.append((i, k, t - int(offsets[k])))
    if not hits:
        return uv, pos
    # the face's skin is the primitive most landmarks land on; a landmark on another (teeth seen
    # between parted lips, an eyeball) is not on the skin the wrinkles go to
    skin = np.bincount([k for _, k, _ in hits]).argmax()
    hits = [h for h in hits if h[1] == skin]
    # and on that primitive, the UV islands of the face: an island with a few landmarks only is the
    # inside of the mouth or an ear, which the face's hull in UV must not reach out to
    islands = uv_islands(renderer.draws[skin].prim.uvs, tris[skin])
    counts = np.bincount([islands[t] for _, _, t in hits])
    for i, k, t in hits:
        if counts[islands[t]] < MIN_ISLAND_SHARE * len(hits):
            continue
        x, y = np.asarray(points[i], dtype=np.float64)
        tri = tris[k][t]
        corners = positions[k][tri]
        a, b, c = project(renderer.camera, corners, (w, h))
        m = np.array([b - a, c - a]).T
        try:
            l1, l2 = np.linalg.solve(m, np.array([x, y]) - a)
        except np.linalg.LinAlgError:
            continue
        bary = np.clip(np.array([1 - l1 - l2, l1, l2]), 0, None)
        bary /= bary.sum()
        pos[i] = bary @ corners
        uv[i] = bary @ renderer.draws[k].prim.uvs[tri]
    return uv, pos


def find_uv_landmarks(ctx, character, size: int = RENDER_SIZE, yaw: float = 0.0) -> UVLandmarkResult:
    """Render ``character`` at rest from the front (framing its head), detect the 478 face-mesh
    landmarks on the render and back-project them (:func:`triangle_ids`, :func:`back_project`).

    Parameters
    ----------
    ctx : moderngl.Context
        The GL context (passed in).
    character : Character
        Skinned or static meshes with UVs.
    size : int
        The render's side, pixels.
    yaw : float
        Degrees the camera turns about the vertical (``--yaw``).

    Returns
    -------
    UVLandmarkResult
        ``uv`` ``(478, 2)`` and ``position`` ``(478, 3)`` float64 (NaN where a landmark is off the
        face's skin), the render and the points detected on it.
    """
    from ..landmarks import detect_landmarks

    for p in character.primitives:
        if p.uvs is None:
            raise WrinklesError(f"{character.path.name}: mesh {p.mesh!r} has no UVs (TEXCOORD_0)")
    plain = not has_real_texture(character)
    rest = character.skeleton.rest_pose()
    positions = character.skinned_positions(rest)
    with Renderer(ctx, character, None, [], size=(size, size), samples=4, plain_color=SKIN if plain else None) as r:
        r.set_camera(yaw, margin=1.0)
        image = r.render(rest)
        try:
            face = detect_landmarks(image, f"the render of {character.path.name}")
        except WrinklesError as e:
            raise WrinklesError(
                f"{e}; try --yaw to turn the character toward the camera, or check it faces +Z"
            ) from None
        ids = triangle_ids(r, [positions[i] for i, p in enumerate(character.primitives) if len(p.triangles)])
        uv, pos = back_project(
            face.points, ids, r, [positions[i] for i, p in enumerate(character.primitives) if len(p.triangles)]
        )
    return UVLandmarkResult(uv, pos, image, face.points, plain)
