"""The package version (one place: pyproject.toml reads it, the output files record it)."""
__version__ = "0.3.0"
