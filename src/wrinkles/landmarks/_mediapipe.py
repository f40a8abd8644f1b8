"""The one place that talks to MediaPipe's runtime: its import, and silencing its logging."""

from __future__ import annotations

import contextlib
import os
import sys
import warnings

from ..errors import WrinklesError


@contextlib.contextmanager
def quiet():
    """Silence MediaPipe's C++ logging (it writes to fd 2) and its Python deprecation warnings."""
    os.environ.setdefault("GLOG_minloglevel", "2")
    os.environ.setdefault("TF_CPP_MIN_LOG_LEVEL", "3")
    sys.stderr.flush()
    saved = os.dup(2)
    devnull = os.open(os.devnull, os.O_WRONLY)
    try:
        os.dup2(devnull, 2)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            yield
    finally:
        sys.stderr.flush()
        os.dup2(saved, 2)
        os.close(saved)
        os.close(devnull)


def missing(e: ImportError) -> WrinklesError:
    return WrinklesError(
        f"automatic landmarks need mediapipe==0.10.14 ({e}); run `make demo` or "
        "pip install --no-deps mediapipe==0.10.14 -r requirements-landmarks.txt"
    )
