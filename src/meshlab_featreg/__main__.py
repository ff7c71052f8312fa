"""``python -m meshlab_featreg``: the ``meshlab-featreg`` command (see :mod:`meshlab_featreg.cli`)."""

import sys

from .cli import main

if __name__ == "__main__":
    sys.exit(main())
