"""The second ground truth's families, truth against the default: ``docs/second-truth.png``.

One realistic pair per family (seed 1, a tuning seed; ``wrinkles.synthetic.second``): the registered
expression photo, the true tilt, the tilt the default reads from the photos alone, and where its
normals lean: green with the truth, red against it (crease pixels, true tilt over 3 degrees). Each
row's label gives the pair's mean angular error on those pixels and a flat map's. Tilt scale: black
0, white 20 degrees. Half size.

    .venv/bin/python benchmarks/second_truth_figure.py [OUT.png]
"""

from __future__ import annotations

import cv2
import numpy as np

from figure_tiles import DOCS, labelled_tile, output_path  # (this folder: run as a script)
from ground_truth import tilt as tilt_deg
from wrinkles import acquire
from wrinkles.io import write_png
from wrinkles.synthetic.evaluate import angular_error_deg
from wrinkles.synthetic.second import PROFILES, SecondConfig, render_second

OUT = DOCS / "second-truth.png"
SCALE_DEG = 20.0


def _half(img: np.ndarray) -> np.ndarray:
    return cv2.resize(img, (img.shape[1] // 2, img.shape[0] // 2), interpolation=cv2.INTER_AREA)


def _grey(tilt: np.ndarray) -> np.ndarray:
    return np.clip(tilt / SCALE_DEG * 255.0, 0, 255).astype(np.uint8)


def row(family: str) -> np.ndarray:
    pair = render_second(SecondConfig(family, 1, True))
    res = acquire(pair.neutral, pair.expression, pair.landmarks_neutral, pair.landmarks_expression)
    n, t = res.normals, pair.true_normals
    crease = pair.crease_pixels(3.0, 16)
    err = float(angular_error_deg(n, t)[crease].mean())
    flat = float(pair.tilt_deg[crease].mean())  # a flat map's error is the true tilt
    lean = n[..., 0] * t[..., 0] + n[..., 1] * t[..., 1]
    leans = np.zeros(t.shape, np.uint8)
    leans[crease & (lean > 0)] = (0, 200, 0)
    leans[crease & (lean < 0)] = (255, 40, 40)
    reversed_share = 100.0 * float((crease & (lean < 0)).sum()) / max(int(crease.sum()), 1)
    print(f"  {family:<16} default {err:5.2f}  flat map {flat:5.2f}  leaning against the truth {reversed_share:3.0f} %")
    photo = np.asarray(res.warped)
    labels = (f"{family}, realistic", "true tilt", f"default {err:.2f} deg (flat {flat:.2f})",
              f"lean: {reversed_share:.0f} % against (red)")  # fmt: skip
    images = (photo, _grey(pair.tilt_deg), _grey(tilt_deg(n)), leans)
    tiles = [labelled_tile(_half(im), text, strip=26, scale=0.45) for im, text in zip(images, labels, strict=True)]
    return np.hstack(tiles)


def main() -> None:
    out = output_path(__doc__, OUT)
    write_png(out, np.vstack([row(f) for f in (*PROFILES, "folds")]))
    print(f"wrote {out}")


if __name__ == "__main__":
    main()
