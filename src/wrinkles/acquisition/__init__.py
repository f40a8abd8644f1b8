"""Acquisition (paper section 3.1): two photos to a wrinkle normal map."""

from .masks import feather_mask, hull_mask
from .normals import apply_mask, normals_from_ratio
from .pipeline import METHODS, AcquisitionResult, acquire
from .ratio import blur, luminance, masked_lowpass, ratio_image, weighted_median

__all__ = [
    "METHODS",
    "AcquisitionResult",
    "acquire",
    "apply_mask",
    "blur",
    "feather_mask",
    "hull_mask",
    "luminance",
    "masked_lowpass",
    "normals_from_ratio",
    "ratio_image",
    "weighted_median",
]
