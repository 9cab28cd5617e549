"""``python -m skcontact.cli``: the ``skcontact`` command."""

import sys

from . import main

sys.exit(main())
