"""``python -m shaperep`` runs the command line."""

from shaperep.cli import entry

entry()
