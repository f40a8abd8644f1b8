"""`fit-pose` accuracy on the demo face: for each of its six expressions, render the rest pose and the
known pose (the second shot turned 3 degrees, scaled 3 % and shifted, as a head moves between photos),
detect the face mesh on both, and fit the pose to the detected landmarks as they are and to the same
detections tracked from the neutral render (``wrinkles.landmarks.track``). Prints the error: the mean
distance between the motion the fitted pose gives the landmark points and the known pose's, over the
mean known motion.

    .venv/bin/python benchmarks/fit_pose.py
"""

from __future__ import annotations

import argparse
import tempfile
from pathlib import Path

import cv2
import numpy as np

from wrinkles.demo import face as F
from wrinkles.demo.build import write_face
from wrinkles.landmarks import detect_landmarks
from wrinkles.landmarks.track import track_landmarks
from wrinkles.render import Renderer, offscreen_context
from wrinkles.render.uvlandmarks import find_uv_landmarks
from wrinkles.rig import load_character
from wrinkles.rig.fitting import _sample, fit_pose, surface_samples
from wrinkles.rig.poses import parse_pose_spec

SIZE = 1024
TARGET = 0.2


def main() -> None:
    argparse.ArgumentParser(description=__doc__.splitlines()[0]).parse_args()  # --help, and no stray argument
    with tempfile.TemporaryDirectory() as d:
        ch = load_character(write_face(Path(d)))
        ctx = offscreen_context()
        uv = find_uv_landmarks(ctx, ch).uv
        with Renderer(ctx, ch, None, [], size=(SIZE, SIZE), samples=4) as r:
            r.set_camera(0.0, margin=1.0)
            neutral = r.render(ch.skeleton.rest_pose())
            shots = {e: parse_pose_spec(Path(d), e, {"pose": p}).resolve(ch, e) for e, p in F.EXPRESSIONS.items()}
            renders = {e: r.render(pose) for e, pose in shots.items()}
        ctx.release()
    verts, bary, found = surface_samples(ch, uv)
    p0 = _sample(ch, ch.skeleton.rest_pose(), verts[found], bary[found], 0)
    head = cv2.getRotationMatrix2D((SIZE / 2, SIZE / 2), 3.0, 1.03)
    head[:, 2] += (25, -15)
    pts_n = detect_landmarks(neutral).points
    print(f"{'expression':12s} {'detected':>9s} {'tracked':>9s}")
    worst = 0.0
    for e, pose in shots.items():
        shot = cv2.warpAffine(renders[e], head, (SIZE, SIZE), borderValue=(30, 30, 35))
        pts_e = detect_landmarks(shot).points
        true = (_sample(ch, pose, verts[found], bary[found], 0) - p0)[:, :2]
        errs = []
        for pts in (pts_e, track_landmarks(neutral, shot, pts_n, pts_e).points):
            fit = fit_pose(ch, uv, pts_n, pts, ch.find_head())
            fitted = parse_pose_spec(Path("."), "fit", {"pose": fit.pose}).resolve(ch, "fit")
            motion = (_sample(ch, fitted, verts[found], bary[found], 0) - p0)[:, :2]
            errs.append(np.linalg.norm(motion - true, axis=1).mean() / np.linalg.norm(true, axis=1).mean())
        worst = max(worst, errs[1])
        print(f"{e:12s} {errs[0]:9.0%} {errs[1]:9.0%}")
    print(f"tracked, worst expression: {worst:.0%} (target: under {TARGET:.0%})")
    print("  TARGET MET" if worst < TARGET else "  TARGET MISSED")


if __name__ == "__main__":
    main()
