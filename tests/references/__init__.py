"""The independent references the package is checked against, written from the equations and
not from the package's code: the planar bicycle as six first-order ODEs
(:mod:`.bicycle_ode`, scipy ``solve_ivp``) and the linear bicycle's exact 2x2 state-space
solution (:mod:`.state_space`: the eigen-decomposition of the augmented matrix, scipy
``expm`` where that is ill-conditioned). The tests and the benchmarks import them as
``tests.references``."""
