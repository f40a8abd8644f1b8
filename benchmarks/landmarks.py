"""Landmark benchmark: detection on a 4000x3000 photo, and fully automatic acquisition of a
1350x1350 pair end to end (decode, detect on both, register, ratio, normals, write the PNG).

The 4000x3000 photo is an FRL London face enlarged and placed off-centre on a plain background,
so the face is small in the frame, as in a user's photo. Models are loaded once before timing (a
long-running process or the second photo of a run); the first call, which loads them, is reported
apart. Targets (issue 5): detection at most 0.2 s; automatic acquisition at most 2.5 s.

    .venv/bin/python benchmarks/landmarks.py [--repeats 5]
"""

from __future__ import annotations

import argparse
import statistics
import sys
import tempfile
import time
from pathlib import Path

import cv2
import numpy as np

FRL = Path(__file__).resolve().parents[2] / "shared" / "data" / "frl_london_neutral_smiling"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=5)
    a = ap.parse_args()
    if not (FRL / "024_03.jpg").exists():
        print(f"needs {FRL} (the FRL London pairs beside the clone)")
        sys.exit(1)
    from wrinkles.cli import main as cli_main
    from wrinkles.io import read_image
    from wrinkles.landmarks import detect_landmarks

    face = read_image(FRL / "024_03.jpg")
    big = np.full((3000, 4000, 3), 205, np.uint8)
    f = cv2.resize(face, (2025, 2025), interpolation=cv2.INTER_CUBIC)
    big[600:2625, 2200:4000] = f[:, :1800]
    t = time.perf_counter()
    detect_landmarks(big)
    first = time.perf_counter() - t
    times = []
    for _ in range(a.repeats):
        t = time.perf_counter()
        detect_landmarks(big)
        times.append(time.perf_counter() - t)
    det = statistics.median(times)

    out = Path(tempfile.mkdtemp()) / "auto.png"
    args = ["acquire", str(FRL / "024_03.jpg"), str(FRL / "024_08.jpg"), "-o", str(out), "-q"]
    e2e = []
    for _ in range(a.repeats):
        t = time.perf_counter()
        assert cli_main(args) == 0
        e2e.append(time.perf_counter() - t)
    auto = statistics.median(e2e)
    print(f"detection, 4000x3000 photo, small off-centre face: {det:.3f} s median (target <= 0.2 s); "
          f"first call, loading the models: {first:.2f} s")
    print(f"fully automatic acquisition, 1350x1350 FRL pair, end to end: {auto:.3f} s median (target <= 2.5 s)")
    print("  targets met" if det <= 0.2 and auto <= 2.5 else "  TARGETS NOT MET")


if __name__ == "__main__":
    main()
