"""Atomic writes and output-path checks: nothing is ever half-written, inputs are never touched."""

from __future__ import annotations

import os
import tempfile
from collections.abc import Iterable
from pathlib import Path

from ..errors import WrinklesError


def atomic_write_bytes(path: str | os.PathLike, data: bytes) -> Path:
    """Write ``data`` to a temporary file beside ``path``, then rename it over ``path``.

    Parameters
    ----------
    path : str or path
        The file to write; its folder must exist.
    data : bytes
        The whole content.

    Returns
    -------
    Path
        ``path``. Nothing is left half-written: a failure removes the temporary file.
    """
    path = Path(path)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    try:
        with os.fdopen(fd, "wb") as f:
            f.write(data)
        os.chmod(tmp, 0o644)
        os.replace(tmp, path)
    except BaseException:
        try:
            os.unlink(tmp)
        except FileNotFoundError:
            pass
        raise
    return path


def _same_file(a: Path, b: Path) -> bool:
    try:
        if a.exists() and b.exists():
            return os.path.samefile(a, b)
    except OSError:
        pass
    return a.resolve() == b.resolve()


def check_output_path(
    path: str | os.PathLike,
    *,
    extensions: Iterable[str],
    inputs: Iterable[str | os.PathLike | None] = (),
    what: str = "output",
) -> Path:
    """Validate an output path before any work is done.

    Raises :class:`WrinklesError` when the extension is not one of ``extensions``, the folder does
    not exist, or the path names one of the ``inputs``.

    Parameters
    ----------
    path : str or path
        The output file.
    extensions : iterable of str
        The suffixes allowed (``".png"``), lower case.
    inputs : iterable of path or None
        The command's inputs, none of which may be overwritten.
    what : str
        How the error names it.

    Returns
    -------
    Path
    """
    path = Path(path)
    exts = tuple(e.lower() for e in extensions)
    if path.suffix.lower() not in exts:
        raise WrinklesError(
            f"{what} {str(path)!r}: unknown extension {path.suffix or '(none)'!r} (use {', '.join(exts)})"
        )
    parent = path.parent if str(path.parent) else Path(".")
    if not parent.is_dir():
        raise WrinklesError(f"{what} {str(path)!r}: folder {str(parent)!r} does not exist")
    if path.is_dir():
        raise WrinklesError(f"{what} {str(path)!r} is a folder")
    for inp in inputs:
        if inp is not None and not _is_array(inp) and _same_file(path, Path(inp)):
            raise WrinklesError(f"{what} {str(path)!r} is also an input; refusing to overwrite it")
    return path


def check_output_dir(path: str | os.PathLike, *, what: str = "output folder") -> Path:
    """Validate an output folder before any work: it is a folder, or its parent exists (it is made
    only when something is written into it).

    Parameters
    ----------
    path : str or path
        The folder.
    what : str
        How the error names it (a flag, say).

    Returns
    -------
    Path

    Raises
    ------
    WrinklesError
        It is a file, or its parent folder does not exist.
    """
    path = Path(path)
    if path.exists() and not path.is_dir():
        raise WrinklesError(f"{what} {str(path)!r} exists and is not a folder")
    parent = path.parent if str(path.parent) else Path(".")
    if not path.exists() and not parent.is_dir():
        raise WrinklesError(f"{what} {str(path)!r}: folder {str(parent)!r} does not exist")
    return path


def _is_array(x) -> bool:
    return hasattr(x, "shape") and hasattr(x, "dtype")
