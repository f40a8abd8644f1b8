"""What the browser viewer draws, prepared by the code the desktop renderer uses: each primitive's
vertex attributes as the renderer uploads them (tangents made where the file has none), the textures
it binds (placeholders replaced), the wrinkle maps packed two per layer, the skeleton's rest and
expression transforms, the Eq. 4 constants, the baked curve and the camera framing.

Convention: arrays travel as base64 of little-endian float32 / int32 / uint32; matrices row-major
``(4, 4)`` (the page transposes them for GL); quaternions ``(x, y, z, w)``; images as PNG.
"""

from __future__ import annotations

import base64

import numpy as np

from ..animate import bake
from ..io.images import encode_png
from ..render import shaders
from ..render.scene import (
    BLENDS,
    FLAT_RGB,
    MAX_JOINTS,
    MAX_POSES,
    SHADER,
    VIEWS,
    WHITE_RGB,
    focus_points,
    material_params,
    pack_wrinkle_maps,
    primitive_arrays,
    rgba8,
    texture_image,
)
from ..rig.bones import tail_offsets

WEB_VIEWS = ("shaded", "normals", "influence", "coefficients")  # what the page offers


def b64(a: np.ndarray, dtype: str) -> str:
    """``a`` as base64 of its little-endian ``dtype`` bytes."""
    return base64.b64encode(np.ascontiguousarray(a, dtype=np.dtype(dtype).newbyteorder("<")).tobytes()).decode()


def _png(img: np.ndarray) -> str:
    return base64.b64encode(encode_png(np.ascontiguousarray(img))).decode()


def programs(n_poses: int) -> dict:
    """The GLSL ES 3.00 sources of every program variant the page uses, assembled from
    ``render/shaders/face.glsl`` as the desktop renderer assembles them."""
    base = {"MAX_JOINTS": MAX_JOINTS, "MAX_POSES": MAX_POSES, "NUM_POSES": n_poses}
    out = {}
    for view in WEB_VIEWS:
        for wrinkles in (0, 1):
            for blend, b in BLENDS.items():
                d = {**base, "VIEW": VIEWS[view], "WRINKLES": int(wrinkles and n_poses > 0), "BLEND": b}
                out[f"{view}/{wrinkles}/{blend}"] = {
                    "vertex": shaders.assemble(SHADER, "VERTEX_SHADER", d, es=True),
                    "fragment": shaders.assemble(SHADER, "FRAGMENT_SHADER", d, es=True),
                }
    return out


def _textures(character, plain_color) -> tuple[list[dict], dict, list[str]]:
    prims, textures, notes = [], {}, []
    for p in character.primitives:
        if not len(p.triangles):
            continue
        a = primitive_arrays(character, p)
        m = material_params(character, p, plain_color)
        keys = []
        for index, srgb, fallback in ((m.base, True, WHITE_RGB), (m.normal, False, FLAT_RGB)):
            key = f"{'base' if srgb else 'normal'}:{index}"
            if key not in textures:
                img, note = texture_image(character, index, srgb, fallback)
                if note:
                    notes.append(note)
                textures[key] = {"png": _png(rgba8(img)), "srgb": srgb}
            keys.append(key)
        prims.append({
            "skin": int(p.skin), "count": int(a["indices"].size), "base": keys[0], "normal": keys[1],
            "factor": list(m.factor), "normal_scale": m.normal_scale, "double_sided": m.double_sided,
            "attributes": {k: b64(v, "<i4" if k == "in_joints" else "<f4") for k, v in a.items() if k != "indices"},
            "indices": b64(a["indices"], "<u4"),
        })  # fmt: skip
    return prims, textures, notes


def _pose_arrays(pose) -> dict:
    return {
        "t": b64(pose.translation, "<f4"), "r": b64(pose.rotation, "<f4"), "s": b64(pose.scale, "<f4"),
        "u": [bool(v) for v in pose.use_rest_matrix],
    }  # fmt: skip


def build_scene(character, rig, maps: list, curve, expressions: dict, mode: str = "paper",
                plain_color=None) -> tuple[dict, list[str]]:  # fmt: skip
    """The viewer's scene for ``character`` with its ``rig`` (a :class:`~wrinkles.rig.WrinkleRig`),
    wrinkle ``maps`` and ``expressions`` (``{name: resolved Pose}``); and the notes to tell the user.

    Parameters
    ----------
    character : Character
        The rig.
    rig : WrinkleRig
        Its reference poses.
    maps : list of (H, W, 3) float32
        The wrinkle maps.
    curve : callable
        Eq. 6 or another.
    expressions : dict of str to Pose
        The expressions the page's buttons play.
    mode : {"paper", "weighted"}
        Eq. 5's sum.
    plain_color : (float, float, float), optional
        A base colour in place of the textures.

    Returns
    -------
    scene : dict
        JSON-ready: what the page's script draws and animates (its meshes, textures, skeleton,
        reference poses, expressions and curve table).
    notes : list of str
        What to tell the user (placeholder textures replaced, say).
    """
    prims, textures, notes = _textures(character, plain_color)
    sk = character.skeleton
    rest = sk.rest_pose()
    infl = rig._influence if rig is not None and rig.reference_names else None
    lo_hi = focus_points(character, rig)
    scene = {
        "prims": prims,
        "textures": textures,
        "wrinkles": [_png(layer) for layer in pack_wrinkle_maps(maps)] if maps else [],
        "skins": [
            {"joints": [int(j) for j in s.joints], "inverse_bind": b64(s.inverse_bind, "<f4")} for s in character.skins
        ],
        "nodes": {
            "names": list(sk.names),
            "parents": [int(v) for v in sk.parents],
            "rest": _pose_arrays(rest),
            "rest_matrix": b64(sk.rest_matrix, "<f4"),
            "use_rest_matrix": [bool(v) for v in sk.rest_pose().use_rest_matrix],
        },
        "expressions": {name: _pose_arrays(pose) for name, pose in expressions.items()},
        "rig": None
        if infl is None
        else {
            "head": int(rig.head),
            "position": rig.bone_position,
            "references": list(rig.reference_names),
            "tails": b64(tail_offsets(sk), "<f4") if rig.bone_position == "tail" else None,
            "neutral": b64(infl.neutral, "<f4"),
            "ac": b64(infl.ac, "<f4"),
            "inv_len2": b64(infl.inv_len2, "<f4"),
        },
        "curve": b64(bake(curve), "<f4"),
        "mode": mode,
        "frame": {"lo": lo_hi.min(axis=0).tolist(), "hi": lo_hi.max(axis=0).tolist()},
        "max_joints": MAX_JOINTS,
        "programs": programs(len(rig.reference_names) if rig is not None else 0),
    }
    return scene, notes
