"""The viewer page: ``assets/viewer.html`` with the scene, the glb and ``assets/viewer.js`` inlined, so
the one file works from disk, offline, with no server and no download."""

from __future__ import annotations

import base64
import html
import json
import re
from importlib import resources


def _asset(name: str) -> str:
    return resources.files("wrinkles.web").joinpath("assets", name).read_text(encoding="utf-8")


def _version() -> str:
    from importlib.metadata import PackageNotFoundError, version

    try:
        return version("wrinkles")
    except PackageNotFoundError:
        return "unknown"


def viewer_html(scene: dict, glb: bytes, title: str, glb_name: str = "character.glb") -> str:
    """The page's text: ``scene`` (:func:`wrinkles.web.scene.build_scene`) as JSON, ``glb`` base64.

    Parameters
    ----------
    scene : dict
        :func:`~wrinkles.web.scene.build_scene`'s.
    glb : bytes
        The character, embedded for the page's download link.
    title : str
        The page's title.
    glb_name : str
        The download's file name.

    Returns
    -------
    str
        One self-contained HTML page (WebGL 2, no network).
    """
    values = {
        "VERSION": html.escape(_version()),
        "TITLE": html.escape(title),
        "GLB_NAME": html.escape(glb_name, quote=True),
        "SCENE": json.dumps(scene, separators=(",", ":")).replace("</", "<\\/"),  # never closes the script
        "GLB": base64.b64encode(glb).decode(),
        "VIEWER_JS": _asset("viewer.js"),
    }
    # one pass over the template: text put in is never searched for placeholders again
    return re.sub(r"__([A-Z_]+)__", lambda m: values[m.group(1)], _asset("viewer.html"))
