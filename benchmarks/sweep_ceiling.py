"""How far the depth sweep's shallowest creases can be read: the default against oracles.

The depth sweep (``benchmarks/ground_truth.py``) reads the mean tilt on crease pixels (true tilt over
3 degrees) against the true one. Its clean 5 degree column misses the README's 25 %. Each row here
gives the default something it cannot know, to see what is left when it has it:

- ``the true darkening as the prior``: the tilt's posterior
  (:func:`wrinkles.acquisition.normals.posterior_ratio`) with each pixel's true darkening
  ``1 - cos(tilt)`` as its prior's mean, in the valleys as detected;
- ``the valleys found where the truth is dark``: every pixel whose true darkening is above
  :data:`ORACLE_FLOOR` faded in and leaning somewhere (the sweep reads the tilt, not where it leans),
  read as the default reads what it has not detected (``acos`` of the ratio kept at 1 or less);
- ``both``: the two at once, the posterior applied on every pixel so found;
- ``fine specular off``: ``pipeline.SPECULAR_FINE_SIGMA = 0`` (the clean pairs have no highlight, so
  the fine specular's factor, kept at 1 or more, only brightens the valleys by its noise);
- ``true tilt through the tilt's blur``: ``acos`` of the true ``cos(tilt)`` blurred as the ratio is
  (:func:`wrinkles.acquisition.valleys.oriented_blur`, the default's crease axis), no photo at all.

    .venv/bin/python benchmarks/sweep_ceiling.py [--slope DEG] [--seeds 100,101] [--realistic]
"""

from __future__ import annotations

import argparse

import numpy as np

from ground_truth import patched, run, tilt
from wrinkles.acquisition import masks, pipeline, valleys
from wrinkles.synthetic import render_pair
from wrinkles.synthetic.suite import sweep_config

ORACLE_FLOOR = 1e-4  # true darkening above this: a crease pixel for the oracle's posterior


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--slope", type=float, default=5.0, help="the creases' walls, degrees (default 5)")
    ap.add_argument("--seeds", default="100,101", help="comma-separated sweep seeds (default: tuning 100,101)")
    ap.add_argument("--realistic", action="store_true", help="the realistic pairs instead of the clean ones")
    args = ap.parse_args()
    try:
        seeds = [int(s) for s in args.seeds.split(",")]
    except ValueError:
        ap.error(f"--seeds: not a list of integers: {args.seeds!r}")
    if not 0 < args.slope < 60:
        ap.error("--slope must be between 0 and 60 degrees")

    seen: dict[str, np.ndarray] = {}
    posterior, fields = pipeline.posterior_ratio, valleys.valley_fields

    def keep_axis(*a, **k):
        out = fields(*a, **k)
        seen["ax"], seen["ay"] = out[0], out[1]
        return out

    def oracles(d: np.ndarray, prior: bool, found: bool) -> dict:
        """The functions patched for one pair of true darkening ``d``: :func:`patched`'s keys."""
        true = d > ORACLE_FLOOR

        def oracle_posterior(rt, noise, where, _prior=None):
            return posterior(rt, noise, where | true if found else where, np.maximum(d, np.float32(1e-5)))

        def found_everywhere(*a, **k):  # faded in, and leaning somewhere (the sweep reads the tilt alone)
            ax, ay, fade, level, dark = fields(*a, **k)
            ax[true & (ax == 0) & (ay == 0)] = 1.0
            return ax, ay, np.maximum(fade, true.astype(np.float32)), level, dark

        return {"valley_fields": found_everywhere if found else keep_axis} | (
            {"pipeline.posterior_ratio": oracle_posterior} if prior else {}
        )

    off = {"pipeline.SPECULAR_FINE_SIGMA": 0.0}
    rows = [  # (label, constants patched, the true darkening as the prior, the valleys found where the truth is)
        ("robust (default)", {}, False, False),
        ("fine specular off", off, False, False),
        ("the true darkening as the prior", {}, True, False),
        ("the valleys found where the truth is dark", {}, False, True),
        ("both", {}, True, True),
        ("both, fine specular off", off, True, True),
    ]
    pairs = [render_pair(sweep_config(args.slope, s, args.realistic)) for s in seeds]
    kind = "realistic" if args.realistic else "clean"
    print(f"{kind} {args.slope:g} degree sweep, seeds {seeds}: mean measured tilt / mean true tilt on crease pixels")
    print(f"{'':<56}" + "".join(f"{s:>8}" for s in seeds) + f"{'mean':>8}")
    blurred = []
    for name, constants, prior, found in rows:
        ratios = []
        for p in pairs:
            d = (1.0 - np.cos(np.radians(p.tilt_deg))).astype(np.float32)
            with patched(constants | oracles(d, prior, found)):
                n = run(p)
            sel = p.crease_pixels(3.0, 16)
            ratios.append(float(tilt(n)[sel].mean() / p.tilt_deg[sel].mean()))
            if len(blurred) < len(pairs):  # (first row: the default's crease axis)
                k = valleys.scale_of(masks.face_span(p.landmarks_neutral))  # as the acquisition's blurs
                b = valleys.oriented_blur(
                    1.0 - d, seen["ax"], seen["ay"], valleys.ALONG_BLUR * k, pipeline.ROBUST_BLUR * k
                )
                t = np.degrees(np.arccos(np.clip(b, 0.0, 1.0)))
                blurred.append(float(t[sel].mean() / p.tilt_deg[sel].mean()))
        print(f"{name:<56}" + "".join(f"{r:>8.3f}" for r in ratios) + f"{np.mean(ratios):>8.3f}", flush=True)
    print(f"{'true tilt through the tilt blur (no photos)':<56}" + "".join(f"{r:>8.3f}" for r in blurred)
          + f"{np.mean(blurred):>8.3f}")  # fmt: skip


if __name__ == "__main__":
    main()
