"""The linear two-degree-of-freedom bicycle (Milliken & Milliken, *Race Car Vehicle Dynamics*,
1995, ch. 5): the theory the multibody model is compared with. Pure numpy and scipy; the
responses are :class:`~exu_bicycle.result.Result` objects like the multibody runs.
"""
