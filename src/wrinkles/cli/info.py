"""``wrinkles info``: what a glTF file holds."""

from __future__ import annotations

import json

from .common import ALLOW_OUTSIDE_HELP

HELP = "counts, names, materials, textures and bounding box of a glTF 2.0 file"


def add_parser(sub) -> None:
    """Register ``wrinkles info``."""
    p = sub.add_parser("info", help=HELP, description=HELP + " (.gltf or .glb).")
    p.add_argument("file", metavar="FILE", help="a .gltf or .glb file")
    p.add_argument("--allow-outside-uris", action="store_true", help=ALLOW_OUTSIDE_HELP)
    p.add_argument(
        "--json", action="store_true", help="print JSON (counts under vertices, triangles, joints, skins, animations)"
    )
    p.set_defaults(run=run)


def run(args) -> int:
    """Print the summary of one glTF file, as text or JSON."""
    from ..rig.summary import summarize
    from .common import json_safe

    info = summarize(args.file, args.allow_outside_uris)
    if args.json:
        print(json.dumps(json_safe(info), indent=2, allow_nan=False))
        return 0
    print(f"{info['file']}")
    print(
        f"  vertices {info['vertices']}, triangles {info['triangles']}, joints {info['joints']}, "
        f"skins {info['skins']}, animations {info['animations']}"
    )
    for m in info["meshes"]:
        morphs = f", {m['morph_targets']} morph targets" if m["morph_targets"] else ""
        print(
            f"  mesh {m['name']!r}: {m['primitives']} primitive(s), {', '.join(['POSITION'] + m['attributes'])}{morphs}"
        )
    for name, dur in zip(info["animation_names"], info["animation_durations"], strict=False):
        print(f"  animation {name!r}: {dur:.3f} s")
    for m in info["materials"]:
        print(
            f"  material {m['name']!r}: base colour {m['base_color_factor']}, "
            f"texture {m['base_color_texture']}, normal map {m['normal_texture']}"
        )
    for t in info["textures"]:
        print(f"  texture {t['index']}: {t['mime'] or '?'}, {t['bytes']} bytes, {t['source']}")
    if info["bounding_box"]:
        print(f"  bounding box {info['bounding_box']['min']} .. {info['bounding_box']['max']}")
    if info["joint_names"]:
        shown = info["joint_names"][:12]
        more = len(info["joint_names"]) - len(shown)
        print(f"  joints: {', '.join(shown)}" + (f", ... ({more} more)" if more > 0 else ""))
    return 0
