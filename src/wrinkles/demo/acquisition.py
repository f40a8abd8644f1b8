"""Acquisition demo: a rendered flash pair with known creases, acquired like a user's photos."""

from __future__ import annotations

import json
from dataclasses import replace
from pathlib import Path
from typing import Callable

from ..acquisition import acquire
from ..acquisition.preview import normals_picture
from ..io import atomic_write_bytes, write_landmarks, write_png
from ..synthetic import REALISTIC, render_pair
from ..synthetic.evaluate import crease_error

DEMO_SIZE = (768, 1024)  # (H, W)


def build_acquisition_demo(out: Path, progress: Callable[[str], None] = print, size=DEMO_SIZE) -> dict:
    """Write the demo pair, run ``wrinkles acquire`` on it, and score it against the truth."""
    from ..cli import main as cli_main

    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    progress(f"rendering a {size[1]}x{size[0]} flash photo pair with known creases")
    pair = render_pair(replace(REALISTIC, height=size[0], width=size[1], n_creases=7, seed=7))
    atomic_write_bytes(out / "neutral.jpg", pair.jpeg_neutral)
    atomic_write_bytes(out / "expression.jpg", pair.jpeg_expression)
    write_landmarks(out / "landmarks-neutral.json", pair.landmarks_neutral, image_size=(size[1], size[0]))
    write_landmarks(out / "landmarks-expression.json", pair.landmarks_expression, image_size=(size[1], size[0]))
    write_png(out / "true-normal-map.png", normals_picture(pair.true_normals))

    progress("wrinkles acquire neutral.jpg expression.jpg ... -o normal-map.png --intermediates .")
    rc = cli_main(
        [
            "acquire",
            str(out / "neutral.jpg"),
            str(out / "expression.jpg"),
            "--landmarks-neutral",
            str(out / "landmarks-neutral.json"),
            "--landmarks-expression",
            str(out / "landmarks-expression.json"),
            "-o",
            str(out / "normal-map.png"),
            "--intermediates",
            str(out),
        ]
    )
    if rc != 0:
        raise RuntimeError(f"wrinkles acquire failed on the demo pair (exit {rc})")

    scores = {}
    for method in ("robust", "literal"):
        res = acquire(
            out / "neutral.jpg",
            out / "expression.jpg",
            out / "landmarks-neutral.json",
            out / "landmarks-expression.json",
            method=method,
        )
        scores[method] = round(crease_error(pair, res.normals), 2)
    summary = {
        "mean_angular_error_on_crease_pixels_deg": scores,
        "crease_pixels": int(pair.crease_pixels(3.0, 16).sum()),
    }
    atomic_write_bytes(out / "ground-truth.json", (json.dumps(summary, indent=2) + "\n").encode())
    progress(f"mean angular error on crease pixels: robust {scores['robust']} deg, literal {scores['literal']} deg")
    return summary
