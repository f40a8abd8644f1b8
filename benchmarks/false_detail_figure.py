"""Flat skin's false detail, with and without the faint-valley rule: ``docs/false-detail.png``.

The second ground truth's clean flat pair (seed 1, no crease at all): the tilt the photos give with
``RobustParams.faint_valley`` off (every valley held to 3 noise levels) and on (the default: a valley
under 3 % dark everywhere held to 5; docs/method.md's item 4), the whole photo less a 40 px border,
with the mean tilt printed. Tilt scale: black 0, white 4 degrees.

    .venv/bin/python benchmarks/false_detail_figure.py [OUT.png]
"""

from __future__ import annotations

import numpy as np

from figure_tiles import DOCS, labelled_tile, output_path  # (this folder: run as a script)
from ground_truth import tilt as tilt_deg
from wrinkles import acquire
from wrinkles.acquisition import AcquisitionOptions, RobustParams
from wrinkles.io import write_png
from wrinkles.synthetic.second import SecondConfig, render_second

OUT = DOCS / "false-detail.png"


def main() -> None:
    out = output_path(__doc__, OUT)
    pair = render_second(SecondConfig("flat", 1, False))
    args = (pair.neutral, pair.expression, pair.landmarks_neutral, pair.landmarks_expression)
    tiles = []
    for name, faint in (("3 noise levels for all", None), ("faint valleys: 5 (default)", RobustParams().faint_valley)):
        opts = AcquisitionOptions(robust=RobustParams(faint_valley=faint))
        t = tilt_deg(acquire(*args, options=opts).normals)[40:-40, 40:-40]
        print(
            f"  {name:<28} mean tilt {t.mean():.2f} degrees, over 1 degree on {100 * (t > 1).mean():.0f} % of the skin"
        )
        grey = np.clip(t / 4.0 * 255.0, 0, 255).astype(np.uint8)
        tiles.append(labelled_tile(grey, f"{name}: {t.mean():.2f} deg", strip=30))
    write_png(out, np.hstack(tiles))
    print(f"wrote {out}")


if __name__ == "__main__":
    main()
