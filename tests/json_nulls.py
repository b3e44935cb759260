"""The JSON outputs' rule on nulls (imported by name: tests/ is on the path).

A quantity that does not apply is left out of the JSON; a null stands only where an
enclosing object says what it means (a ``null_means`` key, e.g. the infeasible points of a
design map).
"""

from __future__ import annotations

from typing import Any


def unexplained_nulls(doc: Any, path: str = "$", explained: bool = False) -> list[str]:
    """The paths of the nulls of ``doc`` (parsed JSON) that no enclosing ``null_means``
    explains.

    Examples
    --------
    >>> unexplained_nulls({"a": None, "b": {"null_means": "infeasible", "c": [1, None]}})
    ['$.a']
    """
    if doc is None:
        return [] if explained else [path]
    if isinstance(doc, dict):
        inner = explained or "null_means" in doc
        return [n for k, v in doc.items() for n in unexplained_nulls(v, f"{path}.{k}", inner)]
    if isinstance(doc, list):
        return [
            n for i, v in enumerate(doc) for n in unexplained_nulls(v, f"{path}[{i}]", explained)
        ]
    return []
