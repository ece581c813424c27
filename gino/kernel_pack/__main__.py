"""``python -m gino.kernel_pack build DIR``: :func:`gino.kernel_pack.build.main`."""

import sys

from .build import main

sys.exit(main())
