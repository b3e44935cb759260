"""Plain-text tables and JSON output for the command line."""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING

import numpy as np

from hexiso.core.modal import DOF_NAMES
from hexiso.infra.text import format_value, noise_to_zero
from hexiso.io.writers import to_json

if TYPE_CHECKING:
    from numpy.typing import ArrayLike

__all__ = ["format_dof_matrix", "format_matrix", "format_mode_matrix", "format_table", "to_json"]


def format_table(
    headers: Sequence[str], rows: Sequence[Sequence[object]], *, title: str = ""
) -> str:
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
    A: ArrayLike,
    row_labels: Sequence[str],
    col_labels: Sequence[str],
    *,
    fmt: str = "{:9.4g}",
    title: str = "",
) -> str:
    """A labelled matrix as text."""
    arr = noise_to_zero(A)  # round-off noise prints as 0, and no -0.000
    rows = [[row_labels[i], *(format_value(fmt, v) for v in arr[i])] for i in range(arr.shape[0])]
    return format_table(["", *col_labels], rows, title=title)


def format_dof_matrix(A: ArrayLike, *, fmt: str = "{:11.5g}", title: str = "") -> str:
    """A 6x6 matrix with the DOF names (x y z rx ry rz) on both sides.

    Parameters
    ----------
    A : (6, 6) array_like
        A stiffness, mass or damping matrix about a point (units in ``title``).
    """
    return format_matrix(A, DOF_NAMES, DOF_NAMES, fmt=fmt, title=title)


def format_mode_matrix(shapes: ArrayLike, *, title: str) -> str:
    """The mode matrix: DOF rows, one column per mode (``mode 1`` ...).

    Parameters
    ----------
    shapes : (6, n) array_like
        Mode shapes, m and rad (the note's Eq. 15 scaling in the commands).
    """
    n = np.asarray(shapes).shape[1]
    return format_matrix(
        shapes, DOF_NAMES, [f"mode {i + 1}" for i in range(n)], fmt="{:8.3f}", title=title
    )
