"""Warps: thin-plate splines, dense maps from a coarse grid, image warping."""

from .grid import CoordMap, default_step, dense_map, inside, warp_image
from .tps import ThinPlateSpline, check_landmark_pair, check_landmarks, fit_tps

__all__ = [
    "CoordMap",
    "ThinPlateSpline",
    "check_landmark_pair",
    "check_landmarks",
    "default_step",
    "dense_map",
    "fit_tps",
    "inside",
    "warp_image",
]
