"""Morph-target faces' benchmark (issue 34, item 8).

1. The renderer on the Rocketbox facial avatar (175 morph targets, 80 joints) at 512x512: a frame
   with 10 non-zero morph weights (two of them a morph reference pose's, so Eq. 4 for morphs runs)
   against the same frame with none, interleaved in one run, median over the frames, ended by
   glFinish. Target: at most 1.3x.
2. ``wrinkles coefficients --per-vertex`` on the ICT FaceKit head (28,716 vertices, 4 morph
   reference poses) as a fresh process, wall clock, median of the runs. Target: under 1 s.

    .venv/bin/python benchmarks/morphs.py [--frames 200] [--runs 5]
"""

from __future__ import annotations

import argparse
import json
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

DATA = Path(__file__).resolve().parents[2] / "shared" / "data"
FACIAL = DATA / "rocketbox_face_rig" / "Female_Adult_01_facial.glb"
ICT = DATA / "ict_facekit" / "ict_face_morphs.glb"
TEN = [
    "AK_44_MouthSmileLeft", "AK_45_MouthSmileRight", "AK_25_JawOpen", "AK_03_BrowInnerUp", "AK_07_CheekSquintLeft",
    "AK_08_CheekSquintRight", "AK_19_EyeSquintLeft", "AK_20_EyeSquintRight", "AK_50_NoseSneerLeft", "AK_51_NoseSneerRight",
]  # fmt: skip


def flat_map(folder: Path) -> str:
    import numpy as np

    from wrinkles.io import write_normal_map

    m = np.zeros((256, 256, 3), np.float32)
    m[..., 2] = 1
    write_normal_map(folder / "flat.png", m)
    return "flat.png"


def renderer(frames: int, folder: Path) -> tuple[float, float]:
    """Median frame times (s) with the ten weights and with none."""
    import numpy as np

    from wrinkles.render import Renderer, describe, offscreen_context
    from wrinkles.rig import WrinkleRig, load_character, load_poses

    m = flat_map(folder)
    refs = [{"name": "smile", "wrinkle_map": m, "morphs": {"AK_44_MouthSmileLeft": 1, "AK_45_MouthSmileRight": 1}},
            {"name": "brows", "wrinkle_map": m, "morphs": {"AK_03_BrowInnerUp": 1}}]  # fmt: skip
    (folder / "poses.json").write_text(json.dumps({"reference_poses": refs}))
    ch = load_character(FACIAL)
    poses = load_poses(folder / "poses.json")
    rig = WrinkleRig.build(ch, poses)
    maps = [r.read_map() for r in poses.reference_poses]
    ctx = offscreen_context()
    print(
        f"GL: {describe(ctx)}; {sum(len(p.positions) for p in ch.primitives)} vertices, 175 targets, {frames} frames per case"
    )
    rest = ch.skeleton.rest_pose()
    times: dict[bool, list[float]] = {True: [], False: []}
    with Renderer(ctx, ch, rig, maps, size=(512, 512), samples=1) as r:
        for f in range(frames + 10):
            moved = rest.copy()
            for k, name in enumerate(TEN):
                moved.set_morph(name, 0.3 + 0.6 * ((f + 3 * k) % 20) / 19)
            for morphs in (True, False):
                t = time.perf_counter()
                r.draw(moved if morphs else rest)
                ctx.finish()
                if f >= 10:
                    times[morphs].append(time.perf_counter() - t)
        assert np.count_nonzero(np.concatenate(list(moved.morphs.values()))) == len(TEN)
    ctx.release()
    return statistics.median(times[True]), statistics.median(times[False])


def coefficients(runs: int, folder: Path) -> float:
    """Median wall clock (s) of ``wrinkles coefficients --per-vertex`` on the ICT head, a fresh process each."""
    m = flat_map(folder)
    pairs = [("brows_up", {"browInnerUp_L": 1, "browInnerUp_R": 1}), ("frown", {"browDown_L": 1, "browDown_R": 1}),
             ("outer", {"browOuterUp_L": 1, "browOuterUp_R": 1}), ("jaw", {"jawOpen": 1})]  # fmt: skip
    doc = {
        "reference_poses": [{"name": n, "wrinkle_map": m, "morphs": w} for n, w in pairs],
        "expressions": {"mixed": {"morphs": {"jawOpen": 0.6, "browInnerUp_L": 0.4, "browDown_R": 0.2}}},
    }
    (folder / "ict-poses.json").write_text(json.dumps(doc))
    argv = [sys.executable, "-m", "wrinkles", "coefficients", str(ICT), "--poses", str(folder / "ict-poses.json"),
            "--expression", "mixed", "--per-vertex", "-o", str(folder / "beta.npy")]  # fmt: skip
    walls = []
    for _ in range(runs):
        t = time.perf_counter()
        subprocess.run(argv, check=True, capture_output=True)
        walls.append(time.perf_counter() - t)
    return statistics.median(walls)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--frames", type=int, default=200)
    ap.add_argument("--runs", type=int, default=5)
    a = ap.parse_args()
    for f in (FACIAL, ICT):
        if not f.exists():
            sys.exit(f"benchmarks/morphs.py: {f} is missing (../shared/data beside the repository)")
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        w, n = renderer(a.frames, folder)
        ok = w / n <= 1.3
        print(f"Rocketbox facial 512x512: 10 morph weights {w * 1e3:6.2f} ms, none {n * 1e3:6.2f} ms, ratio {w / n:.2f}x"
              "   (target: <= 1.3x)")  # fmt: skip
        c = coefficients(a.runs, folder)
        ok &= c < 1.0
        print(f"coefficients --per-vertex, ICT head (28,716 vertices, 4 morph reference poses), fresh process: "
              f"{c:.2f} s   (target: < 1 s)")  # fmt: skip
    print("  targets met" if ok else "  TARGETS NOT MET")


if __name__ == "__main__":
    main()
