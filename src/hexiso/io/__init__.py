"""hexiso.io."""
