"""The viewer page: ``assets/viewer.html`` with the glb, three.js, its GLTFLoader, the
``wrinkles-three`` module (``js/src``) and ``assets/viewer.mjs`` inlined, so that the one file works
from disk, offline, with no server and no download. The module is the one implementation of the
runtime maths in JavaScript; three.js comes from ``js/node_modules`` (``make`` installs it, pinned
by ``js/package-lock.json``)."""

from __future__ import annotations

import base64
import html
import json
import re
from importlib import resources
from pathlib import Path

from ..errors import WrinklesError

JS = Path(__file__).resolve().parents[3] / "js"  # the repository's js/ (wrinkles-three and its node_modules)
THREE = "node_modules/three"
# (name, file under js/ or an asset of this package, {import specifier: module name}), in load order
MODULES: tuple[tuple[str, str, dict[str, str]], ...] = (
    ("three-core", f"{THREE}/build/three.core.js", {}),
    ("three", f"{THREE}/build/three.module.js", {"./three.core.js": "three-core"}),
    ("buffer-geometry-utils", f"{THREE}/examples/jsm/utils/BufferGeometryUtils.js", {"three": "three"}),
    ("skeleton-utils", f"{THREE}/examples/jsm/utils/SkeletonUtils.js", {"three": "three"}),
    (
        "gltf-loader",
        f"{THREE}/examples/jsm/loaders/GLTFLoader.js",
        {"three": "three", "../utils/BufferGeometryUtils.js": "buffer-geometry-utils", "../utils/SkeletonUtils.js": "skeleton-utils"},
    ),
    ("wrinkles-maths", "src/maths.js", {}),
    ("wrinkles-three", "src/index.js", {"three": "three", "./maths.js": "wrinkles-maths"}),
    ("viewer", "asset:viewer.mjs", {"three": "three", "three/addons/loaders/GLTFLoader.js": "gltf-loader", "wrinkles-three": "wrinkles-three"}),
)  # fmt: skip
IMPORT = re.compile(r"""(\bfrom\s*)(['"])([^'"\n]+)\2""")


def _asset(name: str) -> str:
    return resources.files("wrinkles.web").joinpath("assets", name).read_text(encoding="utf-8")


def _version() -> str:
    from importlib.metadata import PackageNotFoundError, version

    try:
        return version("wrinkles")
    except PackageNotFoundError:
        return "unknown"


def _source(path: str) -> str:
    if path.startswith("asset:"):
        return _asset(path[len("asset:") :])
    f = JS / path
    if not f.is_file():
        raise WrinklesError(
            f"three.js is not installed ({f} is missing): run `make` in the wrinkles checkout (npm ci --prefix js)"
        )
    return f.read_text(encoding="utf-8")


def inlined_modules() -> list[dict]:
    """Every module of the page, in load order: its name and its code (base64), each import of
    another module written ``'__MODULE:name__'`` (the page puts the blob URLs there)."""
    out = []
    for name, path, imports in MODULES:

        def pointed(m: re.Match, imports: dict[str, str] = imports) -> str:
            spec = m.group(3)
            return f"{m.group(1)}{m.group(2)}__MODULE:{imports[spec]}__{m.group(2)}" if spec in imports else m.group(0)

        code = IMPORT.sub(pointed, _source(path))
        out.append({"name": name, "code": base64.b64encode(code.encode("utf-8")).decode()})
    return out


def three_version() -> str:
    """The version of the three.js the page inlines."""
    pkg = JS / THREE / "package.json"
    return json.loads(pkg.read_text())["version"] if pkg.is_file() else "missing"


def viewer_html(config: dict, glb: bytes, title: str, glb_name: str = "character.glb") -> str:
    """The page's text: the glb (base64), three.js and the module inlined, ``config`` as JSON.

    Parameters
    ----------
    config : dict
        :func:`~wrinkles.web.scene.page_config`'s (the camera, the placeholder skin, Eq. 5's mode).
    glb : bytes
        The character with its wrinkles (``extras.wrinkles``), drawn by the page and offered for download.
    title : str
        The page's title.
    glb_name : str
        The download's file name.

    Returns
    -------
    str
        One self-contained HTML page (WebGL 2, no network).

    Raises
    ------
    WrinklesError
        three.js is not installed beside the module (``js/node_modules``).
    """
    values = {
        "VERSION": html.escape(_version()),
        "THREE": html.escape(three_version()),
        "TITLE": html.escape(title),
        "GLB_NAME": html.escape(glb_name, quote=True),
        "CONFIG": json.dumps(config, separators=(",", ":")).replace("</", "<\\/"),  # never closes the script
        "MODULES": json.dumps(inlined_modules(), separators=(",", ":")),
        "GLB": base64.b64encode(glb).decode(),
    }
    # one pass over the template: text put in is never searched for placeholders again
    return re.sub(r"__([A-Z_]+)__", lambda m: values[m.group(1)], _asset("viewer.html"))
