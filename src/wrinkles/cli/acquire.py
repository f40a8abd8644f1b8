"""``wrinkles acquire``: two photos to a wrinkle normal map."""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path

from .. import choices
from ..acquisition.params import DEFAULTS, DETECTED_SMOOTHING, LITERAL_BLUR
from ..errors import WrinklesError
from .common import Progress, number_or_path

HELP = "two photos (neutral, expression) to a tangent-space wrinkle normal map"
DESCRIPTION = """\
Register the expression photo onto the neutral one with a thin-plate warp on the landmarks, take
the ratio of their linear luminances (paper Eq. 1), and turn it into a tangent-space normal map
(Eq. 2, 3): the ratio gives each pixel's tilt; the direction is across the crease toward its centre
line (robust, the default) or the ratio's gradient (--method literal). The map has the neutral
photo's size, OpenGL convention (+Y up) unless --convention directx.

Landmark files: JSON {"points": [[x, y], ...]}, iBUG .pts, Psychomorph .tem or CSV x,y; pixels,
x right, y down. Without them, the 478 MediaPipe face-mesh landmarks are detected on both photos
and the mask is made of the wrinkle regions. Photos are sRGB unless --linear.
"""

EXAMPLE = """\
examples:
  wrinkles acquire neutral.jpg smile.jpg -o wrinkles.png
  wrinkles acquire neutral.jpg smile.jpg --regions crows_feet_left,crows_feet_right -o w.png
  wrinkles acquire neutral.jpg smile.jpg --landmarks-neutral n.pts --landmarks-expression s.pts \\
      -o wrinkles.png --intermediates out/
"""


def add_parser(sub) -> None:
    """Register ``wrinkles acquire``."""
    p = sub.add_parser(
        "acquire",
        help=HELP,
        description=DESCRIPTION,
        epilog=EXAMPLE,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument("neutral", metavar="NEUTRAL", help="neutral photo (JPEG, PNG, TIFF, ...)")
    p.add_argument("expression", metavar="EXPRESSION", help="expression photo; may differ in size")
    p.add_argument("--landmarks-neutral", metavar="F", help="landmarks of the neutral photo (default: detected)")
    p.add_argument(
        "--landmarks-expression",
        metavar="F",
        help="corresponding landmarks of the expression photo (default: detected)",
    )
    p.add_argument("-o", "--output", metavar="OUT.png", required=True, help="normal map to write (PNG)")
    _add_extraction_args(p.add_argument_group("extraction"))
    _add_output_args(p.add_argument_group("output"))
    p.set_defaults(run=run)


def _add_extraction_args(g) -> None:
    g.add_argument(
        "--mask",
        metavar="F",
        help="grey PNG, the neutral's size: where details are kept (soft 0..1); default: the wrinkle regions with detected landmarks, else the landmarks' convex hull",
    )
    g.add_argument("--regions", metavar="LIST", help="all, or some of: " + ", ".join(choices.REGIONS))
    g.add_argument("--feather", type=float, metavar="PX", help="feather width of the mask border in pixels")
    g.add_argument(
        "--blur",
        type=float,
        metavar="S",
        help="Gaussian sigma (pixels) on the ratio before the tilt: across the creases, "
        f"{DEFAULTS.along_blur:g} px along them (robust, default {DEFAULTS.tilt_blur:g}); "
        f"round (literal, default {LITERAL_BLUR:g})",
    )
    _add_capture_args(g)
    g.add_argument(
        "--sign", choices=choices.SIGNS, default="valley", help="valleys tilt toward the darker side (default)"
    )
    g.add_argument("--linear", action="store_true", help="the photos are linear light, not sRGB")
    g.add_argument("--no-normalize", action="store_true", help="do not divide the ratio by its median over the mask")
    g.add_argument(
        "--method",
        choices=choices.ACQUISITION_METHODS,
        default="robust",
        help="'literal' is section 3.1 as written; 'robust' (default) is described in docs/method.md",
    )
    g.add_argument(
        "--direction-blur",
        type=float,
        metavar="S",
        help="(robust) the coarse scale, sigma in pixels, at which each valley is one dark band whose centre "
        f"line the normals lean toward (default {DEFAULTS.direction_blur:g})",
    )
    g.add_argument(
        "--flatten",
        type=float,
        metavar="S",
        help=f"(robust) sigma of the shading low-pass the ratio is divided by; 0 = off (default {DEFAULTS.flatten:g})",
    )
    g.add_argument("--no-specular", action="store_true", help="(robust) keep the specular reflection in the luminance")
    g.add_argument(
        "--no-skin-test",
        action="store_true",
        help="(robust) keep what is not skin (hair, background, clothing) inside the mask; "
        "by default a chromaticity test against the skin's colour leaves it out of both photos",
    )
    g.add_argument(
        "--refine",
        action="store_true",
        help="(robust) refine the landmark warp by optical flow on the photos' chromaticity, which "
        "follows the skin's texture (freckles, stubble) and not its creases",
    )
    g.add_argument(
        "--smoothing",
        type=float,
        default=None,
        metavar="L",
        help="thin-plate regularisation (default 0 = interpolate given landmarks, "
        f"{DETECTED_SMOOTHING:g} for detected ones)",
    )


def _add_capture_args(g) -> None:
    """What the user knows of the capture: the neutral skin's plane or normals, the flash's place."""
    g.add_argument(
        "--nz",
        type=number_or_path,
        default=1.0,
        metavar="V|F",
        help="neutral normal z, a number in (0, 1] or a grey image (default 1)",
    )
    g.add_argument(
        "--base-normals",
        type=Path,
        metavar="F",
        help="the neutral face's large-scale normals in the photo (an OpenGL normal map, the neutral's size, "
        "e.g. rendered from a scan): robust reads each crease's tilt against their slope; literal takes their z as --nz",
    )
    g.add_argument(
        "--flash-offset",
        metavar="RIGHT,UP",
        help="(robust) where the flash is against the lens, as the face sees it: degrees toward the image's right "
        "and top (a flash 10 cm above the lens at 1 m: 0,5.7; left of it: --flash-offset=-3,0); the creases are "
        "read on the slope it acts as (default 0,0: on the axis)",
    )


def _add_output_args(o) -> None:
    o.add_argument(
        "--convention",
        choices=choices.CONVENTIONS,
        default="opengl",
        help="normal-map convention (default opengl, +Y up)",
    )
    o.add_argument(
        "--bit-depth", type=int, choices=choices.BIT_DEPTHS, default=8, help="PNG bits per channel (default 8)"
    )
    o.add_argument(
        "--intermediates",
        metavar="DIR",
        help="also write "
        + ", ".join(choices.ACQUISITION_INTERMEDIATES)
        + " here (the landmarks used, for `wrinkles adapt`)",
    )
    o.add_argument("-q", "--quiet", action="store_true", help="no progress lines")


def options_from_args(args):
    """The :class:`~wrinkles.acquisition.AcquisitionOptions` the flags ask for."""
    from ..acquisition import AcquisitionOptions

    return AcquisitionOptions(
        method=args.method,
        blur=args.blur,
        direction_blur=args.direction_blur,
        flatten=args.flatten,
        specular=False if args.no_specular else None,
        skin=False if args.no_skin_test else None,
        refine=args.refine,
        smoothing=args.smoothing,
        feather=args.feather,
        sign=args.sign,
        linear=args.linear,
        normalize=not args.no_normalize,
        flash_offset=parse_flash_offset(args.flash_offset),
    )


def parse_flash_offset(text: str | None) -> tuple[float, float]:
    """``--flash-offset RIGHT,UP`` (degrees) to a pair; None: on the axis."""
    if text is None:
        return (0.0, 0.0)
    try:
        right, up = (float(v) for v in text.split(","))
    except ValueError:
        raise WrinklesError(f"--flash-offset {text!r}: give RIGHT,UP in degrees, e.g. 0,5") from None
    if not (math.isfinite(right) and math.isfinite(up)):
        raise WrinklesError(f"--flash-offset {text!r}: give finite degrees")
    return (right, up)


def _check_paths(args) -> tuple[Path, Path | None]:
    """The output path and the intermediates folder, checked before any work."""
    from ..io import check_output_dir, check_output_path

    if (args.landmarks_neutral is None) != (args.landmarks_expression is None):
        raise WrinklesError(
            "give both --landmarks-neutral and --landmarks-expression, or neither (then they are detected)"
        )
    if args.regions is not None:
        from ..landmarks import parse_regions

        parse_regions(args.regions)
    inputs = [args.neutral, args.expression, args.landmarks_neutral, args.landmarks_expression, args.mask]
    if isinstance(args.nz, Path):
        inputs.append(args.nz)
    if args.base_normals is not None:
        inputs.append(args.base_normals)
    out = check_output_path(args.output, extensions=[".png"], inputs=inputs, what="output")
    inter = None
    if args.intermediates:
        inter = check_output_dir(args.intermediates, what="--intermediates")
        for f in inputs:
            if (
                f is not None
                and Path(f).resolve().parent == inter.resolve()
                and Path(f).name in choices.ACQUISITION_INTERMEDIATES
            ):
                raise WrinklesError(f"--intermediates would overwrite the input {str(f)!r}")
    return out, inter


def run(args) -> int:
    """``wrinkles acquire``: check the paths, acquire, write the map (and the intermediates)."""
    from ..acquisition import acquire
    from ..acquisition.outputs import write_intermediates, write_map

    out, inter = _check_paths(args)
    say = Progress("acquire", args.quiet)
    res = acquire(
        args.neutral,
        args.expression,
        args.landmarks_neutral,
        args.landmarks_expression,
        mask=args.mask,
        regions=args.regions,
        nz=args.nz,
        base=args.base_normals,
        options=options_from_args(args),
        progress=say,
    )
    for note in res.report.get("warnings", []):
        print(f"wrinkles acquire: warning: {note}", file=sys.stderr)
    say(f"writing {out}")
    write_map(out, res, args.convention, args.bit_depth)
    if inter is not None:
        write_intermediates(inter, res, args.neutral, args.expression)
        say(f"intermediates in {inter}")
    rep = res.report["landmarks"]["leave_one_out_residual_px"]
    say(
        f"done: {out} ({res.normals.shape[1]}x{res.normals.shape[0]}), leave-one-out landmark residual "
        f"{rep['mean']:.2f} px mean, {res.report['seconds']['total']:.2f} s"
    )
    return 0
