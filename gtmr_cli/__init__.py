"""gtmr command-line interface: analyses, sweeps, figures and simulations of multirotors
with tilted propellers, built on the library ``gtmr_core``."""

from gtmr_core import __version__  # one version: pyproject.toml's, through the compiled core

__all__ = ["__version__"]
