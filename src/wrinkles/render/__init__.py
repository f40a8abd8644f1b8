"""Rendering: moderngl on an OpenGL 3.3 core context passed in by the caller; GLSL in .glsl files."""

from .camera import Camera, frame_points, look_at, ortho_front, orthographic, perspective
from .context import GL_PACKAGES, describe, offscreen_context
from .geometry import tangents_from_uvs, vertex_normals
from .renderer import Renderer
from .scene import BLENDS, MAX_JOINTS, MAX_POSES, VIEWS, View, pack_wrinkle_maps, parse_view

__all__ = [
    "BLENDS",
    "GL_PACKAGES",
    "MAX_JOINTS",
    "MAX_POSES",
    "VIEWS",
    "Camera",
    "Renderer",
    "View",
    "describe",
    "frame_points",
    "look_at",
    "offscreen_context",
    "ortho_front",
    "orthographic",
    "pack_wrinkle_maps",
    "parse_view",
    "perspective",
    "tangents_from_uvs",
    "vertex_normals",
]
