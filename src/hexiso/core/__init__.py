"""hexiso.core."""
