"""The demo face driven by morph targets: the same head with 16 ARKit-named targets baked by code
from its bones' offsets (``demo-face-arkit.glb``), reference poses and expressions given as morph
weights, the acquired wrinkle maps, and a figure of it (``figure-arkit.png``)."""

from __future__ import annotations

import json
from collections.abc import Callable
from pathlib import Path

import numpy as np

from ..io import atomic_write_bytes, write_png
from ..render import Renderer, offscreen_context
from ..render.geometry import vertex_normals
from ..rig import WrinkleRig, load_character, load_poses
from ..rig.poses import parse_pose_spec
from . import face as F
from .layout import FIGURE_SIZE, face_points, label_grid


def arkit_targets(ch) -> list[tuple[str, np.ndarray, np.ndarray]]:
    """Every ARKit target of :data:`~wrinkles.demo.face.ARKIT_TARGETS` as position and normal
    deltas of the demo face's one primitive: its bone pose skinned, minus the rest."""
    p = ch.primitives[0]
    rest = ch.skinned_positions(ch.skeleton.rest_pose())[0]
    n0 = vertex_normals(rest, p.triangles)
    out = []
    for name, bones in F.ARKIT_TARGETS.items():
        pose = parse_pose_spec(ch.path, name, {"pose": bones}).resolve(ch, name)
        moved = ch.skinned_positions(pose)[0]
        out.append(
            (name, (moved - rest).astype(np.float32), (vertex_normals(moved, p.triangles) - n0).astype(np.float32))
        )
    return out


def poses_doc(maps: dict[str, str]) -> dict:
    """The morph-driven poses file: the bone rig's wrinkle maps on morph reference poses."""
    return {
        "head_bone": "head",
        "reference_poses": [
            {"name": n, "wrinkle_map": maps[n], "morphs": w} for n, w in F.ARKIT_REFERENCE_POSES.items()
        ],
        "expressions": {n: {"morphs": w} for n, w in F.ARKIT_EXPRESSIONS.items()},
    }


def build_arkit_demo(out: Path, write_face: Callable, maps: dict[str, str], say: Callable[[str], None]) -> dict:
    """``demo-face-arkit.glb`` (exported, its maps and poses embedded), ``demo-arkit-poses.json``
    and ``figure-arkit.png``; returns each expression's largest coefficient per reference pose."""
    from ..rig.export import export_glb

    say("demo-face-arkit.glb: the demo face with 16 ARKit-named morph targets baked from its bones")
    glb = write_face(out, targets=arkit_targets(load_character(out / "demo-face.glb")))
    atomic_write_bytes(out / "demo-arkit-poses.json", (json.dumps(poses_doc(maps), indent=2) + "\n").encode())
    poses = load_poses(out / "demo-arkit-poses.json")
    ch = load_character(glb)
    rig = WrinkleRig.build(ch, poses)
    pngs = [Path(r.wrinkle_map).read_bytes() for r in poses.reference_poses]
    atomic_write_bytes(glb, export_glb(glb, poses, rig, "theta", pngs))
    say("figure-arkit.png: the morph-driven expressions without and with wrinkles, and their influence")
    wmaps = [r.read_map() for r in poses.reference_poses]
    exprs = {n: poses.expression(n).resolve(ch, n) for n in F.ARKIT_EXPRESSIONS}
    ctx = offscreen_context()
    try:
        with Renderer(ctx, ch, rig, wmaps, size=(FIGURE_SIZE, FIGURE_SIZE)) as r:
            r.set_camera(points=face_points(ch), margin=1.05)
            fig = label_grid(
                [
                    [(n, r.render(p, wrinkles=False)) for n, p in exprs.items()],
                    [(f"{n} + wrinkles", r.render(p)) for n, p in exprs.items()],
                    [(f"{n}: influence", r.render(p, "influence")) for n, p in exprs.items()],
                ]
            )
    finally:
        ctx.release()
    write_png(out / "figure-arkit.png", fig)
    return {n: [round(float(c), 4) for c in rig.coefficients(p).max(axis=0)] for n, p in exprs.items()}
