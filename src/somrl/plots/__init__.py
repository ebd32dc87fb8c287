"""Figures (matplotlib). Imported only when something is drawn."""
