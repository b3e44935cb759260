"""Plain-text tables and JSON output for the command line."""

from __future__ import annotations

import json
import math
from collections.abc import Sequence
from typing import Any

import numpy as np

__all__ = ["format_matrix", "format_table", "to_json"]


def format_table(headers: Sequence[str], rows: Sequence[Sequence[Any]], *, title: str = "") -> str:
    """A fixed-width text table; numbers are right-aligned.

    Parameters
    ----------
    headers : sequence of str
        Column headers (state units in them).
    rows : sequence of sequences
        Cells, already formatted or plain values.
    title : str, optional
        A line above the table.
    """
    cells = [[str(c) for c in row] for row in rows]
    widths = [len(h) for h in headers]
    for row in cells:
        for j, c in enumerate(row):
            widths[j] = max(widths[j], len(c))
    out = [title] if title else []
    out.append("  ".join(h.rjust(w) for h, w in zip(headers, widths, strict=True)))
    out.append("  ".join("-" * w for w in widths))
    out.extend("  ".join(c.rjust(w) for c, w in zip(row, widths, strict=True)) for row in cells)
    return "\n".join(out)


def format_matrix(
    A: Any,
    row_labels: Sequence[str],
    col_labels: Sequence[str],
    *,
    fmt: str = "{:9.4g}",
    title: str = "",
) -> str:
    """A labelled matrix as text."""
    arr = np.asarray(A, dtype=float)
    scale = float(np.max(np.abs(arr))) if arr.size else 0.0
    arr = np.where(np.abs(arr) <= 1e-10 * scale, 0.0, arr)  # round-off noise prints as 0
    rows = [[row_labels[i], *(fmt.format(v) for v in arr[i])] for i in range(arr.shape[0])]
    return format_table(["", *col_labels], rows, title=title)


def _default(obj: Any) -> Any:
    if isinstance(obj, np.ndarray):
        return obj.tolist()
    if isinstance(obj, np.generic):
        return obj.item()
    if hasattr(obj, "as_dict"):
        return obj.as_dict()
    raise TypeError(f"not JSON serialisable: {type(obj).__name__}")


def _clean(obj: Any) -> Any:
    """Replace non-finite floats by None so that the output is strict JSON."""
    if isinstance(obj, float) and not math.isfinite(obj):
        return None
    if isinstance(obj, dict):
        return {k: _clean(v) for k, v in obj.items()}
    if isinstance(obj, list | tuple):
        return [_clean(v) for v in obj]
    return obj


def to_json(obj: Any, *, indent: int | None = 2) -> str:
    """Strict JSON (numpy arrays as lists, nan/inf as null)."""
    return json.dumps(_clean(json.loads(json.dumps(obj, default=_default))), indent=indent)
