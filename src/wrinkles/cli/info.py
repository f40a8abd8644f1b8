"""``wrinkles info``: what a glTF file holds."""

from __future__ import annotations

import json

import numpy as np

HELP = "counts, names, materials, textures and bounding box of a glTF 2.0 file"


def add_parser(sub) -> None:
    p = sub.add_parser("info", help=HELP, description=HELP + " (.gltf or .glb).")
    p.add_argument("file", metavar="FILE", help="a .gltf or .glb file")
    p.add_argument(
        "--json", action="store_true", help="print JSON (counts under vertices, triangles, joints, skins, animations)"
    )
    p.set_defaults(run=run)


def summarize(path) -> dict:
    from ..rig import load_character
    from ..rig.transforms import transform_points

    ch = load_character(path)
    d = ch.data
    world = ch.skeleton.rest_pose().world()
    pts = []
    skinned_nodes = {p.node for p in ch.primitives}
    for pos in ch.skinned_positions(ch.skeleton.rest_pose()) if ch.primitives else []:
        pts.append(pos)
    for ni, node in enumerate(d.nodes):
        if node.mesh is not None and ni not in skinned_nodes:
            for prim in d.meshes[node.mesh].primitives:
                pts.append(transform_points(world[ni], prim.positions))
    allp = np.concatenate(pts) if pts else np.zeros((0, 3))
    bbox = {"min": allp.min(axis=0).round(6).tolist(), "max": allp.max(axis=0).round(6).tolist()} if len(allp) else None
    return {
        "file": str(path),
        "vertices": int(sum(len(p.positions) for m in d.meshes for p in m.primitives)),
        "triangles": int(sum(len(p.triangles) for m in d.meshes for p in m.primitives)),
        "joints": int(sum(len(s.joints) for s in d.skins)),
        "skins": int(len(d.skins)),
        "animations": int(len(d.animations)),
        "meshes": [
            {
                "name": m.name,
                "primitives": len(m.primitives),
                "attributes": sorted(
                    {
                        a
                        for p in m.primitives
                        for a, v in (
                            ("NORMAL", p.normals),
                            ("TANGENT", p.tangents),
                            ("TEXCOORD_0", p.uvs),
                            ("JOINTS_0", p.joints),
                        )
                        if v is not None
                    }
                ),
            }
            for m in d.meshes
        ],
        "skin_names": [s.name for s in d.skins],
        "joint_names": [d.nodes[j].name for s in d.skins for j in s.joints],
        "animation_names": [a.name for a in d.animations],
        "animation_durations": [round(a.duration, 6) for a in d.animations],
        "materials": [
            {
                "name": m.name,
                "base_color_factor": m.base_color_factor.round(4).tolist(),
                "base_color_texture": m.base_color_texture,
                "normal_texture": m.normal_texture,
            }
            for m in d.materials
        ],
        "textures": [
            {"index": i, "mime": t.mime, "source": t.source, "bytes": len(t.data)} for i, t in enumerate(d.textures)
        ],
        "bounding_box": bbox,
    }


def run(args) -> int:
    info = summarize(args.file)
    if args.json:
        print(json.dumps(info, indent=2))
        return 0
    print(f"{info['file']}")
    print(
        f"  vertices {info['vertices']}, triangles {info['triangles']}, joints {info['joints']}, "
        f"skins {info['skins']}, animations {info['animations']}"
    )
    for m in info["meshes"]:
        print(f"  mesh {m['name']!r}: {m['primitives']} primitive(s), {', '.join(['POSITION'] + m['attributes'])}")
    for name, dur in zip(info["animation_names"], info["animation_durations"]):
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
