"""The whole demo: the procedural face, its flash photos, the acquisition of its wrinkle maps,
the glTF and poses file, the paper's figures and a video.

Pipeline (every step is the project's own code): build the face -> write demo-face.glb -> render
flash photos of it, neutral and in each reference pose with true creases on the skin -> acquire a
wrinkle normal map from each pair (landmarks: projected vertices) -> adapt it from the photo frame
to the face's UV frame -> write demo-poses.json -> render Fig. 3, 6, 7 and expressions.mp4.
"""

from __future__ import annotations

import json
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np

from ..acquisition import acquire
from ..acquisition.preview import normals_picture, ratio_picture, side_by_side
from ..adapt import adapt_normal_map
from ..io import atomic_write_bytes, encode_png, write_normal_map, write_png
from ..io.gltf_write import SkinnedMeshData, write_skinned_glb
from ..render import Renderer, offscreen_context, ortho_front
from ..render.geometry import tangents_from_uvs, vertex_normals
from ..rig import WrinkleRig, expression_cycle, load_character, load_poses
from ..rig.poses import PosesFile, PoseSpec, ReferencePose
from . import face as F
from .arkit import build_arkit_demo
from .layout import FIGURE_SIZE, face_points, label_grid

PHOTO_SIZE = 1024
PHOTO_BOX = (np.array([-0.1, -0.085, -0.2]), np.array([0.1, 0.115, 0.2]))


def _poses_doc(maps: dict[str, str]) -> dict:
    return {
        "head_bone": "head",
        "bone_position": "origin",
        "reference_poses": [{"name": "neutral"}]
        + [{"name": name, "wrinkle_map": maps[name], "pose": pose} for name, pose in F.REFERENCE_POSES.items()],
        "expressions": {name: {"pose": pose} for name, pose in F.EXPRESSIONS.items()},
    }


def write_crease_poses(out: Path, size: int = 256) -> Path:
    """A poses file for the demo face in ``out`` whose two reference poses carry procedural crease
    maps (forehead, glabella; ``size`` texels, ``w-NAME.png``) instead of acquired ones, and the six
    expressions: quick to make, for tests and benchmarks. Returns its path."""
    for name, kind in {"brows_up": "forehead", "frown": "glabella"}.items():
        write_normal_map(out / f"w-{name}.png", F.crease_normals(kind, size))
    refs = [{"name": n, "wrinkle_map": f"w-{n}.png", "pose": p} for n, p in F.REFERENCE_POSES.items()]
    doc = {
        "head_bone": "head",
        "reference_poses": refs,
        "expressions": {n: {"pose": p} for n, p in F.EXPRESSIONS.items()},
    }
    atomic_write_bytes(out / "poses.json", json.dumps(doc).encode())
    return out / "poses.json"


def write_face(out: Path, targets: list | None = None) -> Path:
    """Build the demo face and write it as ``demo-face.glb`` in ``out`` (with morph ``targets``, as
    ``demo-face-arkit.glb``); returns the path."""
    face = F.build_face()
    normals = vertex_normals(face.positions, face.triangles)
    tangents = tangents_from_uvs(face.positions, normals, face.uvs, face.triangles)
    local = face.bone_rest.copy()
    for j, p in enumerate(face.bone_parents):
        if p >= 0:
            local[j] = face.bone_rest[j] - face.bone_rest[p]
    from ..io.normalmaps import quantize_normals

    mesh = SkinnedMeshData(
        face.positions,
        normals,
        tangents,
        face.uvs,
        face.joints,
        face.weights,
        face.triangles,
        face.bone_names,
        face.bone_parents,
        local,
        encode_png(face.base_color),
        encode_png(quantize_normals(face.neutral_normals)),
        targets=list(targets or []),
    )
    return write_skinned_glb(out / ("demo-face-arkit.glb" if targets else "demo-face.glb"), mesh)


def _project(points: np.ndarray) -> np.ndarray:
    lo, hi = PHOTO_BOX
    x = (points[:, 0] - lo[0]) / (hi[0] - lo[0]) * PHOTO_SIZE - 0.5
    y = (hi[1] - points[:, 1]) / (hi[1] - lo[1]) * PHOTO_SIZE - 0.5
    return np.stack([x, y], axis=1)


def _landmark_vertices(ch, step: int = 7) -> np.ndarray:
    """Front-facing vertices, spread over the face: the landmarks of the demo's photos."""
    p = ch.primitives[0]
    n = vertex_normals(p.positions, p.triangles)
    pts = _project(p.positions)
    ok = (
        (n[:, 2] > 0.45)
        & (pts[:, 0] > 8)
        & (pts[:, 0] < PHOTO_SIZE - 8)
        & (pts[:, 1] > 8)
        & (pts[:, 1] < PHOTO_SIZE - 8)
    )
    idx = np.flatnonzero(ok)
    # one per cell of a coarse grid, so the spline is not fitted to near-duplicates
    cells: dict[tuple[int, int], int] = {}
    for i in idx:
        key = (int(pts[i, 0] // (PHOTO_SIZE / 40)), int(pts[i, 1] // (PHOTO_SIZE / 40)))
        cells.setdefault(key, i)
    return np.array(sorted(cells.values()))[:: max(1, step // 7)]


def acquire_maps(out: Path, ch, say: Callable[[str], None]) -> dict[str, str]:
    """Flash photos of the face, the acquisition, the adaptation to UV space: one map per pose."""
    kinds = {"brows_up": "forehead", "frown": "glabella"}
    truth = [F.crease_normals(kinds[name]) for name in F.REFERENCE_POSES]
    specs = [
        ReferencePose(name, out / f"wrinkles-{name}.png", PoseSpec(joints=pose))
        for name, pose in F.REFERENCE_POSES.items()
    ]
    poses = PosesFile(out / "demo-poses.json", "head", "origin", specs, {})
    rig = WrinkleRig.build(ch, poses)
    ctx = offscreen_context()
    r = Renderer(ctx, ch, rig, truth, size=(PHOTO_SIZE, PHOTO_SIZE))
    r.set_camera(camera=ortho_front(*PHOTO_BOX))
    rest = ch.skeleton.rest_pose()
    lm = _landmark_vertices(ch)
    neutral = r.render(rest, "photo", beta_override=(0, 0, 0, 0))
    write_png(out / "photo-neutral.png", neutral)
    lm_n = _project(ch.skinned_positions(rest)[0][lm])
    uv_px = ch.primitives[0].uvs[lm] * F.TEXTURE - 0.5
    maps = {}
    for k, (name, pose) in enumerate(zip(rig.reference_names, rig.reference_local, strict=False)):
        beta = [0.0, 0.0, 0.0, 0.0]
        beta[k] = 1.0
        photo = r.render(pose, "photo", beta_override=beta)
        write_png(out / f"photo-{name}.png", photo)
        lm_e = _project(ch.skinned_positions(pose)[0][lm])
        say(f"acquiring the {name} wrinkle map from its flash photo pair ({len(lm)} landmarks)")
        res = acquire(neutral, photo, lm_n, lm_e)
        uv_map = adapt_normal_map(res.normals, lm_n, uv_px, (F.TEXTURE, F.TEXTURE))
        maps[name] = f"wrinkles-{name}.png"
        write_normal_map(out / maps[name], uv_map)
        write_png(
            out / f"acquisition-{name}.png",
            side_by_side(
                [
                    ("neutral photo", neutral),
                    (f"{name} photo", photo),
                    ("registered", res.warped),
                    ("ratio", ratio_picture(res.ratio)),
                    ("normal map (photo)", normals_picture(res.normals)),
                    ("wrinkle map (UV)", normals_picture(uv_map)),
                ],
                height=320,
            ),
        )
    ctx.release()
    return maps


def figures(out: Path, ch, poses, rig, maps: list[np.ndarray], say) -> dict:
    """Figures 3, 6 and 7 of the paper redone on the demo face; returns what they show."""
    ctx = offscreen_context()
    r = Renderer(ctx, ch, rig, maps, size=(FIGURE_SIZE, FIGURE_SIZE))
    r.set_camera(points=face_points(ch), margin=1.05)
    rest = ch.skeleton.rest_pose()
    refs = dict(zip(rig.reference_names, rig.reference_local, strict=False))
    say("figure 3: skinning influence of two brow bones, and a reference pose's influence")
    fig3 = label_grid(
        [
            [
                ("weights: brow_inner_R", r.render(rest, "weights:brow_inner_R")),
                ("weights: brow_outer_R", r.render(rest, "weights:brow_outer_R")),
                ("influence: brows_up pose", r.render(refs["brows_up"], "influence")),
            ]
        ]
    )
    write_png(out / "figure3.png", fig3)
    say("figure 6: neutral and the two reference poses, without and with wrinkles")
    cols = [("neutral", rest), *list(refs.items())]
    fig6 = label_grid(
        [
            [(f"{n}, no wrinkles", r.render(p, wrinkles=False)) for n, p in cols],
            [(f"{n}, wrinkles", r.render(p)) for n, p in cols],
        ]
    )
    write_png(out / "figure6.png", fig6)
    say("figure 7: six expressions without and with wrinkles, and their influence")
    exprs = {name: poses.expression(name).resolve(ch, name) for name in F.EXPRESSIONS}
    fig7 = label_grid(
        [
            [(n, r.render(p, wrinkles=False)) for n, p in exprs.items()],
            [(f"{n} + wrinkles", r.render(p)) for n, p in exprs.items()],
            [(f"{n}: influence", r.render(p, "influence")) for n, p in exprs.items()],
        ]
    )
    write_png(out / "figure7.png", fig7)
    coef = {n: [float(c) for c in rig.coefficients(p).max(axis=0)] for n, p in exprs.items()}
    ctx.release()
    return coef


def expressions_video(out: Path, ch, poses, rig, maps, seconds: float = 12.0, size: int = 512, fps: int = 30) -> Path:
    """``expressions.mp4``: neutral to each expression and back, with wrinkles."""
    from ..render.video import write_mp4

    ctx = offscreen_context()
    r = Renderer(ctx, ch, rig, maps, size=(size, size))
    r.set_camera(points=face_points(ch), margin=1.05)
    rest = ch.skeleton.rest_pose()
    exprs = [poses.expression(n).resolve(ch, n) for n in F.EXPRESSIONS]
    n = int(seconds * fps)

    frames = (r.render(pose) for _, pose in expression_cycle(rest, exprs, n))
    path = write_mp4(out / "expressions.mp4", frames, fps, (size, size))
    ctx.release()
    return path


def build_face_demo(out: Path, progress: Callable[[str], None] = print, video_seconds: float = 12.0) -> dict:
    """The whole face demo: the glb, its photos acquired into wrinkle maps, the poses file, figures, video.

    Parameters
    ----------
    out : Path
        The folder to write.
    progress : callable
        Called with a line as each step starts.
    video_seconds : float
        The length of ``expressions.mp4``.

    Returns
    -------
    dict
        What ``demo-face.json`` holds: triangles, bones, each expression's largest coefficient (of
        the bone rig and of the ARKit morph rig), seconds (``wrinkles demo`` adds the curve captured
        from its video).
    """
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    t0 = time.perf_counter()
    progress("building the demo face (procedural head, 21 bones) -> demo-face.glb")
    glb = write_face(out)
    ch = load_character(glb)
    maps = acquire_maps(out, ch, progress)
    doc = _poses_doc(maps)
    atomic_write_bytes(out / "demo-poses.json", (json.dumps(doc, indent=2) + "\n").encode())
    poses = load_poses(out / "demo-poses.json")
    rig = WrinkleRig.build(ch, poses)
    from ..io import read_normal_map
    from ..rig.export import export_glb

    progress("demo-face.glb with its wrinkle maps and poses embedded (as `wrinkles export` writes it)")
    pngs = [Path(r.wrinkle_map).read_bytes() for r in poses.reference_poses]
    atomic_write_bytes(glb, export_glb(glb, poses, rig, "theta", pngs))

    wmaps = [read_normal_map(r.wrinkle_map) for r in poses.reference_poses]
    coef = figures(out, ch, poses, rig, wmaps, progress)
    progress(f"expressions.mp4 ({video_seconds:.0f} s)")
    expressions_video(out, ch, poses, rig, wmaps, video_seconds)
    arkit = build_arkit_demo(out, write_face, maps, progress)
    from .sequence import write_sequence

    write_sequence(out, ch, PHOTO_BOX, _project, _landmark_vertices(ch), progress)
    summary = {
        "triangles": len(ch.primitives[0].triangles),
        "bones": len(ch.joint_nodes),
        "max_coefficient_per_expression": coef,
        "arkit_max_coefficient_per_expression": arkit,
        "seconds": round(time.perf_counter() - t0, 1),
    }
    atomic_write_bytes(out / "demo-face.json", (json.dumps(summary, indent=2) + "\n").encode())
    return summary
