"""`uv-landmarks` benchmark: the Rocketbox rig, a fresh `wrinkles uv-landmarks` process (Python's
start, imports, loading the glb, the render, MediaPipe's face mesh, the ID buffer), median of 3.

    .venv/bin/python benchmarks/uv_landmarks.py
"""

from __future__ import annotations

import argparse
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROCKETBOX = Path(__file__).resolve().parents[2] / "shared" / "data" / "rocketbox_face_rig" / "Female_Adult_01.glb"
TARGET_S = 5.0


def main() -> None:
    argparse.ArgumentParser(description=__doc__.splitlines()[0]).parse_args()  # --help, and no stray argument
    times = []
    with tempfile.TemporaryDirectory() as d:
        for _ in range(3):
            t = time.perf_counter()
            argv = [sys.executable, "-m", "wrinkles", "uv-landmarks", str(ROCKETBOX), "-q", "-o", f"{d}/uv.json"]
            subprocess.run(argv, check=True, capture_output=True)
            times.append(time.perf_counter() - t)
    med = sorted(times)[1]
    print(
        f"uv-landmarks on Rocketbox Female_Adult_01, fresh process: {med:.2f} s median of 3 (target: under {TARGET_S} s)"
    )
    print("  TARGET MET" if med < TARGET_S else "  TARGET NOT MET")


if __name__ == "__main__":
    main()
