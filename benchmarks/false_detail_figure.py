"""Flat skin's false detail, with and without the faint-valley rule: ``docs/false-detail.png``.

The second ground truth's clean flat pair (seed 1, no crease at all): the tilt the photos give with
``RobustParams.faint_valley`` off (every valley held to 3 noise levels) and on (the default: a valley
under 3 % dark everywhere held to 5; docs/method.md's item 4), the whole photo less a 40 px border,
with the mean tilt printed. Tilt scale: black 0, white 4 degrees.

    .venv/bin/python benchmarks/false_detail_figure.py [OUT.png]
"""

from __future__ import annotations

import argparse
from pathlib import Path

import cv2
import numpy as np

from ground_truth import tilt as tilt_deg  # (this folder: run as a script)
from wrinkles import acquire
from wrinkles.acquisition import AcquisitionOptions, RobustParams
from wrinkles.io import write_png
from wrinkles.synthetic.second import SecondConfig, render_second

OUT = Path(__file__).resolve().parents[1] / "docs" / "false-detail.png"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("out", nargs="?", type=Path, default=OUT, metavar="OUT.png", help="default: docs/")
    out = ap.parse_args().out
    pair = render_second(SecondConfig("flat", 1, False))
    args = (pair.neutral, pair.expression, pair.landmarks_neutral, pair.landmarks_expression)
    tiles = []
    for name, faint in (("3 noise levels for all", None), ("faint valleys: 5 (default)", RobustParams().faint_valley)):
        opts = AcquisitionOptions(robust=RobustParams(faint_valley=faint))
        t = tilt_deg(acquire(*args, options=opts).normals)[40:-40, 40:-40]
        print(f"  {name:<28} mean tilt {t.mean():.2f} degrees, over 1 degree on {100 * (t > 1).mean():.0f} % of the skin")
        tile = cv2.cvtColor(np.clip(t / 4.0 * 255.0, 0, 255).astype(np.uint8), cv2.COLOR_GRAY2RGB)
        tile = np.pad(tile, ((30, 0), (0, 0), (0, 0)))  # a black strip for the label
        label = f"{name}: {t.mean():.2f} deg"
        cv2.putText(tile, label, (8, 22), cv2.FONT_HERSHEY_SIMPLEX, 0.6, (255, 200, 0), 1, cv2.LINE_AA)
        tiles.append(np.pad(tile, ((0, 0), (0, 4), (0, 0))))
    write_png(out, np.hstack(tiles))
    print(f"wrote {out}")


if __name__ == "__main__":
    main()
