"""The real smiles' nasolabial folds, photo against map: ``docs/real-folds.png`` (issue 38).

For each FRL London pair (021, 024, 107, 136): the lower face of the expression registered onto the
neutral, the tilt of the default's wrinkle map there (black 0, white 20 degrees or more) and the map
shaded by a light from the upper left, as a renderer would show it; the fully automatic acquisition
(`acquire` with detected landmarks and all the zones). Where the photo has one smooth fold, the map
should have one. Needs ``../shared/data``.

    .venv/bin/python benchmarks/real_folds_figure.py [OUT.png]
"""

from __future__ import annotations

import sys

import cv2
import numpy as np

from figure_tiles import DOCS, labelled_tile, output_path  # (this folder: run as a script)
from ground_truth import tilt as tilt_deg
from real_pairs import FRL, NASOLABIAL
from wrinkles import acquire
from wrinkles.io import read_image, write_png
from wrinkles.landmarks import detect_landmarks, region_masks

OUT = DOCS / "real-folds.png"
LIGHT = np.array([-0.45, 0.45, 0.77])  # from the upper left (normal frame: y up)
TILE = 300  # px, each tile's side in the figure


def _lower_face(points: np.ndarray, shape: tuple[int, int]) -> tuple[slice, slice]:
    """A square from the nose to the chin, across both nasolabial folds."""
    x0, x1 = np.percentile(points[:, 0], [3, 97])
    y0, y1 = np.percentile(points[:, 1], 55), points[:, 1].max()
    side = int(max(x1 - x0, y1 - y0))
    cx, cy = (x0 + x1) / 2, (y0 + y1) / 2
    top, left = int(np.clip(cy - side / 2, 0, shape[0] - side)), int(np.clip(cx - side / 2, 0, shape[1] - side))
    return slice(top, top + side), slice(left, left + side)


def _tile(grey: np.ndarray) -> np.ndarray:
    return cv2.resize(grey, (TILE, TILE), interpolation=cv2.INTER_AREA)


def main() -> None:
    out = output_path(__doc__, OUT)
    if not (FRL / "136_03.jpg").exists():
        print(f"needs {FRL}")
        sys.exit(1)
    rows = []
    light = LIGHT / np.linalg.norm(LIGHT)
    for i in ("021", "024", "107", "136"):
        neutral, expression = read_image(FRL / f"{i}_03.jpg"), read_image(FRL / f"{i}_08.jpg")
        ln, le = detect_landmarks(neutral).points, detect_landmarks(expression).points
        res = acquire(neutral, expression, ln, le, regions="all")
        tilt = tilt_deg(res.normals)
        zones = region_masks(ln, neutral.shape)
        folds = np.mean([tilt[zones[z] > 0.5].mean() for z in NASOLABIAL])
        box = _lower_face(ln, neutral.shape[:2])
        photo = cv2.cvtColor(np.ascontiguousarray(res.warped[box]), cv2.COLOR_RGB2GRAY)
        # flat skin mid-grey, a wall facing the light brighter, one facing away darker
        shaded = (160.0 * np.clip(res.normals[box] @ light, 0, 1) / float(light[2])).clip(0, 255).astype(np.uint8)
        t8 = np.clip(tilt[box] / 20.0 * 255.0, 0, 255).astype(np.uint8)
        print(f"  pair {i}: nasolabial mean tilt {folds:.2f} degrees")
        rows.append(
            np.hstack(
                [
                    labelled_tile(_tile(photo), f"{i} smile, registered", strip=30),
                    labelled_tile(_tile(t8), f"tilt (nasolabial {folds:.1f} deg)", strip=30),
                    labelled_tile(_tile(shaded), "the map, lit from top left", strip=30),
                ]
            )
        )
    write_png(out, np.vstack(rows))
    print(f"wrote {out}")


if __name__ == "__main__":
    main()
