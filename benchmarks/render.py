"""Renderer benchmark: the demo face, 2 reference poses, offscreen.

Frame time = the CPU's part (forward kinematics, Eq. 4, uploads) plus the GPU's (skinning, Eq. 5,
shading), ended by glFinish, median over the frames. "With wrinkles" shades with the two wrinkle
maps blended (the face in a pose that raises them); "neutral map alone" is the same frame with the
wrinkle layer off. Both in the same run, interleaved, on whatever GL the machine has (llvmpipe
here). Targets (issue 4): at least 60 fps at 512x512; wrinkles at most 1.4x the neutral-only time.

    .venv/bin/python benchmarks/render.py [--frames 200] [--demo DIR]
"""

from __future__ import annotations

import argparse
import statistics
import tempfile
import time
from pathlib import Path


def build(demo: Path | None):
    from wrinkles.demo.build import build_face_demo

    if demo and (demo / "demo-face.glb").exists() and (demo / "demo-poses.json").exists():
        return demo
    d = Path(tempfile.mkdtemp(prefix="wrinkles-bench-"))
    print(f"building the demo face in {d} ...", flush=True)
    build_face_demo(d, progress=lambda m: None, video_seconds=1)
    return d


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--frames", type=int, default=200)
    ap.add_argument("--demo", type=Path, default=Path("demo-out"))
    ap.add_argument(
        "--samples", type=int, default=1, help="multisampling (1: off, as the timings in docs/benchmarks.md)"
    )
    a = ap.parse_args()

    from wrinkles.io import read_normal_map
    from wrinkles.render import Renderer, describe, offscreen_context
    from wrinkles.rig import WrinkleRig, load_character, load_poses, mix_poses

    d = build(a.demo)
    ch = load_character(d / "demo-face.glb")
    poses = load_poses(d / "demo-poses.json")
    rig = WrinkleRig.build(ch, poses)
    maps = [read_normal_map(r.wrinkle_map) for r in poses.reference_poses]
    ctx = offscreen_context()
    print(
        f"GL: {describe(ctx)}; {len(ch.primitives[0].triangles)} triangles, {len(ch.joint_nodes)} bones, "
        f"{len(maps)} reference poses, {a.frames} frames per case, multisampling {a.samples}"
    )
    rest = ch.skeleton.rest_pose()
    surprise = poses.expression("surprise").resolve(ch, "surprise")
    angry = poses.expression("angry").resolve(ch, "angry")
    ok = True
    for size in ((512, 512), (1024, 1024), (1920, 1080)):
        r = Renderer(ctx, ch, rig, maps, size=size, samples=a.samples)
        times = {True: [], False: []}
        for f in range(a.frames + 10):
            target = surprise if (f // 20) % 2 == 0 else angry
            pose = mix_poses(rest, target, 0.5 + 0.5 * ((f % 20) / 19))
            for wrinkles in (True, False):
                t = time.perf_counter()
                r.draw(pose, "shaded", wrinkles=wrinkles)
                ctx.finish()
                if f >= 10:
                    times[wrinkles].append(time.perf_counter() - t)
        w, n = statistics.median(times[True]), statistics.median(times[False])
        line = (
            f"{size[0]}x{size[1]}: with wrinkles {w * 1e3:6.2f} ms ({1 / w:6.1f} fps), "
            f"neutral map alone {n * 1e3:6.2f} ms ({1 / n:6.1f} fps), ratio {w / n:.2f}x"
        )
        if size == (512, 512):
            line += "   (targets: >= 60 fps, <= 1.4x)"
            ok &= 1 / w >= 60 and w / n <= 1.4
        print(line)
    print("  targets met" if ok else "  TARGETS NOT MET")


if __name__ == "__main__":
    main()
