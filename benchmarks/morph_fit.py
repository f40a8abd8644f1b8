"""Reference poses fitted as morph weights (issue 34, item 6), on three families of faces.

1. The demo face's ARKit rig (16 targets baked from its bones), known ground truth: each ARKit
   expression rendered, the second shot turned 3 degrees, scaled 3 % and shifted (a head moving
   between photos), the face mesh detected on both and tracked; the morph weights fitted (no bone)
   and compared with the true ones, and the landmark motion the fit leaves unexplained.
2. The Rocketbox facial avatar (175 targets, 28 facial bones) with the four FRL London smiles: how
   much of the photos' landmark motion stays unexplained with morphs alone, bones alone and both
   (`fit-pose --bones none`, `--morphs none`, the default), and the largest weights of the default.
3. The ICT FaceKit head (7 targets, no bone) with the same smiles: morphs alone.

    .venv/bin/python benchmarks/morph_fit.py [--markdown]
"""

from __future__ import annotations

import argparse
import tempfile
from pathlib import Path

import cv2
import numpy as np

from wrinkles.demo import face as F
from wrinkles.demo.arkit import arkit_targets
from wrinkles.demo.build import write_face
from wrinkles.io import read_image
from wrinkles.landmarks import detect_landmarks
from wrinkles.landmarks.track import track_landmarks
from wrinkles.render import Renderer, offscreen_context
from wrinkles.render.uvlandmarks import find_uv_landmarks
from wrinkles.rig import load_character
from wrinkles.rig.fitting import fit_pose
from wrinkles.rig.morph_fit import choose_targets
from wrinkles.rig.wrinkle_rig import head_of

DATA = Path(__file__).resolve().parents[2] / "shared" / "data"
FRL = DATA / "frl_london_neutral_smiling"
PAIRS = ("021", "024", "107", "136")
SIZE = 1024


def demo_rig(folder: Path) -> list[str]:
    ch = load_character(write_face(folder, targets=arkit_targets(load_character(write_face(folder)))))
    ctx = offscreen_context()
    uv = find_uv_landmarks(ctx, ch).uv
    with Renderer(ctx, ch, None, [], size=(SIZE, SIZE), samples=4) as r:
        r.set_camera(0.0, margin=1.0)
        neutral = r.render(ch.skeleton.rest_pose())
        shots = {}
        for name, weights in F.ARKIT_EXPRESSIONS.items():
            pose = ch.skeleton.rest_pose()
            for t, w in weights.items():
                pose.set_morph(t, w)
            shots[name] = r.render(pose)
    ctx.release()
    head = cv2.getRotationMatrix2D((SIZE / 2, SIZE / 2), 3.0, 1.03)
    head[:, 2] += (25, -15)
    pts_n = detect_landmarks(neutral).points
    targets = choose_targets(ch.skeleton.morph_target_names(), None)
    rows = ["| expression | weight error (mean, worst) | unexplained | largest fitted weights |", "|---|---|---|---|"]
    for name, img in shots.items():
        shot = cv2.warpAffine(img, head, (SIZE, SIZE), borderValue=(30, 30, 35))
        pts_e = track_landmarks(neutral, shot, pts_n, detect_landmarks(shot).points).points
        fit = fit_pose(ch, uv, pts_n, pts_e, head_of(ch, None), [], targets)
        truth = F.ARKIT_EXPRESSIONS[name]
        err = np.array([abs(fit.morphs.get(t, 0.0) - truth.get(t, 0.0)) for t in targets])
        top = ", ".join(f"{t} {w:.2f}" for t, w in sorted(fit.morphs.items(), key=lambda kv: -kv[1])[:4])
        rows.append(f"| {name} | {err.mean():.3f}, {err.max():.2f} | {fit.residual:.0%} | {top} |")
    return rows


def photo_landmarks(pair: str):
    n, e = read_image(FRL / f"{pair}_03.jpg"), read_image(FRL / f"{pair}_08.jpg")
    pn, pe = detect_landmarks(n).points, detect_landmarks(e).points
    return pn, track_landmarks(n, e, pn, pe).points


def real_rigs() -> list[str]:
    rows = ["| face | pair | morphs alone | bones alone | both | largest weights (both) |", "|---|---|---|---|---|---|"]
    ctx = offscreen_context()
    rigs = []
    for rel in ("rocketbox_face_rig/Female_Adult_01_facial.glb", "ict_facekit/ict_face_morphs.glb"):
        ch = load_character(DATA / rel)
        rigs.append((Path(rel).stem, ch, find_uv_landmarks(ctx, ch).uv))
    ctx.release()
    for pair in PAIRS:
        pn, pe = photo_landmarks(pair)
        for name, ch, uv in rigs:
            targets = choose_targets(ch.skeleton.morph_target_names(), None)
            head = head_of(ch, None)
            morphs = fit_pose(ch, uv, pn, pe, head, [], targets)
            has_bones = name.endswith("facial")
            bones = fit_pose(ch, uv, pn, pe, head, None, []) if has_bones else None
            both = fit_pose(ch, uv, pn, pe, head, None, targets) if has_bones else morphs
            top = ", ".join(f"{t} {w:.2f}" for t, w in sorted(both.morphs.items(), key=lambda kv: -kv[1])[:4])
            b = f"{bones.residual:.0%}" if bones else "(no bone)"
            c = f"{both.residual:.0%}" if has_bones else "(no bone)"
            rows.append(f"| {name} | FRL {pair} | {morphs.residual:.0%} | {b} | {c} | {top} |")
    return rows


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--markdown", action="store_true", help="print the tables only (for docs/guide/morphs.md)")
    ap.parse_args()
    with tempfile.TemporaryDirectory() as d:
        demo = demo_rig(Path(d))
    real = real_rigs()
    print("Demo face, ARKit rig, known weights (morphs alone):\n")
    print("\n".join(demo))
    print("\nReal faces, FRL London smiles (share of the tracked landmark motion left unexplained):\n")
    print("\n".join(real))


if __name__ == "__main__":
    main()
