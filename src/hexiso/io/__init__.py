"""Formats: design files (TOML) to typed values, and the files hexiso reads and writes.

- :mod:`hexiso.io.document`: :class:`~hexiso.io.document.DesignDocument`, a design file
  read once, each section given as the typed value of its reader, checked when asked for:
  the one way in of the commands and the study (no raw TOML table leaves io);
- :mod:`hexiso.io.reader`: :class:`~hexiso.io.reader.SectionReader` (typed, checked access
  to one table; unknown keys are errors), ``check_number``, ``check_array``, ``load_toml``;
- the sections: ``[hexapod]``, ``[struts]``, ``[payload]`` (:mod:`hexiso.io.config`,
  :mod:`hexiso.io.struts`), ``[telescope]`` (:mod:`hexiso.io.telescope`), ``[tune]``
  (:mod:`hexiso.io.tuning`), ``[design]`` (:mod:`hexiso.io.design`), ``[response]`` and
  ``[psd]`` (:mod:`hexiso.io.response`), ``[jitter]`` (:mod:`hexiso.io.jitter`),
  ``[study]`` (:mod:`hexiso.io.study`), ``[disturbance]`` (:mod:`hexiso.io.disturbance`),
  ``[bus]`` and ``[budget]`` (:mod:`hexiso.io.budget`), ``[uncertainty]``
  (:mod:`hexiso.io.uncertainty`);
- the writers: TOML and strict JSON (:mod:`hexiso.io.writers`);
- the other formats: the superelement file, HDF5 (:mod:`hexiso.io.superelement`), Nastran
  OP4 (:mod:`hexiso.io.nastran`), CSV spectra (:mod:`hexiso.io.response`,
  :mod:`hexiso.io.disturbance`), VTU (:mod:`hexiso.io.vtu`).

Every error is a :class:`~hexiso.errors.ConfigError` naming the key as ``section.key``.
Files are written through :mod:`hexiso.infra.output` (atomically).
"""
