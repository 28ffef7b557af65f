"""The package's version (``drake_grasp.__version__``), in a module of its own so that every
layer may read it."""

__version__ = "0.1.0"
