"""Section 3.2: a wrinkle normal map from the photo frame into a character's UV frame."""

from .normalmap import adapt_normal_map, jacobian_rotation, warp_normals
from .uv import UVAdaptation, UVLandmarks, adapt_to_uv, pad_gutters, read_uv_landmarks, uv_coverage

__all__ = [
    "UVAdaptation",
    "UVLandmarks",
    "adapt_normal_map",
    "adapt_to_uv",
    "jacobian_rotation",
    "pad_gutters",
    "read_uv_landmarks",
    "uv_coverage",
    "warp_normals",
]
