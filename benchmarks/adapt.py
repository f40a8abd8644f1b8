"""`adapt` benchmark: a 1350x1350 photo-frame wrinkle map into a 2048x2048 UV map, 478 landmarks.

Median of 5, in-process (`adapt_to_uv`: the thin-plate fit and its dense map, the resampling with
the tangent rotation, the feathered face region, the gutter padding of the Rocketbox UV layout).

    .venv/bin/python benchmarks/adapt.py
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np

from wrinkles.adapt import adapt_to_uv, uv_coverage
from wrinkles.io.gltf import load_gltf

ROCKETBOX = Path(__file__).resolve().parents[2] / "shared" / "data" / "rocketbox_face_rig" / "Female_Adult_01.glb"
TARGET_S = 1.5


def main() -> None:
    argparse.ArgumentParser(description=__doc__.splitlines()[0]).parse_args()  # --help, and no stray argument
    rng = np.random.default_rng(0)
    n = rng.normal(0, 0.1, (1350, 1350, 3)).astype(np.float32)
    n[..., 2] = 1
    n /= np.linalg.norm(n, axis=2, keepdims=True)
    photo = rng.uniform(300, 1050, (478, 2))
    uv = 0.3 + 0.4 * (photo - 300) / 750
    data = load_gltf(ROCKETBOX)
    prims = [p for m in data.meshes for p in m.primitives if p.uvs is not None]
    size = (2048, 2048)
    t = time.perf_counter()
    covered = uv_coverage([p.uvs for p in prims], [p.triangles for p in prims], size)
    t_cover = time.perf_counter() - t
    times = []
    for _ in range(5):
        t = time.perf_counter()
        adapt_to_uv(n, photo, uv, size, covered)
        times.append(time.perf_counter() - t)
    med = float(np.median(times))
    print(f"UV coverage of the Rocketbox layout at 2048x2048: {t_cover:.3f} s (once per character)")
    print(f"adapt_to_uv 1350x1350 -> 2048x2048, 478 landmarks: {med:.3f} s median of 5 (target: at most {TARGET_S} s)")
    print("  TARGET MET" if med + t_cover <= TARGET_S else "  TARGET NOT MET")
    cli = _cli(n, photo, uv)
    print(f"the same as a fresh `wrinkles adapt ... --character Female_Adult_01.glb` process (start, imports, "
          f"reading and writing the PNGs): {cli:.3f} s median of 3")  # fmt: skip


def _cli(n, photo, uv) -> float:
    import json
    import subprocess
    import sys
    import tempfile

    from wrinkles.io import write_landmarks, write_normal_map

    with tempfile.TemporaryDirectory() as d:
        write_normal_map(f"{d}/map.png", n)
        write_landmarks(f"{d}/lm.json", photo)
        Path(f"{d}/uv.json").write_text(json.dumps({"uv": uv.tolist()}))
        argv = [sys.executable, "-m", "wrinkles", "adapt", f"{d}/map.png", "--landmarks", f"{d}/lm.json", "--uv-landmarks",
                f"{d}/uv.json", "--character", str(ROCKETBOX), "-q", "-o", f"{d}/out.png"]  # fmt: skip
        times = []
        for _ in range(3):
            t = time.perf_counter()
            subprocess.run(argv, check=True)
            times.append(time.perf_counter() - t)
    return float(np.median(times))


if __name__ == "__main__":
    main()
