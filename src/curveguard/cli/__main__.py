"""``python -m curveguard.cli``: the command line."""

from curveguard.cli import main

main()
