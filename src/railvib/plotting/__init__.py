"""Figures (matplotlib, imported lazily). Nothing outside this package imports matplotlib."""
