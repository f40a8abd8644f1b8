"""The demo's video: the demo face raising its brows over 1.5 s, its true forehead creases deepening
along Eq. 6 (``sequence.mp4``, and each frame's landmarks, projected vertices, in
``sequence-landmarks/``), from which ``make demo`` captures the curve back (``curve.json``,
``curve.png``) and tracks every frame's wrinkle map (``tracked.mp4``), with the CLI."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

import numpy as np

from ..io import write_landmarks
from ..render import Renderer, offscreen_context, ortho_front
from ..render.video import write_mp4
from ..rig import WrinkleRig, mix_poses
from ..rig.poses import PosesFile, PoseSpec, ReferencePose
from . import face as F

FPS = 24
FRAMES = 36
HOLD = 4
SIZE = 512


def progress() -> np.ndarray:
    """Each frame's progress: held at 0, a ramp, held at 1."""
    return np.concatenate([np.zeros(HOLD), np.linspace(0, 1, FRAMES - 2 * HOLD), np.ones(HOLD)])


def write_sequence(out: Path, ch, box, project: Callable, vertices: np.ndarray, say: Callable[[str], None]) -> Path:
    """``sequence.mp4``: flash photos of the demo face going to ``brows_up``, its true forehead creases
    at ``theta(progress)`` of their depth; and each frame's landmarks (the projected ``vertices``)."""
    from ..animate import theta

    say(f"sequence.mp4: the demo face raising its brows, {FRAMES} frames, its creases deepening along Eq. 6")
    spec = ReferencePose("brows_up", out / "unused.png", PoseSpec(joints=F.REFERENCE_POSES["brows_up"]))
    rig = WrinkleRig.build(ch, PosesFile(out / "unused.json", "head", "origin", [spec], {}))
    lm = out / "sequence-landmarks"
    lm.mkdir(exist_ok=True)
    rest, full = ch.skeleton.rest_pose(), rig.reference_local[0]
    poses = [mix_poses(rest, full, float(p)) for p in progress()]
    scale = SIZE / 1024  # project() maps to the 1024-pixel photos
    for i, pose in enumerate(poses):
        write_landmarks(lm / f"{i:05d}.json", project(ch.skinned_positions(pose)[0][vertices]) * scale)
    ctx = offscreen_context()
    try:
        with Renderer(ctx, ch, rig, [F.crease_normals("forehead")], size=(SIZE, SIZE)) as r:
            r.set_camera(camera=ortho_front(*box))
            frames = (r.render(pose, "photo", beta_override=(float(theta(p)), 0, 0, 0))
                      for pose, p in zip(poses, progress(), strict=True))  # fmt: skip
            return write_mp4(out / "sequence.mp4", frames, FPS, (SIZE, SIZE))
    finally:
        ctx.release()
