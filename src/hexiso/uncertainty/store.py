"""Results on disk, chunk by chunk, so that an interrupted run keeps what it finished.

A run's folder holds ``manifest.json`` (what the run is: its fingerprint, the columns,
the chunk count, the file format, and the size and SHA-256 of every chunk file written)
and one file per finished chunk, ``chunks/chunk-000012.parquet`` (Parquet through
pyarrow) or ``.csv`` (without pyarrow). A chunk file is written atomically
(:func:`hexiso.infra.output.atomic_path`) and recorded in the manifest once it is in
place. ``resume`` keeps the chunks whose files have the recorded size and SHA-256 and
computes the others again (a file cut short, changed, or written but not yet recorded when
the run was killed); the files it keeps are only read. A folder with chunks of another run
(another fingerprint, or no readable manifest) is refused, as is one with the files of a
run when not resuming.

The manifest is written again as chunks are recorded, at most every
:data:`MANIFEST_INTERVAL_S` (and then only if writing it takes less than a twentieth of
the time since the last write, so that a run of many small chunks does not spend its
time rewriting it), and always when the run ends or is interrupted.
"""

from __future__ import annotations

import hashlib
import json
import os
import time
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from hexiso.errors import InputError
from hexiso.infra.output import atomic_path, write_text_atomic

__all__ = ["FORMATS", "MANIFEST_INTERVAL_S", "ResultStore", "default_format", "file_digest"]

Array = NDArray[np.float64]

#: The chunk file formats.
FORMATS = ("parquet", "csv")
#: Shortest time between two writes of the manifest during a run, s.
MANIFEST_INTERVAL_S = 0.1


def default_format() -> str:
    """Parquet when pyarrow is installed, else CSV."""
    try:
        import pyarrow  # noqa: F401
    except ImportError:
        return "csv"
    return "parquet"


def file_digest(path: Path) -> tuple[int, str]:
    """The size (bytes) and SHA-256 (hex) of a file."""
    h = hashlib.sha256()
    size = 0
    with path.open("rb") as fh:
        while block := fh.read(1 << 20):
            h.update(block)
            size += len(block)
    return size, h.hexdigest()


class ResultStore:
    """The chunk files of one run in a folder.

    Parameters
    ----------
    folder : path-like
    fingerprint : str
        Identifies the run (spec and design); a resume must match it.
    n_chunks : int
    resume : bool
        Keep the finished chunks of an earlier run with the same fingerprint (those whose
        files match the manifest's size and SHA-256).
    file_format : {"parquet", "csv"}, optional
        Default :func:`default_format`.

    Raises
    ------
    InputError
        Naming ``--out`` for a folder with the files of a run when not resuming, or
        ``--resume`` for a folder of another run.
    """

    def __init__(
        self,
        folder: str | os.PathLike[str],
        fingerprint: str,
        n_chunks: int,
        *,
        resume: bool = False,
        file_format: str | None = None,
    ) -> None:
        self.folder = Path(folder)
        self.fingerprint = fingerprint
        self.n_chunks = n_chunks
        self.format = file_format or default_format()
        if self.format not in FORMATS:
            raise InputError("format", self.format, "one of " + ", ".join(FORMATS))
        self._columns: list[str] = []
        self._records: dict[int, dict[str, Any]] = {}
        self._written = ""  # the manifest's text as last written or read
        self._last = 0.0  # when the manifest was last written (time.monotonic)
        self._cost = 0.0  # how long that took, s
        self._check(resume)

    @property
    def chunk_dir(self) -> Path:
        """Where the chunk files are."""
        return self.folder / "chunks"

    @property
    def manifest(self) -> Path:
        """The run's ``manifest.json``."""
        return self.folder / "manifest.json"

    def path(self, index: int) -> Path:
        """The file of chunk ``index``."""
        return self.chunk_dir / f"chunk-{index:06d}.{self.format}"

    def _check(self, resume: bool) -> None:
        existing = sorted(self.chunk_dir.glob("chunk-*")) if self.chunk_dir.is_dir() else []
        if not existing and not self.manifest.exists():
            return
        if not resume:
            raise InputError(
                "--out",
                str(self.folder),
                "a folder without the chunks of an earlier run (or --resume to continue it)",
            )
        try:
            old = json.loads(self.manifest.read_text(encoding="utf-8"))
        except (OSError, ValueError):
            old = {}
        if not isinstance(old, dict):
            old = {}
        if old.get("fingerprint") != self.fingerprint or old.get("format") != self.format:
            raise InputError(
                "--resume",
                str(self.folder),
                "the folder of the same run (same design file, [uncertainty] and samples)",
            )
        records = old.get("chunks")
        for key, rec in (records if isinstance(records, dict) else {}).items():
            if self._intact(key, rec):
                self._records[int(key)] = {"bytes": rec["bytes"], "sha256": rec["sha256"]}
        columns = old.get("columns")
        if isinstance(columns, list) and all(isinstance(c, str) for c in columns):
            self._columns = columns

    def _intact(self, key: object, rec: object) -> bool:
        """Whether chunk ``key``'s file is the one the manifest recorded."""
        if not (isinstance(key, str) and key.isdigit() and int(key) < self.n_chunks):
            return False
        if not (isinstance(rec, dict) and isinstance(rec.get("bytes"), int)):
            return False
        path = self.path(int(key))
        try:
            if not path.is_file() or path.stat().st_size != rec["bytes"]:
                return False
            return file_digest(path) == (rec["bytes"], rec.get("sha256"))
        except OSError:
            return False

    def done(self) -> set[int]:
        """The chunks whose files are the ones recorded (the others are computed again)."""
        return set(self._records)

    def _document(self) -> str:
        doc = {
            "fingerprint": self.fingerprint,
            "format": self.format,
            "n_chunks": self.n_chunks,
            "columns": self._columns,
            "chunks": {f"{i:06d}": self._records[i] for i in sorted(self._records)},
        }
        return json.dumps(doc, indent=2)

    def flush(self) -> None:
        """Write the manifest if it changed since it was last written."""
        text = self._document()
        if text == self._written:
            return
        t0 = time.monotonic()
        write_text_atomic(self.manifest, text)
        self._last = time.monotonic()
        self._cost = self._last - t0
        self._written = text

    def start(self, columns: list[str]) -> None:
        """Write the manifest (the folder is made if needed), keeping the chunks that
        passed the check (a resumed run whose manifest is unchanged is not rewritten)."""
        self.chunk_dir.mkdir(parents=True, exist_ok=True)
        if self.manifest.is_file():
            try:
                self._written = self.manifest.read_text(encoding="utf-8")
            except OSError:
                self._written = ""
        self._columns = list(columns)
        self.flush()

    def write(self, index: int, columns: Mapping[str, Array]) -> Path:
        """Write chunk ``index`` (all columns of one length) atomically and record its
        size and SHA-256 (the manifest is written at most every
        :data:`MANIFEST_INTERVAL_S`; :meth:`flush` writes it)."""
        path = self.path(index)
        with atomic_path(path, notify=None) as tmp:
            if self.format == "parquet":
                import pyarrow as pa
                import pyarrow.parquet as pq

                table = pa.table({k: np.asarray(v, float) for k, v in columns.items()})
                pq.write_table(table, tmp)
            else:
                names = list(columns)
                data = np.column_stack([np.asarray(columns[k], float) for k in names])
                header = ",".join(names)
                np.savetxt(tmp, data, delimiter=",", header=header, comments="", fmt="%.17g")
            size, sha = file_digest(tmp)
        self._records[index] = {"bytes": size, "sha256": sha}
        since = time.monotonic() - self._last
        if since >= max(MANIFEST_INTERVAL_S, 20.0 * self._cost):
            self.flush()
        return path

    def read(self, index: int) -> dict[str, Array]:
        """The columns of chunk ``index``."""
        path = self.path(index)
        if self.format == "parquet":
            import pyarrow.parquet as pq

            table = pq.read_table(path)
            return {k: table.column(k).to_numpy() for k in table.column_names}
        with path.open(encoding="utf-8") as fh:
            names = fh.readline().strip().split(",")
        data = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)
        return {k: data[:, j] for j, k in enumerate(names)}

    def read_all(self) -> dict[str, Array]:
        """Every chunk's columns, concatenated in chunk order."""
        parts = [self.read(i) for i in range(self.n_chunks)]
        return {k: np.concatenate([p[k] for p in parts]) for k in parts[0]}
