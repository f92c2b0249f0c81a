"""Evaluation of passive cars and closed loops: random road, step and bump, poles and margins.

Every signal is chosen from the plant's structure, not from output names: the
acceleration of each body and seat coordinate, the travel of every
``suspension`` element and the dynamic load of every ``tyre`` element (from
``element_kinematics``), the seat's coordinate (the one only ``seat``
elements touch) and the actuator forces; each is the generated model's output
of that name (every generated model builds them), and a loop adds the
commands that saturate, −K z − K_w w. Random-road values are exact for the
stated road model (spectral: H S Hᴴ by fullcar.analysis.spectral.road_response,
isotropic coherence and the exact wheelbase delay); step and bump responses are
exact (matrix exponentials of the loop with an exosystem for the road).

Margins are taken at the plant input (the actuator commands): with
α = min_ω σ_min(I + L(iω)), every loop keeps stability for simultaneous gain
changes in [1/(1 + α), 1/(1 − α)] and phase changes up to ±2 arcsin(α/2)
(the return-difference bound). An LQ design on its own model has α ≥ 1
(Kalman's inequality) when all inputs carry one weight and the cost has no
cross term between state and command: with an actuator lag, or with no
weighted output that the command moves directly. A weighted acceleration
under an ideal actuator makes a cross term, and α can fall well below 1
(about 0.45 for the quarter car weighted on its body acceleration).
"""

from __future__ import annotations

import csv
import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from scipy import special

from fullcar.comfort import weighted_rms
from fullcar.analysis.signals import is_road_system, road_system_argument
from fullcar.errors import ArgumentTypeError, InputError, NumericalError
from fullcar.limits import STANDARD_GRAVITY, static_element_forces
from fullcar.loop import LoopMatrices
from fullcar.road import RoadSpectrum, bump, check_spectrum, step
from fullcar.validation import frequencies, non_negative, positive, time_samples
from fullcar.validation import seed as check_seed
from fullcar.validation import speed as check_speed
from fullcar.vehicle import RoadMatrices

__all__ = ["ComparisonTable", "evaluate", "final_values", "margins", "wheel_hop_damping", "structure",
           "static_tyre_loads"]



@dataclass(frozen=True)
class Structure:
    """Coordinates and elements of a plant by role (indices)."""

    wheels: tuple
    seats: tuple
    body: tuple
    suspensions: tuple
    tyres: tuple


def structure(plant) -> Structure:
    """Roles of the plant's coordinates, read from its elements' roles and kinematics.

    Wheels are the coordinates a ``tyre`` element touches; the seat is the one
    only ``seat`` elements touch; the rest is the body.

    Parameters
    ----------
    plant : Vehicle
        The model.

    Returns
    -------
    Structure
        Indices of the coordinates (``wheels``, ``seats``, ``body``) and of
        the elements (``suspensions``, ``tyres``).

    Examples
    --------
    >>> from fullcar.design.evaluate import structure
    >>> from fullcar.vehicle import Vehicle
    >>> roles = structure(Vehicle("full8"))
    >>> [int(i) for i in roles.wheels], [int(i) for i in roles.seats], roles.body
    ([0, 1, 2, 3], [7], (4, 5, 6))
    """
    module = plant.module
    W = module.element_kinematics(plant.params).W
    roles = [module.ELEMENT_ROLES[e] for e in module.ELEMENTS]

    def touched(role: str) -> set[int]:
        return {j for e, rl in enumerate(roles) if rl == role for j in np.flatnonzero(W[e])}

    wheels = touched("tyre")
    seats = touched("seat") - touched("suspension") - wheels
    body = set(range(W.shape[1])) - wheels - seats
    return Structure(tuple(sorted(wheels)), tuple(sorted(seats)), tuple(sorted(body)),
                     tuple(e for e, rl in enumerate(roles) if rl == "suspension"),
                     tuple(e for e, rl in enumerate(roles) if rl == "tyre"))


def static_tyre_loads(plant, gravity: float = STANDARD_GRAVITY) -> np.ndarray:
    """Static load (N, positive pressing on the road) on each ``tyre`` element under gravity.

    Parameters
    ----------
    plant : Vehicle
        The model.
    gravity : float
        Gravitational acceleration, m/s².

    Returns
    -------
    ndarray, shape (tyres,)
        Load on each tyre element, N, in the order of ``structure(plant).tyres``.

    Examples
    --------
    A quarter car's tyre carries its whole mass:

    >>> from fullcar.design.evaluate import static_tyre_loads
    >>> from fullcar.limits import STANDARD_GRAVITY
    >>> from fullcar.vehicle import Vehicle
    >>> car = Vehicle("quarter2")
    >>> load = static_tyre_loads(car)[0]
    >>> round(float(load), 1), round(float(load / ((car.params["m_s"] + car.params["m_u"]) * STANDARD_GRAVITY)), 9)
    (5070.5, 1.0)
    """
    return static_element_forces(plant, gravity)[list(structure(plant).tyres)]


class _SignalSystem:
    """A road system (fullcar.loop.RoadSystem) with a loop's actuator commands as outputs ``<input>_command``.

    The commands, −K z − K_w w of the loop's parts, are what saturates; every other output is the
    system's own. A passive car has no commands: its view is the car's own matrices.
    """

    def __init__(self, system):
        self.system, self.feedback, self.road_inputs = system, system.feedback, system.road_inputs
        self.plant, self.law, self.realisable = system.plant, system.law, system.realisable
        self._commands = {f"{u}_command": j for j, u in enumerate(system.plant.inputs)} if system.feedback else {}

    def loop_matrices(self, outputs) -> LoopMatrices | None:
        """The loop's parts with the rows of ``outputs``, the commands' among them; None for a passive car."""
        if isinstance(outputs, str):  # "states" or "all": the system's own
            return self.system.loop_matrices(outputs)
        names = list(outputs)
        own = [n for n in names if n not in self._commands]
        parts = self.system.loop_matrices(own)
        if parts is None or len(own) == len(names):
            return parts
        m, nw = parts.B.shape[1], parts.G.shape[1]
        C, D_u, D_w = np.zeros((len(names), parts.A.shape[0])), np.zeros((len(names), m)), np.zeros((len(names), nw))
        at = [k for k, n in enumerate(names) if n not in self._commands]
        C[at], D_u[at], D_w[at] = parts.C, parts.D_u, parts.D_w
        for k, n in enumerate(names):
            if n in self._commands:
                C[k], D_w[k] = -parts.K[self._commands[n]], -parts.K_w[self._commands[n]]
        return parts._replace(C=C, D_u=D_u, D_w=D_w)

    def road_matrices(self, outputs) -> RoadMatrices:
        """The linear loop with ``outputs`` as its outputs (LoopMatrices.closed, as the loop's own)."""
        names = outputs if isinstance(outputs, str) else list(outputs)
        if isinstance(names, str) or not any(n in self._commands for n in names):
            return self.system.road_matrices(names)
        states = self.system.road_matrices([]).states
        return self.loop_matrices(names).closed(states, names, [self.unit(n) for n in names])

    def road_input_positions(self) -> np.ndarray:
        return self.system.road_input_positions()

    def unit(self, name: str) -> str:
        return "N" if name in self._commands else self.system.unit(name)


def _psd(system, names, spectrum: RoadSpectrum, speed: float, f: np.ndarray, coherence: str, front_rear: str):
    """The evaluation signals' one-sided PSDs (fullcar.analysis.road_response)."""
    from fullcar.analysis import road_response

    return road_response(_SignalSystem(system), spectrum, speed, f, list(names), coherence=coherence,
                         front_rear=front_rear)


def _event_outputs(system, names, event, t) -> np.ndarray:
    from fullcar.analysis import road_event_response

    return road_event_response(_SignalSystem(system), event, t, outputs=list(names)).values


def final_values(system, names, road) -> np.ndarray:
    """Exact steady state of the named signals on a road at constant heights ``road`` (m, per road input).

    Parameters
    ----------
    system : Vehicle or ClosedLoop
        A passive car or a loop.
    names : sequence of str
        Evaluation signals: ``<coordinate>_ddot``, ``<suspension>_travel``,
        ``<tyre>_load``, and for loops ``<input>_force`` and ``<input>_command``.
    road : array_like, shape (r,)
        Road height under each displacement road input, m.

    Returns
    -------
    ndarray, shape (len(names),)
        The final values, SI units (m, N, m/s²).

    Examples
    --------
    After a 5 cm step the road-relative law comes to rest with no travel and
    no force; the paper's absolute law holds the body down with a lasting force:

    >>> from fullcar.design import Scheme, design
    >>> from fullcar.design.evaluate import final_values
    >>> from fullcar.vehicle import Vehicle
    >>> car = Vehicle("quarter2")
    >>> controller = design(car, Scheme("ride", {"z_s_ddot": 1.0, "suspension_travel": 0.05}, 1000.0))
    >>> final = final_values(controller.close(car), ["suspension_travel", "u_force"], [0.05])
    >>> [round(float(v), 6) + 0.0 for v in final]
    [0.0, 0.0]
    >>> travel, force = final_values(controller.close(car, law="absolute"), ["suspension_travel", "u_force"], [0.05])
    >>> f"{travel:.4f} m, {force:.0f} N"
    '-0.0269 m, -457 N'
    """
    rm = _SignalSystem(system).road_matrices(list(names))
    nr = rm.G.shape[1] // 2
    road = np.asarray(road, dtype=float)
    try:
        # A pole at rounding level next to ‖A‖ is a pole at 0 (the loops of the shipped designs stay below 1e11).
        if np.abs(np.linalg.eigvals(rm.A)).min(initial=np.inf) <= 1e-13 * np.linalg.norm(rm.A, 1):
            raise np.linalg.LinAlgError("singular")
        z = -np.linalg.solve(rm.A, rm.G[:, :nr] @ road)
    except np.linalg.LinAlgError:
        raise NumericalError("the system has no static equilibrium on a raised road (its state matrix is singular: "
                             "a pole at 0 rad/s); a design that leaves a mode undamped and unsprung has no final "
                             "values") from None
    return rm.C @ z + rm.D[:, :nr] @ road


def margins(loop, f=None) -> dict:
    """Loop margins at the plant input (see the module docstring); frequencies in Hz, angles in degrees.

    Parameters
    ----------
    loop : RoadSystem
        A loop (``feedback``, :class:`fullcar.loop.RoadSystem`), broken at
        the actuator commands of its parts (``loop_matrices``).
    f : array_like, optional
        Frequency grid, Hz, for the minimum of σ_min(I + L); refined locally
        (default 2000 log-spaced points from 0.01 Hz to 1 kHz). The return
        difference at DC, I − K A⁻¹ B, is evaluated exactly as well and
        joins the minimum (skipped when the open loop has a pole at 0).

    Returns
    -------
    dict
        ``sigma_min`` (α), ``at_hz`` (where it is reached; 0.0 for DC),
        ``gain_margin`` ([1/(1 + α), 1/(1 − α)], unbounded above as ``inf``
        when α ≥ 1), ``phase_margin_deg`` (2 arcsin(α/2)) and
        ``at_grid_edge`` (True when the minimum is at the grid's first or
        last point and not at DC: the true minimum may lie beyond the grid).

    Examples
    --------
    With an actuator lag the LQ cost has no cross term between state and
    command, and the LQ loop keeps Kalman's guarantee α ≥ 1: gain margin
    [1/2, ∞), phase margin ≥ 60°.

    >>> import math
    >>> from fullcar.design import Scheme, design
    >>> from fullcar.design.evaluate import margins
    >>> from fullcar.vehicle import Vehicle
    >>> car = Vehicle("quarter2")
    >>> scheme = Scheme("ride", {"z_s_ddot": 1.0, "suspension_travel": 0.05}, 1000.0, time_constant=0.01)
    >>> result = margins(design(car, scheme).close(car))
    >>> result["sigma_min"] >= 1, round(result["gain_margin"][0], 2), result["gain_margin"][1] == math.inf
    (True, 0.5, True)
    >>> round(result["phase_margin_deg"])
    60
    """
    road_system_argument("loop", loop, "a closed loop, e.g. controller.close(Vehicle('full8'))")
    parts = loop.loop_matrices(())
    if parts is None:
        raise InputError("loop: has no loop parts (its loop_matrices is None), so it cannot be broken at the "
                         "actuator commands for margins")
    poles = np.linalg.eigvals(parts.A - parts.B @ parts.K)
    if not np.isfinite(poles).all() or poles.real.max() >= 0:
        on = getattr(getattr(loop, "plant", None), "model", None)
        raise InputError(f"loop: unstable{' on ' + on if on else ''} (closed-loop pole at "
                         f"{poles[np.argmax(poles.real)]:.4g} rad/s): stability margins describe a stable loop only")
    f = np.logspace(-2, 3, 2000) if f is None else frequencies("f", f)
    k, sv_k = _weakest(parts.return_difference(f))
    # Refine around the minimum on a fine local grid.
    lo, hi = f[max(k - 1, 0)], f[min(k + 1, f.size - 1)]
    fine = np.linspace(lo, hi, 200)
    j, sv_j = _weakest(parts.return_difference(fine))
    alpha = float(min(sv_j, sv_k))
    at = float(fine[j] if sv_j <= sv_k else f[k])
    # DC is exact and often the weakest point of an output feedback (slow estimator modes), below any grid.
    dc = _dc_sigma_min(parts)
    if dc < alpha:
        alpha, at = dc, 0.0
    edge = at > 0 and (k == 0 or k == f.size - 1)
    upper = math.inf if alpha >= 1 else 1 / (1 - alpha)
    return {"sigma_min": alpha, "at_hz": at, "gain_margin": [1 / (1 + alpha), upper],
            "phase_margin_deg": math.degrees(2 * math.asin(min(alpha / 2, 1.0))), "at_grid_edge": bool(edge)}


def _weakest(T: np.ndarray) -> tuple[int, float]:
    """(index, σ_min) of the frequency where σ_min(T) is least: found on the Gram matrices' eigenvalues (half
    the cost of a batched SVD), its σ_min then taken by an SVD of that matrix alone."""
    gram = np.linalg.eigvalsh(np.conj(np.swapaxes(T, 1, 2)) @ T)[:, 0]
    k = int(np.argmin(gram))
    return k, float(np.linalg.svd(T[k], compute_uv=False)[-1])


def _dc_sigma_min(parts: LoopMatrices) -> float:
    """σ_min(I + L(0)) = σ_min(I − K A⁻¹ B); inf (no DC point) when the open loop has a pole at 0."""
    A = parts.A
    if np.abs(np.linalg.eigvals(A)).min(initial=np.inf) <= 1e-13 * max(np.linalg.norm(A, 1), 1.0):
        return math.inf
    try:
        X = np.linalg.solve(A, parts.B)
    except np.linalg.LinAlgError:
        return math.inf
    T = np.eye(parts.B.shape[1]) - parts.K @ X
    return float(np.linalg.svd(T, compute_uv=False)[-1]) if np.isfinite(T).all() else math.inf


def wheel_hop_damping(system) -> tuple[float, float]:
    """(ζ, f in Hz) of the least-damped closed-loop mode dominated by wheel motion.

    A mode is a wheel mode when the wheels hold more than half of its kinetic energy.

    Parameters
    ----------
    system : Vehicle or ClosedLoop
        A passive car or a loop.

    Returns
    -------
    zeta : float
        Damping ratio (inf if no wheel mode).
    frequency : float
        Its undamped natural frequency, Hz (NaN if no wheel mode).

    Examples
    --------
    The quarter car's wheel hop lies near the classic estimate
    √((k_s + k_t)/m_u)/2π of the wheel between spring and tyre:

    >>> import math
    >>> from fullcar.design.evaluate import wheel_hop_damping
    >>> from fullcar.vehicle import Vehicle
    >>> car = Vehicle("quarter2")
    >>> zeta, f = wheel_hop_damping(car)
    >>> p = car.params
    >>> round(zeta, 3), round(f, 2), round(math.sqrt((p["k_s"] + p["k_t"]) / p["m_u"]) / (2 * math.pi), 2)
    (0.222, 11.89, 11.94)
    """
    plant = system.plant
    rm = system.road_matrices("states")
    values, vectors = np.linalg.eig(rm.A)
    M = np.diag(plant.second_order()[0])
    n = M.size
    wheels = list(structure(plant).wheels)
    best = (math.inf, math.nan)
    for lam, vec in zip(values, vectors.T):
        if lam.imag <= 0:
            continue
        energy = M * np.abs(vec[n:2 * n]) ** 2
        if energy.sum() == 0 or energy[wheels].sum() / energy.sum() < 0.5:
            continue
        zeta = -lam.real / abs(lam)
        if zeta < best[0]:
            best = (float(zeta), float(abs(lam) / (2 * math.pi)))
    return best


def _saturated_run(system, seat, loads, static, spectrum, speed, duration, seed) -> dict:
    """Random-road time simulation with saturation (fullcar.analysis.timesim), 500 Hz first-order hold."""
    from fullcar.analysis.timesim import simulate_road

    view = _SignalSystem(system)
    names = ([seat] if seat else []) + loads
    res = simulate_road(view, spectrum, speed, duration, outputs=names, fs=TIME_DOMAIN_FS, seed=seed)
    rms = res.rms(skip=min(2.0, duration / 4))
    out = {"time-domain saturated share [-]": float(res.saturated)}
    if seat:
        out["time-domain seat rms [m/s^2]"] = rms[seat]
    out["time-domain tyre load rms / static max [-]"] = max(rms[n] / s for n, s in zip(loads, static))
    return out


def _settling(t: np.ndarray, y: np.ndarray, band: float) -> float:
    outside = np.flatnonzero(np.abs(y) > band)
    return float(t[outside[-1] + 1]) if outside.size and outside[-1] + 1 < t.size else (0.0 if not outside.size else math.inf)


@dataclass
class ComparisonTable:
    """One row per case: random-road RMS, ISO 2631 comfort, events, margins (SI units in the column names).

    Made by :func:`evaluate` and :func:`~fullcar.design.compare.compare`;
    every field is also a constructor argument.

    Attributes
    ----------
    rows : list of dict
        One dict per case, all with the same keys: ``case``, ``law``,
        ``realisable``, then values whose keys name their unit
        (``"seat rms [m/s^2]"``, ``"step final travel [m]"``, ...).
    setup : dict
        Road, speed and event choices.
    psd : dict
        case → (frequency Hz, {signal: PSD unit²/Hz}) for plots.
    steps : dict
        case → (time s, {signal: response to the step}) for plots.

    Examples
    --------
    >>> from fullcar.design.evaluate import evaluate
    >>> from fullcar.vehicle import Vehicle
    >>> table = evaluate({"passive": Vehicle("quarter2")})
    >>> row = table.row("passive")
    >>> round(row["z_s_ddot rms [m/s^2]"], 2), round(row["travel rms max [m]"] * 1000, 1)  # m/s^2, mm
    (0.82, 16.1)
    >>> table.setup["plant"], table.to_csv("passive.csv").name
    ('quarter2', 'passive.csv')
    """

    rows: list
    setup: dict = field(default_factory=dict)
    psd: dict = field(default_factory=dict)
    steps: dict = field(default_factory=dict)

    def to_pandas(self):
        """A pandas DataFrame indexed by case; needs pandas (the ``fullcar[pandas]`` extra).

        Returns
        -------
        pandas.DataFrame
            One row per case, the columns of :attr:`rows` (units in their names).

        Examples
        --------
        >>> from fullcar.design.evaluate import evaluate
        >>> from fullcar.vehicle import Vehicle
        >>> table = evaluate({"passive": Vehicle("quarter2")})
        >>> frame = table.to_pandas()
        >>> list(frame.index), round(float(frame.loc["passive", "wheel hop [Hz]"]), 2)
        (['passive'], 11.89)
        """
        from fullcar.optional import pandas

        return pandas().DataFrame(self.rows).set_index("case")

    def to_csv(self, path) -> Path:
        """Write the table as CSV (one row per case); returns the path.

        Parameters
        ----------
        path : str or Path
            The file to write (replaced as a whole).

        Returns
        -------
        Path
            ``path``.

        Examples
        --------
        Floats are written to six significant digits:

        >>> from fullcar.design.evaluate import ComparisonTable
        >>> table = ComparisonTable([{"case": "passive", "law": "passive", "realisable": True,
        ...                           "seat rms [m/s^2]": 0.81234567}])
        >>> table.to_csv("table.csv").read_text().splitlines()
        ['case,law,realisable,seat rms [m/s^2]', 'passive,passive,True,0.812346']
        """
        from fullcar.files import atomic_file

        path = Path(path)
        with atomic_file(path, "w", flag="path", newline="") as handle:
            writer = csv.DictWriter(handle, fieldnames=list(self.rows[0]))
            writer.writeheader()
            for row in self.rows:
                writer.writerow({k: (f"{v:.6g}" if isinstance(v, float) else v) for k, v in row.items()})
        return path

    def row(self, case: str) -> dict:
        """The row of ``case``.

        Parameters
        ----------
        case : str
            A case label, as given to :func:`evaluate`.

        Returns
        -------
        dict
            Column → value, SI units named in the columns.

        Examples
        --------
        >>> from fullcar.design.evaluate import evaluate
        >>> from fullcar.vehicle import Vehicle
        >>> table = evaluate({"passive": Vehicle("quarter2")})
        >>> table.row("passive")["law"]
        'passive'
        >>> table.row("active")
        Traceback (most recent call last):
        ...
        fullcar.errors.InputError: case: 'active' is not one of passive
        """
        for row in self.rows:
            if row["case"] == case:
                return row
        from fullcar.errors import InputError

        raise InputError(f"case: {case!r} is not one of {', '.join(r['case'] for r in self.rows)}")

    def plot(self, signal: str | None = None, cases=None):
        """PSD of ``signal`` (default the first signal) for ``cases``: active solid, passive dashed.

        Parameters
        ----------
        signal : str, optional
            An evaluation signal (``table.setup["seat signal"]`` is the seat's).
        cases : sequence of str, optional
            Cases to draw (default all).

        Returns
        -------
        matplotlib.figure.Figure
            The figure, log-log, PSD in the signal's (unit)²/Hz against Hz.

        Examples
        --------
        >>> from fullcar.design.evaluate import evaluate
        >>> from fullcar.vehicle import Vehicle
        >>> table = evaluate({"passive": Vehicle("quarter2")})
        >>> figure = table.plot(table.setup["seat signal"])
        >>> figure.axes[0].get_xlabel(), figure.axes[0].get_ylabel()
        ('frequency [Hz]', 'PSD of z_s_ddot [(m/s^2)²/Hz]')
        >>> import matplotlib.pyplot as plt
        >>> plt.close(figure)
        """
        import matplotlib.pyplot as plt

        fig, ax = plt.subplots(figsize=(7, 4))
        name = signal or next(iter(next(iter(self.psd.values()))[1]))
        for case in cases or list(self.psd):
            f, spectra = self.psd[case]
            ax.loglog(f, spectra[name], label=case, **self.case_style(case))
        unit = self.unit(name)
        ax.set_xlabel("frequency [Hz]")
        ax.set_ylabel(f"PSD of {name} [({unit})²/Hz]" if unit else f"PSD of {name} [(its unit)²/Hz]")
        ax.set_title(f"{self.setup.get('plant', '')}, G_d(n0) = {self.setup.get('road class / G_d(n0) [m^3]', 0):.3g} "
                     f"m³, {self.setup.get('speed [m/s]', 0):g} m/s", fontsize=9)
        ax.grid(True, which="major", lw=0.3)
        ax.legend(fontsize=8)
        fig.tight_layout()
        return fig

    def unit(self, signal: str) -> str:
        """The SI unit of an evaluation signal, read from the rows' column names ("" if none names it).

        Parameters
        ----------
        signal : str
            A signal of ``psd`` or ``steps``.

        Returns
        -------
        str
            E.g. ``"m/s^2"`` for an acceleration, ``"m"`` for a travel, ``"N"`` for a load or force.

        Examples
        --------
        >>> from fullcar.design.evaluate import evaluate
        >>> from fullcar.vehicle import Vehicle
        >>> table = evaluate({"passive": Vehicle("quarter2")})
        >>> table.unit(table.setup["seat signal"]), table.unit(table.setup["travel signals"][0])
        ('m/s^2', 'm')
        """
        keys = list(self.rows[0]) if self.rows else []
        for key in keys:
            if key.startswith(f"{signal} rms [") or (signal == self.setup.get("seat signal") and
                                                    key.startswith("seat rms [")):
                return key.rsplit("[", 1)[1].rstrip("]")
        if signal in self.setup.get("travel signals", ()):
            return "m"
        return "N" if signal.endswith(("_load", "_force", "_command")) else ""

    def case_style(self, case: str) -> dict:
        """One colour per case (its place in ``rows``), passive dashed, active solid: the same in every plot.

        Parameters
        ----------
        case : str
            A case of the table.

        Returns
        -------
        dict
            ``color``, ``linestyle`` and ``linewidth`` for ``Axes.plot``.

        Examples
        --------
        >>> from fullcar.design.evaluate import evaluate
        >>> from fullcar.vehicle import Vehicle
        >>> evaluate({"passive": Vehicle("quarter2")}).case_style("passive")["linestyle"]
        '--'
        """
        cases = [row["case"] for row in self.rows]
        index = cases.index(case) if case in cases else len(cases)
        return {"color": f"C{index % 10}", "linestyle": "--" if case == "passive" else "-", "linewidth": 1.2}


#: Sampling rate of the time-domain runs of :func:`evaluate` (``time_domain``), Hz.
TIME_DOMAIN_FS = 500.0


def _arguments(systems, speed, f, step_height, bump_height, bump_length, duration, dt, settle_band, time_domain,
               seed) -> float:
    """Every argument of :func:`evaluate` within its domain, all problems raised at once; returns the speed."""
    if not isinstance(systems, Mapping):
        raise ArgumentTypeError(f"systems: expected a mapping of case label to Vehicle or closed loop, e.g. "
                                f"{{'passive': car}}, got {type(systems).__name__}")
    if not systems:
        raise InputError("systems: give at least one case, e.g. {'passive': Vehicle('full8')}")
    problems: list[str] = []

    def check(test, *args):
        try:
            return test(*args)
        except (InputError, ArgumentTypeError) as exc:
            problems.append(str(exc))
            return None

    for label, system in systems.items():
        if check(road_system_argument, f"systems[{label!r}]", system) is not None:
            models = {getattr(s.plant, "model", None) for s in systems.values() if is_road_system(s)}
            if len(models) > 1:
                problems.append(f"systems: every case must act on one plant model, got {', '.join(sorted(models))}")
                break
    v = check(check_speed, "speed", speed)
    if f is not None:
        check(frequencies, "f", f)
    for name, value, unit in (("step_height", step_height, "m"), ("bump_height", bump_height, "m"),
                              ("bump_length", bump_length, "m"), ("settle_band", settle_band, "m")):
        check(positive, name, value, unit)
    if check(positive, "dt", dt, "s") is not None and check(positive, "duration", duration, "s") is not None:
        check(time_samples, "duration", duration, 1.0 / dt)
    if check(non_negative, "time_domain", time_domain, "s"):
        check(time_samples, "time_domain", time_domain, TIME_DOMAIN_FS)
    check(check_seed, "seed", seed)
    if problems:
        raise InputError.from_problems("evaluate", problems, "problem(s) with the arguments")
    return v


def evaluate(systems: Mapping[str, object], *, spectrum: RoadSpectrum | None = None, speed: float = 20.0,
             coherence: str = "isotropic", front_rear: str = "delay", f=None, step_height: float = 0.05,
             bump_height: float = 0.05, bump_length: float = 2.0, duration: float = 4.0, dt: float = 0.002,
             settle_band: float = 0.001, time_domain: float = 0.0, seed: int = 1) -> ComparisonTable:
    """Evaluate passive cars and closed loops of one plant on one road.

    Parameters
    ----------
    systems : mapping of str to Vehicle or ClosedLoop
        Cases by label; all on the same plant model.
    spectrum : RoadSpectrum
        Default ISO 8608 class C.
    speed : float
        m/s.
    coherence, front_rear : str
        The true road's input model (:func:`fullcar.road.cross_spectral_matrix`).
    f : array_like, optional
        Frequency grid, Hz (default 1200 log-spaced points over the road band's image, up to 50 Hz).
    step_height, bump_height, bump_length : float
        m: a step under all wheels and a haversine bump under all wheels.
    duration, dt : float
        s: the event window and its sampling.
    settle_band : float
        m: settling is the time after which every suspension travel stays within this band of its final value.
    time_domain : float
        s of random road (seed ``seed``) to simulate in the time domain with the actuators saturating at
        their force limit (0: skip); adds the share of samples at the limit and the saturated RMS values.
    seed : int
        Random seed of the time-domain road.

    Returns
    -------
    ComparisonTable
        One row per case, in the order of ``systems``.

    Examples
    --------
    An LQ design on the quarter car halves the body's RMS acceleration on an
    ISO 8608 class C road at 20 m/s, and both settle after the step with no
    lasting suspension travel:

    >>> from fullcar.design import Scheme, design
    >>> from fullcar.design.evaluate import evaluate
    >>> from fullcar.vehicle import Vehicle
    >>> car = Vehicle("quarter2")
    >>> controller = design(car, Scheme("ride", {"z_s_ddot": 1.0, "suspension_travel": 0.05}, 1000.0))
    >>> table = evaluate({"passive": car, "LQ": controller.close(car)})
    >>> for row in table.rows:
    ...     print(f"{row['case']:8} {row['z_s_ddot rms [m/s^2]']:.2f} m/s^2  "
    ...           f"{row['step final travel [m]'] * 1000:.3f} mm  {row['force rms max [N]']:.0f} N")
    passive  0.82 m/s^2  0.000 mm  0 N
    LQ       0.40 m/s^2  0.000 mm  284 N
    """
    spectrum = RoadSpectrum.from_class("C") if spectrum is None else check_spectrum(spectrum)
    v = _arguments(systems, speed, f, step_height, bump_height, bump_length, duration, dt, settle_band, time_domain,
                   seed)
    if f is None:
        low, high = spectrum.band[0] * v, min(50.0, spectrum.band[1] * v)
        f = np.logspace(math.log10(low), math.log10(high), 1200)
    f = frequencies("f", f)
    t = np.arange(0.0, duration + dt / 2, dt)
    plant = next(iter(systems.values())).plant
    positions = plant.road_input_positions()
    static = static_tyre_loads(plant)
    st = structure(plant)
    module = plant.module
    travel = [f"{module.ELEMENTS[e]}_travel" for e in st.suspensions]
    loads = [f"{module.ELEMENTS[e]}_load" for e in st.tyres]
    accel = [f"{module.COORDINATES[i]}_ddot" for i in st.body + st.seats]
    seat = f"{module.COORDINATES[st.seats[0]]}_ddot" if st.seats else None
    events = {"step": step(step_height, positions, v, start=0.1),
              "bump": bump(bump_height, bump_length, positions, v, start=0.1)}
    rows, psds, steps = [], {}, {}
    for case, system in systems.items():
        forces = [f"{u}_force" for u in plant.inputs] if system.feedback else []
        commands = [f"{u}_command" for u in plant.inputs] if forces else []
        names = accel + travel + loads + forces + commands
        psd = _psd(system, names, spectrum, v, f, coherence, front_rear)
        rms = psd.rms()
        psds[case] = (f, {n: psd.of(n) for n in names})
        row = {"case": case, "law": system.law, "realisable": bool(system.realisable)}
        if seat:
            row["seat rms [m/s^2]"] = rms[seat]
            row["seat a_w Wk [m/s^2]"] = weighted_rms(f, psd.of(seat), "Wk")
        for n in accel:
            if n != seat:
                row[f"{n} rms [{plant.unit(n)}]"] = rms[n]
        row["travel rms max [m]"] = max(rms[n] for n in travel)
        row["tyre load rms / static max [-]"] = max(rms[n] / s for n, s in zip(loads, static))
        if forces:
            row["force rms max [N]"] = max(rms[n] for n in forces)
            sigma = [rms[n] for n in commands]
            row["command rms max [N]"] = max(sigma)
            parts = system.loop_matrices(())
            limits = None if parts is None else parts.force_limit
            # Gaussian response: the share of time the linear loop's command exceeds the limit (the largest).
            row["P(|u| > limit) [-]"] = 0.0 if limits is None else max(
                float(special.erfc(limit / (s * math.sqrt(2)))) for limit, s in zip(limits, sigma))
        else:
            row["force rms max [N]"] = row["command rms max [N]"] = row["P(|u| > limit) [-]"] = 0.0
        if time_domain > 0:
            row.update(_saturated_run(system, seat, loads, static, spectrum, v, time_domain, seed))
        for label, event in events.items():
            names_ev = ([seat] if seat else []) + travel + forces
            y = _event_outputs(system, names_ev, event, t)
            if label == "step":
                steps[case] = (t, dict(zip(names_ev, y.T)))
            if seat:
                row[f"{label} peak seat [m/s^2]"] = float(np.abs(y[:, 0]).max())
            tr = y[:, [names_ev.index(n) for n in travel]]
            row[f"{label} peak travel [m]"] = float(np.abs(tr).max())
            row[f"{label} settling [s]"] = _settling(t, np.abs(tr - tr[-1]).max(axis=1), settle_band)
        final = final_values(system, travel + forces, np.full(positions.shape[0], step_height))
        row["step final travel [m]"] = float(np.abs(final[: len(travel)]).max())
        row["step final force [N]"] = float(np.abs(final[len(travel):]).max()) if forces else 0.0
        poles = system.road_matrices("states").A
        row["max pole real [1/s]"] = float(np.linalg.eigvals(poles).real.max())
        zeta, fh = wheel_hop_damping(system)
        row["wheel hop damping [-]"] = zeta
        row["wheel hop [Hz]"] = fh
        if system.feedback:
            mg = margins(system)
            row["sigma_min(I+L) [-]"] = mg["sigma_min"]
            row["gain margin low [-]"] = mg["gain_margin"][0]
            row["gain margin high [-]"] = mg["gain_margin"][1]
            row["phase margin [deg]"] = mg["phase_margin_deg"]
        rows.append(row)
    keys = []
    for row in rows:
        keys += [k for k in row if k not in keys]
    rows = [{k: row.get(k, math.nan) for k in keys} for row in rows]
    setup = {"road class / G_d(n0) [m^3]": spectrum.gd0, "waviness": spectrum.waviness, "speed [m/s]": v,
             "coherence": coherence, "front_rear": front_rear, "step height [m]": step_height,
             "bump height [m]": bump_height, "bump length [m]": bump_length, "plant": plant.model,
             "seat signal": seat or accel[0], "travel signals": travel}
    return ComparisonTable(rows, setup, psds, steps)
