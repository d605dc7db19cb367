"""Measurements on time histories (pure functions): the step-steer metrics of ISO 7401 in
:mod:`.metrics`; the manoeuvres (:mod:`exu_bicycle.manoeuvres`) build their metrics on them.
"""
