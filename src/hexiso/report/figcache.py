"""The report's rendered figures kept in the model cache, keyed by what they are drawn from.

A figure that a presenter gives as a :class:`~hexiso.report.document.FigureSpec` (a
module-level builder and its arguments) has a key: the figure's file stem (the SVG's
element ids derive from it), the builder's qualified name, the content digest of its
arguments (:func:`hexiso.infra.digest.content_digest`: every number, string and field they
hold), the digest of the hexiso package's source files (any change of the code makes
every figure a miss), the matplotlib version, its settings (``rcParams``), the PNG
resolution and whether the SVG is written. Its entry (kind ``figure``) holds the PNG file
and the SVG file (only for a report with vector figures) as rendered. A study
run again on the same inputs therefore takes its figures from the cache without drawing
them; when one input changes, only the figures drawn from it are drawn again.

A figure given already drawn (a ``Figure``), or whose arguments hold a value that cannot
be digested, is rendered every time. Entries are checked like every model-cache entry
(SHA-256 of the data, the key in ``entry.json``); a rejected one is rendered again.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from hexiso.infra.arrays import Arrays, CodecError
from hexiso.infra.cache import ModelCache, key_digest
from hexiso.infra.digest import UndigestableError, content_digest, package_digest
from hexiso.report.document import FigureItem, FigureSpec

__all__ = ["FIGURE_KIND", "FigureCache", "Files", "matplotlib_style"]

#: The model-cache kind (folder) of rendered figures.
FIGURE_KIND = "figure"

#: A figure's files: the PNG's bytes, the SVG's (None for a report of PNG figures only).
Files = tuple[bytes, bytes | None]

#: ``rcParams`` that do not change a saved file (and whose values may name objects).
_NOT_STYLE = frozenset({"backend", "backend_fallback", "interactive", "toolbar"})


def matplotlib_style() -> str:
    """The matplotlib version and a digest of its settings (``rcParams``)."""
    import matplotlib

    items = sorted((k, repr(v)) for k, v in dict.items(matplotlib.rcParams) if k not in _NOT_STYLE)
    return f"{matplotlib.__version__}:{key_digest({'rc': items})}"


@dataclass(frozen=True)
class FigureCache:
    """Rendered figures in a model cache.

    Attributes
    ----------
    cache : ModelCache
    code : str
        :func:`~hexiso.infra.digest.package_digest` of the running hexiso.
    style : str
        :func:`matplotlib_style` now.
    dpi : int
        The PNG resolution, dots per inch.
    svg : bool
        Whether a figure is stored with its SVG (True) or as a PNG only.
    """

    cache: ModelCache
    code: str
    style: str
    dpi: int
    svg: bool = True
    #: Digests of the arguments seen, by ``id``: an argument shared by several figures
    #: (the telescope model) is read once. Valid while the figures hold their arguments.
    _seen: dict[int, tuple[object, str]] = field(default_factory=dict, repr=False, compare=False)

    @classmethod
    def of(cls, cache: ModelCache | None, dpi: int, *, svg: bool = True) -> FigureCache | None:
        """The figure cache of ``cache`` (None when there is none or it is disabled), for
        figures at ``dpi`` with their SVG (``svg``) or without."""
        if cache is None or not cache.enabled:
            return None
        return cls(cache, package_digest(), matplotlib_style(), int(dpi), bool(svg))

    def key(self, fig: FigureItem) -> dict[str, Any] | None:
        """The key of ``fig``'s rendered files, or None (not a spec, or undigestable)."""
        spec = fig.figure
        if not isinstance(spec, FigureSpec):
            return None
        try:
            builder = content_digest(spec.build)
            args = [self._digest(a) for a in spec.args]
            kwargs = {k: self._digest(v) for k, v in spec.kwargs.items()}
        except UndigestableError:
            return None
        arguments = content_digest((args, kwargs))
        return {
            "figure": fig.key,
            "builder": builder,
            "arguments": arguments,
            "hexiso_code": self.code,
            "matplotlib": self.style,
            "png_dpi": self.dpi,
            "svg": self.svg,
        }

    def _digest(self, value: object) -> str:
        """:func:`content_digest` of ``value``, once per object."""
        seen = self._seen.get(id(value))
        if seen is not None and seen[0] is value:
            return seen[1]
        digest = content_digest(value)
        self._seen[id(value)] = (value, digest)
        return digest

    def has(self, key: dict[str, Any]) -> bool:
        """Whether the files of ``key`` are stored (not checked: reading checks them)."""
        return self.cache.has(FIGURE_KIND, key)

    def get(self, key: dict[str, Any]) -> Files | None:
        """The PNG and SVG bytes stored for ``key`` (the SVG None without :attr:`svg`), or
        None."""
        return self.cache.read(FIGURE_KIND, key, self._decode)

    def put(self, key: dict[str, Any], png: bytes, svg: bytes | None) -> bool:
        """Store a figure's PNG and SVG bytes under ``key`` (the SVG only with
        :attr:`svg`)."""
        return self.cache.put(FIGURE_KIND, key, self._encode((png, svg)))

    def get_or_render(self, key: dict[str, Any], draw: Callable[[], Files]) -> Files:
        """The files stored for ``key``, or those ``draw()`` makes (then stored); waits
        for a process that is drawing the same figure
        (:meth:`~hexiso.infra.cache.ModelCache.get_or_build`)."""
        return self.cache.get_or_build(FIGURE_KIND, key, draw, self._encode, self._decode).value

    def render_if_free(self, key: dict[str, Any], draw: Callable[[], Files]) -> bool:
        """Draw and store the figure of ``key`` unless it is stored or another process is
        drawing it; True when drawn here. A figure that fails to draw is left to
        :meth:`get_or_render` (which raises its error)."""
        if self.has(key):
            return False
        with self.cache.building(FIGURE_KIND, key, wait=False) as mine:
            if not mine or self.has(key):
                return False
            try:
                files = draw()
            except Exception:
                return False
            self.put(key, *files)
        return True

    def _encode(self, files: Files) -> Arrays:
        png, svg = files
        arrays: Arrays = {"png": np.frombuffer(png, dtype=np.uint8)}
        if self.svg:
            if svg is None:
                raise ValueError("a figure cache entry with vector figures needs the SVG")
            arrays["svg"] = np.frombuffer(svg, dtype=np.uint8)
        return arrays

    def _decode(self, arrays: Arrays) -> Files:
        if set(arrays) != ({"png", "svg"} if self.svg else {"png"}):
            raise CodecError(f"figure files {sorted(arrays)}, not those of svg={self.svg}")
        return arrays["png"].tobytes(), arrays["svg"].tobytes() if self.svg else None
