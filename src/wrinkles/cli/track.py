"""``wrinkles track``: every frame's wrinkle map against frame 0, as a video (the paper's future work)."""

from __future__ import annotations

import argparse
import os
import tempfile
from pathlib import Path

import numpy as np

from .. import choices
from ..errors import WrinklesError
from .common import Progress
from .curve import landmark_source

HELP = "every frame's wrinkle map against frame 0, written as a video beside the frames"
DESCRIPTION = """\
SEQUENCE is a video or a folder of frames (as `wrinkles curve` reads them). Each frame is acquired
against frame 0, in frame 0's zones, and OUT.mp4 shows the frame and its wrinkle normal map side by
side (OpenGL convention, (n + 1) / 2), as the frames come; --maps DIR also writes each map as a PNG
(DIR/0007.png). The video is written to a temporary file and renamed at the end: an interrupted run
leaves no broken file. A frame that cannot be read, or shows no face, is skipped with a warning.
"""


def add_parser(sub) -> None:
    """Register ``wrinkles track``."""
    p = sub.add_parser("track", help=HELP, description=DESCRIPTION, formatter_class=argparse.RawDescriptionHelpFormatter,
                       epilog="example:\n  wrinkles track smile.mp4 -o smile-maps.mp4 --maps maps/\n")  # fmt: skip
    p.add_argument("sequence", metavar="SEQUENCE", help="a video file or a folder of frames")
    p.add_argument("-o", "--output", required=True, metavar="OUT.mp4", help="the video to write")
    p.add_argument("--maps", metavar="DIR", help="also write each frame's map as DIR/NAME.png")
    p.add_argument("--size", type=int, default=480, metavar="N", help="the output's height in pixels (default 480)")
    zones = p.add_mutually_exclusive_group()
    zones.add_argument("--regions", metavar="LIST", help="all, or some of: " + ", ".join(choices.REGIONS))
    zones.add_argument("--mask", metavar="F", help="grey PNG of frame 0's size: where details are kept")
    p.add_argument("--landmarks-dir", metavar="DIR", help="one landmark file per frame, named after its stem")
    p.add_argument("--method", choices=choices.ACQUISITION_METHODS, default="literal",
                   help="the acquisition per frame (default literal, the faster)")  # fmt: skip
    p.add_argument(
        "--workers",
        type=int,
        default=1,
        metavar="N",
        help="worker processes (default 1: the video's decoding and encoding take the other core)",
    )
    p.add_argument("-q", "--quiet", action="store_true", help="no progress lines")
    p.set_defaults(run=run)


def run(args) -> int:
    """Acquire every frame and write the video (and the maps)."""
    import imageio_ffmpeg

    from ..acquisition import AcquisitionOptions
    from ..acquisition.preview import side_by_side
    from ..io import check_output_path, write_png
    from ..io.sequence import open_sequence
    from ..video.measure import track
    from .curve import _mask

    if args.size < 16 or args.workers < 1:
        raise WrinklesError("--size needs at least 16 and --workers at least 1")
    seq = open_sequence(args.sequence)
    out = check_output_path(args.output, extensions=[".mp4"], inputs=[args.sequence, args.mask])
    if seq.kind == "frames" and out.resolve().parent == seq.path.resolve():
        raise WrinklesError(f"{str(out)!r} is inside the sequence's folder: write it elsewhere")
    maps = Path(args.maps) if args.maps else None
    if maps is not None:
        if maps.resolve() == seq.path.resolve():
            raise WrinklesError("--maps is the sequence's own folder: choose another")
        maps.mkdir(parents=True, exist_ok=True)
    say = Progress("track", args.quiet)
    say(f"{seq.kind} {args.sequence}: {seq.count} frames of {seq.size[0]}x{seq.size[1]}")
    of = landmark_source(args.landmarks_dir)
    frames = track(seq.frames(), of, mask=_mask(args.mask, seq.size), regions=args.regions,
                   options=AcquisitionOptions(method=args.method), workers=args.workers)  # fmt: skip
    fd, tmp = tempfile.mkstemp(prefix=f".{out.stem}.", suffix=".mp4", dir=out.parent)
    os.close(fd)
    writer = None
    written = skipped = 0
    try:
        for frame, picture, why in frames:
            if picture is None:
                skipped += 1
                say(f"warning: frame {frame.name} skipped: {why}")
                continue
            panel = side_by_side([(f"frame {frame.name}", frame.image), ("wrinkle map", picture)], height=args.size)
            panel = np.ascontiguousarray(panel[: panel.shape[0] // 2 * 2, : panel.shape[1] // 2 * 2])
            if writer is None:
                fps = seq.fps or 24.0
                writer = imageio_ffmpeg.write_frames(tmp, (panel.shape[1], panel.shape[0]), fps=fps, codec="libx264",
                                                     pix_fmt_out="yuv420p", quality=7, macro_block_size=2,
                                                     ffmpeg_log_level="error")  # fmt: skip
                writer.send(None)
            writer.send(panel)
            if maps is not None:
                write_png(maps / f"{frame.name}.png", picture)
            written += 1
            if written % 25 == 0:
                say(f"{written} frames")
        if writer is None:
            raise WrinklesError("no frame could be acquired")
        writer.close()
        writer = None
        os.chmod(tmp, 0o644)
        os.replace(tmp, out)
    finally:
        if writer is not None:
            writer.close()
        if os.path.exists(tmp):
            os.unlink(tmp)
    say(f"wrote {out}: {written} frames, {skipped} skipped")
    return 0
