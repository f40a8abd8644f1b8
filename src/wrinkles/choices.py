"""Every option list of the library, in one place; the CLI's ``choices`` are these tuples.

No imports: the CLI reads them while it builds its parser, before any heavy module loads.
"""

ACQUISITION_METHODS = ("robust", "literal")  # section 3.1 with docs/method.md's additions, or as written
SIGNS = ("valley", "bulge")  # which way a darker pixel tilts the normal
CONVENTIONS = ("opengl", "directx")  # normal-map Y up (glTF, OpenGL) or down
BIT_DEPTHS = (8, 16)  # PNG bits per channel of a written normal map
COEFFICIENT_MODES = ("paper", "weighted")  # Eq. 5: plain sum over the joints, or weighted by the skin
BONE_POSITIONS = ("origin", "tail")  # a bone's position for Eq. 4: its joint origin, or its child joint
BLENDS = ("whiteout", "rnm")  # Eq. 7-8 (whiteout) or reoriented normal mapping
VIEWS = ("shaded", "normals", "influence", "weights", "coefficients", "photo")  # renderer views, in shader order
CURVES = ("theta", "linear", "smoothstep", "ease-in", "ease-out")  # named modulation curves (Eq. 6 is theta)
REGIONS = (  # wrinkle zones of the face mesh (left and right: the subject's)
    "forehead",
    "glabella",
    "crows_feet_left",
    "crows_feet_right",
    "under_eye_left",
    "under_eye_right",
    "nasolabial_left",
    "nasolabial_right",
    "perioral",
    "chin",
)
# the files `acquire --intermediates` writes
ACQUISITION_INTERMEDIATES = (
    "registered.png", "ratio.png", "mask.png", "preview.png", "report.json", "landmarks-neutral.json",
)  # fmt: skip
FRAMES = ("face", "head", "full")  # what `render --frame` fits in the picture
