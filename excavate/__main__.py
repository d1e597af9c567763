"""``python -m excavate`` runs the command line."""

from excavate.cli import main

main()
