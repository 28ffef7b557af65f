"""Subcommands of the ``drake-grasp`` command line (see :mod:`drake_grasp.cli`)."""
