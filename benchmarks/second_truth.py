"""The acquisition on the second ground truth (``wrinkles.synthetic.second``, issue 38), built apart
from the project's own generator: the mean angular error (degrees) on crease pixels (true tilt over
3 degrees) per family, clean and realistic, for the default (robust), the literal method and a flat
map (0, 0, 1), which recovers nothing; and the flat-skin false detail (the mean tilt read on the
``flat`` family, which has no crease). The last three rows are not the photos alone: they are given
where the pair's flash is (``acquire``'s ``flash_offset``, as the camera's user knows it; the clean
pairs' is on the axis), the pair's base normals (the face-like base's own, as a scan would give
them; ``acquire``'s ``base``), or both.

Tuning seeds by default; ``--validation`` the seeds a choice made on them is checked on (neither
tuning nor held-out); ``--held-out`` only once the defaults are fixed (issue 38; measured once on
2026-12-24, docs/validation/second-ground-truth.md).

``--where``: where the default's error is, on the tuning seeds. Its normals with only their sign
across the crease corrected from the truth, with the true azimuth, with the true tilt; the share of
crease pixels whose lean opposes the truth; and how well the registered ratio follows ``cos(tilt)``
(Eq. 2 on flat skin) against ``cos(total) / cos(base)`` (the walls read on the face-like base),
as a correlation over the crease pixels.

    .venv/bin/python benchmarks/second_truth.py [--validation | --held-out] [--seeds N] [--out TABLE.md]
    .venv/bin/python benchmarks/second_truth.py --where [--out TABLE.md]
    .venv/bin/python benchmarks/second_truth.py --detection 2 4    (another detection level)
    .venv/bin/python benchmarks/second_truth.py --costs [--validation | --held-out] [--out TABLE.md]

``--costs``: what each part of the realistic camera costs the default (tuning seeds, or others): the
realistic pairs rendered with one part alone (``SecondConfig.parts``; the flash off the axis, the
specular lobe, the fall-off, the exposure change, the lens blur, the noise, JPEG), against none of
them and all of them, on the same skin, creases and motion.
"""

from __future__ import annotations

import argparse
import concurrent.futures as cf
from pathlib import Path

import numpy as np

from wrinkles.synthetic.second import (
    CAMERA_PARTS,
    FAMILIES,
    HELD_OUT_SEEDS,
    PROFILES,
    TUNING_SEEDS,
    VALIDATION_SEEDS,
    SecondConfig,
    render_second,
)

# not the photos alone: where the pair's flash is, its base normals, or both given
GIVEN_FLASH = "robust, given the flash offset"
GIVEN_BASE = "robust, given the base normals"
GIVEN_BOTH = "robust, given both"
METHODS = ("robust", "literal", "flat", GIVEN_FLASH, GIVEN_BASE, GIVEN_BOTH)


def one(family: str, seed: int, realistic: bool, detection: tuple[float, float] | None = None) -> dict:
    """One pair: each method's crease error (NaN on the flat family) and flat-skin false detail."""
    from wrinkles import acquire
    from wrinkles.acquisition import AcquisitionOptions, RobustParams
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
            robust = RobustParams() if detection is None else RobustParams(detection=detection)
            how = "robust" if method.startswith("robust") else method
            base = pair.base_normals if method in (GIVEN_BASE, GIVEN_BOTH) else None
            flash = pair.flash_offset_deg if method in (GIVEN_FLASH, GIVEN_BOTH) else (0.0, 0.0)
            if method in (GIVEN_FLASH, GIVEN_BOTH) and not any(pair.flash_offset_deg):  # (a clean pair's)
                out[method] = out["robust" if method == GIVEN_FLASH else GIVEN_BASE]
                continue
            n = acquire(pair.neutral, pair.expression, pair.landmarks_neutral, pair.landmarks_expression, base=base,
                        options=AcquisitionOptions(method=how, robust=robust, flash_offset=flash)).normals  # fmt: skip
        err = angular_error_deg(n, pair.true_normals)
        out[method] = (float(err[crease].mean()) if crease.any() else float("nan"), float(err[flat].mean()))
    return {"family": family, "seed": seed, "realistic": realistic, **out}


def _spherical(n: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    return np.arccos(np.clip(n[..., 2], -1.0, 1.0)), np.arctan2(n[..., 1], n[..., 0])


def _cartesian(tilt: np.ndarray, azimuth: np.ndarray) -> np.ndarray:
    s = np.sin(tilt)
    return np.stack([s * np.cos(azimuth), s * np.sin(azimuth), np.cos(tilt)], axis=-1).astype(np.float32)


def where(family: str, seed: int, realistic: bool) -> dict:
    """One pair: the default's error, then with its sign, its azimuth, its tilt taken from the truth."""
    from wrinkles import acquire
    from wrinkles.acquisition.ratio import luminance
    from wrinkles.synthetic.evaluate import angular_error_deg

    pair = render_second(SecondConfig(family, seed, realistic))
    crease = pair.crease_pixels(3.0, 16)
    res = acquire(pair.neutral, pair.expression, pair.landmarks_neutral, pair.landmarks_expression)
    n, truth = res.normals, pair.true_normals
    tilt, az = _spherical(n)
    true_tilt, true_az = _spherical(truth)
    flipped = np.cos(az - true_az) < 0

    def err(m):
        return float(angular_error_deg(m, truth)[crease].mean())

    # the ratio against what each reading predicts (crease pixels where the warp is whole)
    ratio = luminance(res.warped) / np.maximum(luminance(pair.neutral), 1e-3)
    whole = crease & (res.mask > 0.99)
    ratio = ratio / np.median(ratio[res.mask > 0.99])
    corr = [float(np.corrcoef(ratio[whole], p[whole])[0, 1]) for p in (truth[..., 2], pair.sloped_ratio())]
    return {"family": family, "realistic": realistic, "default": err(n),
            "sign": err(_cartesian(tilt, np.where(flipped, az + np.pi, az))), "azimuth": err(_cartesian(tilt, true_az)),
            "tilt": err(_cartesian(true_tilt, az)), "flat": err(np.broadcast_to(np.float32([0, 0, 1]), n.shape)),
            "flipped": 100.0 * float(flipped[crease & (tilt > np.radians(1.0))].mean()), "corr": corr}  # fmt: skip


def where_table(workers: int) -> str:
    jobs = [(f, s, r) for f in (*PROFILES, "folds") for r in (False, True) for s in TUNING_SEEDS]
    with cf.ProcessPoolExecutor(workers) as pool:
        rows = list(pool.map(where, *zip(*jobs, strict=True)))
    lines = [f"Second ground truth, tuning seeds {list(TUNING_SEEDS)}: the default's mean angular error (degrees) on "
             "crease pixels, and with one part of its normals taken from the truth.", "",
             "| family | camera | default | its sign corrected | true azimuth | true tilt | flat map | lean reversed "
             "| ratio vs cos(tilt) / vs on the base (correlation) |", "|---|---|---|---|---|---|---|---|---|"]  # fmt: skip
    for f in (*PROFILES, "folds"):
        for r in (False, True):
            sel = [x for x in rows if x["family"] == f and x["realistic"] == r]
            m = {
                k: float(np.mean([x[k] for x in sel]))
                for k in ("default", "sign", "azimuth", "tilt", "flat", "flipped")
            }
            c = np.mean([x["corr"] for x in sel], axis=0)
            lines.append(f"| {f} | {'realistic' if r else 'clean'} | {m['default']:.2f} | {m['sign']:.2f} | "
                         f"{m['azimuth']:.2f} | {m['tilt']:.2f} | {m['flat']:.2f} | {m['flipped']:.0f} % | "
                         f"{c[0]:.2f} / {c[1]:.2f} |")  # fmt: skip
    return "\n".join(lines) + "\n"


def cost(family: str, seed: int, parts: tuple[str, ...] | None) -> dict:
    """One realistic pair with only ``parts`` of its camera (None: all): the default's crease error."""
    from wrinkles import acquire
    from wrinkles.synthetic.evaluate import angular_error_deg

    pair = render_second(SecondConfig(family, seed, True, parts=parts))
    crease = pair.crease_pixels(3.0, 16)
    n = acquire(pair.neutral, pair.expression, pair.landmarks_neutral, pair.landmarks_expression).normals
    return {"family": family, "parts": parts, "error": float(angular_error_deg(n, pair.true_normals)[crease].mean())}


def costs_table(workers: int, seeds: tuple[int, ...] = TUNING_SEEDS, which: str = "tuning") -> str:
    cameras: list[tuple[str, tuple[str, ...] | None]] = [
        ("none (the realistic pairs' skin and motion, the clean camera)", ()),
        *((f"{part} alone", (part,)) for part in CAMERA_PARTS),
        ("all (the realistic pairs)", None),
    ]
    fams = (*PROFILES, "folds")
    jobs = [(f, s, parts) for f in fams for _, parts in cameras for s in seeds]
    with cf.ProcessPoolExecutor(workers) as pool:
        rows = list(pool.map(cost, *zip(*jobs, strict=True)))

    def mean(family, parts):
        return float(np.mean([r["error"] for r in rows if r["family"] == family and r["parts"] == parts]))

    lines = [f"Second ground truth, {which} seeds {list(seeds)}: the default's mean angular error (degrees) on "
             "crease pixels with each part of the realistic camera alone, and what it adds to none.", "",
             "| camera | " + " | ".join(fams) + " | mean of five |", "|" + "---|" * (len(fams) + 2)]  # fmt: skip
    for name, parts in cameras:
        cells = []
        for f in (*fams, None):
            fs = PROFILES if f is None else (f,)
            v, v0 = (float(np.mean([mean(g, q) for g in fs])) for q in (parts, ()))
            cells.append(f"{v:.2f}" if parts == () else f"{v:.2f} ({v - v0:+.2f})")
        lines.append(f"| {name} | " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    which = ap.add_mutually_exclusive_group()
    which.add_argument("--validation", action="store_true", help="the validation seeds (neither tuning nor held-out)")
    which.add_argument("--held-out", action="store_true", help="the held-out seeds (once, the defaults fixed)")
    ap.add_argument("--seeds", type=int, default=4, help="seeds per family (default 4)")
    ap.add_argument("--out", type=Path, help="also write the table (Markdown) here")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--where", action="store_true", help="where the default's error is (tuning seeds)")
    ap.add_argument("--costs", action="store_true", help="what each part of the realistic camera costs")
    ap.add_argument(
        "--detection",
        type=float,
        nargs=2,
        metavar=("LO", "HI"),
        help="the robust method's valley detection levels (RobustParams.detection) instead of the default's",
    )
    args = ap.parse_args()
    which = "held-out" if args.held_out else "validation" if args.validation else "tuning"
    seeds = {"held-out": HELD_OUT_SEEDS, "validation": VALIDATION_SEEDS, "tuning": TUNING_SEEDS}[which][: args.seeds]
    if args.costs:
        _emit(costs_table(args.workers, seeds, which), args.out)
        return
    if args.where:
        _emit(where_table(args.workers), args.out)
        return
    det = None if args.detection is None else tuple(args.detection)
    jobs = [(f, s, r, det) for f in FAMILIES for r in (False, True) for s in seeds]
    with cf.ProcessPoolExecutor(args.workers) as pool:
        rows = list(pool.map(one, *zip(*jobs, strict=True)))

    def mean(family, realistic, method, k=0):
        return float(np.mean([r[method][k] for r in rows if r["family"] == family and r["realistic"] == realistic]))

    cols = [(f, r) for f in (*PROFILES, "folds") for r in (False, True)]
    head = " | ".join(f"{f} {'R' if r else 'C'}" for f, r in cols)
    lines = [f"Second ground truth, {which} seeds {list(seeds)}: mean angular "
             "error (degrees) on crease pixels; C clean, R realistic.", "",
             f"| method | {head} | mean of five C | mean of five R | flat-skin false detail C / R |",
             "|" + "---|" * (len(cols) + 4)]  # fmt: skip
    for m in METHODS:
        vals = " | ".join(f"{mean(f, r, m):.2f}" for f, r in cols)
        five = [np.mean([mean(f, r, m) for f in PROFILES]) for r in (False, True)]
        false = f"{mean('flat', False, m, 1):.2f} / {mean('flat', True, m, 1):.2f}"
        lines.append(f"| {m} | {vals} | {five[0]:.2f} | {five[1]:.2f} | {false} |")
    lines += ["", "Issue 38's targets, photos alone (the robust row):", "", *targets(mean)]
    _emit("\n".join(lines) + "\n", args.out)


def targets(mean) -> list[str]:
    """Issue 38's figures, met or not, from the run's means (``mean(family, realistic, method, k)``).
    "Clearly better than a flat map" is read as at most 0.9 times its error."""
    cams = (False, True)

    def err(f, r, m="robust"):
        return mean(f, r, m)

    def name(f, r):
        return f"{f} {'realistic' if r else 'clean'}"

    five = [float(np.mean([err(f, r) for f in PROFILES])) for r in cams]
    worst = max(((f, r) for f in PROFILES for r in cams), key=lambda fr: err(*fr))
    margin = min(((f, r) for f in PROFILES for r in cams), key=lambda fr: err(*fr, "literal") - err(*fr))
    false = [mean("flat", r, "robust", 1) for r in cams]
    u = [err("flat-u", r) / err("flat-u", r, "flat") for r in cams]
    folds = [err("folds", r) / err("folds", r, "flat") for r in cams]
    folds_lit = all(err("folds", r) < err("folds", r, "literal") for r in cams)
    rows = [
        ("mean of the five profiles, clean / realistic", "at most 8 / 10.5", f"{five[0]:.2f} / {five[1]:.2f}",
         five[0] <= 8 and five[1] <= 10.5),
        ("worst family of the five", "at most 14", f"{err(*worst):.2f} ({name(*worst)})", err(*worst) <= 14),
        ("below literal on every family of the five", "every family",
         f"closest: {name(*margin)}, {err(*margin):.2f} against {err(*margin, 'literal'):.2f}",
         err(*margin) < err(*margin, "literal")),
        ("flat-skin false detail, clean / realistic", "at most 0.8", f"{false[0]:.2f} / {false[1]:.2f}",
         max(false) <= 0.8),
        ("flat-floored U against a flat map, clean / realistic", "clearly better (at most 0.9 times)",
         f"{u[0]:.2f} / {u[1]:.2f} times", max(u) <= 0.9),
        ("broad folds against a flat map, clean / realistic", "at most 0.75 times, and below literal",
         f"{folds[0]:.2f} / {folds[1]:.2f} times; {'below' if folds_lit else 'not below'} literal",
         max(folds) <= 0.75 and folds_lit),
    ]  # fmt: skip
    out = ["| figure | target | measured | |", "|---|---|---|---|"]
    return out + [f"| {a} | {b} | {v} | {'met' if ok else '**not met**'} |" for a, b, v, ok in rows]


def _emit(text: str, out: Path | None) -> None:
    """The table printed, and written to ``out`` too (atomically)."""
    print(text)
    if out:
        from validation_page import _atomic_write

        _atomic_write(out, text)


if __name__ == "__main__":
    main()
