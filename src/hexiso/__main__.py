"""``python -m hexiso``."""

import sys

from hexiso.cli import console

sys.exit(console())
