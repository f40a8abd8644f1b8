"""Reading small JSON files with errors that name the file."""

from __future__ import annotations

import json
import os
from pathlib import Path

from ..errors import WrinklesError


def read_json(path: str | os.PathLike, what: str):
    """The parsed content of a JSON file; :class:`WrinklesError` if missing or malformed."""
    path = Path(path)
    if not path.is_file():
        raise WrinklesError(f"{what} {str(path)!r}: no such file")
    try:
        return json.loads(path.read_text(encoding="utf-8"))
    except UnicodeDecodeError:
        raise WrinklesError(f"{what} {str(path)!r}: not a text file") from None
    except json.JSONDecodeError as e:
        raise WrinklesError(f"{what} {str(path)!r}: malformed JSON ({e.msg} at line {e.lineno})") from None
