"""hexiso.structure."""
