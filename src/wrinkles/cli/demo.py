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
        _curve_from_video(out, say)
        _web_pages(out, say)
    say(f"demo written to {out}/ (open index.html: the viewers and the pictures)")
    return 0


def _curve_from_video(out, say) -> None:
    """``wrinkles curve`` and ``wrinkles track`` on the demo's ``sequence.mp4``, as a user runs them;
    the table's fit and its largest distance from Eq. 6 (the truth) go into ``demo-face.json``."""
    import json

    import numpy as np

    from ..animate import theta
    from ..io import atomic_write_bytes
    from . import build_parser

    video, lm = str(out / "sequence.mp4"), str(out / "sequence-landmarks")
    for argv in (["curve", video, "--landmarks-dir", lm, "-o", str(out / "curve.json"), "--plot", str(out / "curve.png"), "-q"],
                 ["track", video, "--landmarks-dir", lm, "-o", str(out / "tracked.mp4"), "--size", "360", "-q"]):  # fmt: skip
        say(
            f"`wrinkles {argv[0]}` on sequence.mp4 -> {'curve.json, curve.png' if argv[0] == 'curve' else 'tracked.mp4'}"
        )
        args = build_parser().parse_args(argv)
        args.run(args)
    doc = json.loads((out / "curve.json").read_text())
    x, y = np.array(doc["x"]), np.array(doc["y"])
    summary = json.loads((out / "demo-face.json").read_text())
    summary["curve_from_video"] = {
        "fit": doc["fit"]["name"],
        "max_distance_from_eq6": round(float(np.abs(y - theta(x)).max()), 3),
    }
    atomic_write_bytes(out / "demo-face.json", (json.dumps(summary, indent=2) + "\n").encode())


def _web_pages(out, say) -> None:
    """``face.html`` (the demo face's browser viewer) and ``index.html`` (the viewers and the pictures)."""
    from ..io import atomic_write_bytes
    from ..web.gallery import index_html
    from . import build_parser

    say("face.html: the demo face in a self-contained browser viewer (`wrinkles web`)")
    argv = ["web", str(out / "demo-face.glb"), "-q", "-o", str(out / "face.html"), "--title", "the demo face"]
    web = build_parser().parse_args(argv)
    web.run(web)
    say("face-arkit.html: the same face driven by its ARKit morph targets")
    argv = ["web", str(out / "demo-face-arkit.glb"), "-q", "-o", str(out / "face-arkit.html"),
            "--title", "the demo face, ARKit morph targets"]  # fmt: skip
    web = build_parser().parse_args(argv)
    web.run(web)
    atomic_write_bytes(out / "index.html", index_html(out).encode("utf-8"))
