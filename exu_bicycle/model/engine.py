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

if "exudyn" not in sys.modules and not hasattr(sys, "exudynFast") and "EXUDYN_MODULE" not in os.environ:
    sys.exudynFast = True  # Exudyn's own switches (sys.exudynFast, EXUDYN_MODULE) win if set
with contextlib.redirect_stdout(io.StringIO()):  # exudyn announces the fast module on stdout
    import exudyn as exu

__all__ = ["exu"]
