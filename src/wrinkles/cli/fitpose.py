"""``wrinkles fit-pose``: a reference pose fitted to a photographed expression (beyond the paper)."""

from __future__ import annotations

import argparse
import json

from ..errors import WrinklesError
from .common import Progress

HELP = "fit the facial bones' pose and morph weights to the landmark motion between a neutral and an expression photo"
DESCRIPTION = """\
The photo landmarks' displacement from neutral to expression, scaled into model units through the
landmarks' rest positions (`wrinkles uv-landmarks`), is matched by the facial bones' local
translations (and, for a jaw, rotation) under linear blend skinning, by regularised least squares,
together with a similarity of the whole face (the head's own motion between the shots). The bones
are the head's descendants that weight the face, eyeballs left out (--bones to choose). On a rig
with morph targets their weights, each in [0, 1], are fitted with the bones in the same bounded
least squares (exact columns: a target moves the landmarks linearly); by default the ARKit shapes
where the rig has them (any prefix), else every target, eye-look, tongue and viseme shapes left
out, and of these the ones that move the landmarks (--morphs to choose). Writes {"pose": {bone:
{"offset": [...], "rotate": [...]}}, "morphs": {target: weight}}, a poses-file pose block.

Give the photos too (--neutral-photo, --expression-photo) when the landmarks were detected: a
face-mesh detector's points slide over the skin between expressions, by as much as the expression
moves it, so the expression's landmarks are then tracked from the neutral photo by optical flow
on the skin's texture (the detected ones only start it). `wrinkles poses` always does this.
"""


def add_parser(sub) -> None:
    """Register ``wrinkles fit-pose``."""
    p = sub.add_parser(
        "fit-pose", help=HELP, description=DESCRIPTION, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    p.add_argument("character", metavar="CHARACTER", help="a skinned .glb or .gltf")
    p.add_argument("--uv-landmarks", required=True, metavar="UVLM.json", help="the character's UV landmarks")
    p.add_argument("--neutral", required=True, metavar="N_LM", help="the neutral photo's landmarks (pixels)")
    p.add_argument("--expression", required=True, metavar="E_LM", help="the expression photo's landmarks (pixels)")
    add_fit_args(p)
    p.add_argument(
        "--neutral-photo", metavar="N.jpg", help="the neutral photo: track the landmarks (with --expression-photo)"
    )
    p.add_argument("--expression-photo", metavar="E.jpg", help="the expression photo the landmarks are tracked into")
    p.add_argument("--preview", metavar="P.png", help="the character at rest and in the fitted pose, with the motion")
    p.add_argument("--head-bone", metavar="NAME", help="the head bone (default: found by name)")
    p.add_argument("-o", "--output", required=True, metavar="POSE.json", help="the pose block to write")
    p.add_argument("-q", "--quiet", action="store_true", help="no progress lines")
    p.set_defaults(run=run)


def run(args) -> int:
    """Fit and write the pose (and its preview)."""
    from ..adapt import read_uv_landmarks
    from ..io import atomic_write_bytes, check_output_path, read_landmark_file
    from ..rig import load_character
    from ..rig.fitting import fit_pose
    from ..rig.wrinkle_rig import head_of

    if (args.neutral_photo is None) != (args.expression_photo is None):
        raise WrinklesError("give both --neutral-photo and --expression-photo, or neither")
    inputs = [
        args.character,
        args.uv_landmarks,
        args.neutral,
        args.expression,
        args.neutral_photo,
        args.expression_photo,
    ]
    inputs = [f for f in inputs if f]
    out = check_output_path(args.output, extensions=[".json"], inputs=inputs)
    prev = (
        check_output_path(args.preview, extensions=[".png"], inputs=[*inputs, out], what="preview")
        if args.preview
        else None
    )
    say = Progress("fit-pose", args.quiet)
    ch = load_character(args.character).require_skin()
    uv = read_uv_landmarks(args.uv_landmarks)
    n, e = read_landmark_file(args.neutral).points, read_landmark_file(args.expression).points
    bones, morphs = fit_choice(args, ch)
    if args.neutral_photo:
        e = _tracked(args, n, e, say)
    fit = fit_pose(ch, uv.uv, n, e, head_of(ch, args.head_bone), bones, morphs)
    atomic_write_bytes(out, (json.dumps(pose_block(fit), indent=1) + "\n").encode())
    say(f"wrote {out}: {fit_summary(fit)}")
    if prev is not None:
        write_fit_preview(prev, ch, fit)
        say(f"wrote {prev}")
    return 0


def add_fit_args(p) -> None:
    """--bones and --morphs (fit-pose and poses)."""
    p.add_argument(
        "--bones", metavar="LIST", help="comma-separated bone names, or none (default: the face's bones below the head)"
    )
    p.add_argument(
        "--morphs",
        metavar="LIST",
        help="comma-separated morph target names or glob patterns (AK_*), or none (default: the ARKit shapes, "
        "else all, eye-look, tongue and viseme shapes left out; those that move the landmarks)",
    )


def fit_choice(args, ch) -> tuple[list[str] | None, list[str]]:
    """The bones (None: the default) and morph targets a fit uses, from --bones and --morphs."""
    from ..rig.morph_fit import choose_targets

    bones = None
    if args.bones and args.bones.strip().lower() == "none":
        bones = []
    elif args.bones:
        bones = [b.strip() for b in args.bones.split(",") if b.strip()]
    for b in bones or []:
        if b not in ch.skeleton.names:
            raise WrinklesError(f"--bones: {args.character!r} has no bone {b!r}")
    names = ch.skeleton.morph_target_names()
    if args.morphs and not names and args.morphs.strip().lower() != "none":
        raise WrinklesError(f"--morphs: {args.character!r} has no morph targets")
    return bones, choose_targets(names, args.morphs) if names else []


def pose_block(fit) -> dict:
    """A fit as a poses file's pose block: ``{"pose": ..., "morphs": ...}`` (no morphs: no key)."""
    return {"pose": fit.pose, **({"morphs": fit.morphs} if fit.targets else {})}


def fit_summary(fit) -> str:
    """How the fit went, in one line."""
    parts = [f"{len(fit.bones)} bones"] if fit.bones else []
    if fit.targets:
        parts.append(f"{len(fit.morphs)} of {len(fit.targets)} morph targets")
    return f"{' and '.join(parts)} from {fit.landmarks} landmarks, {fit.residual:.0%} of the motion unexplained"


def _tracked(args, n, e, say):
    from ..io import read_image
    from ..landmarks.track import track_landmarks

    img_n = read_image(args.neutral_photo, what="neutral photo")
    img_e = read_image(args.expression_photo, what="expression photo")
    if len(n) != len(e):
        raise WrinklesError(f"landmark files of different lengths: {len(n)} and {len(e)}")
    res = track_landmarks(img_n, img_e, n, e)
    say(f"tracked {int(res.tracked.sum())} of {len(n)} landmarks into {args.expression_photo} by optical flow")
    return res.points


def write_fit_preview(path, character, fit) -> None:
    """Render the preview of ``fit`` (:func:`wrinkles.render.fitpreview.fit_preview`) to ``path``."""
    from ..io import write_png
    from ..render import offscreen_context
    from ..render.fitpreview import fit_preview
    from ..rig.poses import parse_pose_spec

    pose = parse_pose_spec(path.parent, "fit", pose_block(fit)).resolve(character, "fit")
    ctx = offscreen_context()
    try:
        image = fit_preview(ctx, character, fit, pose)
    finally:
        ctx.release()
    write_png(path, image)
