"""The model cache: built models stored under a content hash of their inputs.

An entry is a folder ``<root>/<kind>/<hash>/`` holding ``data.npz`` (numpy arrays only,
read without pickle) and ``entry.json`` (the key it was built for, the SHA-256 of
``data.npz``, the hexiso version). ``<hash>`` is the SHA-256 of the key, a JSON object of
every input that affects the entry (the design, the mesh size, the solver, the versions
of hexiso and of the libraries that build it). An entry is used only when its
``entry.json`` names the same key and ``data.npz`` has the recorded hash: a corrupted,
truncated, edited or foreign entry is reported, removed and rebuilt, never trusted.

Entries are written into a temporary folder and renamed into place, so a reader never
sees half an entry; two processes writing the same entry both succeed (the second
rename loses and its copy is dropped). :meth:`ModelCache.get_or_build` builds an entry
under a lock (:meth:`ModelCache.build_lock`): a process that wants an entry another is
building waits for it and reads it, instead of building it a second time. A cache that
cannot be written (read-only, disk full) is reported once and the work goes on without
it.

The cache folder is ``$HEXISO_CACHE_DIR`` when set, else the user cache folder of the
platform (:func:`platformdirs.user_cache_dir`, ``~/.cache/hexiso`` on Linux). It is
created private (mode 0700, as its kinds' folders and entries). An entry passes its
checks whoever wrote it (its checksum is in its own folder), so a folder another user
could have written to is not used at all: one owned by another user, or writable by
group or others (:func:`~hexiso.infra.private.folder_problem`), is reported once and
the work goes on without the cache. An entry whose folder or files belong to another
user is rejected.

See docs/performance.md, "The model cache".
"""

from __future__ import annotations

import contextlib
import dataclasses
import hashlib
import io
import json
import os
import shutil
import tempfile
import time
from collections.abc import Callable, Iterator, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Generic, TypeVar

import numpy as np
from numpy.typing import NDArray

from hexiso._version import __version__
from hexiso.infra.arrays import Arrays, CodecError
from hexiso.infra.locks import FileLock
from hexiso.infra.private import FOLDER_MODE, folder_problem, other_owner

__all__ = [
    "CACHE_ENV",
    "CACHE_FORMAT",
    "Built",
    "CacheEntry",
    "ModelCache",
    "default_cache_dir",
    "jsonable",
    "key_digest",
    "library_versions",
]

#: Environment variable that moves the cache folder.
CACHE_ENV = "HEXISO_CACHE_DIR"

#: Layout version of an entry; a change makes every older entry a miss.
CACHE_FORMAT = 1

_DATA = "data.npz"
_ENTRY = "entry.json"
_TMP = ".tmp-"
_LOCK = ".lock-"

Notify = Callable[[str], None]
T = TypeVar("T")


def default_cache_dir() -> Path:
    """The cache folder: ``$HEXISO_CACHE_DIR``, else the platform's user cache folder."""
    env = os.environ.get(CACHE_ENV)
    if env:
        return Path(env).expanduser()
    import platformdirs

    return Path(platformdirs.user_cache_dir("hexiso", appauthor=False))


def library_versions(*distributions: str) -> dict[str, str]:
    """The versions of hexiso and of the installed ``distributions`` (``"absent"`` for
    one not installed): the part of a key that makes an entry of other code a miss."""
    from importlib import metadata

    out = {"hexiso": __version__}
    for dist in distributions:
        try:
            out[dist] = metadata.version(dist)
        except metadata.PackageNotFoundError:
            out[dist] = "absent"
    return out


def jsonable(obj: object) -> object:
    """A JSON-ready image of a value, for keys: dataclasses field by field (with their
    type's name), arrays as dtype, shape and data (every float exactly, by its shortest
    repr), mappings, lists and tuples item by item; anything else by its repr."""
    if dataclasses.is_dataclass(obj) and not isinstance(obj, type):
        return {
            "type": type(obj).__name__,
            **{f.name: jsonable(getattr(obj, f.name)) for f in dataclasses.fields(obj)},
        }
    if isinstance(obj, np.ndarray):
        return {"dtype": str(obj.dtype), "shape": list(obj.shape), "data": obj.ravel().tolist()}
    if isinstance(obj, dict):
        return {str(k): jsonable(v) for k, v in obj.items()}
    if isinstance(obj, list | tuple):
        return [jsonable(v) for v in obj]
    if isinstance(obj, np.generic):
        return obj.item()
    if obj is None or isinstance(obj, bool | int | float | str):
        return obj
    return repr(obj)


def _canonical(key: Mapping[str, Any]) -> str:
    """The key as canonical JSON (sorted keys, floats as their shortest exact repr)."""
    return json.dumps(key, sort_keys=True, separators=(",", ":"), allow_nan=True)


def key_digest(key: Mapping[str, Any]) -> str:
    """SHA-256 (hex) of a key's canonical JSON."""
    return hashlib.sha256(_canonical(key).encode("utf-8")).hexdigest()


@dataclass(frozen=True)
class CacheEntry:
    """One entry of the cache, as listed by :meth:`ModelCache.entries`.

    Attributes
    ----------
    kind : str
        What it holds (``telescope``, ``modes``, ``superelement``).
    digest : str
        The SHA-256 of its key (its folder name).
    bytes : int
        Size of its files, bytes.
    version : str
        The hexiso version that wrote it.
    """

    kind: str
    digest: str
    bytes: int
    version: str


@dataclass(frozen=True)
class Built(Generic[T]):
    """A value from :meth:`ModelCache.get_or_build`.

    Attributes
    ----------
    value : object
        The value, built or read back.
    from_cache : bool
        Whether it was read from the cache.
    seconds : float
        Time to build or read it, s.
    """

    value: T
    from_cache: bool
    seconds: float


@dataclass
class ModelCache:
    """A folder of built models, each stored under the hash of its inputs.

    Parameters
    ----------
    root : Path or None
        The cache folder (created private, mode 0700, when first written); None: a
        disabled cache (every :meth:`get` misses, :meth:`put` does nothing). A folder
        another user could have written to
        (:func:`~hexiso.infra.private.folder_problem`) is not used: the
        cache then behaves as a disabled one, after one line to ``notify``.
    notify : callable, optional
        Receives one line per event worth telling (an entry rejected and rebuilt, a
        cache that cannot be written, a folder that is not used); nothing is said
        otherwise.

    Attributes
    ----------
    hits, misses, rejected : list of str
        ``kind/digest`` of the entries found, not found, and found but rejected, in
        this session (for reports and tests).

    Examples
    --------
    >>> import numpy as np
    >>> cache = ModelCache(Path("models"))
    >>> key = {"design": "an example", "mesh_size_m": 0.045}
    >>> cache.put("example", key, {"K": np.eye(2)})
    True
    >>> cache.get("example", key)["K"]
    array([[1., 0.],
           [0., 1.]])
    >>> cache.get("example", {**key, "mesh_size_m": 0.03}) is None  # other inputs
    True
    >>> [e.kind for e in cache.entries()], cache.hits, len(cache.misses)
    (['example'], ['example/...'], 1)
    """

    root: Path | None
    notify: Notify | None = None
    hits: list[str] = field(default_factory=list)
    misses: list[str] = field(default_factory=list)
    rejected: list[str] = field(default_factory=list)
    _unwritable: bool = False
    _problem: str | None = None

    @classmethod
    def default(cls, notify: Notify | None = None) -> ModelCache:
        """The cache in :func:`default_cache_dir`."""
        return cls(default_cache_dir(), notify)

    @classmethod
    def disabled(cls) -> ModelCache:
        """A cache that stores nothing (``--no-cache``)."""
        return cls(None)

    @property
    def enabled(self) -> bool:
        """Whether entries are read and written (a folder that is not used: no)."""
        return self._trusted()

    def folder_problem(self) -> str:
        """Why the cache folder is not used (:func:`~hexiso.infra.private.folder_problem`),
        ``""`` when it is used, does not exist yet or the cache is disabled."""
        self._trusted()
        return self._problem or ""

    def _trusted(self, *, create: bool = False) -> bool:
        """Whether the folder may be used; ``create``: make it (private) first.

        The verdict on an existing folder is kept for the cache's life and a refusal is
        told once.
        """
        if self.root is None:
            return False
        if create:
            try:
                self.root.mkdir(parents=True, exist_ok=True, mode=FOLDER_MODE)
            except OSError as exc:
                return self._not_writable(exc)
        if self._problem is not None:
            return not self._problem
        problem = folder_problem(self.root)
        if problem is None:  # absent: nothing to read, and created private when written
            return True
        self._problem = problem
        if problem:
            self._say(
                f"cache: {self.root} is not used: {problem}, and an entry in it could be "
                "another user's; going on without the cache (it needs a folder of your own "
                "that only you may write to)"
            )
        return not problem

    def _kind_folder(self, kind: str) -> Path:
        """The kind's folder, created private."""
        if self.root is None:
            raise RuntimeError("a disabled model cache has no folders")
        folder = self.root / kind
        folder.mkdir(mode=FOLDER_MODE, exist_ok=True)
        return folder

    def _say(self, message: str) -> None:
        if self.notify is not None:
            self.notify(message)

    def _folder(self, kind: str, digest: str) -> Path:
        if self.root is None:
            raise RuntimeError("a disabled model cache has no folders")
        return self.root / kind / digest

    # reading -----------------------------------------------------------------------
    def has(self, kind: str, key: Mapping[str, Any]) -> bool:
        """Whether an entry for ``key`` is there (not checked: :meth:`get` checks it)."""
        return self._trusted() and self._folder(kind, key_digest(key)).is_dir()

    def get(self, kind: str, key: Mapping[str, Any]) -> Arrays | None:
        """The arrays stored for ``key``, or None (absent, disabled, or rejected).

        Parameters
        ----------
        kind : str
            The entry's kind (a folder name).
        key : mapping
            JSON-serialisable: every input the entry depends on.

        Returns
        -------
        dict of str to ndarray, or None
            None also when the entry fails a check; it is then removed (and reported),
            so that the caller rebuilds it.
        """
        if not self._trusted():
            return None
        digest = key_digest(key)
        name = f"{kind}/{digest[:16]}"
        folder = self._folder(kind, digest)
        if not folder.is_dir():
            self.misses.append(name)
            return None
        try:
            arrays = _read_entry(folder, kind, _canonical(key))
        except _RejectedError as exc:
            self.rejected.append(name)
            self._say(f"cache: entry {name} rejected ({exc}); rebuilding it")
            shutil.rmtree(folder, ignore_errors=True)
            return None
        self.hits.append(name)
        return arrays

    def read(
        self,
        kind: str,
        key: Mapping[str, Any],
        decode: Callable[[Arrays], T],
        *,
        count_miss: bool = True,
    ) -> T | None:
        """The value stored for ``key``, decoded; None when absent (or removed as
        unreadable: rejected arrays, or arrays ``decode`` refuses).

        Parameters
        ----------
        kind : str
            The entry's kind (a folder name).
        key : mapping
            JSON-serialisable: every input the value depends on.
        decode : callable
            Named arrays to the value (the type's ``from_arrays``); arrays it refuses
            (:class:`~hexiso.infra.arrays.CodecError`: an entry of an older layout) are
            removed, reported and read as absent.
        count_miss : bool
            Record an absent entry in :attr:`misses` (False: a second look).
        """
        if not count_miss and not self.has(kind, key):
            return None
        arrays = self.get(kind, key)
        if arrays is None:
            return None
        try:
            return decode(arrays)
        except CodecError as exc:
            digest = key_digest(key)
            name = f"{kind}/{digest[:16]}"
            self.hits.remove(name)
            self.rejected.append(name)
            self._say(f"cache: entry {name} rejected ({exc}); rebuilding it")
            shutil.rmtree(self._folder(kind, digest), ignore_errors=True)
            return None

    @contextlib.contextmanager
    def building(self, kind: str, key: Mapping[str, Any], *, wait: bool = True) -> Iterator[bool]:
        """Hold the lock of the entry of ``key`` while the block builds it.

        Parameters
        ----------
        kind : str
        key : mapping
        wait : bool
            Wait for a process that holds the lock (True), or give up at once (False).

        Yields
        ------
        bool
            True when this process may build the entry: it holds the lock, or the cache
            is off or cannot be written (no lock to take); False when another process
            holds it (``wait`` False only). The lock file is in the kind's folder and
            exists while held.
        """
        lock = None
        if self.root is not None and not self._unwritable and self._trusted(create=True):
            try:
                folder = self._kind_folder(kind)
                candidate = FileLock(folder / f"{_LOCK}{key_digest(key)[:32]}")
                if not candidate.acquire(blocking=wait):
                    yield False
                    return
                lock = candidate
            except OSError as exc:
                self._not_writable(exc)
        try:
            yield True
        finally:
            if lock is not None:
                lock.release()

    def get_or_build(
        self,
        kind: str,
        key: Mapping[str, Any],
        build: Callable[[], T],
        encode: Callable[[T], Mapping[str, NDArray[np.generic]]],
        decode: Callable[[Arrays], T],
    ) -> Built[T]:
        """The value stored for ``key``, or the value ``build()`` makes (then stored).

        The value is built while the entry's lock is held (:meth:`building`): a process
        that asks for an entry another process is building waits for it and reads it.

        Parameters
        ----------
        kind : str
            The entry's kind (a folder name).
        key : mapping
            JSON-serialisable: every input the value depends on.
        build : callable
            ``build() -> value``, called when the cache does not hold it.
        encode, decode : callable
            The value to named arrays and back (the type's ``to_arrays`` and
            ``from_arrays``; see :meth:`read`).

        Returns
        -------
        Built
            The value, whether it came from the cache, and the seconds it took.

        Examples
        --------
        >>> from hexiso.infra.arrays import pack, unpack
        >>> from dataclasses import dataclass
        >>> @dataclass
        ... class Result:
        ...     rms: float
        >>> cache = ModelCache(Path("cache"))
        >>> key = {"what": "an example", "points": 100}
        >>> def build():
        ...     return Result(0.25)
        >>> def decode(a):
        ...     return unpack(Result, a)
        >>> first = cache.get_or_build("example", key, build, pack, decode)
        >>> again = cache.get_or_build("example", key, build, pack, decode)
        >>> first.from_cache, again.from_cache, again.value
        (False, True, Result(rms=0.25))
        """
        t0 = time.perf_counter()
        found = self.read(kind, key, decode)
        if found is None:
            with self.building(kind, key):  # another process may have built it meanwhile
                found = self.read(kind, key, decode, count_miss=False)
                if found is None:
                    value = build()
                    self.put(kind, key, encode(value))
                    return Built(value, False, time.perf_counter() - t0)
        return Built(found, True, time.perf_counter() - t0)

    # writing -----------------------------------------------------------------------
    def put(self, kind: str, key: Mapping[str, Any], arrays: Mapping[str, NDArray[Any]]) -> bool:
        """Store ``arrays`` under ``key``; False when the cache is off or not writable.

        The entry is written into a temporary folder in the cache and renamed into
        place; an entry another process placed first is kept.
        """
        if self.root is None or self._unwritable or not self._trusted(create=True):
            return False
        digest = key_digest(key)
        target = self._folder(kind, digest)
        try:
            self._kind_folder(kind)
            tmp = Path(tempfile.mkdtemp(prefix=f"{_TMP}{digest[:16]}.", dir=target.parent))
        except OSError as exc:
            return self._not_writable(exc)
        try:
            buf = io.BytesIO()
            payload: dict[str, Any] = {k: np.asarray(v) for k, v in arrays.items()}
            np.savez(buf, **payload)
            data = buf.getvalue()
            (tmp / _DATA).write_bytes(data)
            entry = {
                "format": CACHE_FORMAT,
                "kind": kind,
                "key": _canonical(key),
                "sha256": hashlib.sha256(data).hexdigest(),
                "bytes": len(data),
                "hexiso": __version__,
            }
            (tmp / _ENTRY).write_text(json.dumps(entry, indent=1), encoding="utf-8")
            try:
                os.rename(tmp, target)
            except OSError:
                if not target.is_dir():
                    raise
        except OSError as exc:
            return self._not_writable(exc)
        finally:
            shutil.rmtree(tmp, ignore_errors=True)
        return True

    def _not_writable(self, exc: OSError) -> bool:
        if not self._unwritable:
            self._say(f"cache: {self.root} cannot be written ({exc}); going on without it")
        self._unwritable = True
        return False

    # housekeeping ------------------------------------------------------------------
    def entries(self) -> list[CacheEntry]:
        """Every complete entry in the cache folder (none when disabled, absent or not
        used)."""
        if self.root is None or not self._trusted() or not self.root.is_dir():
            return []
        out = []
        for folder in sorted(self.root.glob(f"*/*/{_ENTRY}")):
            d = folder.parent
            if d.name.startswith(_TMP):  # an entry being written
                continue
            try:
                version = str(json.loads(folder.read_text(encoding="utf-8")).get("hexiso", "?"))
            except (OSError, ValueError, AttributeError):
                version = "?"
            size = sum(p.stat().st_size for p in d.iterdir() if p.is_file())
            out.append(CacheEntry(d.parent.name, d.name, size, version))
        return out

    def clear(self) -> tuple[int, int]:
        """Remove every entry (and temporaries); returns (entries, bytes) removed.

        Only the entries' folders and temporaries go: a cache folder shared with other
        files (``$HEXISO_CACHE_DIR``) keeps them. A folder that is not used is left
        alone.
        """
        found = self.entries()
        if self.root is None or not self._trusted():
            return 0, 0
        for e in found:
            shutil.rmtree(self.root / e.kind / e.digest, ignore_errors=True)
        for tmp in self.root.glob(f"*/{_TMP}*"):
            shutil.rmtree(tmp, ignore_errors=True)
        for kind in {e.kind for e in found}:
            with contextlib.suppress(OSError):
                (self.root / kind).rmdir()
        return len(found), sum(e.bytes for e in found)


class _RejectedError(Exception):
    """An entry that fails a check (its message says which)."""


def _read_entry(folder: Path, kind: str, key: str) -> Arrays:
    """The arrays of an entry after its checks; raises _RejectedError."""
    owner = other_owner(folder, (_ENTRY, _DATA))
    if owner is not None:
        raise _RejectedError(f"written by another user (uid {owner})")
    try:
        entry = json.loads((folder / _ENTRY).read_text(encoding="utf-8"))
        data = (folder / _DATA).read_bytes()
    except (OSError, ValueError) as exc:
        raise _RejectedError(f"unreadable: {exc.__class__.__name__}") from exc
    if not isinstance(entry, dict):
        raise _RejectedError("entry.json is not an object")
    if entry.get("format") != CACHE_FORMAT or entry.get("kind") != kind:
        raise _RejectedError("another format or kind")
    if entry.get("key") != key:
        raise _RejectedError("built for other inputs")
    if entry.get("sha256") != hashlib.sha256(data).hexdigest():
        raise _RejectedError("its data does not have the recorded SHA-256")
    try:
        with np.load(io.BytesIO(data), allow_pickle=False) as z:
            return {k: z[k] for k in z.files}
    except (OSError, ValueError) as exc:
        raise _RejectedError(f"data not readable: {exc}") from exc
