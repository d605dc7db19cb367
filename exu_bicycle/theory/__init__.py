"""The linear two-degree-of-freedom bicycle (Milliken & Milliken, *Race Car Vehicle Dynamics*,
1995, ch. 5): the theory the multibody model is compared with. Pure numpy and scipy; the
responses are :class:`~exu_bicycle.result.Result` objects like the multibody runs.

- :mod:`.bicycle`: stability derivatives, yaw equation, state space, understeer gradient,
  characteristic speed, steady yaw gain;
- :mod:`.step`: the closed-form response to an ideal step (:func:`.step.simulate_linear`);
- :mod:`.forced`: the exact response to any sampled steer input (``scipy.signal.lsim``);
- :mod:`.response`: the theory's Result columns from its state histories;
- :mod:`.derivation`: the study's derivation table, its branch constants and damping class;
- :mod:`.closed_loop`: the linear bicycle steered by the path-following driver (the theory of
  a closed-loop run);
- :mod:`.varying_speed`: the linear bicycle at the varying speed of a brake step or a lift-off
  (not time-invariant: integrated).
"""
