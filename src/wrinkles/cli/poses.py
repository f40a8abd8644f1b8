"""``wrinkles poses``: the whole chain per photo pair, acquire, adapt, fit-pose, into a poses file."""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from ..errors import WrinklesError
from .common import Progress
from .fitpose import add_fit_args, fit_choice, fit_summary, pose_block

HELP = "acquire, adapt and fit a reference pose (bones, morph weights) for each photo pair, into a poses file with its maps"
DESCRIPTION = """\
For each --pair NAME NEUTRAL EXPRESSION: acquire the wrinkle map with automatic landmarks, adapt it
into the character's UV space by its UV landmarks, and fit the reference pose to the landmarks'
motion (the expression's landmarks tracked from the neutral photo by optical flow, see
`wrinkles fit-pose --help`). Writes a poses file whose reference poses carry the adapted maps (NAME.png beside it) and
two expressions per pair: NAME (the fitted pose) and NAME_half (half of it).
"""


def add_parser(sub) -> None:
    """Register ``wrinkles poses``."""
    p = sub.add_parser("poses", help=HELP, description=DESCRIPTION, formatter_class=argparse.RawDescriptionHelpFormatter,
                       epilog="example:\n  wrinkles poses face.glb --uv-landmarks face-uv.json --pair smile n.jpg s.jpg -o poses.json\n")  # fmt: skip
    p.add_argument("character", metavar="CHARACTER", help="a skinned .glb or .gltf with UVs")
    p.add_argument("--uv-landmarks", required=True, metavar="UVLM.json", help="the character's UV landmarks")
    p.add_argument("--pair", nargs=3, action="append", required=True, metavar=("NAME", "NEUTRAL", "EXPRESSION"),
                   help="a reference pose's name and its photo pair (repeat for several, at most 4)")  # fmt: skip
    p.add_argument("--head-bone", metavar="NAME", help="the head bone (default: found by name)")
    add_fit_args(p)
    p.add_argument("-o", "--output", required=True, metavar="POSES.json", help="the poses file to write")
    p.add_argument("-q", "--quiet", action="store_true", help="no progress lines")
    p.set_defaults(run=run)


def _half(pose: dict) -> dict:
    out = {}
    for bone, t in pose.items():
        h = {}
        if "offset" in t:
            h["offset"] = [v / 2 for v in t["offset"]]
        if "rotate" in t:
            h["rotate"] = [*t["rotate"][:3], t["rotate"][3] / 2]
        out[bone] = h
    return out


def run(args) -> int:
    """Run the chain for every pair and write the poses file and its maps."""
    from ..acquisition import acquire
    from ..adapt import adapt_to_uv, read_uv_landmarks, uv_coverage
    from ..io import atomic_write_bytes, check_output_path, read_image, write_normal_map
    from ..landmarks.track import track_landmarks
    from ..rig import load_character
    from ..rig.fitting import fit_pose
    from ..rig.wrinkle_rig import head_of
    from .adapt import _character

    names = [p[0] for p in args.pair]
    if len(set(names)) != len(names) or any(not n.isidentifier() for n in names):
        raise WrinklesError("--pair names must be distinct words (letters, digits, _)")
    if len(names) > 4:
        raise WrinklesError(f"{len(names)} pairs; the renderer holds at most 4 reference poses")
    photos = [f for p in args.pair for f in p[1:]]
    out = check_output_path(args.output, extensions=[".json"], inputs=[args.character, args.uv_landmarks, *photos])
    maps_out = [check_output_path(out.parent / f"{n}.png", extensions=[".png"], inputs=photos) for n in names]
    say = Progress("poses", args.quiet)
    ch = load_character(args.character).require_skin()
    head = head_of(ch, args.head_bone)
    bones, morphs = fit_choice(args, ch)
    uvlm = read_uv_landmarks(args.uv_landmarks)
    uvs, tris, tex = _character(args.character)
    size = tex or (2048, 2048)
    covered = uv_coverage(uvs, tris, size)
    refs, exprs = [], {}
    for (name, neutral, expression), map_path in zip(args.pair, maps_out, strict=True):
        say(f"{name}: acquiring {neutral} -> {expression}")
        res = acquire(neutral, expression, progress=lambda m: None)
        assert res.landmarks_neutral is not None and res.landmarks_expression is not None  # detected
        say(f"{name}: adapting the map into {size[0]}x{size[1]} UV space")
        uvmap = adapt_to_uv(res.normals, res.landmarks_neutral, uvlm.uv, size, covered)
        write_normal_map(map_path, uvmap.normals)
        img_n, img_e = read_image(neutral, what="neutral photo"), read_image(expression, what="expression photo")
        tracked = track_landmarks(img_n, img_e, res.landmarks_neutral, res.landmarks_expression)
        say(f"{name}: {int(tracked.tracked.sum())} of {len(tracked.tracked)} landmarks tracked by optical flow")
        fit = fit_pose(ch, uvlm.uv, res.landmarks_neutral, tracked.points, head, bones, morphs)
        say(f"{name}: pose fitted on {fit_summary(fit)}")
        block = pose_block(fit)
        refs.append({"name": name, "wrinkle_map": map_path.name, **block})
        exprs[name] = block
        exprs[f"{name}_half"] = {
            "pose": _half(fit.pose),
            **({"morphs": {k: v / 2 for k, v in fit.morphs.items()}} if fit.targets else {}),
        }
    doc = {"head_bone": ch.skeleton.names[head], "reference_poses": refs, "expressions": exprs}
    atomic_write_bytes(out, (json.dumps(doc, indent=1) + "\n").encode())
    say(f"wrote {out} and {', '.join(Path(m).name for m in maps_out)}")
    return 0
