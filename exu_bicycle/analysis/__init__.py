"""What a run measured, as pure functions of its time histories:

- :mod:`.signals`: small helpers every metric shares (extrema, values at an instant, fits);
- :mod:`.manoeuvre_metrics`: each manoeuvre's metrics, registered by class, and the words about
  them; the registrations are :mod:`.input_metrics` (step, ramp, sine, pulse, swept sine,
  table), :mod:`.dwell_metrics` (FMVSS 126 sine with dwell), :mod:`.limit_metrics` (NHTSA
  fishhook), :mod:`.braking_metrics` (ISO 7975, ISO 9816, straight-line stop) and
  :mod:`.path_metrics` (path following, ISO 3888-1 lane change), imported here so that any
  use of the package has them;
- :mod:`.metrics`: the step-steer metrics of ISO 7401; :mod:`.transient`: the peak response
  of a transient input (sine, pulse);
- :mod:`.steady_state`: ISO 4138 steady-state circular driving: quasi-steady samples, the
  understeer gradient, where the handling diagram ends;
- :mod:`.frequency`, :mod:`.modes`: frequency responses and modes of a run;
- :mod:`.summary`: a multibody run in words (the command line's one-line summary, the
  drive-mode speed note).
"""
from . import (  # noqa: F401
               braking_metrics,
               dwell_metrics,
               input_metrics,
               limit_metrics,
               path_metrics,  # (the registrations)
)
