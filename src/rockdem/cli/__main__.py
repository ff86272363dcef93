"""``python -m rockdem.cli``: the same as the ``rockdem`` command."""

from . import main

main()
