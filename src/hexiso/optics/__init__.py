"""Integrated optomechanics: surface fits, line-of-sight sensitivity, load cases, jitter."""
