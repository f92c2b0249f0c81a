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

from fullcar.errors import InputError
from fullcar.road import RoadSpectrum, cross_spectral_matrix
from fullcar.validation import choice, finite_array, positive

from .covariance import noise_input
from .lyapunov import cascade_covariance
from .roadmodel import road_rate_model
from .signals import output_list

__all__ = ["BatchRMS", "batch_rms", "output_rows_batch", "METHODS"]

METHODS = ("covariance", "spectral")


@dataclass
class BatchRMS:
    """RMS of outputs over N parameter sets.

    Attributes
    ----------
    outputs : tuple of str (ny,)
    units : tuple of str (ny,)
    values : ndarray (N, ny)
        RMS of each output in each set, output units.
    method : {"covariance", "spectral"}
    """

    outputs: tuple[str, ...]
    units: tuple[str, ...]
    values: np.ndarray
    method: str

    def of(self, name: str) -> np.ndarray:
        """RMS of output ``name`` in every set (N,), its unit."""
        if name not in self.outputs:
            raise InputError(f"output: {name!r} is not one of {', '.join(self.outputs)}")
        return self.values[:, self.outputs.index(name)]

    def rms(self) -> dict[str, np.ndarray]:
        """Output name → RMS over the sets (N,)."""
        return {name: self.values[:, k] for k, name in enumerate(self.outputs)}

    def to_pandas(self):
        """A DataFrame, one row per parameter set, one column per output ("name [unit]"); needs pandas."""
        from fullcar.optional import pandas

        pd = pandas()

        return pd.DataFrame(self.values, columns=[f"{n} [{u}]" for n, u in zip(self.outputs, self.units)],
                            index=pd.RangeIndex(self.values.shape[0], name="set"))

    def plot(self, output: str | None = None, ax=None, bins: int = 40):
        """Histogram of one output's RMS over the sets (default: the first output); returns the Axes."""
        import matplotlib.pyplot as plt

        name = output or self.outputs[0]
        ax = ax or plt.subplots(figsize=(6, 3))[1]
        ax.hist(self.of(name), bins=bins)
        ax.set_xlabel(f"RMS {name} [{self.units[self.outputs.index(name)]}]")
        ax.set_ylabel("parameter sets")
        return ax


def _set(arrays: dict, k: int) -> dict:
    return {name: float(v[k]) if isinstance(v, np.ndarray) and v.ndim else float(v) for name, v in arrays.items()}


def output_rows_batch(module: ModuleType, params: dict, outputs: list[str], A, B, G):
    """C (N, ny, nx) and D_road (N, ny, 2r) of ``outputs`` for a chunk whose [A | B | G] are given.

    States are unit rows. An output whose row of ``output_matrices`` equals a
    row of [A | B | G] (a state derivative: the accelerations) at both ends
    of the chunk is read from the batch itself; any other output is built by
    ``output_matrices`` set by set. "Equals" allows 10⁻¹² of the row's size:
    the scalar and the batch builders round differently.
    """
    states, names = list(module.STATES), list(module.OUTPUTS)
    N, nx = A.shape[0], A.shape[1]
    nw = G.shape[2]
    C = np.zeros((N, len(outputs), nx))
    D = np.zeros((N, len(outputs), nw))
    unknown = [o for o in outputs if o not in states and o not in names]
    if unknown:
        raise InputError(f"outputs: {', '.join(unknown)} are neither outputs ({', '.join(names)}) nor states of "
                         f"{module.MODEL}")
    derived = [o for o in outputs if o in names]
    first, last = (module.output_matrices(_set(params, k)) for k in (0, N - 1))
    from_rows, per_set = {}, []
    for o in derived:
        i = names.index(o)
        match = None
        for k, out in ((0, first), (N - 1, last)):
            row = np.concatenate([out.C[i], out.D[i], out.D_road[i]])
            block = np.concatenate([A[k], B[k], G[k]], axis=1)
            close = np.abs(block - row).max(axis=1) <= 1e-12 * max(np.abs(row).max(), 1e-300)
            hits = set(np.flatnonzero(close).tolist())
            match = hits if match is None else match & hits
        if match:
            from_rows[o] = min(match)
        else:
            per_set.append(o)
    for j, o in enumerate(outputs):
        if o in states:
            C[:, j, states.index(o)] = 1.0
        elif o in from_rows:
            C[:, j], D[:, j] = A[:, from_rows[o]], G[:, from_rows[o]]
    if per_set:
        rows = [names.index(o) for o in per_set]
        cols = [outputs.index(o) for o in per_set]
        for k in range(N):
            out = module.output_matrices(_set(params, k))
            C[k, cols], D[k, cols] = out.C[rows], out.D_road[rows]
    return C, D


def _positions_groups(module, params, N):
    """Unique contact geometries of the sets: (list of (r, 2) arrays, index of each set's group).

    Which varying parameters move the contacts is found by perturbing each by
    10⁻³ (relative) at the first set; the geometry is then evaluated once per
    distinct combination of those, not once per set.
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
              delay_order: int = 8, rate_cutoff: float | None = None, f=None, chunk: int = 1024,
              memory: float = 2e8) -> BatchRMS:
    """RMS of ``outputs`` for N parameter sets on a random road, passive car.

    Parameters
    ----------
    model : str or module
        A generated model.
    params : dict
        Name → 1-D array of length N (or a float shared by every set), SI
        units, as for ``state_space_batch``.
    outputs : str or list of str
        Output and/or state names.
    spectrum : RoadSpectrum
    speed : float
        m/s.
    method : {"covariance", "spectral"}
        "covariance": the stationary RMS (:func:`fullcar.analysis.covariance.covariance_rms`,
        road model options as there). "spectral": the RMS over the grid ``f``
        (Hz) with the band-limited spectrum (:func:`fullcar.response.road_response`).
    chunk : int
        Sets per covariance chunk.
    memory : float
        Bytes of complex response per spectral chunk.

    Returns
    -------
    BatchRMS
    """
    from fullcar.models import resolve

    module = resolve(model)
    choice("method", method, METHODS)
    speed = positive("speed", speed, "m/s")
    if isinstance(chunk, bool) or not isinstance(chunk, int) or chunk < 1:
        raise InputError(f"chunk: must be a positive integer, got {chunk!r}")
    names = output_list(outputs)
    names = list(module.STATES) if names == "states" else list(module.OUTPUTS) if names == "all" else names
    if method == "spectral":
        if f is None:
            raise InputError("f: the spectral method needs a frequency grid (Hz)")
        f = finite_array("f", f, ndim=1)
    elif f is not None:
        raise InputError("f: only the spectral method takes a frequency grid; the covariance is exact")
    sizes = {np.shape(v)[0] for v in params.values() if np.ndim(v) == 1}
    if len(sizes) != 1:
        raise InputError(f"params: expected 1-D arrays of one common length N, got lengths {sorted(sizes)}")
    N = sizes.pop()
    nr = len(module.ROAD_INPUTS) // 2
    if method == "spectral":
        chunk = max(1, int(memory // (16 * f.size * len(names) * nr)))
    values = np.empty((N, len(names)))
    for start in range(0, N, chunk):
        stop = min(start + chunk, N)
        part = {k: (v[start:stop] if np.ndim(v) else v) for k, v in params.items()}
        A, B, G = module.state_space_batch(part)
        C, D = output_rows_batch(module, part, names, A, B, G)
        groups, group = _positions_groups(module, part, stop - start)
        for g, positions in enumerate(groups):
            sel = np.flatnonzero(group == g)
            if method == "covariance":
                road = road_rate_model(spectrum, positions, speed, coherence, front_rear, delay_order, rate_cutoff)
                B1 = noise_input(A[sel], G[sel], C[sel], D[sel], road, names)
                cov = cascade_covariance(A[sel], G[sel], B1, C[sel], D[sel], road.modes)
                values[start + sel] = np.sqrt(np.clip(np.diagonal(cov, axis1=1, axis2=2), 0.0, None))
            else:
                S = cross_spectral_matrix(spectrum, positions, speed, f, coherence, front_rear)
                values[start + sel] = _spectral_rms(A[sel], G[sel], C[sel], D[sel], f, S)
    units = tuple(module.UNITS.get(n, "") for n in names)
    return BatchRMS(tuple(names), units, values, method)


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
