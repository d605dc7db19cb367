"""Fitting a car to a logged run: the parameters, the model's prediction of the log's channels,
the channels' noise, weighted least squares and its confidence intervals.

Pure functions of a :class:`~exu_bicycle.parameters.Scenario` and a
:class:`~exu_bicycle.export.log_file.Log`; scipy.optimize is imported where the fit runs.
"""
