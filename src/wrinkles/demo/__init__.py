"""The demo: everything built by the project itself, so `make demo` needs nothing else."""

from .acquisition import build_acquisition_demo

__all__ = ["build_acquisition_demo"]
