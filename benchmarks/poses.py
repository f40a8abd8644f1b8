"""`poses` benchmark: one FRL pair (136) onto the Rocketbox rig, end to end as a fresh process
(Python's start, imports, automatic landmarks on both photos, acquisition, adaptation into
2048x2048 UV space, the pose fit, writing the map and the poses file), median of 3.

    .venv/bin/python benchmarks/poses.py
"""

from __future__ import annotations

import argparse
import subprocess
import sys
import tempfile
import time
from pathlib import Path

DATA = Path(__file__).resolve().parents[2] / "shared" / "data"
ROCKETBOX = DATA / "rocketbox_face_rig" / "Female_Adult_01.glb"
FRL = DATA / "frl_london_neutral_smiling"
TARGET_S = 15.0


def main() -> None:
    argparse.ArgumentParser(description=__doc__.splitlines()[0]).parse_args()  # --help, and no stray argument
    with tempfile.TemporaryDirectory() as d:
        w = [sys.executable, "-m", "wrinkles"]
        subprocess.run(
            [*w, "uv-landmarks", str(ROCKETBOX), "-q", "-o", f"{d}/uv.json"], check=True, capture_output=True
        )
        argv = [*w, "poses", str(ROCKETBOX), "--uv-landmarks", f"{d}/uv.json", "--pair", "smile",
                str(FRL / "136_03.jpg"), str(FRL / "136_08.jpg"), "-q", "-o", f"{d}/poses.json"]  # fmt: skip
        times = []
        for _ in range(3):
            t = time.perf_counter()
            subprocess.run(argv, check=True, capture_output=True)
            times.append(time.perf_counter() - t)
    med = sorted(times)[1]
    print(
        f"poses, one pair (FRL 136 smile onto Rocketbox), fresh process: {med:.2f} s median of 3 (target: under {TARGET_S} s)"
    )
    print("  TARGET MET" if med < TARGET_S else "  TARGET NOT MET")


if __name__ == "__main__":
    main()
