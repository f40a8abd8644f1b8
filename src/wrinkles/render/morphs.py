"""Morph targets on the GPU: every target's deltas in one float texture per primitive, and each
frame the list of the non-zero weights, so the vertex shader adds only the targets in use (glTF's
order: morph targets, then skinning). Eq. 4 for morphs (:class:`~wrinkles.animate.MorphInfluence`)
reaches the shader as a second texture, of ``c_kuv`` for each reference pose k and each target u it
uses, the frame's list of those targets' weights, and the region as a per-vertex attribute.

Layout of the delta texture (RGBA32F, ``MORPH_WIDTH`` texels a row): texel ``(s * V + v) * stride + c``
holds the delta of slot ``s`` (a target that moves this primitive), vertex ``v``, attribute ``c``
(0 position, 1 normal, 2 tangent where the file has tangent deltas). The coefficient texture (R32F):
texel ``s * V + v`` holds ``c_kuv`` of its slot ``s`` = (k, u). The list texture (RGBA32F, two rows):
row 0 ``(slot, weight)`` of the deformation, row 1 ``(slot, weight, k)`` of Eq. 4. Mirrors ``face.glsl``.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from ..errors import WrinklesError
from ..limits import MAX_MORPH_TARGETS

MORPH_WIDTH = 4096  # texels per row of the delta texture (within every GPU's and WebGL 2's limit)
MORPH_ATTRIBUTES = {"in_morph_region": "4f"}  # per vertex, moderngl formats
LIST_WIDTH = 4 * MAX_MORPH_TARGETS  # entries of a list row: every target, or each of 4 poses' targets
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
    """The region ``r_vk`` of each reference pose (Eq. 4 for morphs) as primitive ``index``'s vertex
    attribute ``in_morph_region`` ``(V, 4)`` (zeros without morph reference poses)."""
    region = np.zeros((count, 4), np.float32)
    m = rig.morph if rig is not None else None
    if m is not None:
        start = sum(len(p.positions) for p in rig.character.primitives[:index])
        region[:, : m.region.shape[0]] = m.region[:, start : start + count].T
    return {"in_morph_region": region}


@dataclass
class CoefficientLayout:
    """A primitive's ``c_kuv`` packed for the GPU: one slot per (reference pose, target) pair."""

    texels: np.ndarray  # (H, MORPH_WIDTH) float32
    pairs: list[tuple[int, int]]  # slot -> (k, u)

    def active(self, offsets: np.ndarray) -> np.ndarray:
        """``(n, 4)`` float32 rows ``(slot, weight, k, 0)`` of the pairs whose target's weight is not 0."""
        rows = [(s, offsets[u], k, 0.0) for s, (k, u) in enumerate(self.pairs) if offsets[u] != 0]
        return np.array(rows, np.float32).reshape(-1, 4)


def pack_coefficients(rig, index: int, count: int, max_rows: int) -> CoefficientLayout | None:
    """Primitive ``index``'s ``c_kuv`` for every pair a reference pose uses and moves it (None: none)."""
    m = rig.morph if rig is not None else None
    if m is None:
        return None
    start = sum(len(p.positions) for p in rig.character.primitives[:index])
    c = m.c[:, :, start : start + count]  # (K, U, V)
    pairs = [(k, u) for k in range(c.shape[0]) for u in range(c.shape[1]) if np.abs(c[k, u]).max(initial=0) > 0]
    if not pairs:
        return None
    flat = np.concatenate([c[k, u] for k, u in pairs]).astype(np.float32)
    rows = -(-len(flat) // MORPH_WIDTH)
    if rows > max_rows:
        raise WrinklesError(
            f"{len(pairs)} morph coefficients of {count} vertices do not fit a {MORPH_WIDTH}x{max_rows} texture"
        )
    texels = np.zeros(rows * MORPH_WIDTH, np.float32)
    texels[: len(flat)] = flat
    return CoefficientLayout(texels.reshape(rows, MORPH_WIDTH), pairs)


class MorphDeltas:
    """The GL side: a delta texture per primitive and the one list of the frame's non-zero weights."""

    def __init__(self, ctx, max_rows: int):
        self.ctx = ctx
        self.max_rows = max_rows
        self.layouts: dict[int, MorphLayout | None] = {}
        self.coefficients: dict[int, CoefficientLayout | None] = {}
        self.textures: dict[tuple[str, int], Any] = {}
        self.list_tex = ctx.texture((LIST_WIDTH, 2), 4, dtype="f4")
        self.empty = ctx.texture((1, 1), 4, np.zeros(4, np.float32).tobytes(), dtype="f4")
        for t in (self.list_tex, self.empty):
            _nearest(t)

    def add(self, key: int, prim, rig=None) -> None:
        """Pack and upload one primitive's deltas and (with a morph rig) its Eq. 4 coefficients."""
        layout = pack_morph_deltas(prim, self.max_rows)
        self.layouts[key] = layout
        if layout is not None:
            h, w = layout.texels.shape[:2]
            self.textures["deltas", key] = _nearest(self.ctx.texture((w, h), 4, layout.texels.tobytes(), dtype="f4"))
        coef = pack_coefficients(rig, key, len(prim.positions), self.max_rows)
        self.coefficients[key] = coef
        if coef is not None:
            h, w = coef.texels.shape
            self.textures["coef", key] = _nearest(self.ctx.texture((w, h), 1, coef.texels.tobytes(), dtype="f4"))

    def bind(self, key: int, prim, pose, offsets, units: tuple[int, int, int]) -> dict:
        """Bind primitive ``key``'s textures to ``units`` (deltas, coefficients, list) and write the
        frame's lists (``offsets``: the rig's :meth:`~wrinkles.rig.WrinkleRig.morph_offsets`, or
        None); returns the uniforms to set."""
        layout, coef = self.layouts.get(key), self.coefficients.get(key)
        rows = layout.active(prim.morph_weights(pose)) if layout is not None else np.zeros((0, 2), np.float32)
        pairs = coef.active(offsets) if coef is not None and offsets is not None else np.zeros((0, 4), np.float32)
        if len(rows):
            data = np.zeros((len(rows), 4), np.float32)
            data[:, :2] = rows
            self.list_tex.write(data.tobytes(), viewport=(0, 0, len(rows), 1))
        if len(pairs):
            self.list_tex.write(np.ascontiguousarray(pairs).tobytes(), viewport=(0, 1, len(pairs), 1))
        self.textures.get(("deltas", key), self.empty).use(units[0])
        self.textures.get(("coef", key), self.empty).use(units[1])
        self.list_tex.use(units[2])
        return {
            "u_morph_count": len(rows),
            "u_coef_count": len(pairs),
            "u_morph_stride": layout.stride if layout is not None else 2,
            "u_morph_vertices": len(prim.positions),
        }

    def release(self) -> None:
        """Free the textures."""
        for t in [*self.textures.values(), self.list_tex, self.empty]:
            t.release()
        self.textures.clear()


def _nearest(tex):
    import moderngl

    tex.filter = (moderngl.NEAREST, moderngl.NEAREST)
    tex.repeat_x = tex.repeat_y = False
    return tex
