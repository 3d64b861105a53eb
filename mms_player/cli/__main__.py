"""`python -m mms_player.cli` (the Makefile's `make serve`) runs the command line."""

import sys

from . import main

sys.exit(main())
