"""A controller built from what a car measures: the steady-state Kalman filter and the LQG law.

The estimator's model is the LQ design model (:func:`~fullcar.design.design_problem`,
state z̄ = [e, f, z]: vehicle, actuator forces, road states) with one
first-order low-pass state s_j per sensor of finite bandwidth ω_j = 2π f_j:

    ż̄ = A z̄ + B u + G w,     ṡ_j = ω_j (y_j − s_j),     y = C_y z̄ + D_y u + H_y w,

measured as s_j + v_j (ideal sensors: y_j + v_j). w is the road model's
white noise (intensity W, m²/s²); v the sensor noise, intensity V = S/2 for
a one-sided PSD S (unit²/Hz). The parts of the signals that only a static
road moves (a travel sensor's static warp) are not in the design state and
are left out of the model; the plant's sensors see them (:meth:`OutputFeedback.close`).

The Kalman gain L = (P Cᵀ + N) R⁻¹ with Q = G W Gᵀ, R = H W Hᵀ + V,
N = G W Hᵀ and P the stabilising solution of the dual Riccati equation
A P + P Aᵀ − (P Cᵀ + N) R⁻¹ (C P + Nᵀ) + Q = 0
(:func:`fullcar.linalg.riccati.care` on (Aᵀ, Cᵀ)). The LQG law is
u = −K ẑ with the LQ gain K (zero on the sensor states, which no cost
weighs), ẑ̇ = A ẑ + B u + L (y − C ẑ − D u). By the separation principle its
poles on the design model are those of A − B K and of A − L C
(:func:`separation_error`).

Loop-transfer recovery (Doyle and Stein, 1979): ``recovery`` = ρ adds a
fictitious white noise of one-sided PSD ρ (N²/Hz) at every actuator command,
Q + (ρ/2) B Bᵀ; as ρ grows the loop broken at the plant input tends to the
LQ loop where the plant allows it, and so do its margins.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from fullcar.errors import InputError, NumericalError
from fullcar.linalg.riccati import care
from fullcar.loop import ClosedLoop, LoopMatrices

from .assembly import actuator_lag, force_rows, sensor_lags
from .controller import ACTUATOR_KEYS, CONTROLLER_FORMAT, MAX_GAIN, actuator_problems, stable_poles
from .sensors import Measurements, SensorSet

__all__ = ["EstimationModel", "estimation_model", "kalman_gain", "unobservable_states", "OutputFeedback",
           "separation_error", "input_margins", "output_feedback_from_dict", "KIND"]

#: The "kind" of an output-feedback controller file.
KIND = "output-feedback"


@dataclass(frozen=True)
class EstimationModel:
    """The estimator's model (see the module docstring); made by :func:`estimation_model`.

    Attributes
    ----------
    A : ndarray, shape (na, na)
        ẋ = A x + B u + G w on x = [z̄, s], 1/s.
    B : ndarray, shape (na, m)
        Commands (N) into x.
    G : ndarray, shape (na, nw)
        Road white noise into x.
    C : ndarray, shape (ny, na)
        Measured y = C x + D u + H w + v.
    D : ndarray, shape (ny, m)
        Feedthrough of the commands.
    H : ndarray, shape (ny, nw)
        Feedthrough of the road noise (ideal sensors only).
    W : ndarray, shape (nw, nw)
        Two-sided intensity of w.
    V : ndarray, shape (ny, ny)
        Two-sided intensity of v (diagonal, S/2).
    states : tuple of str
        Names of x: the design states, then ``sensor:<signal>`` per low-pass.
    measurements : Measurements
        The sensor set resolved on the design model.
    design_states : int
        Length of z̄ (the LQ gain's columns).

    Examples
    --------
    >>> from fullcar.design import design_problem, load_scheme, load_sensor_set
    >>> from fullcar.design.estimation import estimation_model
    >>> from fullcar.vehicle import Vehicle
    >>> car = Vehicle("full7")
    >>> model = estimation_model(design_problem(car, load_scheme("li-chen")), car, load_sensor_set("production"))
    >>> model.A.shape, model.design_states, model.states[-1]
    ((25, 25), 14, 'sensor:acceleration:wheel4')
    """

    A: np.ndarray
    B: np.ndarray
    G: np.ndarray
    C: np.ndarray
    D: np.ndarray
    H: np.ndarray
    W: np.ndarray
    V: np.ndarray
    states: tuple
    measurements: Measurements
    design_states: int


def _design_rows(problem, nx: int, measured: Measurements):
    """(C, D, H) of the measured signals on the design state [e, f, z] (static road parts dropped)."""
    rm = problem.road_model
    nd = problem.A.shape[0]
    nf = nd - nx - rm.A.shape[0]
    nr = measured.D_w.shape[1] // 2
    C = np.zeros((len(measured.names), nd))
    C[:, :nx + nf], D = force_rows(measured.C, measured.D_u, nf > 0)
    rate = measured.D_w[:, nr:]
    C[:, nx + nf:] = rate @ rm.C
    return C, D, rate @ rm.D


def estimation_model(problem, vehicle, sensors: SensorSet) -> EstimationModel:
    """The estimator's model of ``sensors`` on a design problem (see the module docstring).

    Parameters
    ----------
    problem : DesignProblem
        The LQ design's augmented matrices (:func:`~fullcar.design.design_problem`).
    vehicle : Vehicle
        The design model the problem was built on.
    sensors : SensorSet
        What is measured.

    Returns
    -------
    EstimationModel
        The matrices the Kalman filter is designed on.

    Examples
    --------
    >>> from fullcar.design import Scheme, design_problem
    >>> from fullcar.design.estimation import estimation_model
    >>> from fullcar.design.sensors import Sensor, SensorSet
    >>> from fullcar.vehicle import Vehicle
    >>> car = Vehicle("quarter2")
    >>> problem = design_problem(car, Scheme("ride", {"z_s_ddot": 1.0}, 1000.0))
    >>> sensors = SensorSet("s", (Sensor("travel", ("suspension",), 1e-10, 100.0),))
    >>> model = estimation_model(problem, car, sensors)
    >>> model.states, model.C.tolist()
    (('z_s', 'z_u', 'z_s_dot', 'z_u_dot', 'sensor:travel:suspension'), [[0.0, 0.0, 0.0, 0.0, 1.0]])
    """
    measured = sensors.resolve(vehicle, problem.road_model.leaders)
    Cy, Dy, Hy = _design_rows(problem, len(vehicle.states), measured)
    sensed = sensor_lags(problem.A, problem.B, problem.G, Cy, Dy, Hy, measured.bandwidth)
    V = np.diag(measured.noise_psd / 2)
    states = tuple(problem.states) + tuple(f"sensor:{measured.names[j]}" for j in sensed.lagged)
    return EstimationModel(sensed.A, sensed.B, sensed.G, sensed.C, sensed.D, sensed.H, problem.noise, V, states,
                           measured, problem.A.shape[0])


def unobservable_states(A: np.ndarray, C: np.ndarray, states, tolerance: float = 1e-9, *,
                        detectable: bool = False) -> list[str]:
    """Names of the states of the modes C cannot see: PBH rank test, rank [λI − A; C] < n, per eigenvalue cluster.

    In balanced coordinates (``scipy.linalg.matrix_balance``) with unit-norm
    rows of C, the eigenvalues of A are grouped into clusters of nearly equal
    values (within the larger of ``tolerance``·‖A‖ and 1e-6 |λ|, so a
    repeated eigenvalue, split by round-off, is one cluster); for each
    cluster with mean λ and spread δ the singular values of [λI − A; ‖A‖ C]
    below ``tolerance``·‖A‖ + 2δ count its unobservable directions, their
    right singular vectors span them. A repeated eigenvalue
    with one unobservable combination of its eigenvectors is found, which a
    test per eigenvector misses.

    Parameters
    ----------
    A : ndarray, shape (n, n)
        Dynamics, 1/s.
    C : ndarray, shape (ny, n)
        Measured rows.
    states : sequence of str
        Names of the n states.
    tolerance : float
        Relative to ‖A‖ (2-norm, at least 1): the rank threshold and the width of an eigenvalue cluster.
    detectable : bool
        Report only the modes that do not decay, Re λ ≥ −``tolerance``·‖A‖
        (undetectable: what a Kalman filter cannot do without); stable
        unobservable modes are then allowed.

    Returns
    -------
    list of str
        Sorted names of the states with at least a tenth of the largest
        entry of an unobservable direction (empty: observable, or detectable).

    Examples
    --------
    A double integrator seen through its rate only: the position cannot be seen.

    >>> import numpy as np
    >>> from fullcar.design.estimation import unobservable_states
    >>> unobservable_states(np.array([[0.0, 1.0], [0.0, 0.0]]), np.array([[0.0, 1.0]]), ["x", "v"])
    ['x']

    Two equal decaying modes seen through their sum: their difference is unobservable but decays (detectable).

    >>> A, C = -np.eye(2), np.array([[1.0, 1.0]])
    >>> unobservable_states(A, C, ["a", "b"]), unobservable_states(A, C, ["a", "b"], detectable=True)
    (['a', 'b'], [])
    """
    from scipy.linalg import matrix_balance

    n = A.shape[0]
    if n == 0:
        return []
    _, (scale, _) = matrix_balance(A, permute=False, separate=True)
    A_b = A * scale[None, :] / scale[:, None]
    C_b = C * scale[None, :]
    norms = np.linalg.norm(C_b, axis=1)
    C_b = C_b[norms > 0] / norms[norms > 0, None]
    size = max(float(np.linalg.norm(A_b, 2)), 1.0)
    threshold = tolerance * size
    values = np.linalg.eigvals(A_b)
    # Clusters of (nearly) equal eigenvalues: a repeated eigenvalue's unobservable subspace is tested as a whole.
    order = np.argsort(values.real, kind="stable")
    clusters: list[list[complex]] = []
    for lam in values[order]:
        for cluster in clusters:
            if abs(lam - np.mean(cluster)) <= max(threshold, 1e-6 * abs(lam)):
                cluster.append(lam)
                break
        else:
            clusters.append([lam])
    names: set[str] = set()
    for cluster in clusters:
        lam = complex(np.mean(cluster))
        if detectable and lam.real < -threshold:
            continue
        spread = max(abs(x - lam) for x in cluster)
        M = np.vstack([lam * np.eye(n) - A_b, size * C_b])
        _, sv, Vh = np.linalg.svd(M)
        small = np.flatnonzero(sv <= threshold + 2 * spread)
        if small.size:
            # Entries in balanced coordinates: a state's share of the unobservable directions, across units.
            share = np.linalg.norm(Vh[small].conj().T, axis=1)
            names.update(states[i] for i in np.flatnonzero(share >= 0.1 * share.max()))
    return sorted(names)


def kalman_gain(model: EstimationModel, recovery: float = 0.0):
    """(L, P, poles) of the steady-state Kalman filter of ``model`` (see the module docstring).

    Parameters
    ----------
    model : EstimationModel
        The estimator's model.
    recovery : float
        Loop-transfer-recovery noise at the actuator commands, one-sided
        PSD N²/Hz (0: the plain Kalman filter).

    Returns
    -------
    L : ndarray, shape (na, ny)
        Kalman gain.
    P : ndarray, shape (na, na)
        Stationary estimation-error covariance, SI units squared.
    poles : ndarray, shape (na,)
        Eigenvalues of A − L C, rad/s.

    Raises
    ------
    InputError
        The sensors leave a mode that does not decay unobservable (the set
        is not detectable; its states named), or no stabilising filter exists.

    Examples
    --------
    A quarter car seen through its suspension travel and wheel acceleration:

    >>> from fullcar.design import Scheme, design_problem
    >>> from fullcar.design.estimation import estimation_model, kalman_gain
    >>> from fullcar.design.sensors import Sensor, SensorSet
    >>> from fullcar.vehicle import Vehicle
    >>> car = Vehicle("quarter2")
    >>> problem = design_problem(car, Scheme("ride", {"z_s_ddot": 1.0}, 1000.0))
    >>> sensors = SensorSet("s", (Sensor("travel", ("suspension",), 1e-10, 100.0),
    ...                           Sensor("acceleration", ("wheel",), 1e-4, 200.0)))
    >>> L, P, poles = kalman_gain(estimation_model(problem, car, sensors))
    >>> L.shape, bool(poles.real.max() < 0)
    ((6, 2), True)
    """
    A, C = model.A, model.C
    hidden = unobservable_states(A, C, model.states, detectable=True)
    if hidden:
        raise InputError(f"sensors: the set cannot see state(s) "
                         f"{', '.join(hidden)}, whose modes do not decay (a Kalman filter needs every such mode "
                         f"seen): add a sensor that sees them (measured: {', '.join(model.measurements.names)})")
    Q = model.G @ model.W @ model.G.T
    if recovery > 0:
        Q = Q + recovery / 2 * model.B @ model.B.T
    R = model.H @ model.W @ model.H.T + model.V
    N = model.G @ model.W @ model.H.T
    Q, R = (Q + Q.T) / 2, (R + R.T) / 2
    if np.linalg.eigvalsh(R).min() <= 0:
        raise InputError("sensors: every measured signal needs noise (noise_psd > 0) or white road content; "
                         f"the measurement intensity is singular for {', '.join(model.measurements.names)}")
    try:
        P = care(A.T, C.T, Q, R, N)
    except (np.linalg.LinAlgError, ValueError) as exc:
        raise InputError(f"sensors: no stabilising Kalman filter exists for this set ({exc})") from None
    P = (P + P.T) / 2
    L = np.linalg.solve(R, C @ P + N.T).T
    poles = np.linalg.eigvals(A - L @ C)
    if not np.all(np.isfinite(L)) or poles.real.max() >= 0:
        raise NumericalError(f"the Kalman filter is not stable (a pole at {poles[np.argmax(poles.real)]:.4g} rad/s)")
    return L, P, poles


@dataclass
class OutputFeedback:
    """An observer-based output feedback: ẑ̇ = A_e ẑ + B_e u + L y, u = −K ẑ, y the measured signals.

    A_e = A − L C and B_e = B − L D of the estimator's model. Made by
    :func:`~fullcar.design.lqg` (or :func:`output_feedback_from_dict`); :meth:`close` puts it
    on a plant as a :class:`~fullcar.loop.ClosedLoop`, every analysis' input.

    Attributes
    ----------
    design_model : Vehicle
        The model it was designed on.
    label : str
        E.g. ``"balanced / preview, LQG (production)"``.
    sensors : SensorSet
        What it measures; resolved again on each plant.
    leaders : tuple of int
        The design road model's leading road inputs (for ``road_rate`` at ``"leading"``).
    inputs : tuple of str
        Actuators, N.
    states : tuple of str
        Names of ẑ.
    A_e : ndarray, shape (na, na)
        A − L C of the estimator's model, 1/s.
    B_e : ndarray, shape (na, m)
        B − L D.
    L : ndarray, shape (na, ny)
        Kalman gain.
    K : ndarray, shape (m, na)
        The LQ gain (zero on the sensor states), N per state unit.
    time_constant : float
        Actuator lag, s.
    force_limit : float
        Actuator saturation, N (0: none).
    info : dict
        Scheme, variant, speed, sensor set, recovery, the poles.
    lq : Controller or None
        The full-state LQ controller it was built from (None when loaded).
    model : EstimationModel or None
        The estimator's model (None when loaded).
    problem : DesignProblem or None
        The LQ design's matrices (:func:`~fullcar.design.design_problem`; None when loaded).

    Examples
    --------
    >>> from fullcar.design import lqg
    >>> from fullcar.vehicle import Vehicle
    >>> controller = lqg(Vehicle("full7"), "balanced", "production+preview")
    >>> controller.label, controller.K.shape, controller.L.shape
    ('balanced / preview, LQG (production+preview)', (4, 47), (47, 13))
    """

    design_model: object
    label: str
    sensors: SensorSet
    leaders: tuple
    inputs: tuple
    states: tuple
    A_e: np.ndarray
    B_e: np.ndarray
    L: np.ndarray
    K: np.ndarray
    time_constant: float
    force_limit: float
    info: dict = field(default_factory=dict)
    lq: object = None
    model: EstimationModel | None = None
    problem: object = None

    def plant_measurements(self, plant) -> Measurements:
        """The sensor set resolved on ``plant`` (rows on its states), in the order the estimator expects.

        Parameters
        ----------
        plant : Vehicle
            The car.

        Returns
        -------
        Measurements
            Its signals.
        """
        return self.sensors.resolve(plant, self.leaders)

    def close(self, plant=None) -> ClosedLoop:
        """This controller on ``plant`` (default its design model): plant, actuators, sensors and estimator.

        The loop's state is [x, f, s, ẑ]: the plant's, the actuator forces
        (with a lag), the plant's sensor low-passes and the estimate. The
        sensors see everything the plant's outputs carry, the static road
        parts too. Measurement noise enters through L (:meth:`noise_input`).

        Parameters
        ----------
        plant : Vehicle, optional
            Any model whose outputs the sensor set names.

        Returns
        -------
        ClosedLoop
            Law ``"output-feedback"``.

        Examples
        --------
        >>> from fullcar.design import lqg
        >>> from fullcar.vehicle import Vehicle
        >>> controller = lqg(Vehicle("full7", seat="lump"), "li-chen", "production")
        >>> loop = controller.close(Vehicle("full8"))
        >>> loop.law, bool(loop.poles().real.max() < 0)
        ('output-feedback', True)
        """
        plant = plant or self.design_model
        measured = self.plant_measurements(plant)
        if measured.names != self.info["measurements"]:
            raise InputError(f"plant: its signals {measured.names} differ from the controller's "
                             f"{tuple(self.info['measurements'])}")
        A, B, G = plant.state_space()
        nx, m = B.shape
        nw = G.shape[1]
        A_x, B_x = actuator_lag(A, B, self.time_constant)
        nf = A_x.shape[0] - nx
        Cm, Dm = force_rows(measured.C, measured.D_u, nf > 0)  # the measured signals on [x, f] and u
        sensed = sensor_lags(A_x, B_x, np.vstack([G, np.zeros((nf, nw))]), Cm, Dm, measured.D_w,
                             measured.bandwidth)
        lagged, ideal = sensed.lagged, sensed.ideal
        ns, na = lagged.size, self.A_e.shape[0]
        n = nx + nf + ns + na
        s0, e0 = nx + nf, nx + nf + ns
        A_l, B_l, G_l = np.zeros((n, n)), np.zeros((n, m)), np.zeros((n, nw))
        A_l[:e0, :e0], B_l[:e0], G_l[:e0] = sensed.A, sensed.B, sensed.G
        L_lag, L_ideal = self.L[:, lagged], self.L[:, ideal]
        A_l[e0:, s0:e0] = L_lag
        A_l[e0:, :s0] = L_ideal @ Cm[ideal]
        A_l[e0:, e0:] = self.A_e
        B_l[e0:] = self.B_e + L_ideal @ Dm[ideal]
        G_l[e0:] = L_ideal @ measured.D_w[ideal]
        K = np.zeros((m, n))
        K[:, e0:] = self.K
        limit = np.full(m, self.force_limit) if self.force_limit > 0 else None
        parts = LoopMatrices(A_l, B_l, G_l, K, np.zeros((m, nw)), None, None, None, limit)
        force_states = [f"{u}_actuator" for u in plant.inputs] if nf else []
        states = (list(plant.states) + force_states + [f"sensor:{measured.names[j]}" for j in lagged]
                  + [f"estimate:{s}" for s in self.states])
        return ClosedLoop(plant, self, "output-feedback", parts, states, force_states)

    def noise_input(self, loop) -> np.ndarray:
        """How the sensor noise v enters ``loop``'s state (this controller's loop): (n, ny), L in the estimate's rows.

        Parameters
        ----------
        loop : ClosedLoop
            Made by :meth:`close`.

        Returns
        -------
        ndarray, shape (n, ny)
            Columns per measured signal.
        """
        n = loop.loop_matrices(()).A.shape[0]
        B_v = np.zeros((n, self.L.shape[1]))
        B_v[n - self.L.shape[0]:] = self.L
        return B_v

    def noise_psd(self) -> np.ndarray:
        """One-sided PSD of each measured signal's noise, unit²/Hz, in the order of the estimator's measurements.

        Read from the sensor set resolved on the design model (checked by
        the sensor-set rules when loaded), not from the file's ``info``.

        Returns
        -------
        ndarray, shape (ny,)
            The sensor set's PSDs.

        Examples
        --------
        >>> from fullcar.design import lqg
        >>> from fullcar.vehicle import Vehicle
        >>> lqg(Vehicle("full7"), "li-chen", "production").noise_psd().shape
        (11,)
        """
        return np.array(self.plant_measurements(self.design_model).noise_psd, dtype=float)

    # -- files ---------------------------------------------------------------------
    def to_dict(self, margins: dict | None = None) -> dict:
        """The JSON document (``"kind": "output-feedback"``), read back by :func:`output_feedback_from_dict`.

        Parameters
        ----------
        margins : dict, optional
            Loop margins to store too.

        Returns
        -------
        dict
            JSON-serialisable, SI units.

        Examples
        --------
        >>> from fullcar.design import lqg
        >>> from fullcar.vehicle import Vehicle
        >>> document = lqg(Vehicle("full7"), "li-chen", "production").to_dict()
        >>> document["kind"], document["inputs"], len(document["measurements"])
        ('output-feedback', ['u1', 'u2', 'u3', 'u4'], 11)
        """
        data = {
            "format": CONTROLLER_FORMAT,
            "kind": KIND,
            "law": "x_hat' = A_e x_hat + B_e u + L y, u = -K x_hat; y the measured signals (SI units)",
            "model": self.design_model.model,
            "label": self.label,
            "inputs": list(self.inputs),
            "states": list(self.states),
            "measurements": list(self.info["measurements"]),
            "sensors": {"name": self.sensors.name, "description": self.sensors.description,
                        "sensor": [{"kind": s.kind, "at": list(s.at), "noise_psd": s.noise_psd,
                                    "bandwidth_hz": None if not np.isfinite(s.bandwidth) else s.bandwidth}
                                   for s in self.sensors.sensors]},
            "leaders": [self.design_model.road_inputs[i] for i in self.leaders],
            "A_e": self.A_e.tolist(), "B_e": self.B_e.tolist(), "L": self.L.tolist(), "K": self.K.tolist(),
            "actuator": {"time_constant_s": self.time_constant, "force_limit_N": self.force_limit},
            "info": {k: v for k, v in self.info.items()},
            "parameters": {k: float(v) for k, v in self.design_model.params.items()},
        }
        if margins is not None:
            data["margins"] = margins
        return data

    def save(self, path: str | Path, margins: dict | None = None) -> Path:
        """Write :meth:`to_dict` as strict JSON, atomically; :func:`~fullcar.design.load_controller` reads it.

        Parameters
        ----------
        path : str or Path
            The file.
        margins : dict, optional
            Loop margins to store with it.

        Returns
        -------
        Path
            The file written.
        """
        from fullcar.files import json_text, write_text

        return write_text(path, json_text(self.to_dict(margins), what="controller file"))


def output_feedback_from_dict(data: dict, source: str) -> OutputFeedback:
    """The controller of an ``"output-feedback"`` document (:meth:`OutputFeedback.to_dict`).

    Parameters
    ----------
    data : dict
        The parsed JSON.
    source : str
        Where it came from, for errors.

    Returns
    -------
    OutputFeedback
        Ready for :meth:`OutputFeedback.close`; ``lq`` and ``model`` are None.

    Raises
    ------
    InputError
        Every problem at once: key types (a schema per key), names against the model, matrix shapes,
        the sensor set, actuator ranges, a loop its design model cannot hold (an unstable pole).

    Examples
    --------
    >>> import numpy as np
    >>> from fullcar.design import lqg
    >>> from fullcar.design.estimation import output_feedback_from_dict
    >>> from fullcar.vehicle import Vehicle
    >>> controller = lqg(Vehicle("full7"), "li-chen", "production")
    >>> copy = output_feedback_from_dict(controller.to_dict(), "memory")
    >>> bool(np.array_equal(copy.L, controller.L)), copy.lq is None
    (True, True)
    """
    from fullcar.errors import FullcarError, one_line
    from fullcar.models import resolve
    from fullcar.schema import key_problems, matrix, name_list
    from fullcar.validation import names_problem
    from fullcar.vehicle import Vehicle

    from .sensors import parse_sensor_set

    problems: list[str] = []
    usable = key_problems(data, _FILE_KEYS, "", problems)
    actuator = data.get("actuator") if isinstance(data.get("actuator"), dict) else None
    if actuator is not None and key_problems(actuator, ACTUATOR_KEYS, "actuator.", problems):
        problems += actuator_problems(actuator["time_constant_s"], actuator["force_limit_N"], "actuator.")
    sensors = None
    if isinstance(data.get("sensors"), dict) and key_problems(data["sensors"], _SENSORS_KEYS, "sensors.", problems):
        # Stored as the sensor-set format, with JSON's null for an ideal sensor's infinite bandwidth.
        entries = data["sensors"]["sensor"]
        document = {"sensors": {k: data["sensors"][k] for k in ("name", "description") if k in data["sensors"]},
                    "sensor": [dict(e, bandwidth=math.inf if e.get("bandwidth_hz", 0) is None else e.get("bandwidth_hz"))
                               if isinstance(e, dict) else e for e in entries]}
        for entry in document["sensor"]:
            if isinstance(entry, dict):
                entry.pop("bandwidth_hz", None)
        try:
            sensors = parse_sensor_set(document, source)
        except FullcarError as exc:
            problems += list(getattr(exc, "problems", ())) or [one_line(exc)]
    vehicle = None
    if isinstance(data.get("model"), str) and isinstance(data.get("parameters"), dict):
        try:
            # A data file names its model, never code: a .py here is refused before anything is imported.
            vehicle = Vehicle(resolve(data["model"], source=f"{source}: \"model\""), data["parameters"])
        except FullcarError as exc:
            problems.append(f"model {data['model']!r}: {one_line(exc)}"[:600])
    if vehicle is None or not usable or actuator is None or sensors is None:
        raise InputError.from_problems(source, problems or ["the file cannot be checked against its model"], _PROBLEMS)
    inputs = name_list(data["inputs"], "inputs", problems)
    if inputs is not None and (problem := names_problem("inputs", inputs, vehicle.inputs, vehicle.model)):
        problems.append(problem)
    states = name_list(data["states"], "states", problems)
    measurements = name_list(data["measurements"], "measurements", problems)
    leaders = name_list(data["leaders"], "leaders", problems)
    if leaders is not None and (unknown := [r for r in leaders if r not in vehicle.road_inputs]):
        problems.append(f"leaders: {unknown} are not road inputs of {vehicle.model}")
        leaders = None
    mats = {}
    if states is not None and measurements is not None and inputs is not None:
        na, m, ny = len(states), len(inputs), len(measurements)
        for key, shape in (("A_e", (na, na)), ("B_e", (na, m)), ("L", (na, ny)), ("K", (m, na))):
            mats[key] = matrix(data[key], key, shape, problems)
        for key in ("L", "K"):
            if mats[key] is not None and np.abs(mats[key]).max(initial=0.0) > MAX_GAIN:
                problems.append(f"{key}: an entry of {np.abs(mats[key]).max():.3g} is beyond {MAX_GAIN:g}, where the "
                                "closed loop's poles are out of double precision's reach")
    if leaders is not None and measurements is not None:
        try:
            resolved = sensors.resolve(vehicle, tuple(vehicle.road_inputs.index(r) for r in leaders))
            if list(resolved.names) != measurements:
                problems.append(f"measurements: the sensor set gives {list(resolved.names)[:6]} on "
                                f"{vehicle.model}, the file lists {measurements[:6]}"[:400])
        except FullcarError as exc:
            problems.append(f"sensors: {one_line(exc)}"[:400])
    if problems or any(v is None for v in mats.values()) or not mats:
        raise InputError.from_problems(source, problems or ["the controller cannot be built"], _PROBLEMS)
    info = dict(data.get("info", {}))
    info["measurements"] = tuple(measurements)
    controller = OutputFeedback(vehicle, data.get("label", "loaded"), sensors,
                                tuple(vehicle.road_inputs.index(r) for r in leaders), tuple(inputs), tuple(states),
                                mats["A_e"], mats["B_e"], mats["L"], mats["K"], float(actuator["time_constant_s"]),
                                float(actuator["force_limit_N"]), info)
    stable_poles(controller, source)
    return controller


#: The schema of an output-feedback controller file: key → (JSON type, required).
_FILE_KEYS = {
    "format": (int, True), "kind": (str, True), "law": (str, False), "model": (str, True), "label": (str, False),
    "inputs": (list, True), "states": (list, True), "measurements": (list, True), "sensors": (dict, True),
    "leaders": (list, True), "A_e": (list, True), "B_e": (list, True), "L": (list, True), "K": (list, True),
    "actuator": (dict, True), "info": (dict, False), "parameters": (dict, True), "margins": (dict, False),
}
_SENSORS_KEYS = {"name": (str, True), "description": (str, False), "sensor": (list, True)}
_PROBLEMS = "problem(s) in the output-feedback controller file"


class _InputBreak:
    """A loop's parts with the controller's own command kept inside it: only the plant's path is broken."""

    def __init__(self, loop):
        self.loop = loop

    def __getattr__(self, name):
        # Everything but the broken point is the loop's own (margins checks it is a whole road system).
        return getattr(self.loop, name)

    def loop_matrices(self, outputs):
        parts = self.loop.loop_matrices(outputs)
        controller = self.loop.controller
        na = controller.A_e.shape[0]
        B_internal = np.zeros_like(parts.B)
        B_internal[-na:] = controller.B_e
        # The estimator's u is −K ẑ from inside the controller; the plant (and its sensors) see the broken one.
        return parts._replace(A=parts.A - B_internal @ parts.K, B=parts.B - B_internal)


def input_margins(loop, f=None) -> dict:
    """Margins at the plant input of an output-feedback loop, broken between the controller's command and the plant.

    The estimator keeps its own copy of the command, as an ECU does, so
    L(s) = K(s) P(s) with K(s) the whole controller. With
    α = min_ω σ_min(I + L(iω)) the loop keeps stability for simultaneous gain
    changes in [1/(1 + α), 1/(1 − α)] and phase changes up to ±2 arcsin(α/2)
    (:func:`fullcar.design.evaluate.margins`).

    Parameters
    ----------
    loop : ClosedLoop
        Made by :meth:`~fullcar.design.estimation.OutputFeedback.close`; a
        state-feedback loop's margins are :func:`fullcar.design.evaluate.margins`.
    f : array_like, optional
        Frequency grid, Hz.

    Returns
    -------
    dict
        ``sigma_min``, ``at_hz``, ``gain_margin`` and ``phase_margin_deg`` as
        in :func:`fullcar.design.evaluate.margins`.

    Examples
    --------
    >>> from fullcar.design import lqg
    >>> from fullcar.design.estimation import input_margins
    >>> from fullcar.vehicle import Vehicle
    >>> car = Vehicle("full7")
    >>> plain = input_margins(lqg(car, "balanced", "production").close())
    >>> recovered = input_margins(lqg(car, "balanced", "production", recovery=1e6).close())
    >>> bool(recovered["sigma_min"] > plain["sigma_min"])
    True
    """
    from .evaluate import margins

    if not hasattr(loop.controller, "B_e"):
        raise InputError("loop: not an output-feedback loop; use fullcar.design.evaluate.margins")
    return margins(_InputBreak(loop), f)


def separation_error(controller: OutputFeedback) -> float:
    """Largest distance of the LQG poles on the design model from regulator ∪ estimator poles, relative.

    On the estimator's own model (the design model with its sensors, no
    static road parts) the closed loop's poles are eig(A − B K) ∪ eig(A − L C)
    exactly; this returns max_k |λ_k − μ_k| / max(1, |μ_k|) after matching
    the two sets.

    Parameters
    ----------
    controller : OutputFeedback
        Made by :func:`~fullcar.design.lqg` (needs its ``model``).

    Returns
    -------
    float
        The relative mismatch (round-off: about 1e-10 and below).

    Examples
    --------
    >>> from fullcar.design import lqg
    >>> from fullcar.design.estimation import separation_error
    >>> from fullcar.vehicle import Vehicle
    >>> separation_error(lqg(Vehicle("full7"), "li-chen", "production")) < 1e-8
    True
    """
    from scipy.optimize import linear_sum_assignment

    model = controller.model
    A, B, C, D = model.A, model.B, model.C, model.D
    K, L = controller.K, controller.L
    loop = np.block([[A, -B @ K], [L @ C, controller.A_e - (controller.B_e + L @ D) @ K]])
    closed = np.linalg.eigvals(loop)
    expected = np.concatenate([np.linalg.eigvals(A - B @ K), np.linalg.eigvals(A - L @ C)])
    cost = np.abs(closed[:, None] - expected[None, :]) / np.maximum(1.0, np.abs(expected))[None, :]
    rows, cols = linear_sum_assignment(cost)
    return float(cost[rows, cols].max())
