"""pavedyn: a road vehicle crossing concrete pavement slabs."""

from pavedyn._version import __version__

__all__ = ["__version__"]
