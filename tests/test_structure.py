"""The shape of the code: imports run one way (docs/architecture.md's layer table), functions stay short,
the option lists the CLI offers are the library's."""

import ast
import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
SRC = ROOT / "src" / "wrinkles"
MAX_FUNCTION_LINES = 80


def layer_table(readme: str) -> dict[str, int]:
    """``{unit: layer}`` from the architecture page's table rows ``| N | `name` | ... |``."""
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
                bad.append(f"{f}:{line} imports {target}, which docs/architecture.md's layer table does not list")
            elif layers[target] >= layers[u]:
                bad.append(f"{f}:{line}: {u} (layer {layers[u]}) imports {target} (layer {layers[target]})")
    return bad


def test_every_import_runs_down_the_readme_layers():
    layers = layer_table((ROOT / "docs" / "architecture.md").read_text())
    assert {"errors", "io", "acquisition", "render", "cli", "wrinkles"} <= set(layers)
    sources = sorted(SRC.rglob("*.py"))
    units = {str(f.relative_to(ROOT)): unit_of(f) for f in sources}
    missing = sorted({u for u in units.values() if u not in layers})
    assert not missing, f"units missing from docs/architecture.md's layer table: {missing}"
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


# option lists a module may spell out: a documented subset of one of choices' lists
SUBSETS: set[tuple[str, str]] = set()


def spelt_option_lists(path: Path, lists: dict[str, set[str]]) -> list[str]:
    """Every literal tuple, list or set in ``path`` holding two or more names of one of ``lists``
    (an option list written out again instead of taken from :mod:`wrinkles.choices`)."""
    found = []
    tree = ast.parse(path.read_text())
    named = {}
    for node in ast.walk(tree):
        if isinstance(node, ast.Assign) and len(node.targets) == 1 and isinstance(node.targets[0], ast.Name):
            named[id(node.value)] = node.targets[0].id
    for node in ast.walk(tree):
        if isinstance(node, (ast.Tuple, ast.List, ast.Set)):
            names = {e.value for e in node.elts if isinstance(e, ast.Constant) and isinstance(e.value, str)}
            rel = str(path.relative_to(ROOT)) if path.is_relative_to(ROOT) else str(path)
            for list_name, members in lists.items():
                if len(names & members) >= 2 and (rel, named.get(id(node))) not in SUBSETS:
                    found.append(f"{rel}:{node.lineno} spells {list_name}")
    return found


def choice_lists() -> dict[str, set[str]]:
    from wrinkles import choices

    return {
        k: set(v)
        for k, v in vars(choices).items()
        if k.isupper() and isinstance(v, tuple) and len(v) > 1 and all(isinstance(x, str) for x in v)
    }


def test_every_option_list_is_taken_from_choices():
    found = []
    for f in sorted(SRC.rglob("*.py")):
        if f.name != "choices.py":
            found += spelt_option_lists(f, choice_lists())
    assert found == []


def test_the_option_list_check_catches_a_list_written_out(tmp_path):
    f = tmp_path / "m.py"
    f.write_text('import argparse\nargparse.ArgumentParser().add_argument("--b", choices=("origin", "tail"))\n')
    assert spelt_option_lists(f, choice_lists()) == [f"{f}:2 spells BONE_POSITIONS"]


MAX_MODULE_LINES = 500
README_MAX_LINES = 200


def test_no_module_in_src_is_longer_than_500_lines():
    long = [
        f"{f.relative_to(ROOT)} ({n})"
        for f in sorted(SRC.rglob("*.py"))
        if (n := len(f.read_text().splitlines())) > MAX_MODULE_LINES
    ]
    assert long == []


def constant_patches(path: Path) -> list[str]:
    """Where a test or benchmark sets a module's UPPER_CASE constant: ``monkeypatch.setattr(m, "X", v)``,
    ``setattr(m, "X", v)`` or ``m.X = v`` (tuning goes through ``dataclasses.replace`` of the parameters
    object instead)."""
    found = []
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Call):
            f = node.func
            name = f.attr if isinstance(f, ast.Attribute) else f.id if isinstance(f, ast.Name) else ""
            if name == "setattr" and len(node.args) >= 2:
                key = node.args[1]
                if isinstance(key, ast.Constant) and isinstance(key.value, str) and key.value.isupper():
                    found.append(f"{path.name}:{node.lineno} sets {key.value}")
        elif isinstance(node, ast.Assign):
            for t in node.targets:
                if isinstance(t, ast.Attribute) and t.attr.isupper() and isinstance(t.value, ast.Name):
                    found.append(f"{path.name}:{node.lineno} sets {t.value.id}.{t.attr}")
    return sorted(found, key=lambda m: int(m.split(":")[1].split()[0]))


def test_no_test_or_benchmark_patches_a_module_constant():
    files = sorted((ROOT / "tests").rglob("*.py")) + sorted((ROOT / "benchmarks").glob("*.py"))
    assert [p for f in files for p in constant_patches(f)] == []


def test_the_constant_patch_check_catches_one(tmp_path):
    f = tmp_path / "t.py"
    f.write_text(
        'def test(monkeypatch):\n    monkeypatch.setattr(valleys, "BROAD_RADIUS", 0)\n    pipeline.CUBIC_WARP = False\n'
    )
    assert constant_patches(f) == ["t.py:2 sets BROAD_RADIUS", "t.py:3 sets pipeline.CUBIC_WARP"]


# the acquisition's module-level constants that are not tuning: numerical guards and working sizes
ACQUISITION_CONSTANTS = {
    "BLOCK_ROWS", "WORK_SIZE", "SKIN_WORK_SIZE", "SIGNS", "POSTERIOR_Z", "INTERMEDIATES", "METHODS",
    "RATIO_CONTRAST", "EPS", "MEDIAN_SAMPLES", "DEFAULTS", "LITERAL_BLUR", "DETECTED_SMOOTHING", "ImageLike",
    "MAX_FLASH_OFFSET",
}  # fmt: skip


def test_the_acquisitions_tuning_lives_in_its_parameters_object():
    """Every tuning value of the acquisition is a field of ``RobustParams`` (or, for section 3.1 and the
    landmarks' smoothing, a named default beside it in ``params.py``): no module holds one of its own."""
    found = []
    for f in sorted((SRC / "acquisition").glob("*.py")):
        for node in ast.parse(f.read_text()).body:
            targets = (
                node.targets
                if isinstance(node, ast.Assign)
                else [node.target]
                if isinstance(node, ast.AnnAssign)
                else []
            )
            for t in targets:
                if isinstance(t, ast.Name) and t.id[:1].isupper() and t.id not in ACQUISITION_CONSTANTS:
                    found.append(f"{f.name}:{node.lineno} {t.id}")
    assert found == []


def test_the_readme_is_a_front_door():
    """At most 200 lines, no link outside the repository, no test count typed by hand."""
    text = (ROOT / "README.md").read_text()
    assert len(text.splitlines()) <= README_MAX_LINES
    assert "../" not in text and "shared/" not in text
    assert not re.search(r"\b\d+ (tests|passed)\b", text)


def test_the_docs_point_nowhere_outside_the_repository():
    for f in [ROOT / "README.md", ROOT / "CHANGELOG.md", *sorted((ROOT / "docs").rglob("*.md"))]:
        for target in re.findall(r"\]\(([^)#\s]+)", f.read_text()):
            if "://" in target:
                continue
            assert (f.parent / target).resolve().is_relative_to(ROOT), f"{f.relative_to(ROOT)} links to {target}"
            assert (f.parent / target).exists(), f"{f.relative_to(ROOT)} links to the missing {target}"


def numpydoc_gaps(obj, name: str) -> list[str]:
    """What numpydoc sections ``obj`` lacks: a class, Attributes or Parameters; a function,
    Parameters (where it takes any) and Returns."""
    import inspect

    doc = inspect.getdoc(obj) or ""
    if inspect.isclass(obj):
        ok = "Attributes\n----------" in doc or "Parameters\n----------" in doc
        return [] if ok else [f"{name}: Attributes"]
    gaps = []
    if inspect.signature(obj).parameters and "Parameters\n----------" not in doc:
        gaps.append(f"{name}: Parameters")
    if "Returns\n-------" not in doc:
        gaps.append(f"{name}: Returns")
    return gaps


def cli_facing() -> list[tuple[str, str]]:
    """``(module, name)`` of every library function or class the CLI's modules import."""
    names = set()
    for f in sorted((SRC / "cli").glob("*.py")):
        for node in ast.walk(ast.parse(f.read_text())):
            if isinstance(node, ast.ImportFrom) and node.level == 2 and node.module:
                names |= {(f"wrinkles.{node.module}", a.name) for a in node.names}
    return sorted(names)


def test_the_public_api_and_what_the_cli_calls_are_documented_with_numpydoc():
    """Everything ``wrinkles.__all__`` names, and every library function the CLI imports, has its
    numpydoc sections (shapes, units and equation numbers go there)."""
    import importlib
    import inspect

    import wrinkles

    objects = [(name, getattr(wrinkles, name)) for name in wrinkles.__all__]
    objects += [(f"{m}.{n}", getattr(importlib.import_module(m), n)) for m, n in cli_facing()]
    missing = []
    for name, obj in objects:
        if inspect.ismodule(obj) or not callable(obj):
            continue
        missing += numpydoc_gaps(obj, name)
    assert len(objects) > 40 and missing == []


def test_the_reference_pages_are_what_the_code_says():
    """docs/reference/cli.md (every --help) and parameters.md (every RobustParams field) are current."""
    import importlib.util

    spec = importlib.util.spec_from_file_location("reference_pages", ROOT / "tools" / "reference_pages.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    for name, make in mod.PAGES.items():
        page = (ROOT / "docs" / "reference" / name).read_text()
        assert page == make(), f"docs/reference/{name} is stale: run .venv/bin/python tools/reference_pages.py"


@pytest.mark.slow
@pytest.mark.parametrize(
    "script",
    sorted(
        p.name for p in (ROOT / "benchmarks").glob("*.py") if p.name not in ("validation_page.py", "figure_tiles.py")
    ),
)
def test_every_benchmark_script_starts(script):
    """A benchmark's ``--help`` runs: its imports still resolve after the library moves."""
    import subprocess
    import sys

    r = subprocess.run(
        [sys.executable, str(ROOT / "benchmarks" / script), "--help"], capture_output=True, text=True, timeout=120
    )
    assert r.returncode == 0 and "usage:" in r.stdout, r.stderr[-500:]
