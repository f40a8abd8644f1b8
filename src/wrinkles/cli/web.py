"""``wrinkles web``: one self-contained HTML page that shows a character's wrinkles in a browser."""

from __future__ import annotations

import argparse
import sys

from ..errors import WrinklesError
from .common import Progress, add_character_args, add_rig_args

HELP = "write one self-contained HTML page (WebGL2) where the character's wrinkles move under sliders"
DESCRIPTION = """\
Writes one HTML file that works from disk, offline, with no server: the glb (with --poses: the glb
`wrinkles export` would write), three.js and the wrinkles-three module (js/, the one JavaScript
implementation of Eq. 4-8) inlined, the camera framing the head as `wrinkles render` does. One
slider per expression (several can mix), wrinkles on/off, the views, the blend, orbit with the
mouse, frames per second. URL parameters set the state, e.g.
VIEWER.html?expression=smile&strength=0.5&view=influence.
"""


def add_parser(sub) -> None:
    """Register ``wrinkles web``."""
    p = sub.add_parser("web", help=HELP, description=DESCRIPTION, formatter_class=argparse.RawDescriptionHelpFormatter,
                       epilog="example:\n  wrinkles web rb-smile.glb -o viewer.html\n"
                              "  chromium 'viewer.html?expression=smile&wrinkles=1'\n")  # fmt: skip
    add_character_args(p, "a skinned .glb or .gltf with UVs (an exported glb carries its poses)")
    add_rig_args(p)
    p.add_argument("--title", metavar="TEXT", help="the page's title (default: the character's file name)")
    p.add_argument("-o", "--output", required=True, metavar="VIEWER.html", help="the page to write")
    p.add_argument("-q", "--quiet", action="store_true", help="no progress lines")
    p.set_defaults(run=run)


def _glb_bytes(args, character, poses, rig) -> bytes:
    """The glb the page carries: the file itself when it is a glb that carries its poses, else the one
    ``wrinkles export`` writes."""
    from pathlib import Path

    from ..rig.export import export_glb

    path = Path(args.character)
    if not args.poses and path.suffix.lower() == ".glb":
        return path.read_bytes()
    maps = [r.image if r.image is not None else Path(r.wrinkle_map).read_bytes() for r in poses.reference_poses]
    return export_glb(path, poses, rig, args.curve or "theta", maps)


def run(args) -> int:
    """Build the page and write it atomically."""
    from pathlib import Path

    from ..io import atomic_write_bytes, check_output_path
    from ..web import page_config, viewer_html
    from .render import load_scene

    out = check_output_path(args.output, extensions=[".html", ".htm"], inputs=[args.character, args.poses])
    say = Progress("web", args.quiet)
    character, poses, rig, maps, _curve = load_scene(args)
    if not poses.reference_poses:
        raise WrinklesError("the poses have no reference poses with wrinkle maps: nothing would wrinkle")
    for name in poses.expressions:  # (every expression must resolve: the glb carries them)
        poses.expression(name).resolve(character, f"expression {name!r}")
    say(f"preparing {len(character.primitives)} meshes, {len(maps)} wrinkle maps, {len(poses.expressions)} expressions")
    config, notes = page_config(character, rig, mode=args.mode)
    for note in dict.fromkeys(notes):
        print(f"wrinkles web: warning: {note}", file=sys.stderr)
    glb = _glb_bytes(args, character, poses, rig)
    page = viewer_html(
        config, glb, args.title or Path(args.character).name, Path(args.character).with_suffix(".glb").name
    )
    atomic_write_bytes(out, page.encode("utf-8"))
    say(f"wrote {out} ({len(page) / 1e6:.1f} MB); open it in a browser with WebGL2")
    return 0
