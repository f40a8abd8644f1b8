"""``wrinkles coefficients``: per-bone reference-pose influence (Eq. 4) for one pose, and how many
vertices each reference pose reaches (Eq. 5)."""

from __future__ import annotations

import io
import json
from pathlib import Path

import numpy as np

from ..errors import WrinklesError
from .common import Progress, add_character_args, add_rig_args, json_safe

HELP = "per-bone alpha of every reference pose (Eq. 4) for a pose, and the vertices each one reaches"
THRESHOLD = 0.1


def add_parser(sub) -> None:
    """Register ``wrinkles coefficients``."""
    p = sub.add_parser("coefficients", help=HELP, description=HELP + ".")
    add_character_args(p, "a skinned .gltf or .glb")
    which = p.add_mutually_exclusive_group(required=True)
    which.add_argument("--expression", metavar="NAME", help="a named expression of the poses file")
    which.add_argument(
        "--pose", metavar="FILE", help="a JSON pose: {joint name: {translation, rotation, scale, offset, rotate}}"
    )
    which.add_argument("--animation", metavar="NAME", help="an animation of the character (with --time)")
    p.add_argument("--time", type=float, default=None, metavar="T", help="seconds into --animation")
    add_rig_args(p)
    out = p.add_mutually_exclusive_group()
    out.add_argument("--json", action="store_true", help="print JSON")
    out.add_argument(
        "-o",
        "--output",
        metavar="OUT.npy",
        help="write alpha as a (K, J) float32 array, J in the skin's joint order; with --per-vertex, the "
        "coefficients (V, K), V in the file's order of meshes, primitives and vertices (as info counts them)",
    )
    p.add_argument(
        "--per-vertex",
        action="store_true",
        help="-o writes every vertex's coefficient for each reference pose (bones and morph targets) instead of alpha",
    )
    p.set_defaults(run=run)


def run(args) -> int:
    """Print (or save) each reference pose's alpha and coefficient counts for one pose."""
    from ..io import atomic_write_bytes, check_output_path
    from ..io.jsonfile import read_json
    from ..rig import WrinkleRig, load_character
    from ..rig.poses import parse_pose_spec

    if args.animation is not None and args.time is None:
        raise WrinklesError("--animation needs --time T (seconds)")
    if args.animation is None and args.time is not None:
        raise WrinklesError("--time goes with --animation")
    if args.per_vertex and not args.output:
        raise WrinklesError("--per-vertex goes with -o BETA.npy")
    out = None
    if args.output:
        out = check_output_path(args.output, extensions=[".npy"], inputs=[args.character, args.poses, args.pose])
    from .render import scene_poses

    character = load_character(args.character, args.allow_outside_uris).require_skin()
    poses, curve = scene_poses(args, character)
    rig = WrinkleRig.build(character, poses, args.head_bone, args.bone_position)
    if args.expression:
        pose = poses.expression(args.expression).resolve(character, f"expression {args.expression!r}")
    elif args.pose:
        path = Path(args.pose)
        doc = read_json(path, "pose file")
        pose = parse_pose_spec(path, "pose", doc, "pose file").resolve(character, f"pose file {str(path)!r}")
    else:
        pose = character.pose_at(args.animation, args.time)

    alpha = rig.alpha(pose)  # (K, N)
    joints = character.joint_nodes
    names = [character.skeleton.names[j] for j in joints]
    coef = rig.coefficients(pose, mode=args.mode, curve=curve)  # (V, K)
    reached = (coef > THRESHOLD).sum(axis=0)
    result = {
        "character": str(args.character),
        "head_bone": character.skeleton.names[rig.head],
        "bone_position": rig.bone_position,
        "mode": args.mode,
        "vertices": int(coef.shape[0]),
        "reference_poses": [
            {
                "name": name,
                "alpha": {
                    n: round(float(alpha[k, j]), 6) for n, j in zip(names, joints, strict=False) if alpha[k, j] > 0
                },
                "vertices_above_0.1": int(reached[k]),
                "morphs": rig.reference_local[k].morph_weights(),
            }
            for k, name in enumerate(rig.reference_names)
        ],
    }
    if out is not None:
        arr = rig.file_order(coef) if args.per_vertex else alpha[:, joints].astype(np.float32)
        buf = io.BytesIO()
        np.save(buf, arr)
        atomic_write_bytes(out, buf.getvalue())
        Progress("coefficients")(f"wrote {'coefficients' if args.per_vertex else 'alpha'} {arr.shape} to {out}")
    elif args.json:
        print(json.dumps(json_safe(result), indent=2, allow_nan=False))
    else:
        print(
            f"head bone {result['head_bone']!r}, bone position {rig.bone_position}, {result['vertices']} skinned vertices"
        )
        for r in result["reference_poses"]:
            top = sorted(r["alpha"].items(), key=lambda kv: -kv[1])[:8]
            shown = ", ".join(f"{n} {v:.3f}" for n, v in top) or "no bone moved toward it"
            if rig.morph is not None:
                shown += f"; morph targets: {', '.join(r['morphs']) or 'none'}"
            print(f"  {r['name']}: {r['vertices_above_0.1']} vertices above {THRESHOLD}; alpha: {shown}")
    return 0
