"""python -m tvda_mj: the same as the `tvda` command."""

import sys

from tvda_mj.console import main

sys.exit(main())
