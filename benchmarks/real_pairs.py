"""Real pairs: where the fully automatic acquisition puts its detail on the FRL London smiles.

For each pair: the mean tilt (degrees) of the wrinkle map in the smile's zones (crow's feet and
nasolabial folds) and in zones a smile leaves alone (forehead, glabella), and the thin-plate
leave-one-out landmark residual; averaged over the four pairs, for the default and for the parts
of the robust ratio turned off one at a time.

    .venv/bin/python benchmarks/real_pairs.py
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

FRL = Path(__file__).resolve().parents[2] / "shared" / "data" / "frl_london_neutral_smiling"
SMILE = ["crows_feet_left", "crows_feet_right", "nasolabial_left", "nasolabial_right"]
CALM = ["forehead", "glabella"]


def main() -> None:
    if not (FRL / "024_03.jpg").exists():
        print(f"needs {FRL}")
        sys.exit(1)
    from wrinkles import acquire
    from wrinkles.acquisition import valleys
    from wrinkles.io import read_image
    from wrinkles.landmarks import detect_landmarks, region_masks

    pairs = []
    for i in ("021", "024", "107", "136"):
        n, e = read_image(FRL / f"{i}_03.jpg"), read_image(FRL / f"{i}_08.jpg")
        ln, le = detect_landmarks(n).points, detect_landmarks(e).points
        pairs.append((n, e, ln, le, region_masks(ln, n.shape)))

    def run(label, **kw):
        rows = []
        for n, e, ln, le, zones in pairs:
            res = acquire(n, e, ln, le, regions="all", **kw)
            tilt = np.degrees(np.arccos(np.clip(res.normals[..., 2], -1, 1)))
            s = np.mean([tilt[zones[z] > 0.5].mean() for z in SMILE])
            c = np.mean([tilt[zones[z] > 0.5].mean() for z in CALM])
            rows.append((s, c, res.report["landmarks"]["leave_one_out_residual_px"]["mean"]))
        r = np.array(rows)
        print(
            f"{label:<44}{r[:, 0].mean():>8.2f}{r[:, 1].mean():>8.2f}{r[:, 0].mean() / max(r[:, 1].mean(), 1e-3):>9.1f}"
            f"{r[:, 2].mean():>8.2f}"
        )

    print(f"{'':<44}{'smile':>8}{'calm':>8}{'ratio':>9}{'LOO px':>8}")
    run("default (smoothing 0.1 for detected points)", smoothing=0.1)
    run("no per-region median (one median)", smoothing=0.1, normalize=False)
    run("thin-plate interpolating (smoothing 0)", smoothing=0.0)
    run("blur 1 px", smoothing=0.1, blur=1.0)
    run("blur 2 px", smoothing=0.1, blur=2.0)
    run("no specular removal", smoothing=0.1, specular=False)
    run("no shading flattening", smoothing=0.1, flatten=0)
    confidence = valleys.CONFIDENCE
    valleys.CONFIDENCE = (-1e9, -1e9 + 1.0)
    run("no fade by the noise level", smoothing=0.1)
    valleys.CONFIDENCE = confidence
    run("literal section 3.1", smoothing=0.1, method="literal")


if __name__ == "__main__":
    main()
