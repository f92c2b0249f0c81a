"""Road-aware LQ synthesis: the design model augmented with actuator and road, solved by Riccati; and its LQG.

The design state is [e, f, z] (see :mod:`fullcar.design.controller`):

    ė = A e + B f + (G_v − X)(C_road z + D_road w)
    ḟ = (u − f)/T                    (with an actuator lag T > 0; else f ≡ u)
    ż = A_road z + B_road w

w is the white noise of the road model (:func:`fullcar.road.road_model`).
The cost weights named outputs z_y = C_y e + D_y f and the commands u. The
outputs' parts that only the road moves (static warp, the tyre damper's ṙ)
are left out: no input can change them. The gain on e does not depend on the
road model (the road states are not controllable, so the Riccati solution's
e-block is the one without them); preview and coherence add feedforward
from the road states. :func:`lqg` puts the same gain on a Kalman filter's
estimate from a sensor set (:mod:`fullcar.design.estimation`).
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np

from fullcar.errors import InputError
from fullcar.road import RoadSpectrum, road_model
from fullcar.validation import instance, time_scales
from fullcar.validation import speed as check_speed

from .assembly import actuator_lag, force_rows
from .controller import Controller
from .coordinates import static_road_response
from .lqr import solve_lqr, weighted_cost
from .scheme import Scheme, load_scheme

__all__ = ["design", "lqg", "DesignProblem", "design_problem"]


class DesignProblem:
    """The augmented matrices of one design, as :func:`design` hands them to the Riccati solver.

    Made by :func:`design_problem`. The design state z̄ = [e, f, z] has nd
    entries (vehicle, actuator forces with a lag, road states), u has m and
    the road model's white noise w has nw.

    Parameters
    ----------
    **items : ndarray, list, dict or str
        The attributes below, by name.

    Attributes
    ----------
    A : ndarray, shape (nd, nd)
        ż̄ = A z̄ + B u + G w, 1/s.
    B : ndarray, shape (nd, m)
        How the commands (N) enter.
    G : ndarray, shape (nd, nw)
        How the road model's white noise enters.
    Q : ndarray, shape (nd, nd)
        State weight of the cost ∫ z̄ᵀQz̄ + 2z̄ᵀNu + uᵀRu dt.
    N : ndarray, shape (nd, m)
        Cross weight.
    R : ndarray, shape (m, m)
        Input weight, 1/N².
    C : ndarray, shape (p, nd)
        Weighted outputs z_y = C z̄ + D u (rows ``outputs``).
    D : ndarray, shape (p, m)
        Their feedthrough of u.
    noise : ndarray, shape (nw, nw)
        Two-sided intensity of w, m²/s².
    road_model : RoadModel
        The design's road model.
    road_offset : ndarray, shape (2n, r)
        X, the static road response (:func:`~fullcar.design.static_road_response`).
    outputs : list of str
        The weighted outputs, rows of C.
    q : ndarray, shape (p,)
        Their weights, 1/(output unit)².
    r : ndarray, shape (m,)
        The actuators' weights, 1/N².
    states : list of str
        Names of z̄.
    variant : str
        The road model's variant.
    weights_q : dict
        Output name → weight.
    weights_r : dict
        Actuator name → weight.

    Examples
    --------
    >>> from fullcar.design import Scheme, design_problem
    >>> from fullcar.vehicle import Vehicle
    >>> problem = design_problem(Vehicle("quarter2"), Scheme("ride", {"z_s_ddot": 1.0}, 1000.0, time_constant=0.01))
    >>> problem.states, problem.A.shape, problem.B.shape
    (['z_s', 'z_u', 'z_s_dot', 'z_u_dot', 'u_actuator'], (5, 5), (5, 1))
    """

    def __init__(self, **items):
        self.__dict__.update(items)


def _design_model(vehicle):
    """The design model must be a Vehicle (a name is not one: ``Vehicle("full7", seat="lump")``) whose time scales
    double precision can hold (:func:`fullcar.validation.time_scales`)."""
    from fullcar.vehicle import Vehicle

    example = f"Vehicle({vehicle!r})" if isinstance(vehicle, str) else 'Vehicle("full7", seat="lump")'
    instance("vehicle", vehicle, Vehicle, f"a Vehicle, e.g. {example}")
    with np.errstate(over="ignore", invalid="ignore"):  # an overflow is refused by name
        time_scales(vehicle.model, vehicle.state_space()[0])  # k = 1e300 N/m: no design can be computed
    return vehicle


def design_problem(vehicle, scheme: Scheme, *, variant: str | None = None, speed: float = 20.0,
                   spectrum: RoadSpectrum | None = None, pade_order: int | None = None,
                   coherence_form: str | None = None) -> DesignProblem:
    """The augmented design matrices for ``scheme`` on ``vehicle`` (see :func:`design`).

    Parameters
    ----------
    vehicle, scheme, variant, speed
        As in :func:`design`, the scheme a :class:`Scheme`.
    spectrum : RoadSpectrum, optional
        Road for the noise intensity (default ISO 8608 class C).
    pade_order, coherence_form
        As in :func:`design`.

    Returns
    -------
    DesignProblem
        The matrices :func:`~fullcar.design.lqr.solve_lqr` solves.

    Examples
    --------
    The design's gain is the LQ gain of these matrices:

    >>> import numpy as np
    >>> from fullcar.design import Scheme, design, design_problem
    >>> from fullcar.design.lqr import solve_lqr
    >>> from fullcar.vehicle import Vehicle
    >>> car = Vehicle("quarter2")
    >>> scheme = Scheme("ride", {"z_s_ddot": 1.0, "suspension_travel": 0.05}, 1000.0)
    >>> problem = design_problem(car, scheme)
    >>> problem.outputs, problem.q.round(6).tolist(), problem.r.tolist()
    (['z_s_ddot', 'suspension_travel'], [1.0, 400.0], [1e-06])
    >>> K, S, poles = solve_lqr(problem.A, problem.B, problem.Q, problem.R, problem.N)
    >>> bool(np.allclose(K, design(car, scheme).gain))
    True
    """
    _design_model(vehicle)
    instance("scheme", scheme, Scheme, "a Scheme (fullcar.design.load_scheme reads a name or a file)")
    return _augmented(vehicle, scheme, variant, speed, spectrum, pade_order, coherence_form)


def _augmented(vehicle, scheme: Scheme, variant, speed, spectrum, pade_order, coherence_form) -> DesignProblem:
    """:func:`design_problem` of a checked design model and scheme (the check costs an eigenvalue solve)."""
    variant = scheme.variant if variant is None else variant
    weights_q = scheme.output_weights(list(vehicle.outputs) + list(vehicle.states))
    weights_r = scheme.input_weights(vehicle.inputs)
    rm = road_model(vehicle.road_input_positions(), vehicle.road_inputs[: len(vehicle.road_inputs) // 2], variant,
                    speed=speed, spectrum=spectrum,
                    pade_order=scheme.pade_order if pade_order is None else pade_order,
                    coherence_form=scheme.coherence_form if coherence_form is None else coherence_form)
    A, B, G = vehicle.state_space()
    nx, m = A.shape[0], B.shape[1]
    nr = G.shape[1] // 2
    X = static_road_response(vehicle)
    D_e = G[:, nr:] - X
    names = list(weights_q)
    _, C_y, D_y, _ = vehicle.output_rows(names)
    A_x, B_x = actuator_lag(A, B, scheme.time_constant)
    nf = A_x.shape[0] - nx
    nz = rm.A.shape[0]
    n = nx + nf + nz
    A_d = np.zeros((n, n))
    B_d = np.zeros((n, m))
    G_d = np.zeros((n, rm.B.shape[1]))
    A_d[:nx + nf, :nx + nf], B_d[:nx + nf] = A_x, B_x
    A_d[:nx, nx + nf:] = D_e @ rm.C
    A_d[nx + nf:, nx + nf:] = rm.A
    G_d[:nx] = D_e @ rm.D
    G_d[nx + nf:] = rm.B
    C_z = np.zeros((len(names), n))
    C_z[:, :nx + nf], D_z = force_rows(C_y, D_y, nf > 0)
    q = np.array([weights_q[k] for k in names])
    r = np.array([weights_r[u] for u in vehicle.inputs])
    Q, N, R = weighted_cost(C_z, D_z, q, r)
    states = list(vehicle.states) + ([f"{u}_actuator" for u in vehicle.inputs] if nf else []) + list(rm.states)
    return DesignProblem(A=A_d, B=B_d, G=G_d, Q=Q, N=N, R=R, C=C_z, D=D_z, noise=rm.noise, road_model=rm,
                         road_offset=X, outputs=names, q=q, r=r, states=states, variant=variant,
                         weights_q=weights_q, weights_r=weights_r)


class _DesignRms(Mapping):
    """The design's stationary RMS (output or command name → RMS, SI units), solved when first read.

    The white road rates through the design loop: the loop's states [e, f]
    driven by the road model's states z (a loop, so the block solve of
    :func:`fullcar.analysis.lyapunov.road_covariance`). A sweep that closes
    the loop on another plant never reads it.
    """

    def __init__(self, A_cl: np.ndarray, G: np.ndarray, noise: np.ndarray, rows: np.ndarray, road_states: int,
                 labels: list[str]):
        self._inputs = (A_cl, G, noise, rows, road_states)
        self._labels = labels
        self._values: dict | None = None

    def _solved(self) -> dict:
        if self._values is None:
            from fullcar.analysis.lyapunov import RoadModes, road_covariance

            A_cl, G, noise, rows, nz = self._inputs
            n = A_cl.shape[0] - nz  # the loop's states [e, f], then the road states z, which no input reaches
            L = np.linalg.cholesky(noise)  # w = L n, n of unit intensity
            road = RoadModes(A_cl[n:, n:], G[n:] @ L, 1.0)
            cov = road_covariance(A_cl[:n, :n], A_cl[:n, n:], G[:n] @ L, rows[:, :n], rows[:, n:], road,
                                  feedback=True)
            self._values = {k: float(np.sqrt(max(x, 0.0))) for k, x in zip(self._labels, np.diag(cov))}
            self._inputs = None
        return self._values

    def __getitem__(self, name: str) -> float:
        return self._solved()[name]

    def __iter__(self):
        return iter(self._labels)

    def __len__(self) -> int:
        return len(self._labels)

    def __repr__(self) -> str:
        return repr(self._solved())


def design(vehicle, scheme: Scheme | str = "balanced", *, variant: str | None = None, speed: float = 20.0,
           spectrum: RoadSpectrum | None = None, pade_order: int | None = None,
           coherence_form: str | None = None) -> Controller:
    """An H2-optimal (LQ) controller for the road, designed on ``vehicle``.

    Parameters
    ----------
    vehicle : Vehicle
        The design model (e.g. ``Vehicle("full7", seat="lump")``).
    scheme : Scheme or str
        A :class:`Scheme`, a shipped scheme name (``"comfort"``, ``"balanced"``,
        ``"road-holding"``, ``"li-chen"``) or a scheme file path.
    variant : {"independent", "preview", "preview+coherence"}, optional
        Road model; default the scheme's.
    speed : float
        m/s; sets the wheelbase delays of preview (default 20, 72 km/h).
    spectrum : RoadSpectrum, optional
        Road for the design's stationary RMS (default ISO 8608 class C); the
        gain does not depend on its roughness.
    pade_order : int, optional
        Padé order of each delay (default the scheme's).
    coherence_form : {"filters", "correlated"}, optional
        How coherence enters "preview+coherence" (default the scheme's).

    Returns
    -------
    Controller
        u = −K [x − X r, f, z]; :meth:`Controller.close` applies it to a plant.

    Examples
    --------
    >>> from fullcar.vehicle import Vehicle
    >>> from fullcar.design import design
    >>> controller = design(Vehicle("full7", seat="lump"), "comfort", variant="preview")
    >>> loop = controller.close(Vehicle("full8"))
    >>> bool(loop.poles().real.max() < 0)
    True
    """
    _design_model(vehicle)
    scheme = scheme if isinstance(scheme, Scheme) else load_scheme(scheme)
    if scheme.semi_active is not None:
        raise InputError(f"scheme: {scheme.name!r} is semi-active; use fullcar.design.semi_active_law")
    v = check_speed("speed", speed)
    problem = _augmented(vehicle, scheme, variant, v, spectrum, pade_order, coherence_form)
    K, S, poles = solve_lqr(problem.A, problem.B, problem.Q, problem.R, problem.N)
    labels = problem.outputs + [f"{u}_command" for u in vehicle.inputs]
    rms = _DesignRms(problem.A - problem.B @ K, problem.G, problem.noise, np.vstack([problem.C - problem.D @ K, -K]),
                     problem.road_model.A.shape[0], labels)
    rm = problem.road_model
    form = scheme.coherence_form if coherence_form is None else coherence_form
    variant_label = problem.variant + (f" ({form})" if problem.variant == "preview+coherence" else "")
    info = {"scheme": scheme.name, "scheme_source": scheme.source, "variant": problem.variant,
            "speed_m_per_s": v, "road_class_for_rms": "C" if spectrum is None else None}
    return Controller(vehicle, f"{scheme.name} / {variant_label}", tuple(problem.states), tuple(vehicle.inputs), K,
                      problem.road_offset, rm, scheme.time_constant, scheme.force_limit, S, poles,
                      dict(problem.weights_q), dict(problem.weights_r), rms, info)


def lqg(vehicle, scheme="balanced", sensors="production", *, variant: str | None = None, speed: float = 20.0,
        spectrum=None, pade_order: int | None = None, coherence_form: str | None = None,
        recovery: float = 0.0):
    """The LQG output feedback of ``scheme`` with ``sensors``: the LQ gain on a Kalman filter's estimate.

    Parameters
    ----------
    vehicle : Vehicle
        The design model.
    scheme : Scheme or str
        As in :func:`~fullcar.design.design`.
    sensors : SensorSet or str
        A :class:`~fullcar.design.sensors.SensorSet`, a shipped set's name or a file.
    variant, speed, spectrum, pade_order, coherence_form
        As in :func:`~fullcar.design.design` (the road model sets the
        estimator's road noise too).
    recovery : float
        Loop-transfer recovery, N²/Hz (see the module docstring; 0: none).

    Returns
    -------
    OutputFeedback
        (:class:`~fullcar.design.estimation.OutputFeedback`) with ``lq`` (the full-state design) and ``model`` set.

    Raises
    ------
    InputError
        Signals the model does not have, an unobservable set (naming the
        states it cannot see), or a bad recovery.

    Examples
    --------
    >>> import numpy as np
    >>> from fullcar.design import lqg
    >>> from fullcar.design.estimation import separation_error
    >>> from fullcar.vehicle import Vehicle
    >>> controller = lqg(Vehicle("full7"), "balanced", "production")
    >>> controller.label
    'balanced / preview, LQG (production)'
    >>> separation_error(controller) < 1e-6
    True
    """
    from fullcar.validation import non_negative

    from .estimation import OutputFeedback, estimation_model, kalman_gain
    from .sensors import SensorSet, load_sensor_set

    recovery = non_negative("recovery", recovery, "N^2/Hz")
    scheme = scheme if isinstance(scheme, Scheme) else load_scheme(scheme)
    sensors = sensors if isinstance(sensors, SensorSet) else load_sensor_set(sensors)
    kwargs = dict(variant=variant, speed=speed, spectrum=spectrum, pade_order=pade_order, coherence_form=coherence_form)
    lq = design(vehicle, scheme, **kwargs)
    problem = design_problem(vehicle, scheme, **kwargs)
    model = estimation_model(problem, vehicle, sensors)
    L, P, est_poles = kalman_gain(model, recovery)
    ns = model.A.shape[0] - model.design_states
    K = np.hstack([lq.gain, np.zeros((lq.gain.shape[0], ns))])
    A_e = model.A - L @ model.C
    B_e = model.B - L @ model.D
    info = dict(lq.info)
    info.update({"sensors": sensors.name, "sensor_source": sensors.source, "recovery_N2_per_Hz": recovery,
                 "measurements": model.measurements.names, "units": model.measurements.units,
                 "noise_psd": model.measurements.noise_psd.tolist(),
                 "regulator_poles_rad_per_s": [[float(p.real), float(p.imag)] for p in lq.poles],
                 "estimator_poles_rad_per_s": [[float(p.real), float(p.imag)] for p in est_poles],
                 "estimation_error_rms": {s: float(np.sqrt(max(P[i, i], 0.0))) for i, s in enumerate(model.states)}})
    label = f"{lq.label}, LQG ({sensors.name}" + (f", recovery {recovery:g} N^2/Hz)" if recovery else ")")
    return OutputFeedback(vehicle, label, sensors, problem.road_model.leaders, tuple(vehicle.inputs), model.states,
                          A_e, B_e, L, K, scheme.time_constant, scheme.force_limit, info, lq, model, problem)
