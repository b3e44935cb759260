"""The ``hexiso`` command: one entry point with subcommands.

Each subcommand lives in a module of :mod:`hexiso.cli` that provides
``register(subparsers)``; the parser it adds sets ``handler`` to a function
``run(args) -> int`` (the shared shape, the ``FILE`` and ``--json`` arguments and the
option checks are in :mod:`hexiso.cli.args`). Errors of the
:class:`~hexiso.errors.HexisoError` family are printed without a traceback and give exit
status 2.
"""

from __future__ import annotations

import argparse
import importlib
import sys
from collections.abc import Sequence

from hexiso._version import __version__
from hexiso.errors import HexisoError

__all__ = ["COMMANDS", "build_parser", "main"]

#: The subcommand modules, in the order ``hexiso --help`` lists them.
COMMANDS = (
    "modes",
    "optimize",
    "map",
    "frf",
    "telescope",
    "jitter",
    "budget",
    "montecarlo",
    "superelement",
    "study",
    "cache",
)


def build_parser() -> argparse.ArgumentParser:
    """The argument parser with every subcommand registered."""
    parser = argparse.ArgumentParser(
        prog="hexiso",
        description=(
            "Design Gough-Stewart (hexapod) vibration isolators for space telescopes and "
            "check them with an integrated line-of-sight jitter analysis. SI units."
        ),
    )
    parser.add_argument("--version", action="version", version=f"hexiso {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", required=True)
    for name in COMMANDS:
        module = importlib.import_module(f"hexiso.cli.{name}")
        module.register(sub)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line; return the exit status (0 ok, 2 bad input)."""
    try:
        parser = build_parser()
        args = parser.parse_args(argv)
    except SystemExit as exc:  # argparse: --help (0) or a usage error (2)
        return int(exc.code) if isinstance(exc.code, int) else 2
    except KeyboardInterrupt:
        print("hexiso: interrupted", file=sys.stderr)
        return 130
    try:
        return int(args.handler(args))
    except HexisoError as exc:
        print(f"hexiso {args.command}: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(f"hexiso {args.command}: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
