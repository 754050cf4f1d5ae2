"""``python -m shaperep`` runs the command line."""

import sys

from shaperep.cli import main

sys.exit(main())
