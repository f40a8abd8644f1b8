"""The ``wrinkles`` command line: ``build_parser()`` and ``main(argv) -> int``.

The error policy (:mod:`wrinkles.errors`): bad input (a :class:`~wrinkles.errors.WrinklesError`)
becomes one line on stderr and exit code 2; anything else is a bug of ours: one line naming it and
exit code 1, with the traceback under ``--debug``. Heavy imports happen inside the subcommand that
needs them.
"""

from __future__ import annotations

import argparse
import os
import sys
import traceback

from ..errors import InternalError, WrinklesError
from . import acquire as _acquire
from . import adapt as _adapt
from . import coefficients as _coefficients
from . import curve as _curve
from . import demo as _demo
from . import export as _export
from . import fitpose as _fitpose
from . import info as _info
from . import landmarks as _landmarks
from . import poses as _poses
from . import render as _render
from . import track as _track
from . import uvlandmarks as _uvlandmarks
from . import view as _view
from . import web as _web

PROG = "wrinkles"


class _Parser(argparse.ArgumentParser):
    """argparse with one-line errors (exit 2) instead of the usage block."""

    def error(self, message: str):
        self.exit(2, f"{self.prog}: error: {message} (see --help)\n")


def build_parser() -> argparse.ArgumentParser:
    """The ``wrinkles`` argument parser with every subcommand."""
    from .. import __version__

    parser = _Parser(
        prog=PROG,
        description="Facial wrinkles from two photos, animated on a skinned face (Dutreve et al. 2011).",
    )
    parser.add_argument("--version", action="version", version=f"{PROG} {__version__}")
    parser.add_argument("--debug", action="store_true", help="show the traceback of an internal error")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    sub.required = True
    _acquire.add_parser(sub)
    _landmarks.add_parsers(sub)
    _uvlandmarks.add_parser(sub)
    _adapt.add_parser(sub)
    _fitpose.add_parser(sub)
    _poses.add_parser(sub)
    _export.add_parser(sub)
    _info.add_parser(sub)
    _coefficients.add_parser(sub)
    _curve.add_parser(sub)
    _track.add_parser(sub)
    _render.add_parser(sub)
    _view.add_parser(sub)
    _web.add_parser(sub)
    _demo.add_parser(sub)
    return parser


def main(argv: list[str] | None = None) -> int:
    """Run one command; returns the exit code (0 done, 1 internal error, 2 bad input, 130 interrupted)."""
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
    except BrokenPipeError:
        raise  # the reader of stdout went away: entry_point ends quietly
    except KeyboardInterrupt:
        print(f"{PROG}: interrupted", file=sys.stderr)
        return 130
    except Exception as e:  # a bug: InternalError, or anything unexpected
        if args.debug:
            traceback.print_exc()
        what = "internal error" if isinstance(e, InternalError) else f"internal error ({type(e).__name__})"
        hint = "" if args.debug else " (a bug in wrinkles; --debug shows the traceback)"
        print(f"{PROG} {args.command}: {what}: {e}{hint}", file=sys.stderr)
        return 1


def entry_point() -> None:
    """The ``wrinkles`` console script; a closed stdout (``wrinkles info ... | head``) ends quietly."""
    try:
        code = main()
        sys.stdout.flush()
    except BrokenPipeError:
        # the reader went away: point stdout at /dev/null so the interpreter's final flush is silent
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        code = 0
    sys.exit(code)
