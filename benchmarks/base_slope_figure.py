"""The skin's slope and a shallow crease's two walls: ``docs/base-slope.png``.

The depth sweep's 5 degree pair (seed 100, clean): the true tilt, the tilt the photos alone give, and
the tilt given the skin's base normals (``acquire``'s ``base``; docs/method.md's item 7), over a crop
around its first crease, with the mean tilt of each wall printed. Tilt scale: black 0, white 8 degrees.

    .venv/bin/python benchmarks/base_slope_figure.py [OUT.png]
"""

from __future__ import annotations

import math

import cv2
import numpy as np

from figure_tiles import DOCS, labelled_tile, output_path  # (this folder: run as a script)
from ground_truth import tilt as tilt_deg
from wrinkles import acquire
from wrinkles.io import write_png
from wrinkles.synthetic import render_pair
from wrinkles.synthetic.suite import sweep_config

OUT = DOCS / "base-slope.png"


def main() -> None:
    out = output_path(__doc__, OUT)
    pair = render_pair(sweep_config(5.0, 100))
    args = (pair.neutral, pair.expression, pair.landmarks_neutral, pair.landmarks_expression)
    maps = {
        "truth": pair.tilt_deg,
        "photos alone": tilt_deg(acquire(*args).normals),
        "given the base normals": tilt_deg(acquire(*args, base=pair.base_normals).normals),
    }
    c = pair.creases[0]
    h, w = pair.tilt_deg.shape
    yy, xx = np.mgrid[0:h, 0:w].astype(float)
    t = math.radians(c.angle_deg)
    dx, dy = xx - c.centre[0], yy - c.centre[1]
    along = dx * math.cos(t) + dy * math.sin(t)
    across = -dx * math.sin(t) + dy * math.cos(t) - c.bend * along**2
    core = (np.abs(along) < 0.5 * c.half_length) & (pair.tilt_deg > 3.0)
    walls = {"one wall": core & (across < 0), "the other": core & (across > 0)}
    print(f"crease 0: {c.profile}, half-width {c.width:.1f} px, walls {c.slope_deg:g} degrees")
    for name, m in maps.items():
        print(f"  {name:<24}" + ", ".join(f"{k} {m[v].mean():.2f}" for k, v in walls.items()))
    x0, y0 = int(c.centre[0]) - 60, int(c.centre[1]) - 30
    tiles = []
    for name, m in maps.items():
        crop = np.clip(m[y0 : y0 + 60, x0 : x0 + 120] / 8.0 * 255.0, 0, 255).astype(np.uint8)
        tiles.append(labelled_tile(cv2.resize(crop, (360, 180), interpolation=cv2.INTER_NEAREST), name))
    write_png(out, np.hstack(tiles))
    print(f"wrote {out}")


if __name__ == "__main__":
    main()
