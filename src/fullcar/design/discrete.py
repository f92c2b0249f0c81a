"""The LQG controller at a sample rate, with one sample of computation delay, and its sampled-data loop.

Design (on the estimator's model of :mod:`fullcar.design.estimation`,
x = [z̄, s], sampled with a zero-order hold of period h = 1/rate):

* the command u_k computed from y_k is applied from t_(k+1) (one sample of
  computation delay), so the regulator's state is ξ_k = [z̄_k, u_(k−1)];
  its cost is the continuous one integrated over each sample exactly
  (Van Loan, 1978), shifted one sample since u_k first acts on the next;
  gain by the discrete Riccati equation;
* a filtered ("current") Kalman estimate x̂_(k|k) from y_k: process noise
  Q_d = ∫₀ʰ e^(Aτ) G W Gᵀ e^(Aᵀτ) dτ, sensor noise of variance S f_s / 2
  per sample (the sample average of white noise of one-sided PSD S).
  Every sensor needs a finite bandwidth, or no white road content: a
  point sample of white noise has no finite variance.

The controller handed to an ECU is x_c(k+1) = A x_c(k) + B y_k,
u_applied(k) = C x_c(k) + D y_k with D = 0 (the delay), x_c = [x̂_(k|k−1), u_(k−1)].

Evaluation on the continuous plant (:func:`sampled_covariance`): the plant, its
actuators, its sensors' low-passes and the road (a white-noise model,
:func:`fullcar.road.road_rate_model`) sampled exactly; the joint stationary
covariance at the samples (discrete Lyapunov) and the output variance
averaged over the sample interval (Gauss–Legendre in τ of the exact
intersample state), exact for the linear loop up to the quadrature's
round-off.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from scipy import linalg

from fullcar.errors import InputError, NumericalError
from fullcar.road.statespace import NOISE_INTENSITY, road_rate_model

from .assembly import actuator_lag, force_rows, sensor_lags
from .estimation import OutputFeedback

__all__ = ["DiscreteController", "discretise", "sampled_covariance", "continuous_covariance", "van_loan"]


def van_loan(A: np.ndarray, Q: np.ndarray, h: float) -> tuple[np.ndarray, np.ndarray]:
    """(e^(Ah), ∫₀ʰ e^(Aτ) Q e^(Aᵀτ) dτ) by one matrix exponential (Van Loan, 1978).

    Parameters
    ----------
    A : ndarray, shape (n, n)
        1/s.
    Q : ndarray, shape (n, n)
        Symmetric.
    h : float
        s.

    Returns
    -------
    Phi : ndarray
        The transition over h.
    Qd : ndarray
        The integral, symmetric.

    Examples
    --------
    Scalar a = −1, q = 2: ∫₀ʰ 2 e^(−2τ) dτ = 1 − e^(−2h).

    >>> import numpy as np
    >>> from fullcar.design.discrete import van_loan
    >>> Phi, Qd = van_loan(np.array([[-1.0]]), np.array([[2.0]]), 0.5)
    >>> bool(abs(Qd[0, 0] - (1 - np.exp(-1.0))) < 1e-14), bool(abs(Phi[0, 0] - np.exp(-0.5)) < 1e-15)
    (True, True)
    """
    n = A.shape[0]
    M = np.zeros((2 * n, 2 * n))
    M[:n, :n] = -A
    M[:n, n:] = Q
    M[n:, n:] = A.T
    E = linalg.expm(M * h)
    Phi = E[n:, n:].T
    Qd = Phi @ E[:n, n:]
    return Phi, (Qd + Qd.T) / 2


def _zoh(A: np.ndarray, B: np.ndarray, h: float) -> tuple[np.ndarray, np.ndarray]:
    n, m = B.shape
    M = np.zeros((n + m, n + m))
    M[:n, :n], M[:n, n:] = A, B
    E = linalg.expm(M * h)
    return E[:n, :n], E[:n, n:]


@dataclass
class DiscreteController:
    """x_c(k+1) = A x_c(k) + B y_k, u_applied(k) = C x_c(k) + D y_k, at ``rate`` Hz (see the module docstring).

    Attributes
    ----------
    A : ndarray, shape (nc, nc)
        State transition per sample.
    B : ndarray, shape (nc, ny)
        Measured signals into the state, per their SI unit.
    C : ndarray, shape (m, nc)
        The applied commands, N, from the state.
    D : ndarray, shape (m, ny)
        Zero: one sample of computation delay.
    rate : float
        Sample rate, Hz.
    inputs : tuple of str
        Measured signals (``"<kind>:<where>"``), in their SI units.
    outputs : tuple of str
        Actuator commands, N.
    states : tuple of str
        x̂ (the estimator's model, predicted) then the previous commands.
    continuous : OutputFeedback
        The continuous LQG it was designed with (sensor set, actuator, labels).
    info : dict
        Rate, poles, gains' provenance.

    Examples
    --------
    >>> from fullcar.design.discrete import discretise
    >>> from fullcar.design import lqg
    >>> from fullcar.vehicle import Vehicle
    >>> ecu = discretise(lqg(Vehicle("full7"), "li-chen", "production"), 500.0)
    >>> ecu.label, ecu.outputs, ecu.to_dict()["sample_time_s"]
    ('li-chen / independent, LQG (production) at 500 Hz', ('u1', 'u2', 'u3', 'u4'), 0.002)
    """

    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    D: np.ndarray
    rate: float
    inputs: tuple
    outputs: tuple
    states: tuple
    continuous: OutputFeedback
    info: dict = field(default_factory=dict)

    @property
    def label(self) -> str:
        """The continuous controller's label with the rate, e.g. ``"... at 1000 Hz"``."""
        return f"{self.continuous.label} at {self.rate:g} Hz"

    def to_dict(self) -> dict:
        """The exported document: matrices, sample time, named inputs and outputs, units.

        Returns
        -------
        dict
            JSON-serialisable; ``.mat`` export writes the same fields.
        """
        units = dict(zip(self.continuous.info["measurements"], self.continuous.info.get("units", ())))
        return {"kind": "discrete-output-feedback",
                "law": "x[k+1] = A x[k] + B y[k], u[k] = C x[k] + D y[k]; u[k] is applied from sample k "
                       "(computed at k-1: one sample of computation delay); x[0] = 0",
                "label": self.label, "model": self.continuous.design_model.model,
                "sample_time_s": 1.0 / self.rate, "rate_hz": self.rate,
                "inputs": list(self.inputs), "input_units": [units.get(n, "") for n in self.inputs],
                "outputs": list(self.outputs), "output_units": ["N"] * len(self.outputs),
                "states": list(self.states),
                "A": self.A.tolist(), "B": self.B.tolist(), "C": self.C.tolist(), "D": self.D.tolist(),
                "info": self.info}

    def save(self, path: str | Path) -> Path:
        """Write the controller as JSON (``.json``) or as a MATLAB file (``.mat``, scipy.io.savemat).

        Parameters
        ----------
        path : str or Path
            Ends in ``.json`` or ``.mat``.

        Returns
        -------
        Path
            The file written.
        """
        from fullcar.files import atomic_file, json_text, write_text

        document = self.to_dict()
        if str(path).endswith(".mat"):
            from scipy.io import savemat

            with atomic_file(path, "wb", suffixes=(".mat",)) as handle:
                savemat(handle, {k: (np.array(v, dtype=object) if isinstance(v, list) and v and isinstance(v[0], str)
                                     else v) for k, v in document.items() if k != "info"})
            return Path(path)
        return write_text(path, json_text(document, what="discrete controller file"), suffixes=(".json",))


#: Sample rates a discrete controller may have, Hz: below 1 Hz no ride motion is controlled; above 100 kHz (the
#: sensor bandwidths' cap) the hold matrices differ from the identity by little more than round-off.
RATE_RANGE = (1.0, 1e5)


def _checked_rate(rate) -> float:
    from fullcar.validation import in_range

    return in_range("rate", rate, *RATE_RANGE, "Hz")


def discretise(controller: OutputFeedback, rate: float) -> DiscreteController:
    """The discrete LQG of ``controller``'s design at ``rate`` Hz with one sample of delay (see the module).

    Parameters
    ----------
    controller : OutputFeedback
        A continuous LQG from :func:`~fullcar.design.lqg` (needs its
        ``model`` and ``problem``).
    rate : float
        Sample rate, Hz, in [1, 1e5] (:data:`RATE_RANGE`).

    Returns
    -------
    DiscreteController
        The ECU's controller.

    Raises
    ------
    InputError
        A rate outside :data:`RATE_RANGE`, a sensor with white road content and no bandwidth, or a controller
        loaded from a file.

    Examples
    --------
    >>> import numpy as np
    >>> from fullcar.design.discrete import discretise
    >>> from fullcar.design import lqg
    >>> from fullcar.vehicle import Vehicle
    >>> ecu = discretise(lqg(Vehicle("full7"), "li-chen", "production"), 1000.0)
    >>> ecu.A.shape, ecu.B.shape, ecu.C.shape, float(abs(ecu.D).max())
    ((29, 29), (29, 11), (4, 29), 0.0)
    >>> bool(abs(np.linalg.eigvals(ecu.A)).max() < 1)
    True
    """
    h = 1.0 / _checked_rate(rate)
    model, problem = controller.model, controller.problem
    if model is None or problem is None:
        raise InputError("controller: a loaded controller has no design model to sample; design it with lqg()")
    white = [n for n, row in zip(model.measurements.names, model.H) if np.abs(row).max() > 0]
    if white:
        raise InputError(f"sensors: {', '.join(white)} carry white road content and have no bandwidth; give them a "
                         "finite bandwidth (Hz) to sample them")
    A, B = model.A, model.B
    na, m = B.shape
    nd = model.design_states
    # The regulator on ξ = [z̄, u_prev]: the continuous cost over each sample, exactly.
    F = np.zeros((nd + m, nd + m))
    F[:nd, :nd], F[:nd, nd:] = problem.A, problem.B
    Qfull = np.block([[problem.Q, problem.N], [problem.N.T, problem.R]])
    M = np.zeros((2 * (nd + m), 2 * (nd + m)))
    M[:nd + m, :nd + m], M[:nd + m, nd + m:], M[nd + m:, nd + m:] = -F.T, Qfull, F
    E = linalg.expm(M * h)
    Q_xi = E[nd + m:, nd + m:].T @ E[:nd + m, nd + m:]
    Q_xi = (Q_xi + Q_xi.T) / 2
    eF = E[nd + m:, nd + m:]
    F_d = np.zeros_like(eF)
    F_d[:nd] = eF[:nd]
    G_d = np.zeros((nd + m, m))
    G_d[nd:] = np.eye(m)
    Qs, Ss, Rs = F_d.T @ Q_xi @ F_d, F_d.T @ Q_xi @ G_d, G_d.T @ Q_xi @ G_d
    try:
        S = linalg.solve_discrete_are(F_d, G_d, (Qs + Qs.T) / 2, (Rs + Rs.T) / 2, s=Ss)
    except (np.linalg.LinAlgError, ValueError) as exc:
        raise NumericalError(f"the discrete regulator at {1 / h:g} Hz has no stabilising solution ({exc})") from None
    K_xi = np.linalg.solve(Rs + G_d.T @ S @ G_d, G_d.T @ S @ F_d + Ss.T)
    K_x = np.zeros((m, na))
    K_x[:, :nd] = K_xi[:, :nd]
    K_u = K_xi[:, nd:]
    # The Kalman filter on the sampled estimator's model.
    Phi, Gam = _zoh(A, B, h)
    _, Q_d = van_loan(A, model.G @ model.W @ model.G.T, h)
    C, D = model.C, model.D
    R_d = np.diag(model.measurements.noise_psd * (1 / h) / 2)
    try:
        P = linalg.solve_discrete_are(Phi.T, C.T, Q_d, R_d)
    except (np.linalg.LinAlgError, ValueError) as exc:
        raise NumericalError(f"the discrete Kalman filter at {1 / h:g} Hz has no stabilising solution ({exc})") from None
    Mk = np.linalg.solve(C @ P @ C.T + R_d, C @ P).T
    I_MC = np.eye(na) - Mk @ C
    A_c = np.block([[Phi @ I_MC, Gam - Phi @ Mk @ D], [-K_x @ I_MC, K_x @ Mk @ D - K_u]])
    B_c = np.vstack([Phi @ Mk, -K_x @ Mk])
    C_c = np.hstack([np.zeros((m, na)), np.eye(m)])
    D_c = np.zeros((m, C.shape[0]))
    poles = np.linalg.eigvals(A_c)
    states = tuple(f"estimate:{s}" for s in model.states) + tuple(f"{u}_previous" for u in controller.inputs)
    info = {"rate_hz": 1 / h, "delay_samples": 1, "regulator_gain_on": "[x_hat(k|k), u(k-1)]",
            "controller_poles_abs_max": float(np.abs(poles).max()),
            "regulator_poles_abs": sorted(float(abs(p)) for p in np.linalg.eigvals(F_d - G_d @ K_xi))[-3:],
            "estimator_poles_abs_max": float(np.abs(np.linalg.eigvals(Phi - Phi @ Mk @ C)).max())}
    return DiscreteController(A_c, B_c, C_c, D_c, 1 / h, tuple(model.measurements.names), tuple(controller.inputs),
                              states, controller, info)


class _Plant:
    """The continuous plant with actuator lag, sensor low-passes and a white-noise road, for covariances.

    In road-relative coordinates e = x − X r, driven by the road rates only:
    ė = A e + B f + (G_ṙ − X) ṙ (A X + G_r = 0); the state is [e, f, z, s]
    (forces, road model, sensor low-passes). A signal's static part
    (C X + D_r) r sees only the road's stationary part r_s = C_w A_w⁻¹ ζ
    (as in :mod:`fullcar.analysis.covariance`): the wandering common level
    R_w ∫n moves no travel, load or acceleration, which is checked.
    """

    def __init__(self, controller: OutputFeedback, plant, outputs, spectrum, speed, rate_cutoff, pade_order):
        from .coordinates import static_road_response

        measured = controller.plant_measurements(plant)
        A, B, G = plant.state_space()
        nx, m = B.shape
        nr = G.shape[1] // 2
        X = static_road_response(plant)
        road = road_rate_model(spectrum, plant.road_input_positions(), speed, coherence="isotropic",
                               front_rear="delay", pade_order=pade_order, rate_cutoff=rate_cutoff)
        A_x, B_x = actuator_lag(A, B, controller.time_constant)
        nf = A_x.shape[0] - nx
        iz = nx + nf
        n = iz + road.A.shape[0]
        Aa, Ba, Bn = np.zeros((n, n)), np.zeros((n, m)), np.zeros((n, road.B.shape[1]))
        Aa[:iz, :iz], Ba[:iz] = A_x, B_x
        Aa[:nx, iz:] = (G[:, nr:] - X) @ road.C
        Bn[:nx] = (G[:, nr:] - X) @ road.D
        Aa[iz:, iz:] = road.A
        Bn[iz:] = road.B

        level = road.D - road.C @ np.linalg.solve(road.A, road.B)  # R_w: the wandering level per ∫n
        stationary = road.C @ np.linalg.inv(road.A)  # r_s = C_w A_w⁻¹ ζ

        def signal_rows(C, D_u, D_w):
            """Rows of y = C e + (C X + D_r) r_s + D_u f + D_ṙ ṙ on [e, f, z], on u and on the road noise n."""
            static = C @ X + D_w[:, :nr]
            if np.abs(static @ level).max(initial=0.0) > 1e-9 * max(1.0, np.abs(static).max()):
                raise InputError("outputs: a signal moves with the road's absolute level; it has no stationary RMS")
            rows = np.zeros((C.shape[0], n))
            rows[:, :iz], du = force_rows(C, D_u, nf > 0)
            rows[:, iz:] = D_w[:, nr:] @ road.C + static @ stationary
            return rows, du, D_w[:, nr:] @ road.D

        ym, ydu, yn = signal_rows(measured.C, measured.D_u, measured.D_w)
        sensed = sensor_lags(Aa, Ba, Bn, ym, ydu, yn, measured.bandwidth)
        if np.abs(yn[sensed.ideal]).max(initial=0.0) > 0:
            raise InputError("sensors: an ideal sensor carries white road content; give it a finite bandwidth")
        names = list(outputs)
        _, C_o, D_o, Dw_o = plant.output_rows(names)
        Co, Do, No = signal_rows(C_o, D_o, Dw_o)
        if np.abs(No).max(initial=0.0) > 0:
            raise InputError("outputs: white road content in an evaluated output; give rate_cutoff (Hz)")
        self.A, self.B, self.Bn = sensed.A, sensed.B, sensed.G
        self.Cy, self.Dy = sensed.C, sensed.D
        self.Co, self.Do = np.hstack([Co, np.zeros((len(names), sensed.lagged.size))]), Do
        self.noise = NOISE_INTENSITY * np.eye(road.B.shape[1])
        self.noise_psd = measured.noise_psd
        self.names = names


def _lyapunov(A: np.ndarray, W: np.ndarray) -> np.ndarray:
    """Σ of A Σ + Σ Aᵀ + W = 0, refined by one solve for its residual.

    An output-feedback loop's states span metres, newtons, radians and the
    road's Padé states (eigenvector condition ≈ 6·10⁹ for the paper's LQG):
    Bartels–Stewart alone left its variances wrong by 2·10⁻⁸ to 2·10⁻⁷
    relative, moving with the order of the states; one correction brings the
    residual to ≈ 10⁻¹³ of W and the variances to agree with a balanced solve.
    """
    S = linalg.solve_continuous_lyapunov(A, -W)
    S = S + linalg.solve_continuous_lyapunov(A, -(A @ S + S @ A.T + W))
    return 0.5 * (S + S.T)


def _discrete_lyapunov(J: np.ndarray, W: np.ndarray) -> np.ndarray:
    """Σ of J Σ Jᵀ − Σ + W = 0, refined by one solve for its residual (as :func:`_lyapunov`; a sampled loop's
    slow modes put eigenvalues of J near 1, which the Lyapunov solve alone rounds worse still)."""
    S = linalg.solve_discrete_lyapunov(J, W)
    S = S + linalg.solve_discrete_lyapunov(J, J @ S @ J.T + W - S)
    return 0.5 * (S + S.T)


def continuous_covariance(controller: OutputFeedback, plant=None, outputs=(), *, spectrum=None, speed: float = 20.0,
                          rate_cutoff: float = 50.0, pade_order: int = 8) -> dict:
    """Stationary RMS of ``outputs`` of the continuous LQG loop on the white-noise road, sensor noise included.

    The same road and plant as :func:`sampled_covariance` (for a like-for-like comparison).

    Parameters
    ----------
    controller : OutputFeedback
        The continuous controller.
    plant : Vehicle, optional
        Default its design model.
    outputs : sequence of str
        The plant's outputs.
    spectrum : RoadSpectrum, optional
        Default ISO 8608 class C.
    speed : float
        m/s.
    rate_cutoff : float
        Hz: first-order low-pass of the road rates (keeps tyre loads finite).
    pade_order : int
        Of the road model's wheelbase delay.

    Returns
    -------
    dict
        Output → RMS, SI units.

    Examples
    --------
    >>> from fullcar.design.discrete import continuous_covariance
    >>> from fullcar.design import lqg
    >>> from fullcar.vehicle import Vehicle
    >>> rms = continuous_covariance(lqg(Vehicle("full7"), "li-chen", "production"), outputs=["suspension1_travel"])
    >>> round(rms["suspension1_travel"] * 1000, 2)  # mm
    11.86
    """
    from fullcar.road import RoadSpectrum

    spectrum = RoadSpectrum.from_class("C") if spectrum is None else spectrum
    plant = plant or controller.design_model
    p = _Plant(controller, plant, outputs, spectrum, speed, rate_cutoff, pade_order)
    n, na = p.A.shape[0], controller.A_e.shape[0]
    A = np.zeros((n + na, n + na))
    A[:n, :n] = p.A
    A[:n, n:] = -p.B @ controller.K
    A[n:, :n] = controller.L @ p.Cy
    A[n:, n:] = controller.A_e - (controller.B_e + controller.L @ p.Dy) @ controller.K
    Bw = np.vstack([p.Bn, np.zeros((na, p.Bn.shape[1]))])
    Bv = np.vstack([np.zeros((n, len(p.noise_psd))), controller.L])
    W = Bw @ p.noise @ Bw.T + Bv @ np.diag(p.noise_psd / 2) @ Bv.T
    Sigma = _lyapunov(A, W)
    rows = np.hstack([p.Co, -p.Do @ controller.K])
    return {name: float(math.sqrt(max(v, 0.0))) for name, v in zip(p.names, np.diag(rows @ Sigma @ rows.T))}


def sampled_covariance(ecu: DiscreteController, plant=None, outputs=(), *, spectrum=None, speed: float = 20.0,
                       rate_cutoff: float = 50.0, pade_order: int = 8, nodes: int = 12) -> dict:
    """Stationary RMS of ``outputs`` of the sampled-data loop, averaged over the sample interval (see the module).

    Parameters
    ----------
    ecu : DiscreteController
        The discrete controller.
    plant : Vehicle, optional
        Default its design model.
    outputs : sequence of str
        The plant's outputs.
    spectrum, speed, rate_cutoff, pade_order
        As in :func:`continuous_covariance`.
    nodes : int
        Gauss–Legendre nodes in the sample interval.

    Returns
    -------
    dict
        Output → RMS over time (not only at the samples), SI units.

    Examples
    --------
    >>> from fullcar.design.discrete import continuous_covariance, discretise, sampled_covariance
    >>> from fullcar.design import lqg
    >>> from fullcar.vehicle import Vehicle
    >>> controller = lqg(Vehicle("full7"), "li-chen", "production")
    >>> fast = sampled_covariance(discretise(controller, 1000.0), outputs=["y5_ddot"])["y5_ddot"]
    >>> slow = continuous_covariance(controller, outputs=["y5_ddot"])["y5_ddot"]
    >>> bool(abs(fast / slow - 1) < 0.05)
    True
    """
    from fullcar.road import RoadSpectrum

    spectrum = RoadSpectrum.from_class("C") if spectrum is None else spectrum
    c = ecu.continuous
    plant = plant or c.design_model
    p = _Plant(c, plant, outputs, spectrum, speed, rate_cutoff, pade_order)
    h = 1.0 / ecu.rate
    A, B, Bn = p.A, p.B, p.Bn
    Phi, Gam = _zoh(A, B, h)
    _, Qw = van_loan(A, Bn @ p.noise @ Bn.T, h)
    Cy, Dy = p.Cy, p.Dy
    Rv = np.diag(p.noise_psd / h / 2)
    # Joint state [X_k, x_c,k]; the applied command u_k = C_c x_c,k.
    Cc = ecu.C
    J = np.block([[Phi, Gam @ Cc], [ecu.B @ Cy, ecu.A + ecu.B @ Dy @ Cc]])
    Wj = linalg.block_diag(Qw, ecu.B @ Rv @ ecu.B.T)
    if np.abs(np.linalg.eigvals(J)).max() >= 1:
        raise NumericalError(f"the sampled-data loop at {ecu.rate:g} Hz is unstable")
    Sigma = _discrete_lyapunov(J, Wj)
    Co, Do = p.Co, p.Do
    x, w = np.polynomial.legendre.leggauss(nodes)
    tau, weight = (x + 1) * h / 2, w / 2
    total = np.zeros((len(p.names), len(p.names)))
    for t, wt in zip(tau, weight):
        Phi_t, Gam_t = _zoh(A, B, t)
        _, Q_t = van_loan(A, Bn @ p.noise @ Bn.T, t)
        # o(t_k + τ) = C_o (Φ(τ) X_k + Γ(τ) u_k + noise) + D_o u_k
        R = np.hstack([Co @ Phi_t, (Co @ Gam_t + Do) @ Cc])
        total += wt * (R @ Sigma @ R.T + Co @ Q_t @ Co.T)
    return {name: float(math.sqrt(max(v, 0.0))) for name, v in zip(p.names, np.diag(total))}
