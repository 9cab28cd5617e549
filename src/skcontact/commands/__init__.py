"""Subcommands of the ``skcontact`` command line (see :mod:`skcontact.cli`)."""

#: Printed by every command run with ``--quick``.
QUICK_NOTE = (
    "note: --quick checks that the installation works (a few recordings, epochs or trials): "
    "its scores and times say nothing about the method"
)
