"""``python -m exu_bicycle`` = the ``exu-bicycle`` command."""
import sys

from .cli import main

if __name__ == "__main__":  # MPI worker ranks import this module without running it
    sys.exit(main())
