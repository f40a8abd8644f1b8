"""File I/O: photos, greyscale masks, landmark files, normal-map PNGs, atomic writes."""

from .atomic import atomic_write_bytes, check_output_dir, check_output_path
from .images import encode_png, read_grey, read_image, to_uint8, write_png
from .landmarks import FORMATS as LANDMARK_FORMATS
from .landmarks import Landmarks, format_landmarks, read_landmark_file, read_landmarks, write_landmarks
from .normalmaps import encode_normal_map, quantize_normals, read_normal_map, write_normal_map

__all__ = [
    "LANDMARK_FORMATS",
    "Landmarks",
    "atomic_write_bytes",
    "check_output_dir",
    "check_output_path",
    "encode_normal_map",
    "encode_png",
    "format_landmarks",
    "quantize_normals",
    "read_grey",
    "read_image",
    "read_landmark_file",
    "read_landmarks",
    "read_normal_map",
    "to_uint8",
    "write_landmarks",
    "write_normal_map",
    "write_png",
]
