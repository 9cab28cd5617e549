"""Subcommands of the ``skcontact`` command line (see :mod:`skcontact.cli`)."""
