"""Ground-floor numerics: our own Riccati and Sylvester/Lyapunov solvers, used where they beat SciPy's (measured).

* :mod:`.sylvester` — Schur forms, Bartels–Stewart Sylvester and Lyapunov solves on cached factors.
* :mod:`.resolvent` — C (sI − A)⁻¹ B at many frequencies from one balanced complex Schur form.
* :mod:`.riccati` — the continuous algebraic Riccati equation, and its split off states no input reaches.
"""
