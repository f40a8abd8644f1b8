"""The demo: everything built by the project itself, so `make demo` needs nothing else."""

from .acquisition import build_acquisition_demo
from .build import build_face_demo

__all__ = ["build_acquisition_demo", "build_face_demo"]
