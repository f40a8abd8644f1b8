"""The picture of three.js drawing a character with its wrinkles, for docs/guide/three.md.

    .venv/bin/python tools/three_picture.py [GLB] [--expression NAME] [-o docs/three-rocketbox.png]

GLB: a glb ``wrinkles export`` wrote (default ``demo-out/real/rb-smile.glb``, which ``make demo``
writes). Drawn by ``js/examples/basic.html`` in headless Chromium with the desktop renderer's face
framing: the expression without wrinkles, with them, and the influence view, side by side.
"""

from __future__ import annotations

import argparse
import json
import shutil
import sys
import tempfile
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests"))


def face_camera(glb: Path, zoom: float = 1.6) -> str:
    """``wrinkles render --frame face --zoom Z``'s camera, as the example page takes it."""
    from wrinkles.render.camera import frame_points
    from wrinkles.render.scene import focus_points
    from wrinkles.rig import WrinkleRig, load_character
    from wrinkles.rig.export import poses_from_extras

    ch = load_character(glb)
    pts = focus_points(ch, WrinkleRig.build(ch, poses_from_extras(ch)))
    front = pts[pts[:, 2] >= (pts[:, 2].min() + pts[:, 2].max()) / 2]
    cam = frame_points(front if len(front) > 10 else pts, 1.0, 0.0, margin=1.15 / zoom)
    return json.dumps({"view": cam.view.T.reshape(-1).tolist(), "proj": cam.proj.T.reshape(-1).tolist()})


def main() -> None:
    """Draw the three panels and write the picture."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("glb", nargs="?", type=Path, default=ROOT / "demo-out" / "real" / "rb-smile.glb")
    ap.add_argument("--expression", default="smile")
    ap.add_argument("-o", "--output", type=Path, default=ROOT / "docs" / "three-rocketbox.png")
    args = ap.parse_args()
    if not args.glb.exists():
        ap.error(f"{args.glb} is missing (make demo writes it)")
    from helpers import chromium, page_states, serve
    from wrinkles.acquisition.preview import side_by_side
    from wrinkles.io import write_png

    d = Path(tempfile.mkdtemp(prefix="wrinkles-three-picture-"))
    shutil.copy(args.glb, d / "c.glb")
    e = args.expression
    states = [{"expression": e, "enabled": False}, {"expression": e}, {"expression": e, "view": "influence"}]
    with chromium() as browser, serve(d) as base:
        images, logs, facts = page_states(browser, base, "c.glb", face_camera(d / "c.glb"), states, size=512)
    if facts["error"] or logs:
        sys.exit(f"the page said: {facts['error'] or logs}")
    labels = [f"three.js: {e}", f"{e} + wrinkles", "influence"]
    write_png(args.output, side_by_side([(t, i.astype(np.uint8)) for t, i in zip(labels, images, strict=True)], 384))
    print(f"wrote {args.output}")


if __name__ == "__main__":
    main()
