"""gtmr command-line interface: analyses, sweeps, figures and simulations of multirotors
with tilted propellers, built on the C++ core ``gtmr_core``."""

__version__ = "0.1.0"
