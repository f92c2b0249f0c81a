"""Ground-floor numerics: our own Riccati and Sylvester/Lyapunov solvers, used where they beat SciPy's (measured).

* :mod:`.sylvester` — Schur forms, Bartels–Stewart Sylvester and Lyapunov solves on cached factors.
* :mod:`.riccati` — the continuous algebraic Riccati equation, and its split off states no input reaches.
"""
