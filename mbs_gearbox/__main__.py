"""``python -m mbs_gearbox``: the command line (same as ``mbs-gearbox``)."""

from .cli import main

raise SystemExit(main())
