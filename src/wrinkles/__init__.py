"""wrinkles: facial wrinkles captured from two photos and animated on a skinned face.

Implements and extends Dutreve, Meyer and Bouakaz, "Easy acquisition and real-time animation of
facial wrinkles" (2011). Conventions are in :mod:`wrinkles.conventions`.
"""

from . import io
from .acquisition import AcquisitionOptions, AcquisitionResult, acquire
from .animate import bake, blend_normals, bone_influence, load_curve, theta, vertex_coefficients
from .errors import WrinklesError

__version__ = "0.1.0"
__all__ = [
    "AcquisitionOptions",
    "AcquisitionResult",
    "WrinklesError",
    "__version__",
    "acquire",
    "bake",
    "blend_normals",
    "bone_influence",
    "io",
    "load_curve",
    "theta",
    "vertex_coefficients",
]
