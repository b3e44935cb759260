"""``python -m hexiso``."""

import sys

from hexiso.cli import main

sys.exit(main())
