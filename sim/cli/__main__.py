"""``python -m sim.cli``: the ``asm`` command (:func:`sim.cli.main`)."""

import sys

from sim.cli import main

sys.exit(main())
