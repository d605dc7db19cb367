"""``python -m exu_bicycle`` = the ``exu-bicycle`` command."""
import sys

from .cli import main

sys.exit(main())
