"""``wrinkles demo``: build the project's own demo into a folder."""

from __future__ import annotations

from .common import Progress

HELP = (
    "build the demo into a folder: a photo pair with known creases acquired; a face of our own, its "
    "wrinkle maps acquired from its photos, the paper's figures and a video"
)


def add_parser(sub) -> None:
    """Register ``wrinkles demo``."""
    p = sub.add_parser("demo", help=HELP, description=HELP + ".")
    p.add_argument("-o", "--output", metavar="DIR", default="demo-out", help="folder to write (default demo-out)")
    p.add_argument(
        "--video", type=float, default=12.0, metavar="SECONDS", help="length of expressions.mp4 (default 12)"
    )
    p.add_argument("--skip-face", action="store_true", help="only the acquisition demo")
    p.add_argument("-q", "--quiet", action="store_true", help="no progress lines")
    p.set_defaults(run=run)


def run(args) -> int:
    """Build the acquisition demo and the face demo into the output folder."""
    from ..demo import build_acquisition_demo, build_face_demo
    from ..io import check_output_dir

    out = check_output_dir(args.output, what="output")
    say = Progress("demo", args.quiet)
    build_acquisition_demo(out, say)
    if not args.skip_face:
        build_face_demo(out, say, video_seconds=args.video)
    say(f"demo written to {out}/ (open preview.png, figure6.png, figure7.png, expressions.mp4)")
    return 0
