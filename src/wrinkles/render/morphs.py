"""Morph targets on the GPU: every target's deltas in one float texture per primitive, and each
frame the list of the non-zero weights, so the vertex shader adds only the targets in use (glTF's
order: morph targets, then skinning). Eq. 4 for morphs (:class:`~wrinkles.animate.MorphInfluence`)
reaches the shader as two per-vertex attributes.

Layout of the delta texture (RGBA32F, ``MORPH_WIDTH`` texels a row): texel ``(s * V + v) * stride + c``
holds the delta of slot ``s`` (a target that moves this primitive), vertex ``v``, attribute ``c``
(0 position, 1 normal, 2 tangent where the file has tangent deltas). Mirrors ``face.glsl``.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from ..errors import WrinklesError
from ..limits import MAX_MORPH_TARGETS

MORPH_WIDTH = 4096  # texels per row of the delta texture (within every GPU's and WebGL 2's limit)
MORPH_ATTRIBUTES = {"in_morph_ref": "16f", "in_morph_zero": "4f"}  # per vertex, moderngl formats
NEGLIGIBLE = 1e-6  # a target whose deltas all stay below this, in a primitive, is left out of its texture


@dataclass
class MorphLayout:
    """A primitive's morph deltas packed for the GPU (no GL here)."""

    texels: np.ndarray  # (H, MORPH_WIDTH, 4) float32
    slots: np.ndarray  # (M,) int: the slot of each target, -1 for a target that does not move it
    stride: int  # texels per vertex and slot: 2 (position, normal) or 3 (and tangent)
    vertices: int

    def active(self, weights: np.ndarray | None) -> np.ndarray:
        """``(n, 2)`` float32 rows ``(slot, weight)`` of the non-zero weights of targets in the texture."""
        if weights is None:
            return np.zeros((0, 2), np.float32)
        nz = np.flatnonzero(np.asarray(weights) != 0)
        nz = nz[self.slots[nz] >= 0]
        return np.stack([self.slots[nz].astype(np.float32), np.asarray(weights, np.float32)[nz]], axis=1)


def pack_morph_deltas(prim, max_rows: int) -> MorphLayout | None:
    """The delta texture of a primitive (None when it has no morph targets)."""
    parts = [getattr(prim, f"morph_{c}") for c in ("positions", "normals", "tangents")]
    if parts[0] is None and parts[1] is None:
        return None
    m, v = next(len(p) for p in parts if p is not None), len(prim.positions)
    if parts[2] is None:
        parts = parts[:2]
    stack = np.stack([p if p is not None else np.zeros((m, v, 3), np.float32) for p in parts], axis=2)  # (M, V, C, 3)
    used = np.flatnonzero(np.abs(stack).reshape(m, -1).max(axis=1, initial=0.0) >= NEGLIGIBLE)
    slots = np.full(m, -1, np.int64)
    slots[used] = np.arange(len(used))
    flat = stack[used].reshape(-1, 3)
    rows = max(1, -(-len(flat) // MORPH_WIDTH))
    if rows > max_rows:
        raise WrinklesError(
            f"mesh {prim.mesh!r}: {len(used)} morph targets of {v} vertices do not fit a {MORPH_WIDTH}x{max_rows} texture"
        )
    texels = np.zeros((rows * MORPH_WIDTH, 4), np.float32)
    texels[: len(flat), :3] = flat
    return MorphLayout(texels.reshape(rows, MORPH_WIDTH, 4), slots, len(parts), v)


def morph_attributes(rig, index: int, count: int) -> dict[str, np.ndarray]:
    """Eq. 4 for morphs as vertex attributes of primitive ``index``: ``in_morph_ref`` ``(V, 16)``,
    for each reference pose k a column ``(a_vk, r_vk)`` (:class:`~wrinkles.animate.MorphInfluence`),
    and ``in_morph_zero`` ``(V, 4)``, ``d0_v . a_vk`` of the neutral displacement ``d0`` (the
    shader's displacement is from the undeformed mesh, Eq. 4's from the neutral)."""
    ref = np.zeros((count, 4, 4), np.float32)
    zero = np.zeros((count, 4), np.float32)
    m = rig.morph if rig is not None else None
    if m is not None:
        start = sum(len(p.positions) for p in rig.character.primitives[:index])
        a = m.a[:, start : start + count]  # (K, V, 3)
        k = a.shape[0]
        ref[:, :k, :3] = a.transpose(1, 0, 2)
        ref[:, :k, 3] = m.region[:, start : start + count].T
        d0 = rig.neutral_displacement[index]
        if d0 is not None:
            zero[:, :k] = np.einsum("vc,kvc->vk", d0, a)
    return {"in_morph_ref": ref.reshape(count, 16), "in_morph_zero": zero}


class MorphDeltas:
    """The GL side: a delta texture per primitive and the one list of the frame's non-zero weights."""

    def __init__(self, ctx, max_rows: int):
        self.ctx = ctx
        self.max_rows = max_rows
        self.layouts: dict[int, MorphLayout | None] = {}
        self.textures: dict[int, Any] = {}
        self.list_tex = ctx.texture((MAX_MORPH_TARGETS, 1), 2, dtype="f4")
        self.empty = ctx.texture((1, 1), 4, np.zeros(4, np.float32).tobytes(), dtype="f4")
        for t in (self.list_tex, self.empty):
            _nearest(t)

    def add(self, key: int, prim) -> None:
        """Pack and upload one primitive's deltas."""
        layout = pack_morph_deltas(prim, self.max_rows)
        self.layouts[key] = layout
        if layout is not None:
            h, w = layout.texels.shape[:2]
            self.textures[key] = self.ctx.texture((w, h), 4, layout.texels.tobytes(), dtype="f4")
            _nearest(self.textures[key])

    def bind(self, key: int, prim, pose, units: tuple[int, int]) -> dict:
        """Bind primitive ``key``'s textures to ``units`` (deltas, list) and write the frame's list;
        returns the uniforms to set (count, stride, vertices)."""
        layout = self.layouts.get(key)
        rows = layout.active(prim.morph_weights(pose)) if layout is not None else np.zeros((0, 2), np.float32)
        if len(rows):
            self.list_tex.write(np.ascontiguousarray(rows).tobytes(), viewport=(0, 0, len(rows), 1))
        self.textures.get(key, self.empty).use(units[0])
        self.list_tex.use(units[1])
        return {
            "u_morph_count": len(rows),
            "u_morph_stride": layout.stride if layout is not None else 2,
            "u_morph_vertices": layout.vertices if layout is not None else 0,
        }

    def release(self) -> None:
        """Free the textures."""
        for t in [*self.textures.values(), self.list_tex, self.empty]:
            t.release()
        self.textures.clear()


def _nearest(tex) -> None:
    import moderngl

    tex.filter = (moderngl.NEAREST, moderngl.NEAREST)
    tex.repeat_x = tex.repeat_y = False
