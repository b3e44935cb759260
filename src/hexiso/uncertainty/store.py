"""Results on disk, chunk by chunk, so that an interrupted run keeps what it finished.

A run's folder holds ``manifest.json`` (what the run is: its fingerprint, the columns,
the chunk count and the file format) and one file per finished chunk,
``chunks/chunk-000012.parquet`` (Parquet through pyarrow) or ``.csv`` (without pyarrow).
A chunk file is written atomically (:func:`hexiso.infra.output.atomic_path`), so a file
that exists is complete; ``resume`` skips the chunks whose files exist. A folder with
chunks of another run (another fingerprint) is refused, as is one with chunks when not
resuming.
"""

from __future__ import annotations

import json
import os
from collections.abc import Mapping
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from hexiso.errors import InputError
from hexiso.infra.output import atomic_path, write_text_atomic

__all__ = ["FORMATS", "ResultStore", "default_format"]

Array = NDArray[np.float64]

#: The chunk file formats.
FORMATS = ("parquet", "csv")


def default_format() -> str:
    """Parquet when pyarrow is installed, else CSV."""
    try:
        import pyarrow  # noqa: F401
    except ImportError:
        return "csv"
    return "parquet"


class ResultStore:
    """The chunk files of one run in a folder.

    Parameters
    ----------
    folder : path-like
    fingerprint : str
        Identifies the run (spec and design); a resume must match it.
    n_chunks : int
    resume : bool
        Keep the finished chunks of an earlier run with the same fingerprint.
    file_format : {"parquet", "csv"}, optional
        Default :func:`default_format`.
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
        self._check(resume)

    @property
    def chunk_dir(self) -> Path:
        """Where the chunk files are."""
        return self.folder / "chunks"

    def path(self, index: int) -> Path:
        """The file of chunk ``index``."""
        return self.chunk_dir / f"chunk-{index:06d}.{self.format}"

    def _check(self, resume: bool) -> None:
        manifest = self.folder / "manifest.json"
        existing = sorted(self.chunk_dir.glob("chunk-*")) if self.chunk_dir.is_dir() else []
        if not existing:
            return
        if not resume:
            raise InputError(
                "--out",
                str(self.folder),
                "a folder without the chunks of an earlier run (or --resume to continue it)",
            )
        try:
            old = json.loads(manifest.read_text(encoding="utf-8"))
        except (OSError, ValueError):
            old = {}
        if old.get("fingerprint") != self.fingerprint or old.get("format") != self.format:
            raise InputError(
                "--resume",
                str(self.folder),
                "the folder of the same run (same design file, [uncertainty] and samples)",
            )

    def start(self, columns: list[str]) -> None:
        """Write the manifest (the folder is made if needed)."""
        self.chunk_dir.mkdir(parents=True, exist_ok=True)
        doc = {
            "fingerprint": self.fingerprint,
            "format": self.format,
            "n_chunks": self.n_chunks,
            "columns": columns,
        }
        write_text_atomic(self.folder / "manifest.json", json.dumps(doc, indent=2))

    def done(self) -> set[int]:
        """The chunks whose files exist."""
        return {i for i in range(self.n_chunks) if self.path(i).is_file()}

    def write(self, index: int, columns: Mapping[str, Array]) -> Path:
        """Write chunk ``index`` (all columns of one length), atomically."""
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
