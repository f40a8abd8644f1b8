"""``wrinkles landmarks`` and ``wrinkles mask``: face landmarks and wrinkle-zone masks of a photo."""

from __future__ import annotations

import sys

from ..errors import WrinklesError
from .common import Progress

HELP_LM = "detect the 478 MediaPipe face-mesh landmarks of a photo (JSON), with a preview"
HELP_MASK = "a soft wrinkle-zone mask of a photo from its face mesh (grey PNG), with a preview"
PREVIEW_SIZE = 2048  # the mask preview is drawn at most this large (long side)


def add_parsers(sub) -> None:
    """Register ``wrinkles landmarks`` and ``wrinkles mask``."""
    p = sub.add_parser(
        "landmarks",
        help=HELP_LM,
        description=HELP_LM + ". The ten iris points (468-477) come from MediaPipe's "
        'iris network and the limbus, closer than the mesh\'s own. JSON: {"scheme": "mediapipe-478", '
        '"image_size": [W, H], "points": [[x, y], ...]} in pixels, x right, y down.',
    )
    p.add_argument("image", metavar="IMAGE")
    p.add_argument("-o", "--output", required=True, metavar="OUT.json")
    p.add_argument("--preview", metavar="PNG", help="the photo with the points and the mesh drawn")
    p.add_argument("-q", "--quiet", action="store_true", help="no progress on stderr")
    p.set_defaults(run=run_landmarks)
    m = sub.add_parser("mask", help=HELP_MASK, description=HELP_MASK + ".")
    m.add_argument("image", metavar="IMAGE")
    m.add_argument("--landmarks", metavar="F", help="a mediapipe-478 landmark file (default: detected)")
    m.add_argument(
        "--regions",
        default="all",
        metavar="LIST",
        help="all (default), or a comma-separated list of: "
        "forehead, glabella, crows_feet_left, crows_feet_right, under_eye_left, under_eye_right, "
        "nasolabial_left, nasolabial_right, perioral, chin",
    )
    m.add_argument("-o", "--output", required=True, metavar="MASK.png")
    m.add_argument("--preview", metavar="PNG", help="the regions tinted over the photo")
    m.add_argument("-q", "--quiet", action="store_true", help="no progress on stderr")
    m.set_defaults(run=run_mask)


def _detect(path, say):
    from ..io import read_image
    from ..landmarks import detect_landmarks

    img = read_image(path, what="image")
    say("detecting face landmarks (MediaPipe face mesh and iris network)")
    res = detect_landmarks(img, f"{str(path)!r}")
    for n in res.warnings:
        print(f"wrinkles: warning: {n}", file=sys.stderr)
    return img, res


def run_landmarks(args) -> int:
    """Detect the 478 face-mesh landmarks of a photo and write them (and a preview)."""
    from ..io import check_output_path, write_landmarks, write_png
    from ..landmarks import SCHEME, landmarks_preview

    out = check_output_path(args.output, extensions=[".json"], inputs=[args.image])
    prev = (
        check_output_path(args.preview, extensions=[".png"], inputs=[args.image, args.output], what="preview")
        if args.preview
        else None
    )
    say = Progress("landmarks", args.quiet)
    img, res = _detect(args.image, say)
    write_landmarks(out, res.points, scheme=SCHEME, image_size=res.image_size)
    if prev:
        write_png(prev, landmarks_preview(img, res.points))
    say(f"wrote {out} ({len(res.points)} points)" + (f" and {prev}" if prev else ""))
    return 0


def run_mask(args) -> int:
    """Write the wrinkle-zone mask of a photo (landmarks detected or read from a file)."""
    from ..io import check_output_path, read_image, read_landmark_file, to_uint8, write_png
    from ..io.landmarks import check_points_on_image
    from ..landmarks import parse_regions, region_masks, regions_preview

    names = parse_regions(args.regions)
    if not names:
        raise WrinklesError("--regions is empty")
    out = check_output_path(args.output, extensions=[".png"], inputs=[args.image, args.landmarks])
    prev = (
        check_output_path(args.preview, extensions=[".png"], inputs=[args.image, args.output], what="preview")
        if args.preview
        else None
    )
    say = Progress("mask", args.quiet)
    if args.landmarks:
        img = read_image(args.image, what="image")
        lm = read_landmark_file(args.landmarks)
        if lm.image_size is not None and tuple(lm.image_size) != (img.shape[1], img.shape[0]):
            raise WrinklesError(
                f"landmarks {args.landmarks!r} were made for a {lm.image_size[0]}x{lm.image_size[1]} "
                f"image, {args.image!r} is {img.shape[1]}x{img.shape[0]}"
            )
        points = lm.points
        check_points_on_image(points, img.shape, f"landmarks {args.landmarks!r}", repr(args.image))
    else:
        img, res = _detect(args.image, say)
        points = res.points
    import cv2
    import numpy as np

    h, w = img.shape[:2]
    small = region_masks(points, img.shape, names, full_size=False)  # drawn small, scaled up once
    union = np.maximum.reduce(list(small.values()))
    write_png(out, to_uint8(np.clip(cv2.resize(union, (w, h), interpolation=cv2.INTER_LINEAR), 0, 1)))
    if prev:
        s = min(1.0, PREVIEW_SIZE / max(h, w))
        size = (max(1, round(w * s)), max(1, round(h * s)))
        shown = cv2.resize(img, size, interpolation=cv2.INTER_AREA) if s < 1 else img
        masks = {k: np.clip(cv2.resize(m, size, interpolation=cv2.INTER_LINEAR), 0, 1) for k, m in small.items()}
        write_png(prev, regions_preview(shown, masks))
    say(f"wrote {out} ({', '.join(names)})")
    return 0
