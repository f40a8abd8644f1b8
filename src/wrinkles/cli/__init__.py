"""The ``wrinkles`` command line: ``build_parser()`` and ``main(argv) -> int``.

Bad input (a :class:`~wrinkles.errors.WrinklesError`) becomes one line on stderr and exit code 2;
heavy imports happen inside the subcommand that needs them.
"""

from __future__ import annotations

import argparse
import sys

from ..errors import WrinklesError
from . import acquire as _acquire
from . import coefficients as _coefficients
from . import demo as _demo
from . import info as _info
from . import landmarks as _landmarks
from . import render as _render
from . import view as _view

PROG = "wrinkles"


class _Parser(argparse.ArgumentParser):
    """argparse with one-line errors (exit 2) instead of the usage block."""

    def error(self, message: str):  # noqa: D401 - argparse API
        self.exit(2, f"{self.prog}: error: {message} (see --help)\n")


def build_parser() -> argparse.ArgumentParser:
    from .. import __version__

    parser = _Parser(
        prog=PROG,
        description="Facial wrinkles from two photos, animated on a skinned face (Dutreve et al. 2011).",
    )
    parser.add_argument("--version", action="version", version=f"{PROG} {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    sub.required = True
    _acquire.add_parser(sub)
    _landmarks.add_parsers(sub)
    _info.add_parser(sub)
    _coefficients.add_parser(sub)
    _render.add_parser(sub)
    _view.add_parser(sub)
    _demo.add_parser(sub)
    return parser


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    try:
        args = parser.parse_args(argv)
    except SystemExit as e:  # --help, --version, usage errors
        return int(e.code or 0)
    try:
        return int(args.run(args) or 0)
    except WrinklesError as e:
        print(f"{PROG} {args.command}: error: {e}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(f"{PROG}: interrupted", file=sys.stderr)
        return 130


def entry_point() -> None:
    sys.exit(main())
