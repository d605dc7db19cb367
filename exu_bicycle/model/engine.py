"""Exudyn, imported once for the model package.

The ``exudyn`` fast module (no range checks, AVX2) is loaded when this module is the first
to import exudyn and nobody chose: Exudyn's own switches win (``sys.exudynFast`` set before
the import, or the environment variable ``EXUDYN_MODULE``; ``EXUDYN_MODULE=regular`` keeps
the range-checked module). Every module of :mod:`exu_bicycle.model` takes ``exu`` from here.
"""
from __future__ import annotations

import contextlib
import io
import os
import sys

CHOSEN = "exudyn" in sys.modules or hasattr(sys, "exudynFast") or "EXUDYN_MODULE" in os.environ
"""Whether someone chose Exudyn's module before this import (then it is theirs)."""
if not CHOSEN:
    sys.exudynFast = True
with contextlib.redirect_stdout(io.StringIO()):  # exudyn announces the fast module on stdout
    import exudyn as exu

__all__ = ["exu"]
