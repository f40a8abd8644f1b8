"""`wrinkles curve` against the known curve of synthetic sequences (issue 36): the table's largest
distance from the truth, the fit chosen, and the same sequence as PNG frames and as an MP4.

The sequences (``wrinkles.synthetic.sequence``): 40 frames of a 512x384 skin patch, its creases
deepening along the known curve, the head turning, scaling and shifting all along, landmarks given.
Two cameras: clean (8-bit PNG) and realistic (sensor noise, a flash 3 degrees off the axis, a
white specular lobe, JPEG at 90). The seeds are split: ``--seeds tuning`` (1 to 4) were looked at
while the method was chosen; ``--seeds held-out`` (17, 18, 19) only once it was fixed (5 to 16 were
held out for earlier versions, and measured once each).

    .venv/bin/python benchmarks/curve_accuracy.py [--seeds tuning|held-out] [--red] [--out TABLE.md]
"""

from __future__ import annotations

import argparse
import concurrent.futures as cf
import json
import subprocess
import sys
import tempfile
from dataclasses import replace
from pathlib import Path

import numpy as np

# held out before, each seen once: 5, 6, 7 (the method before its specular weights), 8, 9, 10 (weights of
# 0.003), 11, 12, 13 (the table's departures without their floor), 14, 15, 16 (fits named by BIC alone)
SEEDS = {"tuning": (1, 2, 3, 4), "held-out": (17, 18, 19)}
TRUTHS = ("theta", "power:2.5", "power:0.6", "smoothstep", "two-stage")


def _curve(src: Path, landmarks: Path, mask: Path, out: Path, *extra: str) -> dict:
    cmd = [sys.executable, "-m", "wrinkles", "curve", str(src), "--landmarks-dir", str(landmarks), "--mask", str(mask),
           "-o", str(out), "-q", "--workers", "1", *extra]  # fmt: skip
    subprocess.run(cmd, check=True)
    return json.loads(out.read_text())


def one(camera: str, truth: str, seed: int, video: bool, extra: tuple = ()) -> dict:
    """One sequence measured: the table's error, the fit, and (``video``) the MP4's distance."""
    from wrinkles.io.sequence import open_sequence
    from wrinkles.render.video import write_mp4
    from wrinkles.synthetic.sequence import SequenceConfig, truth_curve, write_sequence
    from wrinkles.synthetic.skin import CLEAN, REALISTIC

    with tempfile.TemporaryDirectory() as tmp:
        d = Path(tmp)
        base = CLEAN if camera == "clean" else REALISTIC
        cfg = SequenceConfig(frames=40, truth=truth)
        cfg = replace(cfg, skin=replace(base, landmark_grid=cfg.skin.landmark_grid, seed=seed))
        write_sequence(cfg, d)
        doc = _curve(d / "frames", d / "landmarks", d / "mask.png", d / "c.json", *extra)
        x, y = np.array(doc["x"]), np.array(doc["y"])
        row = {"camera": camera, "truth": truth, "seed": seed, "error": float(np.abs(y - truth_curve(truth)(x)).max()),
               "fit": doc["fit"]["name"], "params": doc["fit"]["params"]}  # fmt: skip
        if video:
            seq = open_sequence(d / "frames")
            write_mp4(d / "s.mp4", (f.image for f in seq.frames()), 24, seq.size)
            lm = d / "lm"
            lm.mkdir()
            for i, f in enumerate(sorted((d / "landmarks").iterdir())):
                (lm / f"{i:05d}.json").write_text(f.read_text())
            other = _curve(d / "s.mp4", lm, d / "mask.png", d / "v.json", *extra)
            row["mp4"] = float(np.abs(np.array(other["y"]) - y).max())
        return row


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--seeds", choices=sorted(SEEDS), default="tuning")
    ap.add_argument("--out", type=Path, help="also write the table (Markdown) here")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--red", action="store_true", help="curve --red: the ratio in the red channel")
    args = ap.parse_args()
    extra = ("--red",) if args.red else ()
    jobs = [(c, t, s, c == "clean", extra) for c in ("clean", "realistic") for t in TRUTHS for s in SEEDS[args.seeds]]
    with cf.ProcessPoolExecutor(args.workers) as pool:
        rows = list(pool.map(one, *zip(*jobs, strict=True)))
    lines = [f"Seeds {args.seeds} {SEEDS[args.seeds]}{' (curve --red)' if args.red else ''}: the table's largest distance from the truth (max over seeds), "
             "the fits chosen, and for clean sequences the MP4's distance from the frames' table.", "",
             "| known curve | clean | fits | MP4 vs frames | realistic | fits |", "|---|---|---|---|---|---|"]  # fmt: skip
    for t in TRUTHS:
        cl = [r for r in rows if r["truth"] == t and r["camera"] == "clean"]
        re = [r for r in rows if r["truth"] == t and r["camera"] == "realistic"]
        fits = lambda rs: ", ".join(r["fit"] for r in rs)  # noqa: E731
        lines.append(f"| {t} | {max(r['error'] for r in cl):.3f} | {fits(cl)} | {max(r['mp4'] for r in cl):.3f} | "
                     f"{max(r['error'] for r in re):.3f} | {fits(re)} |")  # fmt: skip
    text = "\n".join(lines) + "\n"
    print(text)
    if args.out:
        args.out.write_text(text)


if __name__ == "__main__":
    main()
