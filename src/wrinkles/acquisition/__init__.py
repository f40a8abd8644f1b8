"""Acquisition (paper section 3.1): two photos to a wrinkle normal map."""

from .masks import feather_mask, hull_mask
from .normals import normals_from_ratio
from .options import METHODS, AcquisitionOptions
from .params import RobustParams
from .pipeline import AcquisitionResult, acquire
from .ratio import blur, luminance, ratio_image, shading_lowpass, weighted_median

__all__ = [
    "METHODS",
    "AcquisitionOptions",
    "AcquisitionResult",
    "RobustParams",
    "acquire",
    "blur",
    "feather_mask",
    "hull_mask",
    "luminance",
    "normals_from_ratio",
    "ratio_image",
    "shading_lowpass",
    "weighted_median",
]
