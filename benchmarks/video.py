"""Video benchmarks (issue 36): `wrinkles track` frames per second, and `wrinkles curve`'s memory
against the sequence's length.

The video: FRL London 136's neutral photo, scaled to the frame and moved as a head moves (a slow
turn and shift), 24 fps, H.264. Landmarks are detected (MediaPipe) and tracked on every frame.

1. `track` at 640x480 and 1280x720, its default workers (one: the video's decoding and encoding take the other core): frames per second over the run, a fresh process
   (its start and the workers' included), and in steady state (the run less that of a 12-frame
   video). Target: at least 10 fps at 640x480.
2. `curve` on a 30 s and a 5 min 1280x720 video, `--max-frames 60`: the peak memory of the process
   and its workers (the largest resident set of any). Target: within 10 % of each other.

    .venv/bin/python benchmarks/video.py [--frames 96] [--skip-memory] [--skip-track]
"""

from __future__ import annotations

import argparse
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import cv2
import numpy as np

from wrinkles.io import read_image
from wrinkles.render.video import write_mp4

PHOTO = Path(__file__).resolve().parents[2] / "shared" / "data" / "frl_london_neutral_smiling" / "136_03.jpg"


def frames(size: tuple[int, int], count: int):
    w, h = size
    img = read_image(PHOTO)
    s = h / img.shape[0]
    base = cv2.resize(img, (int(img.shape[1] * s), h), interpolation=cv2.INTER_AREA)
    pad = (w - base.shape[1]) // 2
    base = cv2.copyMakeBorder(base, 0, 0, max(pad, 0), max(w - base.shape[1] - pad, 0), cv2.BORDER_REPLICATE)[:, :w]
    for i in range(count):
        t = i / 24.0
        m = cv2.getRotationMatrix2D((w / 2, h / 2), 1.5 * np.sin(0.4 * t), 1.0 + 0.01 * np.sin(0.3 * t))
        m[:, 2] += (4 * np.sin(0.5 * t), 3 * np.sin(0.35 * t))
        yield cv2.warpAffine(base, m, (w, h), borderMode=cv2.BORDER_REPLICATE)


def run(argv: list[str]) -> float:
    t = time.perf_counter()
    subprocess.run([sys.executable, "-m", "wrinkles", *argv], check=True, capture_output=True)
    return time.perf_counter() - t


def track_fps(folder: Path, size: tuple[int, int], n: int) -> tuple[float, float]:
    short, long = folder / f"short-{size[1]}.mp4", folder / f"long-{size[1]}.mp4"
    write_mp4(short, frames(size, 12), 24, size)
    write_mp4(long, frames(size, n), 24, size)
    a = run(["track", str(short), "-o", str(folder / "t.mp4"), "-q"])
    b = run(["track", str(long), "-o", str(folder / "t.mp4"), "-q"])
    return n / b, (n - 12) / max(b - a, 1e-9)


def curve_memory(folder: Path, seconds: int) -> float:
    video = folder / f"v{seconds}.mp4"
    write_mp4(video, frames((1280, 720), 24 * seconds), 24, (1280, 720))
    before = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss
    subprocess.run([sys.executable, "-m", "wrinkles", "curve", str(video), "-o", str(folder / "c.json"), "-q",
                    "--max-frames", "60"], check=False, capture_output=True)  # fmt: skip
    after = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss
    return max(after, before) / 1024  # MiB (ru_maxrss is in KiB on Linux): the largest of any child so far


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--frames", type=int, default=96, help="frames of the track runs")
    ap.add_argument("--skip-memory", action="store_true", help="leave out the 5-minute curve run")
    ap.add_argument("--skip-track", action="store_true", help="leave out the track runs")
    a = ap.parse_args()
    if not PHOTO.exists():
        sys.exit(f"benchmarks/video.py: {PHOTO} is missing (../shared/data beside the repository)")
    ok = True
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        for size in ((640, 480), (1280, 720))[: 0 if a.skip_track else 2]:
            whole, steady = track_fps(folder, size, a.frames)
            line = f"track {size[0]}x{size[1]}, {a.frames} frames: {whole:.1f} fps over the run, {steady:.1f} fps in steady state"
            if size == (640, 480):
                ok &= steady >= 10
                line += "   (target: >= 10 fps)"
            print(line, flush=True)
        if not a.skip_memory:
            short = curve_memory(folder, 30)
            long = curve_memory(folder, 300)
            # ru_maxrss of the children is a running maximum: the 5-minute run can only raise it
            print(f"curve 1280x720, --max-frames 60: peak memory 30 s {short:.0f} MiB, 5 min {long:.0f} MiB, "
                  f"ratio {long / short:.2f}   (target: within 10 %)")  # fmt: skip
            ok &= long / short <= 1.10
    print("  targets met" if ok else "  TARGETS NOT MET")


if __name__ == "__main__":
    main()
