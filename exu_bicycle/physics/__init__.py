"""The car's physics as pure functions: no state, no printing, no files.

Each formula is written once against a math namespace (:mod:`exu_bicycle.mathops`), so the
same code runs vectorised in numpy (results, plots, theory), as plain-Python Exudyn user
functions and as Exudyn symbolic (C++) functions (:mod:`exu_bicycle.model`).

- :mod:`.tyres`: tyre kinematics, slip angle and the lateral-force models;
- :mod:`.speed_control`: the longitudinal force of the drive, constant-speed, speed-ramp, brake-step
  and lift-off modes;
- :mod:`.spin`: when a run counts as spun out;
- :mod:`.driver`: the path-following driver's steer law (a pure function of the state);
- the limit's physics: :mod:`.load_transfer` (wheel loads from a_x, a_y),
  :mod:`.force_distribution` (drive and brakes per axle), :mod:`.loaded_axles` (an axle of two
  load-sensitive tyres and its combined slip by the friction ellipse) and
  :mod:`.file_combined_axles` (an axle on a file's own combined slip: :mod:`.combined_slip`,
  :mod:`.longitudinal_slip`), wired into the model by :mod:`exu_bicycle.model.loaded`;
  :mod:`.axle_characteristics` (axle characteristics and limits with load transfer,
  post-processing).
"""
