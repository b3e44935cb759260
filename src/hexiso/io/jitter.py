"""Reading the ``[jitter]`` section of a design file.

The entry point of the io stage for :class:`hexiso.optics.jitter.JitterSettings`.
"""

from __future__ import annotations

from hexiso.io.config import SectionReader
from hexiso.optics.jitter import JitterSettings

__all__ = ["read_jitter_settings"]


def read_jitter_settings(r: SectionReader | None) -> JitterSettings:
    """Read ``[jitter]`` (None: the defaults); unknown keys raise.

    Parameters
    ----------
    r : SectionReader or None
        The ``[jitter]`` reader.

    Returns
    -------
    JitterSettings

    Notes
    -----
    The key-by-key reading is still :meth:`JitterSettings.from_section`, which
    ``hexiso.study`` calls; it moves here once every caller uses this function.
    """
    return JitterSettings.from_section(r)
