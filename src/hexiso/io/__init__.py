"""Design files: the one place that reads and writes TOML.

- :mod:`hexiso.io.reader`: :class:`~hexiso.io.reader.SectionReader` (typed, checked access
  to one table; unknown keys are errors), ``check_number``, ``check_array``, ``load_toml``;
- :mod:`hexiso.io.config`: :func:`~hexiso.io.config.load_design` and the ``[hexapod]``,
  ``[struts]`` (:mod:`hexiso.io.struts`) and ``[payload]`` sections, ``write_design``;
  it re-exports the reader and the writers under their old names;
- :mod:`hexiso.io.telescope`: the ``[telescope]`` section;
- :mod:`hexiso.io.writers`: ``design_to_dict``, ``dump_toml``, ``write_text_atomic``.

Every error is a :class:`~hexiso.errors.ConfigError` naming the key as ``section.key``.
"""
