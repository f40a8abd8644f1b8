"""What a sign read from the photos alone could reach on the second ground truth, and what the slope
is worth (issue 38; ``docs/validation/second-ground-truth.md``, sixth session).

Tuning seeds, per family. The first columns are the default's mean angular error (degrees) on
crease pixels (true tilt over 3 degrees), clean / realistic, beside two oracles, each of which
takes one thing from the truth:

- the default's normals set flat where they lean against the truth, which is what finding the
  reversed leans would be worth;
- the default's tilt with the true azimuth, which is what a perfect sign would be worth with the
  default's tilt.

The last columns need no photo. They solve the creases' height from the clean pair's noise-free
ratio read on the base (``SecondPair.sloped_ratio``), for a flash on the axis:

- ``r = sqrt((1 + |g|^2) / (1 + |g + grad h|^2))``, with ``g`` the slope the creases lie on;
- so ``phi = b + h`` has ``|grad phi|`` known wherever ``g`` is known;
- inside the creases (the true tilt over 0.3 degree, grown 2 px), the valley solution
  ``phi(x) = max_y (b(y) - d(x, y))`` runs from the flat skin around them (8-neighbour geodesic
  distance ``d``, weighted by ``|grad phi|``);
- ``h = min(phi - b, 0)``.

It is given the true slope field, that field's mean over the creases as one uniform slope, no slope,
or the mean turned round. The ratio is the same for ``(h, g)`` and ``(-h, -g)``: the solution is
only as good as the slope it is given.

    .venv/bin/python benchmarks/second_truth_bounds.py [--seeds N] [--out TABLE.md] [--workers 2]
"""

from __future__ import annotations

import argparse
import concurrent.futures as cf
from pathlib import Path

import cv2
import numpy as np

from second_truth import _cartesian, _spherical  # (this folder: run as a script)
from wrinkles.synthetic.second import PROFILES, TUNING_SEEDS, SecondConfig, render_second
from wrinkles.synthetic.second import _normals as normals_of  # (the truth's own: the same differences)

FAMILIES = (*PROFILES, "folds")
SLOPES = ("true field", "its mean", "none", "its mean turned round")
NEIGHBOURS = [(dy, dx, float(np.hypot(dy, dx))) for dy in (-1, 0, 1) for dx in (-1, 0, 1) if dy or dx]


def integrate(p: np.ndarray, q: np.ndarray) -> np.ndarray:
    """The height whose gradient is closest to ``(p, q)`` (image axes, x right, y down), by the
    Fourier transform of its even extension; its mean is 0."""
    h, w = p.shape
    pe = np.block([[p, -p[:, ::-1]], [p[::-1], -p[::-1, ::-1]]])
    qe = np.block([[q, q[:, ::-1]], [-q[::-1], -q[::-1, ::-1]]])
    wy = 2j * np.pi * np.fft.fftfreq(2 * h)[:, None]
    wx = 2j * np.pi * np.fft.fftfreq(2 * w)[None, :]
    den = (wx * np.conj(wx) + wy * np.conj(wy)).real
    den[0, 0] = 1.0
    z = (np.conj(wx) * np.fft.fft2(pe) + np.conj(wy) * np.fft.fft2(qe)) / den
    z[0, 0] = 0.0
    return np.real(np.fft.ifft2(z))[:h, :w]


def valley_height(ratio: np.ndarray, slope: np.ndarray, inside: np.ndarray, iters: int = 600) -> np.ndarray:
    """The creases' height ``h`` (px, at most 0) from ``ratio`` given the ``slope`` they lie on
    (``(H, W, 2)``, normal frame: x right, y up), inside ``inside`` (bool; not on the image's edge)."""
    if not inside.any():
        return np.zeros(ratio.shape)
    gx, gy = slope[..., 0].astype(np.float64), slope[..., 1].astype(np.float64)
    b = integrate(gx, -gy)
    speed = np.sqrt(np.maximum((1 + gx * gx + gy * gy) / np.maximum(ratio, 1e-3) ** 2 - 1, 0.0))
    phi = np.where(inside, -1e9, b)
    for _ in range(iters):
        best = phi.copy()
        for dy, dx, step in NEIGHBOURS:
            there = np.roll(phi, (dy, dx), (0, 1))
            cost = 0.5 * (speed + np.roll(speed, (dy, dx), (0, 1))) * step
            np.maximum(best, there - cost, out=best)
        new = np.where(inside, best, b)
        done = float(np.abs(new - phi)[inside].max()) < 1e-6
        phi = new
        if done:
            break
    return np.minimum(phi - b, 0.0)


def pipeline_rows(family: str, seed: int, realistic: bool) -> dict:
    """One pair through the default: its error, and with each oracle."""
    from wrinkles import acquire
    from wrinkles.synthetic.evaluate import angular_error_deg

    pair = render_second(SecondConfig(family, seed, realistic))
    crease = pair.crease_pixels(3.0, 16)
    n = acquire(pair.neutral, pair.expression, pair.landmarks_neutral, pair.landmarks_expression).normals
    truth = pair.true_normals
    tilt, az = _spherical(n)
    _, true_az = _spherical(truth)
    against = np.cos(az - true_az) < 0
    set_flat = np.where(against[..., None], np.float32([0, 0, 1]), n)

    def err(m):
        return float(angular_error_deg(m, truth)[crease].mean())

    return {"default": err(n), "reversed set flat": err(set_flat), "true azimuth": err(_cartesian(tilt, true_az)),
            "flat map": err(np.broadcast_to(np.float32([0, 0, 1]), n.shape))}  # fmt: skip


def solved_rows(family: str, seed: int) -> dict:
    """One clean pair's noise-free ratio, solved given each slope."""
    from wrinkles.synthetic.evaluate import angular_error_deg

    pair = render_second(SecondConfig(family, seed, False))
    assert pair.base_normals is not None
    crease = pair.crease_pixels(3.0, 16)
    ratio = pair.sloped_ratio().astype(np.float64)
    b = pair.base_normals.astype(np.float64)
    field = -b[..., :2] / b[..., 2:]
    inside = cv2.dilate((pair.tilt_deg > 0.3).astype(np.uint8), np.ones((5, 5), np.uint8)).astype(bool)
    inside[:2], inside[-2:], inside[:, :2], inside[:, -2:] = False, False, False, False
    mean = field[inside].mean(axis=0)
    given = {"true field": field, "its mean": np.broadcast_to(mean, field.shape),
             "none": np.zeros_like(field), "its mean turned round": np.broadcast_to(-mean, field.shape)}  # fmt: skip
    out = {}
    for name, slope in given.items():
        h = valley_height(ratio, np.ascontiguousarray(slope), inside)
        out[name] = float(angular_error_deg(normals_of(h), pair.true_normals)[crease].mean())
    return out


def table(seeds: tuple[int, ...], workers: int) -> str:
    runs = [(f, s, r) for f in FAMILIES for s in seeds for r in (False, True)]
    solves = [(f, s) for f in FAMILIES for s in seeds]
    with cf.ProcessPoolExecutor(workers) as pool:
        piped = dict(zip(runs, pool.map(pipeline_rows, *zip(*runs, strict=True)), strict=True))
        solved = dict(zip(solves, pool.map(solved_rows, *zip(*solves, strict=True)), strict=True))

    def mean(f, key, r=None):
        if r is None:
            return float(np.mean([solved[(f, s)][key] for s in seeds]))
        return float(np.mean([piped[(f, s, r)][key] for s in seeds]))

    piped_keys = ("default", "reversed set flat", "true azimuth")
    lines = [f"Second ground truth, tuning seeds {list(seeds)}: mean angular error (degrees) on crease pixels. "
             "Clean / realistic for the default and its oracles; the noise-free clean ratio solved given a slope.",
             "", "| family | flat map | default | reversed leans set flat (oracle) | default's tilt, true azimuth "
             "(oracle) | " + " | ".join(f"solved, slope: {s}" for s in SLOPES) + " |",
             "|" + "---|" * (5 + len(SLOPES))]  # fmt: skip
    for f in FAMILIES:
        cells = [f"{mean(f, k, False):.2f} / {mean(f, k, True):.2f}" for k in piped_keys]
        cells += [f"{mean(f, s):.2f}" for s in SLOPES]
        lines.append(f"| {f} | {mean(f, 'flat map', False):.2f} | " + " | ".join(cells) + " |")
    folds_flat = mean("folds", "flat map", False)
    lines += ["", f"Issue 38's folds target, 0.75 times a flat map: {0.75 * folds_flat:.2f}."]
    return "\n".join(lines) + "\n"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--seeds", type=int, default=len(TUNING_SEEDS), help="tuning seeds per family (default all 4)")
    ap.add_argument("--out", type=Path, help="also write the table (Markdown) here")
    ap.add_argument("--workers", type=int, default=2)
    args = ap.parse_args()
    if not 1 <= args.seeds <= len(TUNING_SEEDS):
        ap.error(f"--seeds must be 1 to {len(TUNING_SEEDS)}")
    text = table(TUNING_SEEDS[: args.seeds], args.workers)
    print(text)
    if args.out:
        from validation_page import _atomic_write

        _atomic_write(args.out, text)


if __name__ == "__main__":
    main()
