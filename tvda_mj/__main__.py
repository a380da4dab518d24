"""python -m tvda_mj: the same as the `tvda` command."""

import sys

from .cli import main

sys.exit(main())
