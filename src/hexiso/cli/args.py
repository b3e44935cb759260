"""The shared shape of a ``hexiso`` subcommand: parser, common arguments, input checks.

Every command module of :mod:`hexiso.cli` provides ``register(sub)`` (called by
:func:`hexiso.cli.build_parser` with the subparsers object) and ``run(args) -> int``.
All seven commands are written on this module, imported as ``cmd``::

    from hexiso.cli import args as cmd

    _HELP = "one line for hexiso --help"
    _DESCRIPTION = '''
    The paragraph of hexiso NAME --help (argparse folds its white space).
    '''

    def register(sub: cmd.Subparsers) -> argparse.ArgumentParser:
        p = cmd.add_command(sub, "modes", run, help=_HELP, description=_DESCRIPTION)
        cmd.add_design_file(p)              # FILE (required; optional=True for [FILE])
        cmd.add_json(p)                     # --json
        p.add_argument(...)                 # the command's own options
        return p

    def run(args: argparse.Namespace) -> int:
        cmd.check_int_range("--modes", args.modes, 1, 200)  # before any work
        progress = cmd.progress_printer(quiet=args.json)    # timed lines on stderr
        ...
        seconds = progress.elapsed()

The options several commands share have one helper each: :func:`add_output` (``--out``),
:func:`add_force` (``--force``),
:func:`add_mesh_size` (``--mesh-size``, mm), :func:`add_points` (``--points``) and
:func:`add_problem` (``--problem`` and ``--decouple``). Each takes the command's own
help text and metavar, so ``hexiso NAME --help`` reads as before; the checks raise the
:class:`~hexiso.errors.InputError` that :func:`hexiso.cli.main` prints without a
traceback (exit status 2).
"""

from __future__ import annotations

import argparse
import sys
import time
from collections.abc import Callable
from typing import TYPE_CHECKING

from hexiso.design import PRESETS
from hexiso.errors import InputError
from hexiso.infra.cache import ModelCache
from hexiso.io.reader import MAX_POINTS
from hexiso.io.telescope import MAX_MESH_SIZE_MM

__all__ = [
    "MAX_MESH_SIZE_MM",
    "MAX_POINTS",
    "Handler",
    "Progress",
    "add_command",
    "add_design_file",
    "add_force",
    "add_json",
    "add_mesh_size",
    "add_no_cache",
    "add_output",
    "add_points",
    "add_problem",
    "check_int_range",
    "check_mesh_size",
    "check_positive",
    "model_cache",
    "progress_printer",
]

#: A command's ``run(args) -> exit status``.
Handler = Callable[[argparse.Namespace], int]

if TYPE_CHECKING:
    #: What ``ArgumentParser.add_subparsers`` returns: where the commands register.
    Subparsers = argparse._SubParsersAction[argparse.ArgumentParser]


def add_command(
    sub: Subparsers, name: str, handler: Handler, *, help: str, description: str
) -> argparse.ArgumentParser:
    """Add a subcommand whose parser dispatches to ``handler``.

    Parameters
    ----------
    sub : argparse subparsers object
        What ``ArgumentParser.add_subparsers`` returned.
    name : str
        The subcommand (``"modes"``).
    handler : callable
        ``run(args) -> int``, stored as ``args.handler``.
    help, description : str
        The one-line help of ``hexiso --help`` and the paragraph of ``hexiso NAME --help``.

    Returns
    -------
    argparse.ArgumentParser
        The subcommand's parser, for its own arguments.
    """
    p: argparse.ArgumentParser = sub.add_parser(name, help=help, description=description)
    p.set_defaults(handler=handler)
    return p


def add_design_file(
    p: argparse.ArgumentParser, *, optional: bool = False, help: str = "TOML design file"
) -> None:
    """Add the ``FILE`` positional (``args.file``; None when optional and absent)."""
    if optional:
        p.add_argument("file", nargs="?", default=None, metavar="FILE", help=help)
    else:
        p.add_argument("file", metavar="FILE", help=help)


def add_json(
    p: argparse.ArgumentParser, *, help: str = "print one JSON object instead of tables"
) -> None:
    """Add the ``--json`` flag (``args.json``)."""
    p.add_argument("--json", action="store_true", help=help)


def add_output(
    p: argparse.ArgumentParser,
    *,
    metavar: str,
    help: str,
    default: str | None = None,
    required: bool = False,
) -> None:
    """Add the ``--out`` option (``args.out``): the file or folder a command writes."""
    if required:
        p.add_argument("--out", required=True, metavar=metavar, help=help)
    else:
        p.add_argument("--out", default=default, metavar=metavar, help=help)


def add_force(p: argparse.ArgumentParser, *, help: str = "replace existing output files") -> None:
    """Add the ``--force`` flag (``args.force``): outputs may replace existing files.

    The output options are checked with :mod:`hexiso.infra.output` before any work.
    """
    p.add_argument("--force", action="store_true", help=help)


def add_mesh_size(p: argparse.ArgumentParser, *, help: str, metavar: str = "MM") -> None:
    """Add ``--mesh-size`` (``args.mesh_size``): the telescope element size in mm, or None."""
    p.add_argument("--mesh-size", type=float, default=None, metavar=metavar, help=help)


def add_no_cache(p: argparse.ArgumentParser) -> None:
    """Add ``--no-cache`` (``args.no_cache``): build the telescope without the model cache."""
    p.add_argument(
        "--no-cache",
        action="store_true",
        help="build the telescope, its modes and its superelement again instead of reading "
        "them from the model cache (see `hexiso cache info`); nothing is stored",
    )


def model_cache(args: argparse.Namespace) -> ModelCache:
    """The model cache of a command: disabled with ``--no-cache``, else the user's
    (:func:`hexiso.infra.cache.default_cache_dir`); its notices go to stderr."""
    if getattr(args, "no_cache", False):
        return ModelCache.disabled()
    return ModelCache.default(notify=lambda m: print(f"hexiso: {m}", file=sys.stderr))


def add_points(p: argparse.ArgumentParser, *, help: str, metavar: str | None = None) -> None:
    """Add ``--points`` (``args.points``): the number of log-spaced frequencies, or None."""
    p.add_argument("--points", type=int, default=None, metavar=metavar, help=help)


def add_problem(p: argparse.ArgumentParser, *, help: str | None = None) -> None:
    """Add ``--problem`` (a preset of :mod:`hexiso.design` or ``file``) and ``--decouple``."""
    p.add_argument("--problem", choices=[*PRESETS, "file"], default=None, help=help)
    p.add_argument("--decouple", action="store_true", help="add h = h* (Eq. 3)")


def check_int_range(option: str, value: int | None, low: int, high: int) -> int:
    """An integer option within ``[low, high]``, or :class:`InputError` naming the option."""
    if value is None or value < low or value > high:
        raise InputError(option, value, f"an integer from {low} to {high}")
    return value


def check_mesh_size(option: str, value: float | None) -> float | None:
    """An optional element size in mm: > 0 and <= :data:`MAX_MESH_SIZE_MM` when given."""
    if value is not None and not 0 < value <= MAX_MESH_SIZE_MM:
        raise InputError(
            option, value, f"a positive element size in mm, at most {MAX_MESH_SIZE_MM:g}"
        )
    return value


def check_positive(option: str, value: float | None, accepted: str) -> float | None:
    """An optional number option that must be > 0 when given (``accepted`` describes it)."""
    if value is not None and not value > 0:
        raise InputError(option, value, accepted)
    return value


class Progress:
    """A ``progress(message)`` that prints the elapsed seconds and the message on stderr.

    Parameters
    ----------
    quiet : bool
        Print nothing (``--json``: stdout carries only the JSON, stderr stays empty).
    """

    def __init__(self, *, quiet: bool) -> None:
        self._quiet = quiet
        self._t_start = time.perf_counter()

    def elapsed(self) -> float:
        """Seconds since this printer was made, s."""
        return time.perf_counter() - self._t_start

    def __call__(self, message: str) -> None:
        if not self._quiet:
            print(f"  [{self.elapsed():6.1f} s] {message}", file=sys.stderr)


def progress_printer(*, quiet: bool) -> Progress:
    """A :class:`Progress` started now (``quiet``: it prints nothing)."""
    return Progress(quiet=quiet)
