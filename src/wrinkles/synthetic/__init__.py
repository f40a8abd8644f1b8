"""The project's own ground-truth generators (photo pairs with known creases)."""

from .skin import CLEAN, PROFILES, REALISTIC, Crease, SkinConfig, SkinPair, crease_height, render_pair

__all__ = ["CLEAN", "PROFILES", "REALISTIC", "Crease", "SkinConfig", "SkinPair", "crease_height", "render_pair"]
