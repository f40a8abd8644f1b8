"""The limits on what an input may ask for, each a named constant (docs/reference/limits.md lists them).

Inputs come from strangers; each limit is checked before the memory or time it guards is spent,
and crossing one is a one-line :class:`~wrinkles.errors.WrinklesError` that names it. No imports:
every layer may read these.
"""

MAX_FILE_BYTES = 1 << 30  # a .gltf/.glb file, or one external buffer or image it names (1 GiB)
MAX_ACCESSOR_BYTES = 256 << 20  # one glTF accessor's elements, decoded (256 MiB)
MAX_VERTICES = 4_000_000  # one primitive's vertices
MAX_JOINTS = 1024  # one skin's joints
MAX_MORPH_TARGETS = 512  # one mesh's morph targets (production faces: 52 ARKit to a few hundred)
MAX_NODES = 100_000  # nodes in a glTF file
MAX_HIERARCHY_DEPTH = 1000  # levels of the node tree (production rigs: under 20)
MAX_IMAGE_PIXELS = 100_000_000  # photos, masks, maps and textures, read from the header first
MAX_TEXTURE_SIZE = 4096  # a wrinkle map or texture wider or taller is shrunk, with a warning
MAX_TEXT_FILE_BYTES = 64 << 20  # poses, landmark and curve files (64 MiB)
MAX_JSON_DEPTH = 64  # nesting of any JSON file (glTF's own: under 10)
MAX_LANDMARKS = 2000  # landmark points (the thin-plate solve is cubic in their number)
MAX_LANDMARK_COORDINATE = 1e6  # pixels: a landmark farther from the origin is no photo's (NaN: none is)


def describe() -> dict[str, int]:
    """Every limit by name, for messages and documentation."""
    return {k: v for k, v in globals().items() if k.startswith("MAX_")}
