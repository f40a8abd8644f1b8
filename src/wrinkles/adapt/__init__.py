"""Section 3.2: a wrinkle normal map from the photo frame into a character's UV frame."""

from .normalmap import adapt_normal_map, jacobian_rotation, warp_normals

__all__ = ["adapt_normal_map", "jacobian_rotation", "warp_normals"]
