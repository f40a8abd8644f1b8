"""``wrinkles curve``: the modulation curve captured from a video (paper 4.4, its Fig. 4)."""

from __future__ import annotations

import argparse
import json
import math
from pathlib import Path

from .. import choices
from ..errors import WrinklesError
from .common import Progress

HELP = "capture the modulation curve (wrinkle intensity against the expression's progress) from a video"
DESCRIPTION = """\
SEQUENCE is a video (anything the ffmpeg of imageio-ffmpeg reads: MP4, MOV, AVI, WebM) or a folder
of frames sorted by name. Frame 0 is the neutral; the frame whose landmarks move most is the full
expression (--last: the last frame). Two passes, streamed: each frame's landmarks (detected, or
--landmarks-dir) give its progress x, their displacement from frame 0 once the head's motion is
taken out, projected on the full expression's (Eq. 4 on the landmarks); each frame's ratio against
frame 0 (Eq. 1, registered by the acquisition), in frame 0's zones, gives its intensity y: the
ratio's darkening as a slope squared (1/r^2 - 1), weighted by the full expression's wrinkle map,
over the full expression's, then its square root (y grows as the wrinkles' depth). The candidates
(Eq. 6's cosine, a power, smoothstep, a logistic) are fitted to y squared, where the noise adds with
zero mean, and the best kept; CURVE.json holds the table (what --curve reads: the best fit plus the
samples' departures from it beyond their noise, made monotone), the fits and the samples
(docs/guide/curve.md). A frame that cannot be read, or shows no face, is skipped with a warning.
"""


def add_parser(sub) -> None:
    """Register ``wrinkles curve``."""
    p = sub.add_parser("curve", help=HELP, description=DESCRIPTION, formatter_class=argparse.RawDescriptionHelpFormatter,
                       epilog="example:\n  wrinkles curve smile.mp4 -o smile-curve.json --plot smile-curve.png\n"
                              "  wrinkles render face.glb --poses poses.json --expression smile --curve smile-curve.json -o s.png\n")  # fmt: skip
    p.add_argument("sequence", metavar="SEQUENCE", help="a video file or a folder of frames")
    p.add_argument("-o", "--output", required=True, metavar="CURVE.json", help="the curve to write")
    p.add_argument("--plot", metavar="CURVE.png", help="the samples, every fit and Eq. 6, as the paper's Fig. 4")
    zones = p.add_mutually_exclusive_group()
    zones.add_argument("--regions", metavar="LIST", help="all, or some of: " + ", ".join(choices.REGIONS))
    zones.add_argument("--mask", metavar="F", help="grey PNG of frame 0's size: where the wrinkles are measured")
    p.add_argument(
        "--landmarks-dir",
        metavar="DIR",
        help="one landmark file per frame, named after its stem (0007.png: DIR/0007.json)",
    )
    p.add_argument("--last", action="store_true", help="the last frame is the full expression")
    p.add_argument("--method", choices=choices.ACQUISITION_METHODS, default="literal",
                   help="the acquisition per frame (default literal: its map grows about linearly with the wrinkles' depth)")  # fmt: skip
    p.add_argument("--split-specular", action="store_true",
                   help="take the flash's white specular off each pixel first (shiny skin, frames in full colour "
                        "resolution: not a 4:2:0 video)")  # fmt: skip
    p.add_argument("--red", action="store_true",
                   help="read the ratio in the red channel, where a white specular is a smaller share (shiny skin, "
                        "frames in full colour resolution: a 4:2:0 video's chroma bends it)")  # fmt: skip
    p.add_argument(
        "--max-frames", type=int, default=120, metavar="N", help="measure at most N frames, evenly spread (default 120)"
    )
    p.add_argument("--workers", type=int, default=2, metavar="N", help="worker processes (default 2)")
    p.add_argument("-q", "--quiet", action="store_true", help="no progress lines")
    p.set_defaults(run=run)


LANDMARK_SUFFIXES = (".json", ".pts", ".tem", ".csv")


def landmark_source(folder: str | None):
    """A frame's name to its landmarks from ``folder``; None (detected) without a folder, or for a
    frame the folder has no file of."""
    if folder is None:
        return lambda name: None
    from ..io import read_landmark_file

    root = Path(folder)
    if not root.is_dir():
        raise WrinklesError(f"--landmarks-dir {folder!r} is not a folder")

    def of(name: str):
        for suffix in LANDMARK_SUFFIXES:
            f = root / f"{name}{suffix}"
            if f.is_file():
                return read_landmark_file(f).points
        return None

    return of


def run(args) -> int:
    """Measure the sequence, fit the curves, write CURVE.json (and the plot)."""
    from ..acquisition import AcquisitionOptions
    from ..io import check_output_path
    from ..io.sequence import open_sequence
    from ..video.measure import measure

    if args.max_frames < 2 or args.workers < 1:
        raise WrinklesError("--max-frames needs at least 2 and --workers at least 1")
    seq = open_sequence(args.sequence)
    inputs = [args.sequence, args.mask]
    out = check_output_path(args.output, extensions=[".json"], inputs=inputs)
    plot = check_output_path(args.plot, extensions=[".png"], inputs=[*inputs, out], what="plot") if args.plot else None
    for o in [out, plot]:
        if o is not None and seq.kind == "frames" and o.resolve().parent == seq.path.resolve():
            raise WrinklesError(f"{str(o)!r} is inside the sequence's folder: write it elsewhere")
    say = Progress("curve", args.quiet)
    step = max(1, math.ceil(seq.count / args.max_frames))
    say(f"{seq.kind} {args.sequence}: {seq.count} frames of {seq.size[0]}x{seq.size[1]}, every {step} measured")
    of = landmark_source(args.landmarks_dir)
    mask = _mask(args.mask, seq.size)
    samples = measure(lambda: seq.frames(step), of, mask=mask, regions=args.regions,
                      options=AcquisitionOptions(method=args.method), last=args.last, workers=args.workers, split_specular=args.split_specular, red=args.red, say=say)  # fmt: skip
    doc = curve_document(samples)
    from ..io import atomic_write_bytes

    atomic_write_bytes(out, (json.dumps(doc, indent=1) + "\n").encode())
    say(
        f"wrote {out}: best fit {doc['fit']['name']} (RMS {doc['fit']['rms']:.3f}), {doc['frames']} frames, {len(doc['skipped'])} skipped"
    )
    if plot is not None:
        from ..animate.curve_plot import plot_curve

        atomic_write_bytes(plot, plot_curve(doc))
        say(f"wrote {plot}")
    return 0


def _mask(path, size):
    if path is None:
        return None
    from ..io import read_grey

    m = read_grey(path, what="mask")
    if (m.shape[1], m.shape[0]) != tuple(size):
        raise WrinklesError(f"mask {path!r} is {m.shape[1]}x{m.shape[0]}; the frames are {size[0]}x{size[1]}")
    return m


def curve_document(samples) -> dict:
    """CURVE.json: the table (``x``, ``y``), the best fit and every fit, the samples, frames and skipped."""
    import numpy as np

    from ..animate.curve_fit import fit_curves, sampled_table

    x, energy = samples.points()
    fits = fit_curves(x, energy, exponent=2.0)
    gx, gy = sampled_table(x, energy, exponent=2.0, prior=fits[0].curve)
    y = np.sqrt(np.clip(energy, 0.0, 1.0))
    return {
        "x": [round(float(v), 6) for v in gx],
        "y": [round(float(v), 6) for v in gy],
        "fit": fits[0].as_dict(),
        "fits": [f.as_dict() for f in fits],
        "measured": {
            "x": [round(float(v), 5) for v in x],
            "y": [round(float(v), 5) for v in y],
            "frames": [s.name for s in samples.samples[1:] if s.intensity == s.intensity],
        },
        "full": samples.samples[samples.full].name,
        "frames": len(samples.samples),
        "skipped": [{"frame": n, "why": w} for n, w in samples.skipped],
    }
