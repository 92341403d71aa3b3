"""python -m vfm_drake.cli: the vfm-drake command."""

import sys

try:
    from vfm_drake.cli import main
except KeyboardInterrupt:  # Ctrl+C while the modules load: one line, as main() says it
    sys.stderr.write("vfm-drake: interrupted (SIGINT)\n")
    sys.exit(130)

sys.exit(main())
