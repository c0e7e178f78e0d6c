"""``python -m fovca_verify`` is the ``fovca`` command."""

import sys

from .cli import main

sys.exit(main())
