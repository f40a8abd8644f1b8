"""Runtime maths of section 4: Eq. 4 to 8 and modulation curves (pure NumPy)."""

from .blend import METHODS as BLEND_METHODS
from .blend import blend_normals, rnm, weighted_wrinkle
from .coefficients import MODES, BoneInfluence, VertexCoefficients, bone_influence, theta, vertex_coefficients
from .curves import ANALYTIC, TABLE_SIZE, SampledCurve, bake, load_curve

__all__ = [
    "ANALYTIC",
    "BLEND_METHODS",
    "MODES",
    "TABLE_SIZE",
    "BoneInfluence",
    "SampledCurve",
    "VertexCoefficients",
    "bake",
    "blend_normals",
    "bone_influence",
    "load_curve",
    "rnm",
    "theta",
    "vertex_coefficients",
    "weighted_wrinkle",
]
