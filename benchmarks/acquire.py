"""Acquisition benchmark: a 4000x3000 JPEG pair end to end, against the I/O floor.

End to end = what `wrinkles acquire` does in-process: decode both JPEGs, register (thin-plate
spline on the coarse grid, warp), ratio, normals, encode and write the PNG. The I/O floor is
decoding the two JPEGs and encoding the one PNG with the same readers and writer, measured in the
same run. Peak memory is the resident set of a fresh process doing one end-to-end run.

Targets (issue 2): at most 2.0 s, at most 3x the I/O floor, peak memory under 1.5 GB.

The fresh-process floor (issue 38): a fresh ``wrinkles acquire`` process (landmarks and a mask
given, 8-bit PNG out) against a fresh Python process that decodes both JPEGs with OpenCV and writes
the neutral photo as an 8-bit PNG with ``cv2.imwrite``, the two alternated. Target: at most 2.5x.

    .venv/bin/python benchmarks/acquire.py [--repeats 5] [--fresh-only]
"""

from __future__ import annotations

import argparse
import json
import statistics
import subprocess
import sys
import time
from dataclasses import replace
from pathlib import Path

OUT = Path(__file__).resolve().parent / "out"
H, W = 3000, 4000


def prepare() -> Path:
    from wrinkles.io import atomic_write_bytes, write_landmarks
    from wrinkles.synthetic import REALISTIC, render_pair

    d = OUT / "acquire-4000x3000"
    if (d / "expression.jpg").exists():
        return d
    d.mkdir(parents=True, exist_ok=True)
    print("rendering a 4000x3000 realistic flash pair (once; cached in benchmarks/out/) ...", flush=True)
    pair = render_pair(replace(REALISTIC, height=H, width=W, n_creases=9, landmark_grid=(7, 10), seed=21))
    atomic_write_bytes(d / "neutral.jpg", pair.jpeg_neutral)
    atomic_write_bytes(d / "expression.jpg", pair.jpeg_expression)
    write_landmarks(d / "neutral.json", pair.landmarks_neutral)
    write_landmarks(d / "expression.json", pair.landmarks_expression)
    return d


def args_for(d: Path) -> list[str]:
    return [
        "acquire",
        str(d / "neutral.jpg"),
        str(d / "expression.jpg"),
        "--landmarks-neutral",
        str(d / "neutral.json"),
        "--landmarks-expression",
        str(d / "expression.json"),
        "-o",
        str(d / "normal-map.png"),
        "-q",
    ]


FLOOR = (
    "import sys, cv2\n"
    "a = cv2.imread(sys.argv[1], cv2.IMREAD_COLOR)\n"
    "b = cv2.imread(sys.argv[2], cv2.IMREAD_COLOR)\n"
    "cv2.imwrite(sys.argv[3], a)\n"
)


def fresh_floor(d: Path, repeats: int) -> tuple[float, float, float]:
    """Medians of a fresh ``wrinkles acquire`` process (landmarks and mask given, 8-bit PNG) and of a
    fresh OpenCV floor process, alternated; and the median of each pair's ratio."""
    import numpy as np

    from wrinkles.io import write_png

    mask = d / "mask.png"
    if not mask.exists():
        m = np.zeros((H, W), np.uint8)
        m[H // 10 : H - H // 10, W // 10 : W - W // 10] = 255
        write_png(mask, m)
    acquire_cmd = [sys.executable, "-m", "wrinkles", *args_for(d), "--mask", str(mask), "--bit-depth", "8"]
    floor_cmd = [sys.executable, "-c", FLOOR, str(d / "neutral.jpg"), str(d / "expression.jpg"), str(d / "floor.png")]
    ours, floor = [], []
    for _ in range(repeats):
        for cmd, out in ((floor_cmd, floor), (acquire_cmd, ours)):
            t = time.perf_counter()
            subprocess.run(cmd, check=True, capture_output=True)
            out.append(time.perf_counter() - t)
    pairs = statistics.median(a / b for a, b in zip(ours, floor, strict=True))
    return statistics.median(ours), statistics.median(floor), pairs


def child(d: Path) -> None:
    """Run once in this fresh process; print peak RSS."""
    from wrinkles.cli import main

    def hwm_mb() -> float:  # the process's peak resident set (ru_maxrss survives exec, VmHWM does not)
        for line in Path("/proc/self/status").read_text().splitlines():
            if line.startswith("VmHWM:"):
                return int(line.split()[1]) / 1024
        return float("nan")

    base = hwm_mb()
    t = time.perf_counter()
    rc = main(args_for(d))
    dt = time.perf_counter() - t
    print(json.dumps({"rc": rc, "seconds": dt, "peak_rss_mb": hwm_mb(), "rss_after_imports_mb": base}))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--fresh-only", action="store_true", help="only the fresh-process floor (issue 38)")
    ap.add_argument("--child", help=argparse.SUPPRESS)
    a = ap.parse_args()
    if a.child:
        child(Path(a.child))
        return
    ours, floor, pairs = fresh_floor(prepare(), a.repeats)
    print(f"fresh processes, {a.repeats} alternated runs, medians: wrinkles acquire (mask, 8-bit) {ours:.3f} s, "
          f"OpenCV floor {floor:.3f} s: {ours / floor:.2f}x (each pair's own: {pairs:.2f}x)   (target <= 2.5x)")  # fmt: skip
    if a.fresh_only:
        return

    from wrinkles.acquisition import acquire
    from wrinkles.cli import main as cli_main
    from wrinkles.io import atomic_write_bytes, encode_normal_map, read_image

    d = prepare()
    assert cli_main(args_for(d)) == 0  # warm-up, and the normal map the floor encodes
    normals = acquire(d / "neutral.jpg", d / "expression.jpg", d / "neutral.json", d / "expression.json").normals

    floor, e2e, stages = [], [], []
    for _ in range(a.repeats):
        t = time.perf_counter()
        read_image(d / "neutral.jpg")
        read_image(d / "expression.jpg")
        atomic_write_bytes(d / "floor.png", encode_normal_map(normals))
        floor.append(time.perf_counter() - t)

        t = time.perf_counter()
        assert cli_main(args_for(d)) == 0
        e2e.append(time.perf_counter() - t)

        res = acquire(d / "neutral.jpg", d / "expression.jpg", d / "neutral.json", d / "expression.json")
        stages.append(res.report["seconds"])

    mem = json.loads(
        subprocess.run([sys.executable, __file__, "--child", str(d)], check=True, capture_output=True, text=True)
        .stdout.strip()
        .splitlines()[-1]
    )
    f, e = statistics.median(floor), statistics.median(e2e)
    print(f"4000x3000 JPEG pair, {a.repeats} runs, medians")
    print(f"  I/O floor (decode 2 JPEGs + encode/write 1 PNG): {f:.3f} s")
    print(f"  end to end (wrinkles acquire in-process):       {e:.3f} s   (target <= 2.0 s)")
    own = statistics.median(x / y for x, y in zip(e2e, floor, strict=True))
    print(f"  ratio end-to-end / floor:                        {e / f:.2f}x   (target <= 3x; issue 10: 2.5x)")
    print(f"  median of each run's own ratio:                  {own:.2f}x   (the floor and the run back to back)")
    print(
        f"  peak memory of a fresh process:                  {mem['peak_rss_mb']:.0f} MB "
        f"({mem['rss_after_imports_mb']:.0f} MB after imports)   (target < 1500 MB)"
    )
    keys = [k for k in stages[0] if k != "total"]
    print(
        "  pipeline stages (median s): " + ", ".join(f"{k} {statistics.median(s[k] for s in stages):.3f}" for k in keys)
    )
    ok = e <= 2.0 and e / f <= 3.0 and mem["peak_rss_mb"] < 1500
    print("  targets met" if ok else "  TARGETS NOT MET")


if __name__ == "__main__":
    main()
