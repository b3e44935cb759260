"""Shared infrastructure, importable by every stage: files written atomically, output
targets and their locks, forked worker processes, content digests, the model cache, and
numbers as text.

- :mod:`hexiso.infra.output`: output targets checked before the work, atomic writes,
  the locked build of a folder, stale temporaries;
- :mod:`hexiso.infra.fork`: forked worker processes;
- :mod:`hexiso.infra.digest`: the SHA-256 of a value's content;
- :mod:`hexiso.infra.cache`: the model cache (entries of arrays under the SHA-256 of their
  inputs, checked before use);
- :mod:`hexiso.infra.text`: numbers as text (round-off printed as 0, no ``-0.000``).

It imports only the leaf modules (:mod:`hexiso.errors`, :mod:`hexiso._version`).
"""
