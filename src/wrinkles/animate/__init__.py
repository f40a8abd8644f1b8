"""Runtime maths of section 4: Eq. 4 to 8 and modulation curves (pure NumPy)."""

from .blend import METHODS as BLEND_METHODS
from .blend import blend_normals, rnm, weighted_wrinkle
from .coefficients import (
    MODES,
    MORPH_REGION,
    BoneInfluence,
    MorphInfluence,
    VertexCoefficients,
    bone_influence,
    combine,
    theta,
    vertex_coefficients,
)
from .curves import ANALYTIC, TABLE_SIZE, SampledCurve, bake, load_curve

__all__ = [
    "ANALYTIC",
    "BLEND_METHODS",
    "MODES",
    "MORPH_REGION",
    "TABLE_SIZE",
    "BoneInfluence",
    "MorphInfluence",
    "SampledCurve",
    "VertexCoefficients",
    "bake",
    "blend_normals",
    "bone_influence",
    "combine",
    "load_curve",
    "rnm",
    "theta",
    "vertex_coefficients",
    "weighted_wrinkle",
]
