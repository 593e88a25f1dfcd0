"""mpdrake: movement primitives as Drake systems."""
__version__ = "0.1.0"
