"""Math namespaces, so each physics formula is written once and evaluated three ways.

The tyre, steer and speed-control formulas take an ``ops`` argument with the functions
they need (``sin, cos, atan, atan2, abs, minimum, maximum``):

- :data:`NUMPY` - vectorised, for post-processing, plots and theory (the default);
- :data:`MATH` - scalar ``math`` functions, for plain-Python Exudyn user functions, where
  a numpy call on a scalar costs ~20x more;
- ``exu_bicycle.model`` adds Exudyn's symbolic functions, recorded once and run in C++.
"""
from __future__ import annotations

import math
from types import SimpleNamespace

import numpy as np

NUMPY = SimpleNamespace(sin=np.sin, cos=np.cos, atan=np.arctan, atan2=np.arctan2, abs=np.abs,
                        minimum=np.minimum, maximum=np.maximum)
MATH = SimpleNamespace(sin=math.sin, cos=math.cos, atan=math.atan, atan2=math.atan2, abs=abs,
                       minimum=min, maximum=max)
