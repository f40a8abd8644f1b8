"""How far the depth sweep's shallowest creases can be read: the default against oracles.

The depth sweep (``benchmarks/ground_truth.py``) reads the mean tilt on crease pixels (true tilt over
3 degrees) against the true one. Its clean 5 degree column was the last to reach docs/validation.md's 25 %. Each row here
gives the default something it cannot know, to see what is left when it has it:

- ``the true darkening as the prior``: the tilt's posterior
  (:func:`wrinkles.acquisition.normals.posterior_ratio`) with each pixel's true darkening
  ``1 - cos(tilt)`` as its prior's mean, in the valleys as detected;
- ``the valleys found where the truth is dark``: every pixel whose true darkening is above
  :data:`ORACLE_FLOOR` faded in and leaning somewhere (the sweep reads the tilt, not where it leans),
  read as the default reads what it has not detected (``acos`` of the ratio kept at 1 or less);
- ``both``: the two at once, the posterior applied on every pixel so found;
- ``fine specular off``: ``RobustParams.specular_fine_sigma = 0`` (the clean pairs have no highlight, so
  the fine specular's factor, kept at 1 or more, only brightens the valleys by its noise);
- ``the true crease axis``: the structure tensor of the true normals (:data:`TRUE_AXIS_SCALE`) in place
  of the ratio's (:func:`wrinkles.acquisition.valleys.crease_axis`), for the detection's smoothing,
  the sign and the tilt's blur;
- ``true tilt through the tilt's blur``: ``acos`` of the true ``cos(tilt)`` blurred as the ratio is
  (:func:`wrinkles.acquisition.oriented.oriented_blur`, the default's crease axis), no photo at all.

Then the default on the same pairs rendered without what makes a shallow crease hard to read: the
head motion between the shots (the photos on the same pixels, so that their 8-bit rounding and
texture cancel in the ratio instead of leaving the registration's resampling noise), the skin's
undulation (whose slope lightens one wall of a shallow crease), or both.

    .venv/bin/python benchmarks/sweep_ceiling.py [--slope DEG] [--seeds 100,101] [--realistic]
"""

from __future__ import annotations

import argparse
from contextlib import contextmanager
from dataclasses import replace

import numpy as np

from ground_truth import run, tilt
from wrinkles import AcquisitionOptions
from wrinkles.acquisition import RobustParams, masks, robust, valleys
from wrinkles.acquisition.multiscale import scale_of
from wrinkles.acquisition.oriented import oriented_blur
from wrinkles.synthetic import render_pair
from wrinkles.synthetic.suite import sweep_config

ORACLE_FLOOR = 1e-4  # true darkening above this: a crease pixel for the oracle's posterior
TRUE_AXIS_SCALE = 2.0  # sigma (px) of the true normals' structure tensor for the true crease axis
STILL = {"rotation_deg": 0.0, "scale": 1.0, "shift": (0.0, 0.0), "wobble": 0.0}  # no head motion


@contextmanager
def oracle_functions(functions: dict):
    """Replace functions of the acquisition by oracles for a block: ``{"valleys.name": f}`` or
    ``{"robust.name": f}`` (the module whose global the pipeline calls)."""
    modules = {"valleys": valleys, "robust": robust}
    where = [(modules[k.split(".")[0]], k.split(".")[1]) for k in functions]
    old = [getattr(m, k) for m, k in where]
    for (m, k), f in zip(where, functions.values(), strict=True):
        setattr(m, k, f)
    try:
        yield
    finally:
        for (m, k), f in zip(where, old, strict=True):
            setattr(m, k, f)


def true_axis(normals: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Unit vectors across the true creases: the leading eigenvector of the true normals' ``(n_x, n_y)``
    structure tensor over :data:`TRUE_AXIS_SCALE` (:func:`wrinkles.acquisition.valleys.leading_axis`)."""
    nx, ny = (np.ascontiguousarray(normals[..., i], dtype=np.float32) for i in (0, 1))
    b = valleys.blur
    return valleys.leading_axis(b(nx * nx, TRUE_AXIS_SCALE), b(nx * ny, TRUE_AXIS_SCALE), b(ny * ny, TRUE_AXIS_SCALE))


def ratio_of(p, normals) -> float:
    """Mean measured tilt over mean true tilt on the sweep's crease pixels."""
    sel = p.crease_pixels(3.0, 16)
    return float(tilt(normals)[sel].mean() / p.tilt_deg[sel].mean())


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
    posterior, fields, valleys_axis = robust.posterior_ratio, valleys.valley_fields, valleys.crease_axis

    def keep_axis(*a, **k):
        out = fields(*a, **k)
        seen["ax"], seen["ay"] = out[0], out[1]
        return out

    def oracles(d: np.ndarray, prior: bool, found: bool, axis=None) -> dict:
        """The oracles for one pair of true darkening ``d`` (``axis``: the true crease axis, or
        None): :func:`oracle_functions`' keys."""
        true = d > ORACLE_FLOOR

        def oracle_posterior(rt, noise, where, _prior=None):
            return posterior(rt, noise, where | true if found else where, np.maximum(d, np.float32(1e-5)))

        def found_everywhere(*a, **k):  # faded in, and leaning somewhere (the sweep reads the tilt alone)
            out = fields(*a, **k)
            out.ax[true & (out.ax == 0) & (out.ay == 0)] = 1.0
            return out._replace(fade=np.maximum(out.fade, true.astype(np.float32)))

        def given_axis(ratio, **k):  # (at the pair's own size: the sweep's faces are the reference's)
            return axis if axis is not None and ratio.shape == axis[0].shape else valleys_axis(ratio, **k)

        return (
            {"valleys.valley_fields": found_everywhere if found else keep_axis}
            | ({"robust.posterior_ratio": oracle_posterior} if prior else {})
            | ({"valleys.crease_axis": given_axis} if axis is not None else {})
        )

    off = {"specular_fine_sigma": 0.0}
    rows = [  # (label, robust tuning changed, the true darkening as the prior, the valleys found where the
        # truth is, the true crease axis)
        ("robust (default)", {}, False, False, False),
        ("fine specular off", off, False, False, False),
        ("the true darkening as the prior", {}, True, False, False),
        ("the valleys found where the truth is dark", {}, False, True, False),
        ("both", {}, True, True, False),
        ("both, fine specular off", off, True, True, False),
        ("the true crease axis", {}, False, False, True),
    ]
    pairs = [render_pair(sweep_config(args.slope, s, args.realistic)) for s in seeds]
    kind = "realistic" if args.realistic else "clean"
    print(f"{kind} {args.slope:g} degree sweep, seeds {seeds}: mean measured tilt / mean true tilt on crease pixels")
    print(f"{'':<56}" + "".join(f"{s:>8}" for s in seeds) + f"{'mean':>8}")
    blurred = []
    for name, tuning, prior, found, axis in rows:
        ratios = []
        opts = AcquisitionOptions(robust=replace(RobustParams(), **tuning))
        for p in pairs:
            d = (1.0 - np.cos(np.radians(p.tilt_deg))).astype(np.float32)
            with oracle_functions(oracles(d, prior, found, true_axis(p.true_normals) if axis else None)):
                n = run(p, options=opts)
            sel = p.crease_pixels(3.0, 16)
            ratios.append(ratio_of(p, n))
            if len(blurred) < len(pairs):  # (first row: the default's crease axis)
                dp = RobustParams()
                k = scale_of(masks.face_span(p.landmarks_neutral), dp)  # as the acquisition's blurs
                b = oriented_blur(
                    1.0 - d, seen["ax"], seen["ay"], dp.along_blur * k, dp.tilt_blur * k, orientations=dp.orientations
                )
                t = np.degrees(np.arccos(np.clip(b, 0.0, 1.0)))
                blurred.append(float(t[sel].mean() / p.tilt_deg[sel].mean()))
        print(f"{name:<56}" + "".join(f"{r:>8.3f}" for r in ratios) + f"{np.mean(ratios):>8.3f}", flush=True)
    print(f"{'true tilt through the tilt blur (no photos)':<56}" + "".join(f"{r:>8.3f}" for r in blurred)
          + f"{np.mean(blurred):>8.3f}")  # fmt: skip
    print("the default on the pairs rendered without:")
    renders = [  # (label, the sweep config's fields changed)
        ("the head motion (the photos on the same pixels)", STILL),
        ("the skin's undulation", {"undulation": 0.0}),
        ("either", STILL | {"undulation": 0.0}),
    ]
    for name, fields_changed in renders:
        ratios = []
        for s in seeds:
            p = render_pair(replace(sweep_config(args.slope, s, args.realistic), **fields_changed))
            ratios.append(ratio_of(p, run(p)))
        print(f"{name:<56}" + "".join(f"{r:>8.3f}" for r in ratios) + f"{np.mean(ratios):>8.3f}", flush=True)


if __name__ == "__main__":
    main()
