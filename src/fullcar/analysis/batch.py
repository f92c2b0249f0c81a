"""RMS of named outputs over N parameter sets at once: the engine of parameter sweeps.

The model's ``state_space_batch`` builds A, B, G for a chunk of sets; the
output rows follow (see :func:`output_rows_batch`); then every set's
stationary covariance (:mod:`.covariance`, one batched split Lyapunov solve)
or spectral RMS (batched modal frequency responses times the road's
cross-spectral matrix, trapezoidal in f) is evaluated for the whole chunk.
Chunks bound the memory: covariance chunks of ``chunk`` sets; spectral
chunks sized so that the (sets, F, ny, r) complex responses stay under
``memory`` bytes.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from types import ModuleType

import numpy as np

from fullcar.errors import FullcarError, InputError
from fullcar.road import (
    COHERENCE, FRONT_REAR, PADE_ORDER_RANGE, RoadSpectrum, check_spectrum, cross_spectral_matrix, road_rate_model,
)
from fullcar.validation import choice, frequencies, integer, positive
from fullcar.validation import speed as check_speed

from .covariance import augmented_system
from .lyapunov import road_covariance, road_modes
from .results import Result
from .signals import output_list

__all__ = ["BatchRMS", "batch_rms", "output_rows_batch", "METHODS", "contact_geometries"]

METHODS = ("covariance", "spectral")


@dataclass
class BatchRMS(Result):
    """RMS of outputs over N parameter sets, as :func:`batch_rms` returns it.

    Attributes
    ----------
    outputs : tuple of str (ny,)
        Output and/or state names, in the order of ``values``' columns.
    units : tuple of str (ny,)
        SI unit of each output.
    values : ndarray (N, ny)
        RMS of each output in each set, in the output's unit.
    method : {"covariance", "spectral"}
        How the RMS was computed (see :func:`batch_rms`).

    Examples
    --------
    >>> import numpy as np
    >>> from fullcar.road import RoadSpectrum
    >>> sets = {"m_s": 480.0, "m_u": 35.0, "k_s": np.array([15e3, 20e3]), "c_s": 1000.0, "k_t": 180e3,
    ...         "c_t": 0.0}
    >>> res = batch_rms("quarter2", sets, ["z_s_ddot", "suspension_travel"],
    ...                 spectrum=RoadSpectrum.from_class("C"), speed=20.0)
    >>> res.values.shape, res.units
    ((2, 2), ('m/s^2', 'm'))
    >>> print(np.round(res.of("z_s_ddot"), 3))
    [0.806 0.92 ]
    """

    outputs: tuple[str, ...]
    units: tuple[str, ...]
    values: np.ndarray
    method: str

    axis = "set"

    def _samples(self):
        return range(self.values.shape[0])

    def _data(self) -> np.ndarray:
        return self.values

    def rms(self) -> dict[str, np.ndarray]:
        """Every output's RMS over the sets.

        Returns
        -------
        dict of str to ndarray (N,)
            Output name → RMS in each set, in the output's unit.

        Examples
        --------
        >>> import numpy as np
        >>> res = BatchRMS(("a", "b"), ("m/s^2", "m"), np.array([[1.0, 0.01], [2.0, 0.02]]), "covariance")
        >>> {name: v.tolist() for name, v in res.rms().items()}
        {'a': [1.0, 2.0], 'b': [0.01, 0.02]}
        """
        return {name: self.values[:, k] for k, name in enumerate(self.outputs)}


def _set(arrays: dict, k: int) -> dict:
    return {name: float(v[k]) if isinstance(v, np.ndarray) and v.ndim else float(v) for name, v in arrays.items()}


def output_rows_batch(module: ModuleType, params: dict, outputs: list[str], A, B, G):
    """The output rows C and D_road of a chunk of parameter sets whose [A | B | G] are given.

    States are unit rows; every other output's rows come from the model's
    batched builder ``output_matrices_batch`` (accelerations as rows of
    [A | B | G], travels, deflections and tyre loads from the batched
    element kinematics), for all sets at once.

    Parameters
    ----------
    module : module
        A generated model (:func:`fullcar.models.resolve`).
    params : dict
        Name → 1-D array (N,) or float, SI units, as given to ``state_space_batch``.
    outputs : list of str
        Output and/or state names of the model.
    A, B, G : ndarray (N, nx, nx), (N, nx, nu), (N, nx, 2r)
        ``module.state_space_batch(params)``.

    Returns
    -------
    C : ndarray (N, ny, nx)
        Each output's state row.
    D : ndarray (N, ny, 2r)
        Its road row: the r displacements (m), then the r rates (m/s).

    Raises
    ------
    InputError
        Naming the outputs that are neither outputs nor states of the model.

    Examples
    --------
    The seat's acceleration is the last row of A, a state a unit row:

    >>> import numpy as np
    >>> from fullcar.generated import full8
    >>> from fullcar.parameters import default_parameters
    >>> params = dict(default_parameters("full8")) | {"c9": np.array([900.0, 1800.0])}
    >>> A, B, G = full8.state_space_batch(params)
    >>> C, D = output_rows_batch(full8, params, ["y8_ddot", "y5"], A, B, G)
    >>> C.shape, D.shape
    ((2, 2, 16), (2, 2, 8))
    >>> bool(np.array_equal(C[:, 0], A[:, full8.STATES.index("y8_dot")])), C[0, 1].tolist().index(1.0)
    (True, 4)
    """
    states, names = list(module.STATES), list(module.OUTPUTS)
    N, nx = A.shape[0], A.shape[1]
    unknown = [o for o in outputs if o not in states and o not in names]
    if unknown:
        raise InputError(f"outputs: {', '.join(unknown)} are neither outputs ({', '.join(names)}) nor states of "
                         f"{module.MODEL}")
    C = np.zeros((N, len(outputs), nx))
    D = np.zeros((N, len(outputs), G.shape[2]))
    derived = [j for j, o in enumerate(outputs) if o in names]
    if derived:
        rows = module.output_matrices_batch(params, [outputs[j] for j in derived], (A, B, G))
        C[:, derived], D[:, derived] = rows.C, rows.D_road
    for j, o in enumerate(outputs):
        if o in states:
            C[:, j, states.index(o)] = 1.0
    return C, D


def contact_geometries(module: ModuleType, params: dict, N: int) -> tuple[list[np.ndarray], np.ndarray]:
    """The distinct road-contact geometries of N parameter sets, and which set has which.

    Which varying parameters move the contacts is found by perturbing each by
    10⁻³ (relative) at the first set; the geometry is then evaluated once per
    distinct combination of those, not once per set. Sets of one geometry
    share one road model.

    Parameters
    ----------
    module : module
        A generated model.
    params : dict
        Name → float or ndarray (N,), SI units (as :func:`batch_rms` takes).
    N : int
        Number of sets.

    Returns
    -------
    geometries : list of ndarray (r, 2)
        Contact positions (x, y) of each distinct geometry, m.
    group : ndarray of int (N,)
        Each set's index into ``geometries``.

    Examples
    --------
    Springs leave the contacts where they are; the front axle's distance L1 moves them:

    >>> import numpy as np
    >>> from fullcar.analysis.batch import contact_geometries
    >>> from fullcar.generated import full8
    >>> from fullcar.parameters import default_parameters
    >>> sets = dict(default_parameters("full8")) | {"k2": np.array([15e3, 18e3, 21e3]),
    ...                                              "L1": np.array([1.2, 1.3, 1.2])}
    >>> geometries, group = contact_geometries(full8, sets, 3)
    >>> len(geometries), group.tolist(), geometries[1][:2, 0].tolist()
    (2, [0, 1, 0], [1.3, 1.3])
    """
    base = _set(params, 0)
    reference = module.road_input_positions(base)
    varying = [k for k, v in params.items() if isinstance(v, np.ndarray) and v.ndim and np.ptp(v) > 0]
    moves = [k for k in varying
             if not np.array_equal(module.road_input_positions(base | {k: base[k] * (1 + 1e-3) + 1e-9}), reference)]
    if not moves:
        return [reference], np.zeros(N, dtype=int)
    keys = np.column_stack([np.asarray(params[k], float) for k in moves])
    unique, group = np.unique(keys, axis=0, return_inverse=True)
    geometries = [module.road_input_positions(base | dict(zip(moves, row.tolist()))) for row in unique]
    return geometries, group.ravel()


def batch_rms(model: str | ModuleType, params: dict, outputs, *, spectrum: RoadSpectrum, speed: float,
              method: str = "covariance", coherence: str = "isotropic", front_rear: str = "delay",
              pade_order: int = 8, rate_cutoff: float | None = None, f=None, chunk: int = 1024,
              memory: float = 2e8) -> BatchRMS:
    """RMS of ``outputs`` for N parameter sets on a random road, passive car.

    Parameters
    ----------
    model : str or module
        A model name (shipped or generated) or its generated module.
    params : dict
        Name → 1-D array of length N (or a float shared by every set), SI
        units, every parameter of the model, as for ``state_space_batch``.
    outputs : str or list of str
        Output and/or state names; "all" (the outputs) or "states".
    spectrum : RoadSpectrum
        The ISO 8608 track spectrum.
    speed : float
        Forward speed, m/s.
    method : {"covariance", "spectral"}
        "covariance": the stationary RMS, exactly, as
        :func:`fullcar.analysis.covariance.covariance_rms` (one batched split
        Lyapunov solve per chunk and road geometry). "spectral": the RMS over
        the grid ``f`` with the band-limited spectrum, as
        :func:`fullcar.analysis.road_response`.
    coherence : {"isotropic", "none", "identical"}
        Left/right coherence of the road model (covariance method; the
        spectral method takes it for the cross-spectral matrix).
    front_rear : {"delay", "independent", "simultaneous"}
        Front/rear relation of the road model, see
        :func:`fullcar.road.road_rate_model`.
    pade_order : int
        Padé order (1-10) of the wheelbase delays (covariance method).
    rate_cutoff : float, optional
        Hz: a first-order low-pass on the road rates, needed by outputs that
        feel the white road rate (tyre loads with tyre damping); covariance method.
    f : array_like (F,), optional
        Frequencies, Hz; the spectral method needs it, the covariance method refuses it.
    chunk : int
        Sets per covariance chunk (full8 needs about 45 kB per set of the chunk).
    memory : float
        Bytes of complex frequency response per spectral chunk.

    Returns
    -------
    BatchRMS
        ``values`` (N, ny), in the outputs' units.

    Raises
    ------
    InputError
        Every problem with ``method``, ``speed``, ``chunk``, ``memory``, ``f``
        and the lengths in ``params`` at once; unknown outputs; outputs without
        a stationary variance (see :func:`fullcar.analysis.covariance.augmented_system`).

    Examples
    --------
    The quarter car without tyre damping on a white-velocity road (ISO
    class C, w = 2, ṙ = b n with b = 2π n₀ √(G_d(n₀) v)): the suspension
    travel's variance is b²(m_s + m_u)/(4 c_s), whatever the springs, a
    closed form of its Lyapunov equation:

    >>> import numpy as np
    >>> from fullcar.road import RoadSpectrum
    >>> sets = {"m_s": 480.0, "m_u": 35.0, "k_s": np.array([12e3, 17e3, 25e3]),
    ...         "c_s": np.array([800.0, 1000.0, 1500.0]), "k_t": 180e3, "c_t": 0.0}
    >>> res = batch_rms("quarter2", sets, "suspension_travel", spectrum=RoadSpectrum.from_class("C"), speed=20.0)
    >>> b = 2 * np.pi * 0.1 * np.sqrt(256e-6 * 20.0)
    >>> closed = np.sqrt(b**2 * (480.0 + 35.0) / (4 * sets["c_s"]))
    >>> print(np.round(res.of("suspension_travel") * 1e3, 4), bool(np.allclose(res.values[:, 0], closed, rtol=1e-12)))
    [18.0361 16.132  13.1717] True
    """
    from fullcar.models import resolve

    module = resolve(model)
    speed, memory, f, N = _checked(method, speed, chunk, memory, f, spectrum, coherence, front_rear, pade_order,
                                   rate_cutoff, params)
    names = output_list(outputs)
    names = list(module.STATES) if names == "states" else list(module.OUTPUTS) if names == "all" else names
    nr = len(module.ROAD_INPUTS) // 2
    if method == "spectral":
        chunk = max(1, int(memory // (16 * f.size * len(names) * nr)))
    values = np.empty((N, len(names)))
    for start in range(0, N, chunk):
        stop = min(start + chunk, N)
        part = {k: (v[start:stop] if np.ndim(v) else v) for k, v in params.items()}
        A, B, G = module.state_space_batch(part)
        C, D = output_rows_batch(module, part, names, A, B, G)
        groups, group = contact_geometries(module, part, stop - start)
        for g, positions in enumerate(groups):
            # One geometry (the usual case): the chunk as it is, no copies.
            sel = slice(None) if len(groups) == 1 else np.flatnonzero(group == g)
            Ag, Gg, Cg, Dg = A[sel], G[sel], C[sel], D[sel]
            out = values[start:stop]
            if method == "covariance":
                road = road_rate_model(spectrum, positions, speed, coherence, front_rear, pade_order, rate_cutoff)
                _, B1, _ = augmented_system(Ag, Gg, Cg, Dg, road, names)
                cov = road_covariance(Ag, Gg, B1, Cg, Dg, road_modes(road))
                out[sel] = np.sqrt(np.clip(np.diagonal(cov, axis1=1, axis2=2), 0.0, None))
            else:
                S = cross_spectral_matrix(spectrum, positions, speed, f, coherence, front_rear)
                out[sel] = _spectral_rms(Ag, Gg, Cg, Dg, f, S)
    units = tuple(module.UNITS.get(n, "") for n in names)
    return BatchRMS(tuple(names), units, values, method)


def _checked(method, speed, chunk, memory, f, spectrum, coherence, front_rear, pade_order, rate_cutoff, params):
    """The arguments of :func:`batch_rms` checked, every problem at once: (speed, memory, f, N)."""
    problems = []

    def check(validate, *args):
        try:
            return validate(*args)
        except FullcarError as exc:
            problems.append(str(exc))

    check(choice, "method", method, METHODS)
    check(choice, "coherence", coherence, COHERENCE)
    check(choice, "front_rear", front_rear, FRONT_REAR)
    speed = check(check_speed, "speed", speed)
    memory = check(positive, "memory", memory, "bytes")
    if rate_cutoff is not None:
        check(positive, "rate_cutoff", rate_cutoff, "Hz")
    if isinstance(chunk, bool) or not isinstance(chunk, int) or chunk < 1:
        problems.append(f"chunk: must be a positive integer, got {chunk!r}")
    check(integer, "pade_order", pade_order, *PADE_ORDER_RANGE)
    check(check_spectrum, spectrum)
    if method == "spectral":
        if f is None:
            problems.append("f: the spectral method needs a frequency grid (Hz)")
        else:
            f = check(frequencies, "f", f)
    elif f is not None:
        problems.append("f: only the spectral method takes a frequency grid; the covariance is exact")
    N = None
    if not isinstance(params, dict):
        problems.append(f"params: expected a dict of parameter name → array (N,) or float, got {type(params).__name__}")
    else:
        wrong = [k for k, v in params.items() if isinstance(v, bool) or not isinstance(v, (np.ndarray, int, float))]
        if wrong:
            problems.append(f"params: {', '.join(map(str, wrong[:6]))}: expected a NumPy array (N,) or a float each, "
                            f"got {type(params[wrong[0]]).__name__}")
        sizes = {np.shape(v)[0] for v in params.values() if np.ndim(v) == 1}
        if len(sizes) != 1:
            problems.append(f"params: expected 1-D arrays of one common length N, got lengths {sorted(sizes)}")
        else:
            N = sizes.pop()
    if len(problems) == 1:
        raise InputError(problems[0])
    if problems:
        raise InputError(f"batch_rms: {len(problems)} problems:\n" + "\n".join(f"  - {p}" for p in problems))
    return speed, memory, f, N


def _spectral_rms(A, G, C, D, f, S):
    """RMS (N, ny) from batched modal responses H (N, F, ny, r) and S (F, r, r)."""
    nr = G.shape[2] // 2
    lam, V = np.linalg.eig(A)
    W = np.linalg.solve(V, G.astype(complex))
    CV = C @ V
    Wr = W[:, :, :nr] + lam[:, :, None] * W[:, :, nr:]
    constant = D[:, :, :nr] + C @ G[:, :, nr:]
    slope = D[:, :, nr:]
    s = 2j * math.pi * f
    poles = 1.0 / (s[None, :, None] - lam[:, None, :])  # (N, F, n)
    # H[k, f, y, j] = Σ_m CV[k, y, m] Wr[k, m, j] poles[k, f, m] + constant + s·slope
    H = np.einsum("kym,kmj,kfm->kfyj", CV, Wr, poles, optimize=True)
    H += constant[:, None] + s[None, :, None, None] * slope[:, None]
    psd = np.einsum("kfyi,fij,kfyj->kfy", H, S, np.conj(H), optimize=True).real
    return np.sqrt(np.clip(np.trapezoid(psd, f, axis=1), 0.0, None))
