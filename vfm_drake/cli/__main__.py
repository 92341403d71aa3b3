"""python -m vfm_drake.cli: the vfm-drake command."""

import sys

from vfm_drake.cli import main

sys.exit(main())
