"""Real pairs: where the fully automatic acquisition puts its detail on the FRL London smiles.

For each pair: the mean tilt (degrees) of the wrinkle map in the smile's zones (crow's feet and
nasolabial folds, together and apart) and in zones a smile leaves alone (forehead, glabella), their
ratios, the 95th percentile of tilt along the crow's-feet zones' outer border (a band 9 px wide,
where the temple's hair and the face's outline moving between the shots show as false detail), and
the same on the border's temple half alone (issue 38's figure: the half beyond the zone's centre, seen
from the eye's outer corner, where the hair and the face's outline are), and the thin-plate
leave-one-out landmark residual; averaged over the four pairs, for the default (each
pair too) and for the parts of the robust ratio turned off one at a time.

    .venv/bin/python benchmarks/real_pairs.py
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

from wrinkles.landmarks.scheme import EYE_OUTER_LEFT, EYE_OUTER_RIGHT

FRL = Path(__file__).resolve().parents[2] / "shared" / "data" / "frl_london_neutral_smiling"
CROWS_FEET = ["crows_feet_left", "crows_feet_right"]
CORNERS = [EYE_OUTER_LEFT, EYE_OUTER_RIGHT]  # each zone's eye's outer corner (face-mesh points)
NASOLABIAL = ["nasolabial_left", "nasolabial_right"]
SMILE = [*CROWS_FEET, *NASOLABIAL]
CALM = ["forehead", "glabella"]
BORDER_PX = 9  # the width of a zone's outer border, pixels of the 1350 px photos


def border(zone):
    """The band just inside a zone's edge, where a moving outline or hair shows as false detail."""
    import cv2

    inside = (zone > 0.5).astype(np.uint8)
    k = cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (2 * BORDER_PX + 1, 2 * BORDER_PX + 1))
    return (inside > 0) & (cv2.erode(inside, k) == 0)


def temple_half(band: np.ndarray, zone: np.ndarray, corner: np.ndarray) -> np.ndarray:
    """The temple half of a crow's-feet zone's border ``band`` (bool): its pixels beyond the zone's
    centre along the line from the eye's outer ``corner`` (x, y) through that centre."""
    ys, xs = np.nonzero(zone > 0.5)
    centre = np.array([xs.mean(), ys.mean()])
    away = centre - np.asarray(corner, float)
    away /= max(float(np.linalg.norm(away)), 1e-9)
    yy, xx = np.mgrid[0 : band.shape[0], 0 : band.shape[1]]
    return band & (((xx - centre[0]) * away[0] + (yy - centre[1]) * away[1]) > 0)


def write_markdown(path: str, results: list, per_pair: list) -> None:
    """The rows the run printed, as a markdown page (written atomically; never typed)."""
    import datetime

    from validation_page import _atomic_write

    head = "| run | smile zones | crow's feet | nasolabial | calm | smile / calm | crow's feet / calm | crow's-feet border p95 | its temple half p95 | leave-one-out px |"
    lines = [
        "# Real pairs: the FRL London smiles",
        "",
        f"*Written by `benchmarks/real_pairs.py --markdown {path}` on {datetime.date.today().isoformat()}; do not edit, run it again.*",
        "",
        "Mean tilt (degrees) of the fully automatic acquisition in the smile's zones and in the zones a smile leaves",
        "alone (forehead, glabella), averaged over pairs 021, 024, 107 and 136.",
        "",
        head,
        "|---" * 10 + "|",
    ]
    for label, r in results:
        calm = max(r[3], 1e-3)
        lines.append(
            f"| {label} | {r[0]:.2f} | {r[1]:.2f} | {r[2]:.2f} | {r[3]:.2f} | {r[0] / calm:.1f} | {r[1] / calm:.1f} | {r[4]:.2f} | {r[6]:.2f} | {r[5]:.2f} |"
        )
    lines += [
        "",
        "Pair by pair:",
        "",
        "| run | pair | crow's feet | nasolabial | calm | border p95 | temple half p95 |",
        "|---|---|---|---|---|---|---|",
    ]
    lines += [
        f"| {label} | {name} | {row[1]:.2f} | {row[2]:.2f} | {row[3]:.2f} | {row[4]:.2f} | {row[6]:.2f} |"
        for label, name, row in per_pair
    ]
    _atomic_write(path, "\n".join([*lines, ""]))


def main() -> None:
    import argparse

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--markdown", metavar="FILE.md", help="also write the rows as a markdown page")
    args = ap.parse_args()
    results: list = []
    per_pair_rows: list = []
    if not (FRL / "024_03.jpg").exists():
        print(f"needs {FRL}")
        sys.exit(1)
    from dataclasses import replace

    from wrinkles import AcquisitionOptions, acquire
    from wrinkles.acquisition import RobustParams
    from wrinkles.io import read_image
    from wrinkles.landmarks import detect_landmarks, region_masks

    pairs = []
    for i in ("021", "024", "107", "136"):
        n, e = read_image(FRL / f"{i}_03.jpg"), read_image(FRL / f"{i}_08.jpg")
        ln, le = detect_landmarks(n).points, detect_landmarks(e).points
        pairs.append((n, e, ln, le, region_masks(ln, n.shape)))

    def run(label, per_pair=False, tuning=None, **kw):
        """One row: ``acquire``'s keywords ``kw``, the robust tuning's fields ``tuning`` changed."""
        kw["options"] = AcquisitionOptions(robust=replace(RobustParams(), **(tuning or {})))
        rows = []
        for (n, e, ln, le, zones), name in zip(pairs, ("021", "024", "107", "136"), strict=True):
            res = acquire(n, e, ln, le, regions="all", **kw)
            tilt = np.degrees(np.arccos(np.clip(res.normals[..., 2], -1, 1)))

            def mean_tilt(names, tilt=tilt, zones=zones):
                return np.mean([tilt[zones[z] > 0.5].mean() for z in names])

            edge = np.concatenate([tilt[border(zones[z])] for z in CROWS_FEET])
            temple = np.concatenate(
                [tilt[temple_half(border(zones[z]), zones[z], ln[k])] for z, k in zip(CROWS_FEET, CORNERS, strict=True)]
            )
            row = (
                mean_tilt(SMILE),
                mean_tilt(CROWS_FEET),
                mean_tilt(NASOLABIAL),
                mean_tilt(CALM),
                float(np.percentile(edge, 95)),
                res.report["landmarks"]["leave_one_out_residual_px"]["mean"],
                float(np.percentile(temple, 95)),
            )
            rows.append(row)
            if per_pair:
                per_pair_rows.append((label, name, row))
                print(f"  pair {name}: crow's feet {row[1]:.2f}, nasolabial {row[2]:.2f}, calm {row[3]:.2f}, "
                      f"crow's-feet border p95 {row[4]:.2f}, its temple half {row[6]:.2f}")  # fmt: skip
        r = np.array(rows).mean(axis=0)
        results.append((label, r))
        calm = max(r[3], 1e-3)
        print(
            f"{label:<44}{r[0]:>8.2f}{r[1]:>8.2f}{r[2]:>8.2f}{r[3]:>8.2f}{r[0] / calm:>8.1f}{r[1] / calm:>8.1f}"
            f"{r[4]:>8.2f}{r[6]:>8.2f}{r[5]:>8.2f}",
            flush=True,
        )

    print(
        f"{'':<44}{'smile':>8}{'crow':>8}{'naso':>8}{'calm':>8}{'ratio':>8}{'crow/c':>8}{'edgep95':>8}{'temple':>8}{'LOO px':>8}"
    )
    run("default (smoothing 0.1 for detected points)", per_pair=True, smoothing=0.1)
    run("refined on chromaticity (--refine)", per_pair=True, smoothing=0.1, refine=True)
    run("no per-region median (one median)", smoothing=0.1, normalize=False)
    run("thin-plate interpolating (smoothing 0)", smoothing=0.0)
    run("blur 1 px across", smoothing=0.1, blur=1.0)
    round_tilt = {"along_blur": 0.0, "orientations": 8}
    run("tilt blurred 1.5 px round (the code before)", per_pair=True, tuning=round_tilt, smoothing=0.1, blur=1.5)
    run("no specular removal", smoothing=0.1, specular=False)
    run("no shading flattening", smoothing=0.1, flatten=0)
    run("broad darkening kept (broad_radius 0)", per_pair=True, tuning={"broad_radius": 0}, smoothing=0.1)
    run(
        "valleys on each photo's own specular",
        per_pair=True,
        tuning={"shared_specular_detection": False},
        smoothing=0.1,
    )
    run("no valley detection (all kept)", tuning={"detection": (-1e9, -1e9)}, smoothing=0.1)
    run("literal section 3.1", smoothing=0.1, method="literal")
    if args.markdown:
        write_markdown(args.markdown, results, per_pair_rows)


if __name__ == "__main__":
    main()
