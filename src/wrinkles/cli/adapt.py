"""``wrinkles adapt``: wrinkle maps from the photo frame into a character's UV space (section 3.2)."""

from __future__ import annotations

import argparse
from pathlib import Path

from ..errors import WrinklesError
from .common import Progress

HELP = "warp wrinkle maps from the photo frame into a character's UV space (paper section 3.2)"
DESCRIPTION = """\
A thin-plate warp from UV texels to photo pixels, paired by the landmarks' index: the photo's
landmarks (in the map's pixels, any format `acquire` reads; `acquire --intermediates` writes the
detected ones as landmarks-neutral.json) and the character's UV landmarks (`wrinkles
uv-landmarks`, or a hand-made {"uv": [[u, v] or null, ...]}). The normals' tangent x and y turn with
the warp's local rotation. Only the face region (the landmarks' UV hull, feathered) gets wrinkles;
the rest is flat. With --character, the UV islands are padded into their gutters and the size is
that of its normal or base-colour texture (else 2048x2048).
"""
EXAMPLE = """\
examples:
  wrinkles adapt smile.png --landmarks out/landmarks-neutral.json --uv-landmarks face-uv.json \\
      --character face.glb -o smile-uv.png --preview smile-uv-preview.png
  wrinkles adapt maps/ --landmarks n.json --uv-landmarks face-uv.json --size 1024 -o maps-uv/
"""


def add_parser(sub) -> None:
    """Register ``wrinkles adapt``."""
    p = sub.add_parser(
        "adapt",
        help=HELP,
        description=DESCRIPTION,
        epilog=EXAMPLE,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument("maps", nargs="+", metavar="MAP", help="wrinkle normal maps (PNG), or a folder of them")
    p.add_argument("--landmarks", required=True, metavar="PHOTO_LM", help="the photo's landmarks, in the maps' pixels")
    p.add_argument("--uv-landmarks", required=True, metavar="UVLM.json", help="the character's UV landmarks")
    which = p.add_mutually_exclusive_group(required=True)
    which.add_argument("--character", metavar="GLB", help="the character (.glb/.gltf): its UVs and texture size")
    which.add_argument("--size", metavar="N|WxH", help="the output size, without a character")
    p.add_argument("-o", "--output", required=True, metavar="OUT.png|DIR", help="output map, or a folder for several")
    p.add_argument(
        "--preview", metavar="P.png", help="the photo-frame and UV-frame maps side by side, with the landmarks"
    )
    p.add_argument("-q", "--quiet", action="store_true", help="no progress lines")
    p.set_defaults(run=run)


def _maps(items: list[str]) -> list[Path]:
    out: list[Path] = []
    for item in items:
        path = Path(item)
        if path.is_dir():
            found = sorted(p for p in path.iterdir() if p.suffix.lower() == ".png")
            if not found:
                raise WrinklesError(f"folder {item!r} holds no PNG maps")
            out += found
        else:
            out.append(path)
    return out


def _size(text: str) -> tuple[int, int]:
    try:
        w, h = (int(v) for v in text.lower().split("x")) if "x" in text.lower() else (int(text),) * 2
    except ValueError:
        raise WrinklesError(f"--size {text!r}: give N or WxH") from None
    if w <= 0 or h <= 0 or max(w, h) > 16384:
        raise WrinklesError(f"--size {text!r}: each side must be 1 to 16384 texels")
    return w, h


def _character(path: str):
    """The character's UVs and triangles, and its texture size (None: placeholder or none)."""
    from ..io.gltf import load_gltf
    from ..io.images import open_image

    data = load_gltf(path)
    prims = [p for m in data.meshes for p in m.primitives if p.uvs is not None and len(p.triangles)]
    if not prims:
        raise WrinklesError(f"{path!r} has no mesh with UVs (TEXCOORD_0) to adapt a map into")
    size = None
    for mat in data.materials:
        for index in (mat.normal_texture, mat.base_color_texture):
            if index is not None and size is None:
                im = open_image(data.textures[index].data, f"texture of {path!r}", decode=False)
                if min(im.width, im.height) > 4:  # 4x4 or smaller: a placeholder
                    size = (im.width, im.height)
    return [p.uvs for p in prims], [p.triangles for p in prims], size


def _outputs(args, maps: list[Path]) -> list[Path]:
    from ..io import check_output_dir, check_output_path

    if len(maps) == 1 and not Path(args.output).is_dir():
        return [check_output_path(args.output, extensions=[".png"], inputs=[*maps, args.landmarks, args.uv_landmarks])]
    folder = check_output_dir(args.output, what="output folder")
    outs = [folder / m.name for m in maps]
    for o, m in zip(outs, maps, strict=True):
        if o.resolve() == m.resolve():
            raise WrinklesError(f"output {str(o)!r} is also an input")
    return outs


def run(args) -> int:
    """Adapt each map; write it (and a preview of the first)."""
    from ..adapt import adapt_to_uv, read_uv_landmarks, uv_coverage
    from ..io import check_output_path, read_landmark_file, read_normal_map, write_normal_map, write_png

    maps = _maps(args.maps)
    outs = _outputs(args, maps)
    prev = check_output_path(args.preview, extensions=[".png"], inputs=maps, what="preview") if args.preview else None
    say = Progress("adapt", args.quiet)
    photo = read_landmark_file(args.landmarks).points
    uvlm = read_uv_landmarks(args.uv_landmarks)
    covered, layout = None, None
    if args.character:
        uvs, tris, tex = _character(args.character)
        size = tex or (2048, 2048)
        covered, layout = uv_coverage(uvs, tris, size), (uvs, tris)
        say(f"{args.character}: {sum(len(t) for t in tris)} UV triangles, maps of {size[0]}x{size[1]}")
    else:
        size = _size(args.size)
    for i, (m, o) in enumerate(zip(maps, outs, strict=True)):
        normals = read_normal_map(m)
        res = adapt_to_uv(normals, photo, uvlm.uv, size, covered)
        if i == 0:
            merged = f", {len(res.merged)} coincident pairs merged" if res.merged else ""
            say(f"{res.pairs} landmark pairs ({res.dropped_null} null pairs dropped{merged})")
        write_normal_map(o, res.normals)
        say(f"wrote {o} ({size[0]}x{size[1]})")
        if i == 0 and prev is not None:
            write_png(prev, _preview(normals, res, photo, uvlm.uv, size, layout))
    return 0


def _preview(normals, res, photo, uv, size, layout):
    """The photo-frame map with its landmarks beside the UV map with the layout and UV landmarks."""
    import cv2
    import numpy as np

    from ..acquisition.preview import normals_picture, side_by_side

    left = normals_picture(normals).copy()
    for x, y in photo[np.isfinite(photo).all(axis=1)]:
        cv2.circle(left, (round(x), round(y)), max(2, left.shape[0] // 300), (255, 220, 0), -1)
    right = normals_picture(res.normals).copy()
    w, h = size
    if layout is not None:
        for uvs, tri in zip(*layout, strict=True):
            px = np.round((uvs * (w, h) - 0.5) * 16).astype(np.int32)
            cv2.polylines(right, list(px[tri]), True, (90, 90, 90), 1, cv2.LINE_AA, shift=4)
    for u, v in uv[np.isfinite(uv).all(axis=1)]:
        cv2.circle(right, (round(u * w - 0.5), round(v * h - 0.5)), max(2, h // 300), (255, 220, 0), -1)
    return side_by_side([("wrinkle map (photo)", left), ("wrinkle map (UV)", right)], height=720)
