"""``wrinkles view``: an interactive window (GLFW)."""

from __future__ import annotations

import argparse

from .render import add_pose_args, load_scene, parse_size

HELP = "an interactive window: keys switch expression, view and wrinkles; fps in the title"


def add_parser(sub) -> None:
    """Register ``wrinkles view``."""
    from ..render.window import KEYS

    p = sub.add_parser(
        "view", help=HELP, description=HELP + ".", epilog=KEYS, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    add_pose_args(p)
    p.add_argument("--size", default="960x960", metavar="WxH", help="window size (default 960x960)")
    p.add_argument("--frames", type=int, default=0, help=argparse.SUPPRESS)  # tests: quit after N frames
    p.set_defaults(run=run)


def run(args) -> int:
    """Open the window on the character and its poses file."""
    from ..render.window import run_viewer

    size = parse_size(args.size)
    character, poses, rig, maps, curve = load_scene(args)
    run_viewer(character, poses, rig, maps, curve, args.mode, size, frames=args.frames)
    return 0
