"""``wrinkles render``: a still (PNG) or the expressions animated (MP4), offscreen."""

from __future__ import annotations

import argparse
import os
import sys
from pathlib import Path
from typing import Any

from .. import choices
from ..errors import WrinklesError
from .common import Progress, add_character_args, add_rig_args

HELP = "render a skinned character with its dynamic wrinkles to a PNG, or --animate to an MP4"
EXAMPLE = """\
examples:
  wrinkles render demo-out/demo-face.glb --poses demo-out/demo-poses.json --expression surprise -o s.png
  wrinkles render face.glb --poses poses.json --expression angry --view influence --size 1024 -o a.png
  wrinkles render face.glb --poses poses.json --animate 12 -o expressions.mp4

views: shaded, normals, influence (pose 1 red, pose 2 green), weights:BONE, coefficients:K
"""


def add_pose_args(p) -> None:
    """The arguments ``render`` and ``view`` share: character, poses file, head bone, modes, curve."""
    add_character_args(p, "a skinned .gltf or .glb with UVs")
    add_rig_args(p)


def add_parser(sub) -> None:
    """Register ``wrinkles render``."""
    p = sub.add_parser(
        "render",
        help=HELP,
        description=HELP + ".",
        epilog=EXAMPLE,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    add_pose_args(p)
    which = p.add_mutually_exclusive_group()
    which.add_argument("--expression", metavar="NAME", help="a named expression of the poses file")
    which.add_argument(
        "--pose", metavar="FILE", help="a JSON pose: {joint name: {translation, rotation, scale, offset, rotate}}"
    )
    which.add_argument("--animation", metavar="NAME", help="an animation of the character (with --time)")
    which.add_argument(
        "--animate",
        type=float,
        metavar="SECONDS",
        help="go through the expressions (neutral -> each -> neutral) into an MP4",
    )
    p.add_argument("--time", type=float, metavar="T", help="seconds into --animation")
    p.add_argument("--no-wrinkles", action="store_true", help="the neutral normal map alone")
    p.add_argument(
        "--view", default="shaded", help="shaded (default), normals, influence, weights:BONE, coefficients:K"
    )
    p.add_argument(
        "--blend",
        choices=choices.BLENDS,
        default="whiteout",
        help="Eq. 8 whiteout (default) or reoriented normal mapping",
    )
    p.add_argument("--size", default="768", metavar="N|WxH", help="image size (default 768)")
    p.add_argument(
        "--yaw",
        type=float,
        default=0.0,
        metavar="DEG",
        help="turn the camera about the vertical (default 0: from the front)",
    )
    p.add_argument(
        "--frame",
        choices=choices.FRAMES,
        default="head",
        help="what the picture fits: the face, the head (default) or all",
    )
    p.add_argument("--zoom", type=float, default=1.0, metavar="Z", help="magnify the framing by Z (default 1)")
    p.add_argument("--fps", type=int, default=30, help="frames per second with --animate (default 30)")
    p.add_argument("--samples", type=int, default=4, choices=(1, 2, 4, 8), help="multisampling (default 4)")
    p.add_argument(
        "--anisotropy",
        type=float,
        default=None,
        metavar="N",
        help="anisotropic texture filtering (default 8 on a GPU, 1 on llvmpipe, where it is slow)",
    )
    p.add_argument("-o", "--output", required=True, metavar="OUT.png|OUT.mp4")
    p.add_argument("-q", "--quiet", action="store_true", help="no progress on stderr")
    p.set_defaults(run=run)


def parse_size(text: str) -> tuple[int, int]:
    """``N`` or ``WxH`` to ``(W, H)``, each side 16 to 8192 pixels."""
    try:
        if "x" in text.lower():
            w, h = (int(v) for v in text.lower().split("x"))
        else:
            w = h = int(text)
    except ValueError:
        raise WrinklesError(f"--size {text!r}: give N or WxH") from None
    if not (16 <= w <= 8192 and 16 <= h <= 8192):
        raise WrinklesError(f"--size {text!r}: each side must be 16 to 8192 pixels")
    return w, h


def scene_poses(args, character):
    """The poses file given with --poses, else the one an exported glb carries, and the curve."""
    from ..animate import load_curve
    from ..animate.curves import table_curve
    from ..rig import load_poses
    from ..rig.export import curve_from_extras, poses_from_extras

    poses = load_poses(args.poses) if args.poses else poses_from_extras(character)
    if poses is None:
        raise WrinklesError(f"{args.character!r} carries no wrinkles poses (extras.wrinkles): give --poses POSES.json")
    carried = curve_from_extras(character) if not args.poses else None
    curve: Any
    if args.curve is None and isinstance(carried, dict):
        curve = table_curve(carried, f"the curve {args.character!r} carries")
    else:
        curve = load_curve(args.curve or (carried if isinstance(carried, str) else "theta"))
    own = [r.read_curve(poses.path.parent) for r in poses.reference_poses]
    if any(c is not None for c in own):
        from ..animate.curves import PoseCurves

        curve = PoseCurves([c if c is not None else curve for c in own], curve)
    return poses, curve


def load_scene(args):
    """Character, poses, rig and wrinkle maps from the common arguments."""
    from ..io.images import open_image
    from ..limits import MAX_TEXTURE_SIZE
    from ..rig import WrinkleRig, load_character

    character = load_character(args.character, args.allow_outside_uris).require_skin()
    poses, curve = scene_poses(args, character)
    rig = WrinkleRig.build(character, poses, args.head_bone, args.bone_position)
    maps = []
    for r in poses.reference_poses:
        m = r.read_map(max_size=MAX_TEXTURE_SIZE)
        if r.image is not None:
            im = open_image(r.image, "wrinkle map", decode=False)
        else:
            with open(r.wrinkle_map, "rb") as f:
                im = open_image(f, "wrinkle map", decode=False)
        w, h = im.size
        if max(w, h) > MAX_TEXTURE_SIZE:
            print(
                f"wrinkles: warning: wrinkle map of {r.name!r} is {w}x{h}; shrunk to "
                f"{m.shape[1]}x{m.shape[0]} (MAX_TEXTURE_SIZE {MAX_TEXTURE_SIZE})",
                file=sys.stderr,
            )
        maps.append(m)
    return character, poses, rig, maps, curve


def check_writable(path: Path) -> None:
    """Refuse an output whose folder (or the file itself) cannot be written, before any work."""
    parent = path.parent if str(path.parent) else Path(".")
    if not os.access(parent, os.W_OK):
        raise WrinklesError(f"output {str(path)!r}: folder {str(parent)!r} is not writable")
    if path.exists() and not os.access(path, os.W_OK):
        raise WrinklesError(f"output {str(path)!r} is not writable")


def _pose(args, character, poses):
    """The one pose asked for (--expression, --pose or --animation), or None for --animate."""
    if args.expression:
        return poses.expression(args.expression).resolve(character, f"expression {args.expression!r}")
    if args.pose:
        from ..io.jsonfile import read_json
        from ..rig.poses import parse_pose_spec

        spec = parse_pose_spec(Path(args.pose), "pose", read_json(args.pose, "pose file"), "pose file")
        return spec.resolve(character, "pose file")
    if args.animation:
        return character.pose_at(args.animation, args.time)
    return None


def _check_args(args) -> Path:
    """Check the flags before any file is read; returns the output path."""
    from ..io import check_output_path

    out = check_output_path(
        args.output,
        extensions=[".mp4"] if args.animate is not None else [".png"],
        inputs=[args.character, args.poses, args.pose],
        what="output",
    )
    check_writable(out)
    if args.animate is None and not (args.expression or args.pose or args.animation):
        raise WrinklesError(
            "give the pose: --expression NAME, --pose FILE, --animation NAME --time T, or --animate SECONDS"
        )
    if (args.animation is None) != (args.time is None):
        raise WrinklesError("--animation and --time go together")
    if args.animate is not None and not (0 < args.animate <= 600):
        raise WrinklesError("--animate takes 0 to 600 seconds")
    if args.anisotropy is not None and not 1.0 <= args.anisotropy <= 16.0:
        raise WrinklesError("--anisotropy takes 1 to 16")
    if not 0.1 <= args.zoom <= 20:
        raise WrinklesError("--zoom takes 0.1 to 20")
    return out


def _write_video(r, out: Path, args, character, poses, view, say) -> None:
    from ..render.video import write_mp4
    from ..rig import expression_cycle

    rest = character.skeleton.rest_pose()
    exprs = [(n, s.resolve(character, n)) for n, s in poses.expressions.items()]
    n = max(1, round(args.animate * args.fps))

    def frames():
        for i, (k, pose) in enumerate(expression_cycle(rest, [p for _, p in exprs], n)):
            if i % max(1, n // 10) == 0:
                say(f"frame {i + 1}/{n}: {exprs[k][0]}")
            yield r.render(pose, view, wrinkles=not args.no_wrinkles, blend=args.blend)

    write_mp4(out, frames(), args.fps, r.size)
    say(f"wrote {out} ({n} frames at {args.fps} fps, {r.size[0]}x{r.size[1]})")


def run(args) -> int:
    """Render one pose to a PNG, or go through the expressions into an MP4."""
    from ..io import write_png
    from ..render import Renderer, offscreen_context, parse_view

    out = _check_args(args)
    size = parse_size(args.size)
    say = Progress("render", args.quiet)
    character, poses, rig, maps, curve = load_scene(args)
    view = parse_view(args.view, character.skeleton.names, len(rig.reference_names))
    if args.animate is not None and not poses.expressions:
        raise WrinklesError(f"poses file {args.poses!r} has no expressions to animate")
    pose = _pose(args, character, poses)
    ctx = offscreen_context()
    try:
        with Renderer(
            ctx, character, rig, maps, size=size, mode=args.mode, curve=curve, samples=args.samples,
            anisotropy=args.anisotropy,
        ) as r:  # fmt: skip
            for note in dict.fromkeys(r.notes):
                print(f"wrinkles render: warning: {note}", file=sys.stderr)
            r.set_camera(args.yaw, points=r.framing_points(args.frame), margin=1.15 / args.zoom)
            if pose is None:
                _write_video(r, out, args, character, poses, view, say)
                return 0
            img = r.render(pose, view, wrinkles=not args.no_wrinkles, blend=args.blend)
    finally:
        ctx.release()
    write_png(out, img)
    say(f"wrote {out} ({size[0]}x{size[1]}, {args.view}, wrinkles {'off' if args.no_wrinkles else 'on'})")
    return 0
