"""``wrinkles export``: one glb that carries the character, its wrinkle maps and its poses."""

from __future__ import annotations

import argparse

from .. import choices
from ..errors import WrinklesError
from .common import Progress

HELP = "write one glb with the wrinkle maps embedded and the poses in extras.wrinkles (any glTF viewer plays the expressions)"
DESCRIPTION = """\
The character's glb with its reference poses' wrinkle maps embedded as images, and the reference
poses, expressions, head bone, bone-position mode and curve in extras.wrinkles of the glTF root
(schema in docs/guide/export.md; bones by node index and name). Each expression is also a glTF animation,
rest -> expression -> rest over 1 s. Unused joint slots (weight 0) are zeroed. `info`,
`coefficients`, `render` and `view` read the result alone, with no --poses.
"""


def add_parser(sub) -> None:
    """Register ``wrinkles export``."""
    p = sub.add_parser("export", help=HELP, description=DESCRIPTION, formatter_class=argparse.RawDescriptionHelpFormatter,
                       epilog="example:\n  wrinkles export face.glb --poses poses.json -o face-wrinkles.glb\n")  # fmt: skip
    p.add_argument("character", metavar="CHARACTER", help="a skinned .glb or .gltf")
    p.add_argument("--poses", required=True, metavar="POSES", help="the poses file with the wrinkle maps")
    p.add_argument("--curve", default="theta", metavar="NAME|FILE", help="the curve to carry (default theta, Eq. 6)")
    p.add_argument(
        "--head-bone", metavar="NAME", help="bone whose frame positions are taken in (default: found by name)"
    )
    p.add_argument(
        "--bone-position", choices=choices.BONE_POSITIONS, help="a bone's position: joint origin (paper) or tail"
    )
    p.add_argument("--base-color", metavar="IMG", help="a PNG or JPEG to replace every material's base colour texture")
    p.add_argument("--normal-map", metavar="IMG", help="a PNG to replace every material's neutral normal map")
    p.add_argument("-o", "--output", required=True, metavar="OUT.glb", help="the glb to write")
    p.add_argument("-q", "--quiet", action="store_true", help="no progress lines")
    p.set_defaults(run=run)


def _warn_placeholders(character) -> None:
    import sys

    from ..io.images import open_image

    for i, t in enumerate(character.textures):
        im = open_image(t.data, "texture", decode=False)
        if max(im.width, im.height) <= 4:
            print(f"wrinkles export: warning: texture {i} is a {im.width}x{im.height} placeholder; renderers will show "
                  "a flat colour (give --base-color and --normal-map to replace the textures)", file=sys.stderr)  # fmt: skip


def run(args) -> int:
    """Build the glb and write it atomically."""
    from pathlib import Path

    from ..animate import load_curve
    from ..io import atomic_write_bytes, check_output_path, read_image
    from ..rig import WrinkleRig, load_character, load_poses
    from ..rig.export import export_glb

    out = check_output_path(
        args.output, extensions=[".glb"], inputs=[args.character, args.poses, args.base_color, args.normal_map]
    )
    say = Progress("export", args.quiet)
    load_curve(args.curve)  # checked now
    character = load_character(args.character).require_skin()
    poses = load_poses(args.poses)
    if not poses.reference_poses:
        raise WrinklesError(f"poses file {args.poses!r} has no reference poses with wrinkle maps to export")
    rig = WrinkleRig.build(character, poses, args.head_bone, args.bone_position)
    maps = []
    for r in poses.reference_poses:
        data = Path(r.wrinkle_map).read_bytes()
        if data[:8] != b"\x89PNG\r\n\x1a\n":
            raise WrinklesError(
                f"wrinkle map {str(r.wrinkle_map)!r} of {r.name!r} is not a PNG; export embeds PNG maps"
            )
        maps.append(data)
    extra = {}
    for key, path in (("base_color", args.base_color), ("normal_map", args.normal_map)):
        if path is not None:
            read_image(path, what=f"--{key.replace('_', '-')}")  # an image, within the pixel limit
            extra[key] = Path(path).read_bytes()
    if args.base_color is None:
        _warn_placeholders(character)
    atomic_write_bytes(out, export_glb(Path(args.character), poses, rig, args.curve, maps, **extra))
    say(f"wrote {out}: {len(maps)} wrinkle maps, {len(poses.expressions)} expressions as animations")
    return 0
