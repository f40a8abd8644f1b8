"""The acquisition on the second ground truth (``wrinkles.synthetic.second``, issue 38), built apart
from the project's own generator: the mean angular error (degrees) on crease pixels (true tilt over
3 degrees) per family, clean and realistic, for the default (robust), the literal method and a flat
map (0, 0, 1), which recovers nothing; and the flat-skin false detail (the mean tilt read on the
``flat`` family, which has no crease).

Tuning seeds by default; ``--held-out`` only once the defaults are fixed (issue 38).

    .venv/bin/python benchmarks/second_truth.py [--held-out] [--seeds N] [--out TABLE.md]
"""

from __future__ import annotations

import argparse
import concurrent.futures as cf
from pathlib import Path

import numpy as np

from wrinkles.synthetic.second import FAMILIES, HELD_OUT_SEEDS, PROFILES, TUNING_SEEDS, SecondConfig, render_second

METHODS = ("robust", "literal", "flat")


def one(family: str, seed: int, realistic: bool) -> dict:
    """One pair: each method's crease error (NaN on the flat family) and flat-skin false detail."""
    from wrinkles import acquire
    from wrinkles.acquisition import AcquisitionOptions
    from wrinkles.synthetic.evaluate import angular_error_deg

    pair = render_second(SecondConfig(family, seed, realistic))
    border = 16
    crease = pair.crease_pixels(3.0, border)
    flat = pair.tilt_deg < 0.5
    flat[:40], flat[-40:], flat[:, :40], flat[:, -40:] = False, False, False, False
    out = {}
    for method in METHODS:
        if method == "flat":
            n = np.broadcast_to(np.float32([0, 0, 1]), pair.true_normals.shape)
        else:
            n = acquire(pair.neutral, pair.expression, pair.landmarks_neutral, pair.landmarks_expression,
                        options=AcquisitionOptions(method=method)).normals  # fmt: skip
        err = angular_error_deg(n, pair.true_normals)
        out[method] = (float(err[crease].mean()) if crease.any() else float("nan"), float(err[flat].mean()))
    return {"family": family, "seed": seed, "realistic": realistic, **out}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--held-out", action="store_true", help="the held-out seeds (once, the defaults fixed)")
    ap.add_argument("--seeds", type=int, default=4, help="seeds per family (default 4)")
    ap.add_argument("--out", type=Path, help="also write the table (Markdown) here")
    ap.add_argument("--workers", type=int, default=2)
    args = ap.parse_args()
    seeds = (HELD_OUT_SEEDS if args.held_out else TUNING_SEEDS)[: args.seeds]
    jobs = [(f, s, r) for f in FAMILIES for r in (False, True) for s in seeds]
    with cf.ProcessPoolExecutor(args.workers) as pool:
        rows = list(pool.map(one, *zip(*jobs, strict=True)))

    def mean(family, realistic, method, k=0):
        return float(np.mean([r[method][k] for r in rows if r["family"] == family and r["realistic"] == realistic]))

    cols = [(f, r) for f in (*PROFILES, "folds") for r in (False, True)]
    head = " | ".join(f"{f} {'R' if r else 'C'}" for f, r in cols)
    lines = [f"Second ground truth, {'held-out' if args.held_out else 'tuning'} seeds {list(seeds)}: mean angular "
             "error (degrees) on crease pixels; C clean, R realistic.", "",
             f"| method | {head} | mean of five C | mean of five R | flat-skin false detail C / R |",
             "|" + "---|" * (len(cols) + 4)]  # fmt: skip
    for m in METHODS:
        vals = " | ".join(f"{mean(f, r, m):.2f}" for f, r in cols)
        five = [np.mean([mean(f, r, m) for f in PROFILES]) for r in (False, True)]
        false = f"{mean('flat', False, m, 1):.2f} / {mean('flat', True, m, 1):.2f}"
        lines.append(f"| {m} | {vals} | {five[0]:.2f} | {five[1]:.2f} | {false} |")
    text = "\n".join(lines) + "\n"
    print(text)
    if args.out:
        args.out.write_text(text)


if __name__ == "__main__":
    main()
