"""The acquisition on the ground-truth suite (``wrinkles.synthetic.suite``): one table.

Rows: the methods and ablations. Columns: each family of crease profile (Gaussian, V, flat-floored U,
sharp quadratic, mixed; half-widths 1.5 to 8 px, odd seeds a tight set 8 to 15 px apart) and the mixed
family on a curved base, clean and realistic (JPEG 4:2:0 q90, sensor noise, exposure 0.82, flash 3 deg
off axis, specular): the mean angular error in degrees on crease pixels (true tilt > 3 deg), then the
mean over the five profile families. Then the flat-skin false detail (mean tilt measured where the
truth is flat, every family and a patch with no crease at all), and the depth sweep: the mean tilt
measured on crease pixels against the true one, for walls 5 to 30 degrees steep. The last two rows
are not the photos alone: one is given where the realistic pairs' flash sits (``acquire``'s
``flash_offset``; the clean pairs' flash is on the axis), the other the skin's large-scale normals
(its undulation and, on the curved base, the dome), which the ratio's tilt is read against
(``acquire``'s ``base``).

Tuning seeds by default; ``--held-out`` measures the held-out seeds (never used to choose a default).
``--sweep-only`` measures the depth sweep alone; ``--highlight S`` renders the realistic pairs with
a specular highlight of ``S`` instead of the suite's (0: none), to see what the highlight a crease's
walls lose does to the readings.

    .venv/bin/python benchmarks/ground_truth.py [--held-out] [--seeds N] [--sweep-only] [--highlight S]
"""

from __future__ import annotations

import argparse
import sys
from dataclasses import replace

import numpy as np

import validation_page
from validation_page import Results
from wrinkles import acquire
from wrinkles.acquisition import AcquisitionOptions, RobustParams
from wrinkles.synthetic import render_pair
from wrinkles.synthetic.evaluate import angular_error_deg, crease_error
from wrinkles.synthetic.suite import (
    FAMILIES,
    HELD_OUT_SEEDS,
    PROFILE_FAMILIES,
    SWEEP_SLOPES_DEG,
    TUNING_SEEDS,
    family_config,
    sweep_config,
)

# (label, acquire's keywords, fields of the robust tuning (RobustParams) changed for the row)
ROWS = [
    ("robust (default)", {}, {}),
    ("literal section 3.1", {"method": "literal"}, {}),
    ("robust, no specular removal", {"specular": False}, {}),
    ("robust, no shading flattening", {"flatten": 0}, {}),
    ("robust, blur 1.0 across", {"blur": 1.0}, {}),
    ("robust, one scale (no coarse)", {"direction_blur": 0.0}, {}),
    ("robust, tilt blurred 1.5 px round", {"blur": 1.5}, {"along_blur": 0.0, "orientations": 8}),
    ("robust, no valley detection", {}, {"detection": (-1e9, -1e9)}),
    ("robust, detection not grown", {}, {"detect_grow": 0}),
    ("robust, broad darkening kept", {}, {"broad_radius": 0}),
    ("robust, valleys on own specular", {}, {"shared_specular_detection": False}),
    ("robust, tilt clamped (no posterior)", {}, {"posterior_tilt": False}),
    ("robust, bilinear registration", {}, {"cubic_warp": False}),
    ("robust, grown ring read clamped", {}, {"ring_prior": None}),
    ("robust, detection level at 2 % margin", {}, {"detection_margin_noise": None}),
    ("robust, detection at 2 and 4 noise levels", {}, {"detection": (2.0, 4.0)}),
    # not the photos alone: where the flash sits (acquire's flash_offset, as the camera's user knows it)
    ("robust, given the flash offset", {"flash_offset": "pair"}, {}),
    # not the photos alone: the skin's large-scale normals given (acquire's base, as from a scan)
    ("robust, given the base normals", {"base": "pair"}, {}),
]
SWEEP_ROWS = (0, 1, len(ROWS) - 2, len(ROWS) - 1)  # the rows measured on the depth sweep


def row_options(kw: dict, tuning: dict) -> dict:
    """``acquire``'s keywords for a row: its own, and the robust tuning with ``tuning`` changed."""
    return {**kw, "options": AcquisitionOptions(robust=replace(RobustParams(), **tuning))}


def flat_error(pair, normals, border=40):
    """Mean tilt error where the truth is flat (true tilt under 0.5 deg), away from the border."""
    flat = pair.tilt_deg < 0.5
    flat[:border], flat[-border:], flat[:, :border], flat[:, -border:] = False, False, False, False
    return float(angular_error_deg(normals, pair.true_normals)[flat].mean())


def run(pair, **kw):
    """The normals ``acquire`` makes of a pair; ``base="pair"``: given the pair's true base normals;
    ``flash_offset="pair"``: where its flash is (none on a clean pair)."""
    if isinstance(kw.get("base"), str) and kw["base"] == "pair":
        kw = {**kw, "base": pair.base_normals}
    if kw.get("flash_offset") == "pair":
        kw = {**kw, "flash_offset": pair.config.flash_offset}
    return acquire(pair.neutral, pair.expression, pair.landmarks_neutral, pair.landmarks_expression, **kw).normals


def tilt(normals):
    return np.degrees(np.arccos(np.clip(normals[..., 2], -1, 1)))


def table_row(sets, flat_sets, kw):
    """Mean crease error and flat-skin false detail per column for one row's keywords."""
    errs, flats = {}, {}
    for key, pairs in sets.items():
        out = [run(p, **kw) for p in pairs]
        errs[key] = float(np.mean([crease_error(p, n) for p, n in zip(pairs, out, strict=True)]))
        flats[key] = float(np.mean([flat_error(p, n) for p, n in zip(pairs, out, strict=True)]))
    for r in (False, True):
        flats[("flat", r)] = float(np.mean([flat_error(p, run(p, **kw)) for p in flat_sets[r]]))
    return errs, flats


def flat_row(sets) -> dict:
    """The error of the flat normal (no detail at all) per column: the baseline any map must beat."""
    out = {}
    for key, pairs in sets.items():
        flat = [np.broadcast_to(np.float32([0, 0, 1]), p.true_normals.shape) for p in pairs]
        out[key] = float(np.mean([crease_error(p, n) for p, n in zip(pairs, flat, strict=True)]))
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--held-out", action="store_true", help="the held-out seeds (final figures only)")
    ap.add_argument("--seeds", type=int, default=4, help="seeds per family (default 4)")
    ap.add_argument("--rows", metavar="TEXT", help="only the rows whose label contains TEXT (and the default's)")
    ap.add_argument("--sweep-only", action="store_true", help="only the depth sweep")
    ap.add_argument("--highlight", type=float, metavar="S", help="the realistic pairs' specular (suite: 0.05)")
    ap.add_argument("--markdown", metavar="FILE.md", help="also write the tables as a markdown page")
    ap.add_argument("--readme", metavar="README.md", help="also write the accuracy table between its markers")
    args = ap.parse_args()
    if args.highlight is not None and args.highlight < 0:
        ap.error("--highlight must be at least 0")
    if (args.markdown or args.readme) and (
        args.rows or args.sweep_only or args.highlight is not None or args.seeds != 4
    ):
        ap.error("--markdown and --readme write the whole table of the default suite only")
    rows = [r for i, r in enumerate(ROWS) if i == 0 or args.rows is None or args.rows in r[0]]
    seeds = (HELD_OUT_SEEDS if args.held_out else TUNING_SEEDS)[: args.seeds]

    def pair(cfg, realistic: bool):
        return render_pair(replace(cfg, specular=args.highlight) if realistic and args.highlight is not None else cfg)

    which = "held-out" if args.held_out else "tuning"
    light = "" if args.highlight is None else f"; realistic pairs with specular {args.highlight:g}"
    if args.sweep_only:
        print(f"{which} seeds {list(seeds[:2])}; 512x384 pairs{light}")
        sweep(rows, seeds, pair)
        return
    sets = {(f, r): [pair(family_config(f, s, r), r) for s in seeds] for f in FAMILIES for r in (False, True)}
    flat_sets = {r: [pair(family_config("flat", s, r), r) for s in seeds] for r in (False, True)}
    print(f"{which} seeds {list(seeds)}; 512x384 pairs{light}; mean angular error (deg) on crease pixels")
    cols = [(f, r) for f in FAMILIES for r in (False, True)]
    head = "".join(f"{(f[:8] + (' R' if r else ' C')):>11}" for f, r in cols)
    print(f"{'method':<36}{head}{'mean5 C':>9}{'mean5 R':>9}")
    table, false_detail = {}, {}
    for name, kw, tuning in rows:
        table[name], false_detail[name] = table_row(sets, flat_sets, row_options(kw, tuning))
        print_row(name, table[name], cols)
    table[FLAT_ROW] = flat_row(sets)
    print_row(FLAT_ROW, table[FLAT_ROW], cols)
    print("\nflat-skin false detail (deg, mean where the truth is flat), C clean / R realistic")
    fcols = [*cols, ("flat", False), ("flat", True)]
    print(f"{'method':<36}" + "".join(f"{(f[:8] + (' R' if r else ' C')):>11}" for f, r in fcols))
    for name in (ROWS[i][0] for i in SWEEP_ROWS if ROWS[i] in rows):  # the sweep's rows, as below
        print(f"{name:<36}" + "".join(f"{false_detail[name][c]:>11.2f}" for c in fcols))
    cells = sweep(rows, seeds, pair)
    results = Results(which, list(seeds), cols, fcols, table, false_detail, cells)
    if args.markdown:
        validation_page.write_page(args.markdown, results, " ".join(["benchmarks/ground_truth.py", *sys.argv[1:]]))
    if args.readme:
        validation_page.write_readme_table(args.readme, results)


FLAT_ROW = "flat normal (no detail)"


def print_row(name: str, errs: dict, cols: list) -> None:
    m = [np.mean([errs[(f, r)] for f in PROFILE_FAMILIES]) for r in (False, True)]
    print(f"{name:<36}" + "".join(f"{errs[c]:>11.2f}" for c in cols) + f"{m[0]:>9.2f}{m[1]:>9.2f}", flush=True)


def sweep(rows, seeds, pair) -> dict:
    """The depth sweep's table: the sweep's rows among ``rows``, the first two of ``seeds``, pairs
    rendered by ``pair`` (a config and whether it is realistic to a :class:`wrinkles.synthetic.SkinPair`);
    ``{row: [cell per slope and clean / realistic]}``."""
    print("\ndepth sweep: mean measured tilt / mean true tilt on crease pixels (1.00 = proportional)")
    print(f"{'method':<36}" + "".join(f"{f'{s:g} deg C':>11}{f'{s:g} deg R':>11}" for s in SWEEP_SLOPES_DEG))
    out = {}
    for name, kw, tuning in (ROWS[i] for i in SWEEP_ROWS if ROWS[i] in rows):
        cells = []
        for s in SWEEP_SLOPES_DEG:
            for r in (False, True):
                ratios = []
                for seed in seeds[:2]:
                    p = pair(sweep_config(s, seed, r), r)
                    sel = p.crease_pixels(3.0, 16)
                    ratios.append(tilt(run(p, **row_options(kw, tuning)))[sel].mean() / p.tilt_deg[sel].mean())
                cells.append(float(np.mean(ratios)))
        out[name] = cells
        print(f"{name:<36}" + "".join(f"{c:>11.2f}" for c in cells), flush=True)
    return out


if __name__ == "__main__":
    main()
