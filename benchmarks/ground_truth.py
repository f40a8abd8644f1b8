"""Angular error of the acquisition on the project's ground-truth pairs, and the blur sweep.

Prints the mean angular error (degrees) on crease pixels (true tilt > 3 deg) and on flat pixels,
for the robust default and the literal section 3.1, on clean flash pairs and on realistic ones
(JPEG 4:2:0 q90, sensor noise, exposure 0.82, flash 3 deg off axis, specular). The defaults in
wrinkles/acquisition/pipeline.py were chosen from this sweep.

    .venv/bin/python benchmarks/ground_truth.py [--seeds 5]
"""

from __future__ import annotations

import argparse
from dataclasses import replace

import numpy as np

from wrinkles import acquire
from wrinkles.synthetic import CLEAN, REALISTIC, render_pair
from wrinkles.synthetic.evaluate import angular_error_deg, crease_error


def flat_error(pair, normals, border=40):
    flat = pair.tilt_deg < 0.5
    flat[:border], flat[-border:], flat[:, :border], flat[:, -border:] = False, False, False, False
    return float(angular_error_deg(normals, pair.true_normals)[flat].mean())


def score(pairs, **kw):
    ce, fe = [], []
    for p in pairs:
        n = acquire(p.neutral, p.expression, p.landmarks_neutral, p.landmarks_expression, **kw).normals
        ce.append(crease_error(p, n))
        fe.append(flat_error(p, n))
    return float(np.mean(ce)), float(np.mean(fe))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, default=5)
    args = ap.parse_args()
    # seeds 100+ are not the ones the tests use
    sets = {
        "clean": [render_pair(replace(CLEAN, seed=100 + s)) for s in range(args.seeds)],
        "realistic": [render_pair(replace(REALISTIC, seed=100 + s)) for s in range(args.seeds)],
    }
    print(f"{args.seeds} pairs of 512x384 per set; mean angular error in degrees (crease pixels / flat pixels)")
    print(f"{'method':<34}{'clean':>16}{'realistic':>18}")
    rows = [("robust (default)", {}), ("literal section 3.1", {"method": "literal"})]
    rows += [("robust, no specular removal", {"specular": False}), ("robust, no shading flattening", {"flatten": 0})]
    rows += [("robust, azimuth from the tilt ratio", {"direction_blur": 0})]
    rows += [(f"robust, blur {b}", {"blur": b}) for b in (0.5, 1.0, 2.0, 3.0)]
    rows += [(f"literal, blur {b}", {"method": "literal", "blur": b}) for b in (0.5, 2.0, 3.0)]
    for name, kw in rows:
        c, r = score(sets["clean"], **kw), score(sets["realistic"], **kw)
        print(f"{name:<34}{c[0]:>8.2f} / {c[1]:<5.2f}{r[0]:>10.2f} / {r[1]:<5.2f}")


if __name__ == "__main__":
    main()
