"""Automatic landmarks (MediaPipe face mesh, 478 points, irises from its iris network) and wrinkle-zone masks."""

from .detect import FaceLandmarks, detect_landmarks
from .preview import landmarks_preview, regions_preview
from .regions import REGIONS, parse_regions, region_mask, region_masks
from .scheme import SCHEME

__all__ = [
    "REGIONS",
    "SCHEME",
    "FaceLandmarks",
    "detect_landmarks",
    "landmarks_preview",
    "parse_regions",
    "region_mask",
    "region_masks",
    "regions_preview",
]
