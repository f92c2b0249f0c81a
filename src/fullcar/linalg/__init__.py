"""Ground-floor numerics: our own Riccati, Sylvester/Lyapunov and transfer-matrix kernels, where they beat SciPy.

* :mod:`.sylvester` — Schur forms, Bartels–Stewart Sylvester and Lyapunov solves on cached factors.
* :mod:`.resolvent` — C (sI − A)⁻¹ B at many frequencies from one balanced complex Schur form.
* :mod:`.riccati` — the continuous algebraic Riccati equation, and its split off states no input reaches.
* :mod:`.resolvent` — transfer matrices C (sI − A)⁻¹ B + D at many frequencies, by one modal product.
"""
