"""Acquisition demo: a rendered flash pair with known creases, acquired like a user's photos."""

from __future__ import annotations

import json
from collections.abc import Callable
from dataclasses import replace
from pathlib import Path

from ..acquisition import acquire
from ..acquisition.outputs import write_intermediates, write_map
from ..acquisition.preview import normals_picture
from ..choices import ACQUISITION_METHODS
from ..io import atomic_write_bytes, write_landmarks, write_png
from ..synthetic import REALISTIC, render_pair
from ..synthetic.evaluate import crease_error

DEMO_SIZE = (768, 1024)  # (H, W)


def build_acquisition_demo(out: Path, progress: Callable[[str], None] = print, size=DEMO_SIZE) -> dict:
    """Write the demo pair, acquire it as ``wrinkles acquire`` would, and score it against the truth.

    Parameters
    ----------
    out : Path
        The folder to write (the photos, their landmarks, the map, the intermediates, the truth).
    progress : callable
        Called with a line as each step starts.
    size : (int, int)
        The photos' ``(W, H)``.

    Returns
    -------
    dict
        What ``ground-truth.json`` holds: the measured angular errors.
    """
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    progress(f"rendering a {size[1]}x{size[0]} flash photo pair with known creases")
    pair = render_pair(replace(REALISTIC, height=size[0], width=size[1], n_creases=7, seed=7))
    assert pair.jpeg_neutral is not None and pair.jpeg_expression is not None  # the realistic mode encodes JPEG
    atomic_write_bytes(out / "neutral.jpg", pair.jpeg_neutral)
    atomic_write_bytes(out / "expression.jpg", pair.jpeg_expression)
    image_size = (size[1], size[0])
    write_landmarks(out / "landmarks-neutral.json", pair.landmarks_neutral, image_size=image_size)
    write_landmarks(out / "landmarks-expression.json", pair.landmarks_expression, image_size=image_size)
    write_png(out / "true-normal-map.png", normals_picture(pair.true_normals))

    photos = (out / "neutral.jpg", out / "expression.jpg")
    landmarks = (out / "landmarks-neutral.json", out / "landmarks-expression.json")
    scores = {}
    for method in ACQUISITION_METHODS:
        progress(f"acquiring neutral.jpg expression.jpg ({method})")
        res = acquire(*photos, *landmarks, method=method)
        scores[method] = round(crease_error(pair, res.normals), 2)
        if method == "robust":  # the default: what `wrinkles acquire ... --intermediates .` writes
            write_map(out / "normal-map.png", res)
            write_intermediates(out, res, *photos)
    summary = {
        "mean_angular_error_on_crease_pixels_deg": scores,
        "crease_pixels": int(pair.crease_pixels(3.0, 16).sum()),
    }
    atomic_write_bytes(out / "ground-truth.json", (json.dumps(summary, indent=2) + "\n").encode())
    progress(f"mean angular error on crease pixels: robust {scores['robust']} deg, literal {scores['literal']} deg")
    return summary
