"""The package version, in a module of its own: every layer may import it without
importing the package root (whose library face sits above them all)."""

__version__ = "0.1.0"
