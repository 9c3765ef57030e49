"""``python -m rrs.cli``: the ``rrs`` console script."""

import sys

from rrs.cli import main

sys.exit(main())
