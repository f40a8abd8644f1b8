"""Write the reference pages made from the code itself (never typed):

- ``docs/reference/cli.md``: every command's ``--help``, as the CLI prints it;
- ``docs/reference/parameters.md``: every field of ``RobustParams``, its default and meaning.

    .venv/bin/python tools/reference_pages.py

``tests/test_structure.py`` checks both pages are what this writes.
"""

from __future__ import annotations

import argparse
import dataclasses
import os
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
WIDTH = "100"  # argparse wraps to $COLUMNS; fixed so the page does not depend on the terminal
NOTE = "*Written by `tools/reference_pages.py` from the code; do not edit, run it again.*"


def cli_page() -> str:
    """The CLI reference's markdown."""
    from wrinkles.cli import build_parser

    old = os.environ.get("COLUMNS")
    os.environ["COLUMNS"] = WIDTH
    try:
        return _cli_page(build_parser())
    finally:
        if old is None:
            del os.environ["COLUMNS"]
        else:
            os.environ["COLUMNS"] = old


def _cli_page(parser: argparse.ArgumentParser) -> str:
    sub = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    lines = ["# Command-line reference", "", NOTE, "", "```", parser.format_help().rstrip(), "```"]
    for name, p in sub.choices.items():
        lines += ["", f"## `wrinkles {name}`", "", "```", p.format_help().rstrip(), "```"]
    return "\n".join(lines) + "\n"


def parameters_page() -> str:
    """The robust method's tuning values as a markdown table."""
    from wrinkles.acquisition.params import DETECTED_SMOOTHING, LITERAL_BLUR, RobustParams, describe

    lines = [
        "# The acquisition's tuning",
        "",
        NOTE,
        "",
        "Every tuning value of the robust method is a field of `wrinkles.acquisition.params.RobustParams`,",
        "passed as `AcquisitionOptions(robust=replace(RobustParams(), field=value))` and recorded whole in",
        "`report.json` (`parameters.robust`). Lengths are pixels of a reference face (`face_reference`,",
        "landmark span); each acquisition scales them by its face's size. What each part buys is in",
        "[the method](../method.md).",
        "",
        "| field | default | meaning |",
        "|---|---|---|",
    ]
    for f in dataclasses.fields(RobustParams):
        lines.append(f"| `{f.name}` | `{f.default!r}` | {describe(f.name)} |")
    lines += [
        "",
        f"Beside it: section 3.1's blur, `LITERAL_BLUR` = `{LITERAL_BLUR!r}` px (round), and the thin-plate",
        f"regularisation for detected landmarks, `DETECTED_SMOOTHING` = `{DETECTED_SMOOTHING!r}` (given ones: 0).",
    ]
    return "\n".join(lines) + "\n"


PAGES = {"cli.md": cli_page, "parameters.md": parameters_page}


def main() -> None:
    """Write every page (atomically) under docs/reference/."""
    for name, make in PAGES.items():
        out = ROOT / "docs" / "reference" / name
        text = make()
        tmp = out.with_suffix(".md.tmp")
        tmp.write_text(text)
        tmp.replace(out)
        print(f"wrote {out} ({len(text.splitlines())} lines)")


if __name__ == "__main__":
    main()
