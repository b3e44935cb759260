"""The analyses of hexiso, one function each on typed inputs, shared by the commands and
the study's steps.

- :mod:`hexiso.services.telescope`: the telescope of an analysis (the built-in one
  through the model cache, or a superelement file) and its jitter analysis on isolators;
- :mod:`hexiso.services.design`: the isolator hexiso adopts for a payload (the note-di
  optimum);
- :mod:`hexiso.services.isolators`: the isolators an analysis evaluates (the design
  file's own first, the labelled references) and the hard mount beside them;
- :mod:`hexiso.services.budget`: the jitter budget of disturbance sources through a bus,
  and the struts' stroke under it;
- :mod:`hexiso.services.montecarlo`: a design's spread under its tolerances.

A command parses its arguments and the design file (:mod:`hexiso.io`), calls a service
and prints; a study step calls the same service with the study's inputs. A new analysis
is a new module here of the same shape.
"""
