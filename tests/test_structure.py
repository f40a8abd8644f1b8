"""The shape of the code: imports run one way (the README's layer table), functions stay short,
the option lists the CLI offers are the library's."""

import ast
import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
SRC = ROOT / "src" / "wrinkles"
MAX_FUNCTION_LINES = 80


def layer_table(readme: str) -> dict[str, int]:
    """``{unit: layer}`` from the README's table rows ``| N | `name` | ... |``."""
    layers = {}
    for m in re.finditer(r"^\| (\d+) \| `([\w.]+?)(?:\.py|/)?` \|", readme, flags=re.M):
        name = m.group(2)
        layers["wrinkles" if name == "__init__" else name] = int(m.group(1))
    return layers


def unit_of(path: Path) -> str:
    """The layer unit of a source file: its subpackage, or the top-level module's name."""
    rel = path.relative_to(SRC).with_suffix("")
    if len(rel.parts) > 1:
        return rel.parts[0]
    return "wrinkles" if rel.parts[0] == "__init__" else rel.parts[0]


def imported_units(path: Path) -> set[tuple[str, int]]:
    """The units a file imports from inside the package, with the line of each import."""
    pkg = path.relative_to(SRC).parent.parts
    out = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.ImportFrom) and node.level:
            base = list(pkg[: len(pkg) - (node.level - 1)])
            mod = base + (node.module.split(".") if node.module else [])
            if mod:
                out.add((mod[0], node.lineno))
            else:  # from .. import x: a unit, or a name of the package's __init__
                for a in node.names:
                    out.add(
                        (
                            a.name if (SRC / a.name).exists() or (SRC / f"{a.name}.py").exists() else "wrinkles",
                            node.lineno,
                        )
                    )
        elif isinstance(node, (ast.Import, ast.ImportFrom)):
            names = [node.module] if isinstance(node, ast.ImportFrom) else [a.name for a in node.names]
            for n in names:
                if n and n.split(".")[0] == "wrinkles":
                    out.add((n.split(".")[1] if "." in n else "wrinkles", node.lineno))
    return out


def upward_imports(files: dict[str, set[tuple[str, int]]], units: dict[str, str], layers: dict[str, int]) -> list[str]:
    """Every import of a unit at the same or a higher layer than the importer's, as messages."""
    bad = []
    for f, imports in files.items():
        u = units[f]
        for target, line in imports:
            if target == u:
                continue
            if target not in layers:
                bad.append(f"{f}:{line} imports {target}, which the README's layer table does not list")
            elif layers[target] >= layers[u]:
                bad.append(f"{f}:{line}: {u} (layer {layers[u]}) imports {target} (layer {layers[target]})")
    return bad


def test_every_import_runs_down_the_readme_layers():
    layers = layer_table((ROOT / "README.md").read_text())
    assert {"errors", "io", "acquisition", "render", "cli", "wrinkles"} <= set(layers)
    sources = sorted(SRC.rglob("*.py"))
    units = {str(f.relative_to(ROOT)): unit_of(f) for f in sources}
    missing = sorted({u for u in units.values() if u not in layers})
    assert not missing, f"units missing from the README's layer table: {missing}"
    files = {str(f.relative_to(ROOT)): imported_units(f) for f in sources}
    assert upward_imports(files, units, layers) == []


def test_the_import_check_catches_an_upward_import():
    layers = {"io": 2, "cli": 7}
    files = {"src/wrinkles/io/x.py": {("cli", 3)}, "src/wrinkles/cli/y.py": {("io", 5)}}
    units = {"src/wrinkles/io/x.py": "io", "src/wrinkles/cli/y.py": "cli"}
    assert upward_imports(files, units, layers) == ["src/wrinkles/io/x.py:3: io (layer 2) imports cli (layer 7)"]


def docstring_lines(node: ast.AST) -> int:
    """How many lines a function's docstring takes (numpydoc sections do not count against its length)."""
    body = getattr(node, "body", [])
    if body and isinstance(body[0], ast.Expr) and isinstance(getattr(body[0], "value", None), ast.Constant):
        if isinstance(body[0].value.value, str):
            return body[0].end_lineno - body[0].lineno + 1
    return 0


def test_no_function_in_src_is_longer_than_80_lines():
    long = []
    for f in sorted(SRC.rglob("*.py")):
        for node in ast.walk(ast.parse(f.read_text())):
            if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
                n = node.end_lineno - node.lineno + 1 - docstring_lines(node)
                if n > MAX_FUNCTION_LINES:
                    long.append(f"{f.relative_to(ROOT)}:{node.lineno} {node.name} ({n} lines)")
    assert long == []


def test_no_test_module_imports_another():
    for f in sorted((ROOT / "tests").glob("test_*.py")):
        for node in ast.walk(ast.parse(f.read_text())):
            if isinstance(node, ast.ImportFrom) and node.module:
                assert not node.module.startswith("test_"), f"{f.name} imports {node.module}"
            if isinstance(node, ast.Import):
                assert not any(a.name.startswith("test_") for a in node.names), f.name


@pytest.mark.parametrize(
    "choices_name, library",
    [
        ("ACQUISITION_METHODS", "wrinkles.acquisition.options:METHODS"),
        ("COEFFICIENT_MODES", "wrinkles.animate.coefficients:MODES"),
        ("BLENDS", "wrinkles.animate.blend:METHODS"),
        ("BONE_POSITIONS", "wrinkles.rig.bones:MODES"),
        ("CURVES", "wrinkles.animate.curves:ANALYTIC"),
        ("VIEWS", "wrinkles.render.scene:VIEWS"),
        ("SIGNS", "wrinkles.acquisition.normals:SIGNS"),
    ],
)
def test_the_library_uses_the_one_list_of_each_option(choices_name, library):
    import importlib

    from wrinkles import choices

    mod, name = library.split(":")
    assert tuple(getattr(importlib.import_module(mod), name)) == getattr(choices, choices_name)
