"""Output targets: checked before any work, written atomically, a folder locked while built.

Every file or folder a command writes goes through this module:

- :func:`check_output_file`, :func:`check_output_dir`, :func:`check_output_files`: run
  before any work; the target's nearest existing ancestor must be a writable folder, the
  target must not be a folder where a file is meant (or a file where a folder is meant),
  and an existing target is replaced only with ``force``. The error is an
  :class:`~hexiso.errors.InputError` naming the option, the value and what is accepted.
- :func:`atomic_path`, :func:`write_bytes_atomic`, :func:`write_text_atomic`,
  :func:`write_figure_atomic`: a temporary file in the target folder (named
  ``.hexiso-tmp-<name>.<pid>.*``), fsync, then :func:`os.replace`; the temporary is
  removed on any error. Every file hexiso writes goes through :func:`atomic_path`.
- :func:`lock_output_dir` and :func:`build_dir_atomic`: a folder (the study's report) is
  built in a temporary sibling folder and renamed into place, under an exclusive lock
  (:class:`~hexiso.infra.locks.FileLock`) on ``.<name>.hexiso-lock`` beside it, held
  from the check until the folder is in place, so that two runs to one folder never both
  succeed. Temporaries that
  killed runs left beside the target are removed (and named) by the next run.
"""

from __future__ import annotations

import contextlib
import io
import os
import re
import shutil
import sys
import tempfile
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

from hexiso.errors import InputError
from hexiso.infra.locks import FileLock

if TYPE_CHECKING:
    from matplotlib.figure import Figure

__all__ = [
    "LOCK_SUFFIX",
    "TMP_PREFIX",
    "OutputLock",
    "atomic_path",
    "build_dir_atomic",
    "check_output_dir",
    "check_output_file",
    "check_output_files",
    "lock_output_dir",
    "remove_stale_temporaries",
    "write_bytes_atomic",
    "write_figure_atomic",
    "write_text_atomic",
]

#: Prefix of every temporary file or folder this module makes beside a target.
TMP_PREFIX = ".hexiso-tmp-"

#: Suffix of the lock file ``.<name>.hexiso-lock`` beside a locked folder.
LOCK_SUFFIX = ".hexiso-lock"

#: What follows ``.hexiso-tmp-<name>.`` in a temporary's name: the pid, then the random
#: part of :func:`tempfile.mkstemp` (8 characters) and the suffix of :func:`atomic_path`.
_TMP_TAIL = re.compile(r"(\d+)\.[a-z0-9_]{8}(\.\w+)?")

#: A ``notify(message)`` that reports what was cleaned up (default: a line on stderr).
Notify = Callable[[str], None]


def _stderr(message: str) -> None:
    print(message, file=sys.stderr)


# ----------------------------------------------------------------------------- checks
def _check_parent(p: Path, option: str, value: str) -> None:
    """The nearest existing ancestor of ``p`` must be a folder that this process can write."""
    anc = p.parent
    while not anc.exists() and not anc.is_symlink() and anc.parent != anc:
        anc = anc.parent
    if not anc.is_dir():
        raise InputError(option, value, f"a path inside a folder ({anc} is a file)")
    # Probe by writing (os.access is not enough: root passes it on read-only mounts).
    try:
        probe = tempfile.mkdtemp(dir=anc, prefix=f"{TMP_PREFIX}probe.")
    except OSError as exc:
        raise InputError(
            option,
            value,
            f"a writable location (cannot create files in {anc}: {exc.strerror or exc})",
        ) from None
    os.rmdir(probe)


def _exists(option: str, value: str, accepted: str, other: str) -> InputError:
    """The error for an existing target without ``--force``."""
    return InputError(
        option,
        value,
        f"{accepted} (it exists: keep it, choose another {other}, or pass --force to replace it)",
    )


def check_output_file(
    path: str | os.PathLike[str],
    *,
    option: str,
    force: bool = False,
    suffixes: Sequence[str] | None = None,
) -> Path:
    """Check that the file ``path`` can be written, before any work starts.

    Parameters
    ----------
    path : path-like
        The file to write (its missing parent folders are created when written).
    option : str
        The option that gave it, for the message (``"--plot"``).
    force : bool
        Allow replacing an existing file.
    suffixes : sequence of str, optional
        The accepted file name endings (``(".png", ".svg")``), lower case.

    Returns
    -------
    Path
        The absolute path.

    Raises
    ------
    InputError
        For a folder of that name, an existing file without ``force``, another suffix, or
        a location that cannot be created or written.
    """
    value = str(path)
    p = Path(path).expanduser().absolute()
    if suffixes is not None and p.suffix.lower() not in suffixes:
        raise InputError(option, value, f"a file name ending in {' or '.join(suffixes)}")
    if p.is_dir():
        raise InputError(option, value, "a file name (a folder of that name exists)")
    if p.exists() or p.is_symlink():
        if not p.is_file():
            raise InputError(option, value, "a regular file name (another kind of file exists)")
        if not force:
            raise _exists(option, value, "a file that does not exist yet", "name")
    _check_parent(p, option, value)
    return p


def check_output_dir(
    path: str | os.PathLike[str], *, option: str = "--out", force: bool = False
) -> Path:
    """Check that the folder ``path`` can be written as a whole, before any work starts.

    Parameters
    ----------
    path : path-like
        The folder (created with its parents when written).
    option : str
        The option that gave it, for the message.
    force : bool
        Allow replacing an existing folder.

    Returns
    -------
    Path
        The absolute folder.

    Raises
    ------
    InputError
        When ``path`` exists (without ``force``), is a file, or its parent cannot be
        created or written.
    """
    value = str(path)
    p = Path(path).expanduser().absolute()
    if p.exists() or p.is_symlink():
        if not p.is_dir():
            raise InputError(option, value, "a folder name (a file of that name exists)")
        if not force:
            raise _exists(option, value, "a folder that does not exist yet", option)
    _check_parent(p, option, value)
    return p


def check_output_files(
    folder: str | os.PathLike[str], names: Sequence[str], *, option: str, force: bool = False
) -> Path:
    """Check a folder (existing or not) into which the files ``names`` will be written.

    Parameters
    ----------
    folder : path-like
        The folder; it may exist (other files in it are left alone).
    names : sequence of str
        The file names written into it; each existing one needs ``force``.
    option : str
        The option that gave the folder, for the message.
    force : bool
        Allow replacing the existing files of ``names``.

    Returns
    -------
    Path
        The absolute folder.
    """
    value = str(folder)
    p = Path(folder).expanduser().absolute()
    if (p.exists() or p.is_symlink()) and not p.is_dir():
        raise InputError(option, value, "a folder name (a file of that name exists)")
    if not p.is_dir():
        _check_parent(p, option, value)
        return p
    for name in names:
        f = p / name
        if f.is_dir() or ((f.exists() or f.is_symlink()) and not f.is_file()):
            raise InputError(option, value, f"a folder without a folder named {name}")
        if f.exists() and not force:
            raise _exists(option, value, f"a folder without {name}", option)
    _check_parent(p / names[0] if names else p / "x", option, value)
    return p


# ----------------------------------------------------------------------------- files
def _tmp_prefix(name: str) -> str:
    """The prefix of this process's temporaries for the target ``name``."""
    return f"{TMP_PREFIX}{name}.{os.getpid()}."


@contextlib.contextmanager
def atomic_path(
    path: str | os.PathLike[str], *, suffix: str = "", notify: Notify | None = _stderr
) -> Iterator[Path]:
    """A temporary file beside ``path`` to write, renamed to ``path`` when the block ends.

    The temporary (``.hexiso-tmp-<name>.<pid>.*`` in the target folder, empty) is given to
    the block, which writes it (directly or through a library that takes a file name);
    then it is flushed to the disk (fsync), given the permissions of a new file, and
    renamed over ``path`` (:func:`os.replace`). On any exception it is removed and
    ``path`` is left as it was.

    Parameters
    ----------
    path : path-like
        The file; its missing parent folders are created. An existing file is replaced
        (check with :func:`check_output_file` first).
    suffix : str
        The temporary's ending (``".msh"``: for a writer that takes the format from it).
    notify : callable, optional
        Told of the temporaries of killed writers of ``path`` that are removed first.

    Yields
    ------
    Path
        The temporary file.

    Examples
    --------
    >>> with atomic_path("table.csv") as tmp:
    ...     _ = tmp.write_text("f_hz,rms")
    >>> Path("table.csv").read_text()
    'f_hz,rms'
    """
    p = Path(path)
    if p.is_dir():
        raise IsADirectoryError(f"{p} is a folder")
    p.parent.mkdir(parents=True, exist_ok=True)
    remove_stale_temporaries(p, notify)
    fd, name = tempfile.mkstemp(dir=p.parent, prefix=_tmp_prefix(p.name), suffix=suffix)
    os.close(fd)
    tmp = Path(name)
    try:
        yield tmp
        _fsync(tmp)
        os.chmod(tmp, 0o666 & ~_umask())
        os.replace(tmp, p)
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise


def write_bytes_atomic(
    path: str | os.PathLike[str], data: bytes, *, notify: Notify | None = _stderr
) -> Path:
    """Write a file atomically (:func:`atomic_path`): a temporary file in the same
    folder, fsync, then a rename.

    Parameters
    ----------
    path : path-like
        The file; its missing parent folders are created. An existing file is replaced
        (check with :func:`check_output_file` first).
    data : bytes
        The content.
    notify : callable, optional
        Told of the temporaries of killed writers of ``path`` that are removed first.

    Returns
    -------
    Path
        ``path``.
    """
    with atomic_path(path, notify=notify) as tmp:
        tmp.write_bytes(data)
    return Path(path)


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def write_text_atomic(path: str | os.PathLike[str], text: str) -> Path:
    """Write a UTF-8 text file atomically (see :func:`write_bytes_atomic`)."""
    return write_bytes_atomic(path, text.encode("utf-8"))


def write_figure_atomic(
    fig: Figure, path: str | os.PathLike[str], *, dpi: float | None = None, fmt: str | None = None
) -> Path:
    """Render a matplotlib figure to bytes, then write them atomically.

    Parameters
    ----------
    fig : matplotlib.figure.Figure
        The figure.
    path : path-like
        The image file.
    dpi : float, optional
        Resolution, dots per inch (matplotlib's default without).
    fmt : str, optional
        The image format (default: from the file name ending, e.g. ``png``).
    """
    p = Path(path)
    buf = io.BytesIO()
    kwargs: dict[str, Any] = {} if dpi is None else {"dpi": dpi}
    fig.savefig(buf, format=fmt or (p.suffix[1:].lower() or "png"), **kwargs)
    return write_bytes_atomic(p, buf.getvalue())


# ----------------------------------------------------------------------------- folders
@dataclass(frozen=True)
class OutputLock:
    """An exclusive lock on an output folder, held while it is built.

    Attributes
    ----------
    target : Path
        The absolute folder.
    lock : FileLock
        The lock file ``.<name>.hexiso-lock`` beside it (it holds the holder's pid).
    """

    target: Path
    lock: FileLock

    @property
    def path(self) -> Path:
        """The lock file."""
        return self.lock.path

    @property
    def fd(self) -> int:
        """The open lock file's descriptor (a forked child closes it)."""
        fd = self.lock.fd
        if fd is None:
            raise RuntimeError(f"the lock of {self.target} is not held")
        return fd


def _acquire(target: Path, option: str) -> OutputLock:
    """Take the lock of ``target`` (non-blocking) or raise :class:`InputError` naming it."""
    lock = FileLock(target.parent / f".{target.name}{LOCK_SUFFIX}")
    if not lock.acquire(blocking=False):
        holder = lock.holder()
        who = "" if holder is None else f" by the run with pid {holder}"
        raise InputError(
            option,
            str(target),
            f"a folder no other hexiso run is writing (it is locked{who}: {lock.path})",
        )
    return OutputLock(target, lock)


def _pid_alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


def remove_stale_temporaries(target: Path, notify: Notify | None = _stderr) -> list[Path]:
    """Remove the temporaries that dead runs left beside ``target`` (call under its lock).

    A temporary is ``.hexiso-tmp-<name>.<pid>.<8 random characters>`` in the target's
    parent; one whose pid is a live process (or this one) is kept.

    Returns
    -------
    list of Path
        The temporaries removed (each also reported through ``notify``).
    """
    removed = []
    prefix = f"{TMP_PREFIX}{target.name}."
    for p in sorted(target.parent.glob(f"{TMP_PREFIX}*")):
        if not p.name.startswith(prefix):
            continue
        m = _TMP_TAIL.fullmatch(p.name[len(prefix) :])
        if m is None:
            continue
        pid = int(m.group(1))
        if pid == os.getpid() or _pid_alive(pid):
            continue
        if p.is_dir() and not p.is_symlink():
            shutil.rmtree(p, ignore_errors=True)
        else:
            p.unlink(missing_ok=True)
        removed.append(p)
        if notify is not None:
            notify(f"removed {p}, left by an interrupted run (pid {pid})")
    return removed


@contextlib.contextmanager
def lock_output_dir(
    path: str | os.PathLike[str],
    *,
    option: str = "--out",
    force: bool = False,
    notify: Notify | None = _stderr,
) -> Iterator[OutputLock]:
    """Check the folder ``path`` and hold its exclusive lock (a context manager).

    The check of :func:`check_output_dir` runs before and again under the lock; the
    temporaries of dead runs beside the folder are removed. Build the folder with
    :func:`build_dir_atomic` (passing the lock) before leaving the context.

    Raises
    ------
    InputError
        For a folder :func:`check_output_dir` refuses, or one another run holds locked.
    """
    target = check_output_dir(path, option=option, force=force)
    target.parent.mkdir(parents=True, exist_ok=True)
    lock = _acquire(target, option)
    try:
        check_output_dir(path, option=option, force=force)
        remove_stale_temporaries(target, notify)
        yield lock
    finally:
        lock.lock.release()


def _publish(tmp: Path, target: Path, option: str, force: bool) -> None:
    """Rename the built folder ``tmp`` to ``target`` (under its lock)."""
    if target.exists() or target.is_symlink():
        # Checked again just before the rename: it may have appeared meanwhile.
        check_output_dir(target, option=option, force=force)
        old = Path(tempfile.mkdtemp(dir=target.parent, prefix=_tmp_prefix(target.name)))
        os.rmdir(old)
        os.rename(target, old)
        try:
            os.rename(tmp, target)
        except BaseException:
            os.rename(old, target)  # put the earlier folder back
            raise
        shutil.rmtree(old, ignore_errors=True)
    else:
        os.rename(tmp, target)


def build_dir_atomic(
    path: str | os.PathLike[str],
    fill: Callable[[Path], None],
    *,
    option: str = "--out",
    force: bool = False,
    lock: OutputLock | None = None,
    notify: Notify | None = _stderr,
) -> Path:
    """Build a folder in a temporary sibling folder, then rename it into place.

    Parameters
    ----------
    path : path-like
        The folder.
    fill : callable
        ``fill(folder)`` writes every file into the (empty) temporary folder.
    option : str
        The option that gave the folder, for the messages.
    force : bool
        Replace an existing folder (kept until the new one is complete).
    lock : OutputLock, optional
        The lock of ``path`` that the caller holds (from :func:`lock_output_dir`);
        without it the lock is taken here.
    notify : callable, optional
        Told of the stale temporaries removed.

    Returns
    -------
    Path
        The absolute folder.

    Raises
    ------
    InputError
        For a folder :func:`check_output_dir` refuses (also when it appeared while the
        folder was built), or one that another run holds locked.
    """
    if lock is None:
        with lock_output_dir(path, option=option, force=force, notify=notify) as held:
            return build_dir_atomic(path, fill, option=option, force=force, lock=held)
    target = Path(path).expanduser().absolute()
    if lock.target != target:
        raise InputError(option, str(path), f"the folder whose lock is held ({lock.target})")
    tmp = Path(tempfile.mkdtemp(dir=target.parent, prefix=_tmp_prefix(target.name)))
    try:
        fill(tmp)
        for p in (*tmp.rglob("*"), tmp):
            _fsync(p)
        _publish(tmp, target, option, force)
        _fsync(target.parent)
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise
    return target


def _fsync(p: Path) -> None:
    """Flush a written file or folder (its entries) to the disk."""
    if p.is_symlink():
        return
    fd = os.open(p, os.O_RDONLY)
    try:
        os.fsync(fd)
    finally:
        os.close(fd)
