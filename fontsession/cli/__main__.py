"""``python -m fontsession.cli ...`` is ``fontsession ...``."""

import sys

from .main import main

sys.exit(main())
