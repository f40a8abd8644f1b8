"""A glTF character summarised: counts, names, materials, textures, bounding box."""

from __future__ import annotations

import numpy as np

from .character import load_character
from .transforms import transform_points


def summarize(path, allow_outside_uris: bool = False) -> dict:
    """What a glTF file holds, as plain JSON-ready values (what ``wrinkles info --json`` prints).

    Counts under ``vertices``, ``triangles``, ``joints``, ``skins``, ``animations``; the names of
    meshes, skins, joints and animations; materials, textures and the rest-pose bounding box.

    Parameters
    ----------
    path : str or path
        A glTF 2.0 file.
    allow_outside_uris : bool
        Read external files outside its folder.

    Returns
    -------
    dict
    """

    ch = load_character(path, allow_outside_uris)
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
        "skins": len(d.skins),
        "animations": len(d.animations),
        "meshes": [
            {
                "name": m.name,
                "primitives": len(m.primitives),
                "morph_targets": len(m.target_names),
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
        "morph_targets": _morph_targets(d.meshes),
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


def _morph_targets(meshes) -> dict[str, list[str]]:
    """``{mesh name: [target names]}`` of the meshes with morph targets (a repeated name gets its index)."""
    out: dict[str, list[str]] = {}
    for i, m in enumerate(meshes):
        if m.target_names:
            out[m.name if m.name not in out else f"{m.name} (mesh {i})"] = list(m.target_names)
    return out
