"""python -m radsim: the radsim command line."""

import sys

from .cli import main

sys.exit(main())
