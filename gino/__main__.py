"""``python -m gino``: the ``gino`` command."""

import sys

from .cli import main

if __name__ == "__main__":
    sys.exit(main())
