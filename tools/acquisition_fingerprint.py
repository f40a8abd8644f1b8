"""A bitwise fingerprint of the acquisition's outputs, to show a refactor changes nothing.

For every family of the ground-truth suite (clean and realistic, two tuning seeds and one held-out
seed), two depth-sweep pairs, and the options that take other paths (literal, no specular, no
flattening, one scale, given base normals, --refine), the SHA-1 of the normals, the ratio and the
mask; then pairs enlarged three times (read reduced: the multiscale path) and grey photos.

    .venv/bin/python tools/acquisition_fingerprint.py OUT.json            # measure
    .venv/bin/python tools/acquisition_fingerprint.py --compare A.json B.json

Run it on the code before (``git worktree add /tmp/before HEAD~1``, then ``PYTHONPATH=/tmp/before/src``)
and after, and compare: every case must be the same to the bit.
"""

from __future__ import annotations

import argparse
import hashlib
import json
import sys
from pathlib import Path

import numpy as np


def digest(a: np.ndarray) -> str:
    """The first 16 hex digits of the SHA-1 of an array's bytes."""
    return hashlib.sha1(np.ascontiguousarray(a).tobytes()).hexdigest()[:16]


VARIANTS = {
    "default": {},
    "literal": {"method": "literal"},
    "nospec": {"specular": False},
    "noflat": {"flatten": 0},
    "onescale": {"direction_blur": 0.0},
    "base": {"base": "pair"},
    "refine": {"refine": True},
}
ONE_SEED = ("refine", "onescale", "noflat")  # the slower or rarer paths: on the first tuning seed only


def cases():
    """``(name, config)`` of every pair measured."""
    from wrinkles.synthetic.suite import FAMILIES, HELD_OUT_SEEDS, TUNING_SEEDS, family_config, sweep_config

    out = []
    for f in [*FAMILIES, "flat"]:
        for r in (False, True):
            for s in (TUNING_SEEDS[0], TUNING_SEEDS[1], HELD_OUT_SEEDS[0]):
                out.append((f"{f}-{r}-{s}", family_config(f, s, r)))
    for deg in (5, 20):
        for r in (False, True):
            out.append((f"sweep{deg}-{r}", sweep_config(deg, TUNING_SEEDS[0], r)))
    return out


def measure(path: Path) -> None:
    """Write every case's digests to ``path`` (JSON), a line of progress each."""
    import cv2

    from wrinkles import acquire
    from wrinkles.synthetic import render_pair
    from wrinkles.synthetic.suite import TUNING_SEEDS

    out: dict[str, list] = {}
    all_cases = cases()
    for name, cfg in all_cases:
        p = render_pair(cfg)
        for v, kw in VARIANTS.items():
            if v in ONE_SEED and not name.endswith(str(TUNING_SEEDS[0])):
                continue
            kw = {"base": p.base_normals} if kw.get("base") == "pair" else kw
            res = acquire(p.neutral, p.expression, p.landmarks_neutral, p.landmarks_expression, **kw)
            out[f"{name}/{v}"] = [digest(res.normals), digest(res.ratio), digest(res.mask)]
        print(name, out[f"{name}/default"][0], flush=True)
    for name, cfg in all_cases[:2] + all_cases[3:5]:
        p = render_pair(cfg)
        big = [
            cv2.resize(x, (x.shape[1] * 3, x.shape[0] * 3), interpolation=cv2.INTER_CUBIC)
            for x in (p.neutral, p.expression)
        ]
        lm = [(q + 0.5) * 3 - 0.5 for q in (p.landmarks_neutral, p.landmarks_expression)]
        res = acquire(big[0], big[1], lm[0], lm[1])
        out[f"{name}/big3"] = [
            digest(res.normals),
            digest(res.ratio),
            digest(res.mask),
            res.report["parameters"]["work_factor"],
        ]
        grey = [x.mean(axis=2).astype(x.dtype) for x in (p.neutral, p.expression)]
        res = acquire(grey[0], grey[1], p.landmarks_neutral, p.landmarks_expression)
        out[f"{name}/grey"] = [digest(res.normals), digest(res.ratio), digest(res.mask)]
        print(name, "enlarged and grey", flush=True)
    tmp = path.with_suffix(".tmp")
    tmp.write_text(json.dumps(out, indent=0, sort_keys=True))
    tmp.replace(path)


def compare(a: Path, b: Path) -> int:
    """0 when both files hold the same cases with the same digests; 1, with the cases that differ."""
    x, y = json.loads(a.read_text()), json.loads(b.read_text())
    differ = sorted(k for k in set(x) | set(y) if x.get(k) != y.get(k))
    print(f"{len(x)} and {len(y)} cases; {len(differ)} differ" + (f": {', '.join(differ[:20])}" if differ else ""))
    return 1 if differ else 0


def main() -> None:
    """Measure, or compare two measurements."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("out", nargs="?", type=Path, help="the JSON file to write")
    ap.add_argument("--compare", nargs=2, type=Path, metavar=("A.json", "B.json"), help="compare two measurements")
    args = ap.parse_args()
    if args.compare:
        sys.exit(compare(*args.compare))
    if args.out is None:
        ap.error("give OUT.json, or --compare A.json B.json")
    measure(args.out)


if __name__ == "__main__":
    main()
