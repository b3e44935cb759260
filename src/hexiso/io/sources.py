"""The names of the ``[disturbance]`` sources.

Every source of a budget has a name of its own (:class:`SourceNames`): the names are keys
of the budget's mappings and rows of its tables, beside the reserved words of
:data:`hexiso.optics.budget.RESERVED_SOURCE_NAMES` (:mod:`hexiso.io.disturbance` reads
the section with these checks; docs/disturbances.md).
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from hexiso.errors import ConfigError
from hexiso.optics.budget import RESERVED_SOURCE_NAMES

__all__ = [
    "MAX_NAME_LENGTH",
    "SourceNames",
]

#: Longest source name, characters: a name is a key of the budget's tables and JSON.
MAX_NAME_LENGTH = 64

#: What a source name must be, in words.
_NAME_RULE = (
    f"a name other than {', '.join(RESERVED_SOURCE_NAMES)} (reserved), unique among the "
    f"sources, of 1 to {MAX_NAME_LENGTH} printable characters without a leading or "
    "trailing space"
)


class SourceNames:
    """The names of a file's sources, each claimed once with the key that gives it.

    Parameters
    ----------
    taken : mapping of str to str, optional
        Names given before the file's: ``{name: what has it}``.

    Examples
    --------
    >>> names = SourceNames({"base [psd]": "the [psd] source"})
    >>> names.claim("disturbance.cryocooler[0].name", "cooler")
    'cooler'
    """

    def __init__(self, taken: Mapping[str, str] | None = None) -> None:
        self.holders: dict[str, str] = dict(taken or {})

    def claim(self, key: str, name: Any) -> str:
        """``name``, checked and claimed for ``key``.

        Raises
        ------
        ConfigError
            Naming ``key``: a name that is not a string of 1 to :data:`MAX_NAME_LENGTH`
            printable characters without a leading or trailing space, a reserved word
            (:data:`hexiso.optics.budget.RESERVED_SOURCE_NAMES`) or a name claimed before
            (the message says by what).
        """
        if not isinstance(name, str):
            raise ConfigError(key, name, _NAME_RULE)
        bad = not name or len(name) > MAX_NAME_LENGTH or name != name.strip()
        if bad or not name.isprintable() or name in RESERVED_SOURCE_NAMES:
            raise ConfigError(key, name, _NAME_RULE)
        if name in self.holders:
            raise ConfigError(key, name, f"{_NAME_RULE} ({self.holders[name]} has it)")
        self.holders[name] = key
        return name
