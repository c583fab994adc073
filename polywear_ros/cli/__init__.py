"""The ``polywear`` command line: a thin adapter over the programs and the nodes."""
