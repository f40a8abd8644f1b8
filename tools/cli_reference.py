"""Write docs/reference/cli.md: every command's ``--help``, as the CLI prints it (never typed).

    .venv/bin/python tools/cli_reference.py [OUT.md]     (default docs/reference/cli.md)

``tests/test_structure.py`` checks the page is what this writes.
"""

from __future__ import annotations

import argparse
import os
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
WIDTH = "100"  # argparse wraps to $COLUMNS; fixed so the page does not depend on the terminal


def page() -> str:
    """The reference page's markdown."""
    from wrinkles.cli import build_parser

    old = os.environ.get("COLUMNS")
    os.environ["COLUMNS"] = WIDTH
    try:
        return _page(build_parser())
    finally:
        if old is None:
            del os.environ["COLUMNS"]
        else:
            os.environ["COLUMNS"] = old


def _page(parser: argparse.ArgumentParser) -> str:
    sub = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    lines = [
        "# Command-line reference",
        "",
        "*Written by `tools/cli_reference.py` from the CLI's own `--help`; do not edit, run it again.*",
        "",
        "```",
        parser.format_help().rstrip(),
        "```",
    ]
    for name, p in sub.choices.items():
        lines += ["", f"## `wrinkles {name}`", "", "```", p.format_help().rstrip(), "```"]
    return "\n".join(lines) + "\n"


def main() -> None:
    """Write the page (atomically) where the first argument says, or to docs/reference/cli.md."""
    out = Path(sys.argv[1]) if len(sys.argv) > 1 else ROOT / "docs" / "reference" / "cli.md"
    text = page()
    tmp = out.with_suffix(".md.tmp")
    tmp.write_text(text)
    tmp.replace(out)
    print(f"wrote {out} ({len(text.splitlines())} lines)")


if __name__ == "__main__":
    main()
