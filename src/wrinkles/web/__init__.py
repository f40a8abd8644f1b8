"""The browser viewer: one self-contained HTML page where three.js and the ``wrinkles-three`` module
(``js/``) draw a character's wrinkles, all inlined."""

from .page import viewer_html
from .scene import page_config

__all__ = ["page_config", "viewer_html"]
