"""``wrinkles uv-landmarks``: a character's face-mesh landmarks in UV space, from a render of it."""

from __future__ import annotations

import argparse
import json
import sys

from ..errors import WrinklesError
from .common import ALLOW_OUTSIDE_HELP, Progress

HELP = "find a character's 478 face-mesh landmarks in its UV space (render, detect, back-project)"
DESCRIPTION = """\
Render the character's rest pose from the front (framing the head) with the project's renderer,
detect MediaPipe's 478 face-mesh landmarks on the render, and back-project each onto the visible
triangle under it (an ID buffer), reading its UV and its rest-pose position. Writes
{"scheme": "mediapipe-478", "uv": [[u, v] or null, ...], "position": [[x, y, z] or null, ...]}:
uv in glTF texture coordinates (origin at the top-left), position in model space, null where a
landmark falls off the mesh or is hidden. A character without a real texture (all 4x4 or smaller)
is rendered in a plain skin colour. No skeleton is needed.
"""


def add_parser(sub) -> None:
    """Register ``wrinkles uv-landmarks``."""
    p = sub.add_parser(
        "uv-landmarks", help=HELP, description=DESCRIPTION, formatter_class=argparse.RawDescriptionHelpFormatter,
        epilog="example:\n  wrinkles uv-landmarks face.glb -o face-uv.json --preview face-uv.png\n",
    )  # fmt: skip
    p.add_argument("character", metavar="CHARACTER", help="a .glb or .gltf with UVs")
    p.add_argument("-o", "--output", required=True, metavar="UVLM.json", help="the UV landmarks to write")
    p.add_argument("--preview", metavar="P.png", help="the points on the render and on the UV layout")
    p.add_argument(
        "--yaw", type=float, default=0.0, metavar="DEG", help="turn the camera (default 0: the character's +Z)"
    )
    p.add_argument("--size", type=int, default=1024, metavar="N", help="the render's size (default 1024)")
    p.add_argument("--allow-outside-uris", action="store_true", help=ALLOW_OUTSIDE_HELP)
    p.add_argument("-q", "--quiet", action="store_true", help="no progress lines")
    p.set_defaults(run=run)


def run(args) -> int:
    """Find the landmarks, write the JSON and the preview."""
    import numpy as np

    from ..io import atomic_write_bytes, check_output_path, write_png
    from ..render import offscreen_context
    from ..render.uvlandmarks import find_uv_landmarks
    from ..rig import load_character

    out = check_output_path(args.output, extensions=[".json"], inputs=[args.character])
    prev = (
        check_output_path(args.preview, extensions=[".png"], inputs=[args.character, args.output], what="preview")
        if args.preview
        else None
    )
    if not 256 <= args.size <= 4096:
        raise WrinklesError("--size takes 256 to 4096")
    say = Progress("uv-landmarks", args.quiet)
    character = load_character(args.character, args.allow_outside_uris, static_meshes=True)
    if not character.primitives:
        raise WrinklesError(f"{args.character!r} has no mesh to render")
    say(f"rendering {args.character} from the front and detecting the face mesh")
    ctx = offscreen_context()
    try:
        res = find_uv_landmarks(ctx, character, args.size, args.yaw)
    finally:
        ctx.release()
    if res.plain:
        print(f"wrinkles uv-landmarks: note: {args.character} has no real texture (all 4x4 or smaller); "
              "rendered in a plain skin colour for the face detector", file=sys.stderr)  # fmt: skip
    ok = np.isfinite(res.uv).all(axis=1)
    doc = {
        "scheme": "mediapipe-478",
        "uv": [[round(float(u), 7), round(float(v), 7)] if k else None for (u, v), k in zip(res.uv, ok, strict=True)],
        "position": [[round(float(c), 7) for c in p] if k else None for p, k in zip(res.position, ok, strict=True)],
    }
    atomic_write_bytes(out, (json.dumps(doc) + "\n").encode())
    if prev is not None:
        write_png(prev, _preview(res, character))
    say(f"wrote {out}: {int(ok.sum())} of {len(ok)} landmarks on the mesh")
    return 0


def _preview(res, character):
    import cv2
    import numpy as np

    from ..acquisition.preview import side_by_side

    left = res.image.copy()
    for x, y in res.points:
        cv2.circle(left, (round(float(x)), round(float(y))), 2, (255, 220, 0), -1, cv2.LINE_AA)
    n = 1024
    right = np.full((n, n, 3), 40, np.uint8)
    for p in character.primitives:
        if p.uvs is not None and len(p.triangles):
            px = np.round((p.uvs * n - 0.5) * 16).astype(np.int32)
            cv2.polylines(right, list(px[p.triangles]), True, (110, 110, 110), 1, cv2.LINE_AA, shift=4)
    for u, v in res.uv[np.isfinite(res.uv).all(axis=1)]:
        cv2.circle(right, (round(float(u * n - 0.5)), round(float(v * n - 0.5))), 3, (255, 220, 0), -1, cv2.LINE_AA)
    return side_by_side([("render, detected landmarks", left), ("UV layout, landmarks", right)], height=720)
