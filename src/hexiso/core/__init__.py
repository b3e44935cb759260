"""hexiso.core: the rigid-body mechanics every later stage builds on.

Geometry and Jacobian (:mod:`~hexiso.core.geometry`), the rigid payload
(:mod:`~hexiso.core.payload`), strut force laws (:mod:`~hexiso.core.struts`), the frames
kernels (:mod:`~hexiso.core.frames`), eigen-solvers (:mod:`~hexiso.core.eigen`), modes
(:mod:`~hexiso.core.modal`) and the corrected closed forms
(:mod:`~hexiso.core.closed_form`) of the design variables of
:mod:`~hexiso.core.design_variables`. This package reads no files (see :mod:`hexiso.io`).
"""
