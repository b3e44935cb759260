"""hexiso.isolator."""
