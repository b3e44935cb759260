"""``hexiso cache info|clear``: the model cache (built telescopes, modes, superelements)."""

from __future__ import annotations

import argparse
import os

from hexiso.cli import args as cmd

_HELP = "show or clear the model cache of built telescopes"
_DESCRIPTION = """
The telescope a study, `hexiso jitter`, `hexiso telescope` or `hexiso montecarlo` builds
(mesh and matrices, clamped and free-free modes, Craig-Bampton superelement) is kept in
the model cache under a hash of every input that changes it (the telescope design, the
element size, the solver, the versions of hexiso and its libraries), and read back by the
next run with the same inputs. Every entry is checked (its SHA-256) before use; one that
fails is rebuilt. The folder is $HEXISO_CACHE_DIR when set, else the user cache folder
(~/.cache/hexiso on Linux), created private (mode 0700); a folder owned by another user or
writable by group or others is not used. `--no-cache` on those commands builds everything
again.
"""


def register(sub: cmd.Subparsers) -> argparse.ArgumentParser:
    """Add the ``cache`` subcommand with ``info`` and ``clear``."""
    p = cmd.add_command(sub, "cache", run, help=_HELP, description=_DESCRIPTION)
    p.add_argument(
        "action",
        choices=("info", "clear"),
        help="info: the folder, its entries and their size; clear: remove every entry",
    )
    cmd.add_json(p)
    return p


def run(args: argparse.Namespace) -> int:
    """Run ``hexiso cache``."""
    from hexiso.cli.textout import to_json
    from hexiso.errors import InputError
    from hexiso.infra.cache import CACHE_ENV, ModelCache

    cache = ModelCache.default()
    if cache.root is None:  # the default cache has a folder
        raise InputError("HEXISO_CACHE_DIR", None, "a cache folder")
    problem = cache.folder_problem()
    if problem:
        raise InputError(
            CACHE_ENV if os.environ.get(CACHE_ENV) else "cache folder",
            str(cache.root),
            f"a folder of your own that only you may write to ({problem})",
        )
    if args.action == "clear":
        n, size = cache.clear()
        if args.json:
            print(to_json({"folder": str(cache.root), "removed": n, "bytes": size}))
        else:
            print(f"removed {n} entries ({size / 1e6:.1f} MB) from {cache.root}")
        return 0
    entries = cache.entries()
    if args.json:
        rows = [
            {"kind": e.kind, "digest": e.digest, "bytes": e.bytes, "hexiso": e.version}
            for e in entries
        ]
        print(to_json({"folder": str(cache.root), "entries": rows}))
        return 0
    total = sum(e.bytes for e in entries)
    print(f"model cache: {cache.root} ({len(entries)} entries, {total / 1e6:.1f} MB)")
    for e in entries:
        print(f"  {e.kind:13s} {e.digest[:16]}  {e.bytes / 1e6:8.1f} MB  hexiso {e.version}")
    return 0
