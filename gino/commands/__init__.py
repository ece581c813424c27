"""Subcommands of the ``gino`` command, one module each (see :mod:`gino.cli`)."""
