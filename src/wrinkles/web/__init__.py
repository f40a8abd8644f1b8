"""The browser viewer: one self-contained HTML page (WebGL2) that draws a character's wrinkles with the
desktop renderer's maths, its GLSL ES assembled from ``render/shaders/face.glsl``."""

from .page import viewer_html
from .scene import build_scene

__all__ = ["build_scene", "viewer_html"]
