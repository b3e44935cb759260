"""Folders of one user: the mode hexiso creates them with, and who else could write to them.

The model cache (:mod:`hexiso.infra.cache`) is such a folder: anything in it is trusted
once it passes checks that its writer can satisfy, so it must be a folder no other user
can write to.
"""

from __future__ import annotations

import os
import stat
from pathlib import Path

__all__ = ["FOLDER_MODE", "folder_problem", "other_owner"]

#: The mode of the folders hexiso creates for itself: the user's only (rwx------).
FOLDER_MODE = 0o700


def folder_problem(path: Path) -> str | None:
    """Why a cache folder must not be used, ``""`` when it may, None when it is absent.

    A folder is used only when it belongs to the user running hexiso (the effective user)
    and neither its group nor others may write to it: anyone else who can write there can
    put an entry that passes every check of its own and changes a result. Where the
    platform has no owners and modes (no :func:`os.geteuid`), every folder may be used.

    Parameters
    ----------
    path : Path
        The cache folder (a symbolic link is judged by the folder it points to).

    Returns
    -------
    str or None
        The reason in words (``"it belongs to another user (uid 65534)"``), ``""``, or
        None for a path that is not a folder (nothing to read; writing it fails and is
        reported as a cache that cannot be written).
    """
    try:
        st = os.stat(path)
    except OSError:
        return None
    if not stat.S_ISDIR(st.st_mode):
        return None
    geteuid = getattr(os, "geteuid", None)
    if geteuid is None:
        return ""
    if st.st_uid != geteuid():
        return f"it belongs to another user (uid {st.st_uid})"
    if st.st_mode & 0o022:
        return f"group or others may write to it (mode {stat.S_IMODE(st.st_mode):04o})"
    return ""


def other_owner(folder: Path, files: tuple[str, ...] = ()) -> int | None:
    """The owner of ``folder`` or of one of its ``files`` when that is another user.

    Parameters
    ----------
    folder : Path
    files : tuple of str
        Names of files in it (a missing one is passed over).

    Returns
    -------
    int or None
        The other user's id, or None (every one is the effective user's, or the platform
        has no owners).
    """
    geteuid = getattr(os, "geteuid", None)
    if geteuid is None:
        return None
    me = geteuid()
    for path in (folder, *(folder / f for f in files)):
        try:
            uid = os.stat(path).st_uid
        except OSError:
            continue
        if uid != me:
            return uid
    return None
