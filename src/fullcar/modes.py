"""Modal analysis: natural frequencies, damping ratios and mode shapes.

The damped modes come from the eigenvalues λ of A: natural frequency
ω_n = |λ|, damping ratio ζ = −Re λ / |λ|, damped frequency |Im λ|. Each mode
is named by its dominant coordinate — the one holding the largest share of
the mode's kinetic energy ½ φᴴ M φ, a unit-consistent measure for mixed
translations (m) and rotations (rad) — through the model's ``MODE_NAMES``
(bounce, pitch, roll, seat, wheel hop); two wheels that share a mode almost
equally, as an axle's in-phase hop and anti-phase tramp do, are named as a
pair, "wheel hop (wheel1 + wheel2)" and "wheel hop (wheel1 − wheel2)" (the
wheels are the model's ``CORNERS``). The
undamped frequency of the most similar undamped shape (K φ = ω² M φ, matched
by the M-weighted modal assurance criterion) is reported beside it.
"""

from __future__ import annotations

import json
import math
from dataclasses import asdict, dataclass

import numpy as np
from scipy import linalg

from fullcar.errors import ArgumentTypeError
from fullcar.validation import finite_matrices, time_scales

__all__ = ["Mode", "ModalAnalysis", "modal_analysis"]


@dataclass(frozen=True)
class Mode:
    """One mode.

    Attributes
    ----------
    name : str
        "bounce", "pitch", "roll", "seat", "wheel hop (wheel1)" …
    dominant : str
        Coordinate with the largest kinetic-energy share.
    energy_share : float
        That share, 0..1.
    frequency_hz : float
        Natural frequency |λ|/2π, Hz.
    damping_ratio : float
        ζ = −Re λ/|λ|.
    damped_frequency_hz : float
        |Im λ|/2π, Hz (0 for an overdamped mode).
    undamped_frequency_hz : float
        Of the most similar undamped mode (K φ = ω² M φ), Hz.
    shape : tuple of float
        Real mode shape over the coordinates, scaled so the dominant entry is 1
        (m or rad per unit of the dominant coordinate).

    Examples
    --------
    The quarter car's wheel hop is close to the wheel on its two springs,
    √((k_s + k_t)/m_u)/2π:

    >>> import math
    >>> from fullcar.vehicle import Vehicle
    >>> car = Vehicle("quarter2")
    >>> hop = car.modes()["wheel hop (wheel)"]
    >>> p = car.params
    >>> print(hop.dominant, round(hop.undamped_frequency_hz, 2),
    ...       round(math.sqrt((p["k_s"] + p["k_t"]) / p["m_u"]) / (2 * math.pi), 2))
    z_u 11.94 11.94
    """

    name: str
    dominant: str
    energy_share: float
    frequency_hz: float
    damping_ratio: float
    damped_frequency_hz: float
    undamped_frequency_hz: float
    shape: tuple[float, ...]


class ModalAnalysis:
    """The modes of a vehicle, sorted by frequency. ``.table()``, ``.to_json()``, ``.plot()``.

    Parameters
    ----------
    model : str
        The model's name.
    coordinates : tuple of str
        The generalized coordinates the shapes are over.
    modes : list of Mode
        The modes, sorted by natural frequency.

    Examples
    --------
    >>> from fullcar.vehicle import Vehicle
    >>> modes = Vehicle("full8").modes()
    >>> print(len(modes), [m.name for m in modes][:4])
    8 ['bounce', 'pitch', 'roll', 'seat']
    >>> print(f"bounce {modes['bounce'].frequency_hz:.2f} Hz, seat {modes['seat'].frequency_hz:.2f} Hz")
    bounce 0.90 Hz, seat 4.67 Hz
    """

    def __init__(self, model: str, coordinates: tuple[str, ...], modes: list[Mode]):
        self.model = model
        self.coordinates = coordinates
        self.modes = modes

    def __iter__(self):
        return iter(self.modes)

    def __len__(self) -> int:
        return len(self.modes)

    def __getitem__(self, name: str) -> Mode:
        """The mode called ``name`` (e.g. "pitch")."""
        for mode in self.modes:
            if mode.name == name:
                return mode
        raise KeyError(f"no mode {name!r} (modes: {', '.join(m.name for m in self.modes)})")

    def table(self) -> str:
        """A plain-text table for the terminal.

        Returns
        -------
        str
            One line per mode: name, dominant coordinate, energy share, f_n (Hz), ζ, f_d (Hz), f_0 (Hz).
        """
        header = f"{'mode':<28} {'dominant':<9} {'share':>6} {'f_n [Hz]':>9} {'zeta [-]':>9} {'f_d [Hz]':>9} {'f_0 [Hz]':>9}"
        lines = [f"Modes of {self.model} (f_n = |λ|/2π, ζ = −Re λ/|λ|, f_d damped, f_0 undamped)", header,
                 "-" * len(header)]
        for m in self.modes:
            lines.append(f"{m.name:<28} {m.dominant:<9} {m.energy_share:>6.2f} {m.frequency_hz:>9.3f} "
                         f"{m.damping_ratio:>9.3f} {m.damped_frequency_hz:>9.3f} {m.undamped_frequency_hz:>9.3f}")
        return "\n".join(lines)

    def to_json(self) -> str:
        """JSON: ``{"model", "coordinates", "modes": [{name, dominant, …, shape}]}``.

        Returns
        -------
        str
            The JSON text, indented.
        """
        return json.dumps({"model": self.model, "coordinates": list(self.coordinates),
                           "modes": [asdict(m) for m in self.modes]}, indent=2)

    def to_pandas(self):
        """A pandas DataFrame, one row per mode; needs pandas.

        Returns
        -------
        pandas.DataFrame
            Every :class:`Mode` field but the shape.

        Raises
        ------
        MissingDependencyError
            When pandas is not installed (``pip install 'fullcar[pandas]'``).
        """
        from fullcar.optional import pandas

        pd = pandas()

        return pd.DataFrame([{k: v for k, v in asdict(m).items() if k != "shape"} for m in self.modes])

    def plot(self, fig=None):
        """Bar chart of every mode shape; returns the matplotlib Figure.

        Parameters
        ----------
        fig : matplotlib.figure.Figure, optional
            Where to draw; default a new figure.

        Returns
        -------
        matplotlib.figure.Figure
            One bar chart per mode.
        """
        import matplotlib.pyplot as plt

        n = len(self.modes)
        cols = min(n, 4)
        rows = math.ceil(n / cols)
        fig = fig or plt.figure(figsize=(3 * cols, 2.4 * rows))
        for i, m in enumerate(self.modes):
            ax = fig.add_subplot(rows, cols, i + 1)
            ax.bar(range(len(self.coordinates)), m.shape, color="C0")
            ax.set_xticks(range(len(self.coordinates)), self.coordinates, rotation=90, fontsize="x-small")
            ax.axhline(0, color="k", lw=0.5)
            ax.set_title(f"{m.name}\n{m.frequency_hz:.2f} Hz, ζ = {m.damping_ratio:.2f}", fontsize="small")
        fig.tight_layout()
        return fig


def _closest(phi0: np.ndarray, mass: np.ndarray, shape: np.ndarray) -> int:
    """Index of the undamped mode most like ``shape`` (modal assurance criterion, M-weighted)."""
    projection = phi0.T @ mass @ shape  # phi0 is M-orthonormal
    return int(np.argmax(projection**2))


def _name(module, coords: tuple[str, ...], energy: np.ndarray, shape: np.ndarray) -> str:
    """The mode's name; two wheels (``CORNERS``' wheel coordinates) hopping together,
    as an axle's hop or tramp, or two seats (``SEATS``) moving together, are named as a pair."""
    first, second = np.argsort(energy)[::-1][:2] if energy.size > 1 else (int(np.argmax(energy)), None)
    name = module.MODE_NAMES[coords[first]]
    if second is None or energy[second] < 0.5 * energy[first]:
        return name
    wheels = {c["wheel"]: c["wheel_body"] for c in module.CORNERS if c["wheel"] is not None}
    seats = {s["coordinate"]: s["body"] for s in module.SEATS}
    for group, label in ((wheels, "wheel hop"), (seats, "seat")):
        if coords[first] in group and coords[second] in group:
            a, b = sorted([group[coords[first]], group[coords[second]]])
            return f"{label} ({a} {'+' if shape[first] * shape[second] > 0 else '−'} {b})"
    return name


def modal_analysis(vehicle) -> ModalAnalysis:
    """Modes of a :class:`~fullcar.vehicle.Vehicle` (damped, from A; undamped, from M and K).

    Parameters
    ----------
    vehicle : Vehicle
        The model and its parameters.

    Returns
    -------
    ModalAnalysis
        One :class:`Mode` per conjugate pair of eigenvalues, sorted by frequency.

    Raises
    ------
    NumericalError
        When ‖A‖₁ / min |λ| exceeds :data:`MAX_SPREAD`.

    Examples
    --------
    The quarter car's bounce is close to the body on the springs in series,
    √(k_eq/m_s)/2π with k_eq = k_s k_t/(k_s + k_t):

    >>> import math
    >>> from fullcar.modes import modal_analysis
    >>> from fullcar.vehicle import Vehicle
    >>> car = Vehicle("quarter2")
    >>> bounce = modal_analysis(car)["bounce"]
    >>> p = car.params
    >>> k_eq = p["k_s"] * p["k_t"] / (p["k_s"] + p["k_t"])
    >>> print(round(bounce.undamped_frequency_hz, 2), round(math.sqrt(k_eq / p["m_s"]) / (2 * math.pi), 2),
    ...       round(bounce.damping_ratio, 3))
    0.9 0.9 0.153
    """
    if isinstance(vehicle, type) or not all(hasattr(vehicle, name) for name in ("module", "params")):
        raise ArgumentTypeError(f"vehicle: expected a Vehicle, e.g. Vehicle('full8'), got "
                                f"{'the class ' + vehicle.__name__ if isinstance(vehicle, type) else type(vehicle).__name__}")
    module, params = vehicle.module, vehicle.params
    with np.errstate(over="ignore", invalid="ignore"):  # overflow is refused just below, by name
        so = module.second_order(params)
        A, _, _ = module.state_space(params)
    n = so.M.shape[0]
    coords = module.COORDINATES
    finite_matrices(module.MODEL, {"A": A}, module.STATES, {"A": module.STATES})
    eigenvalues, vectors = np.linalg.eig(A)
    time_scales(module.MODEL, A, eigenvalues)
    # One mode per conjugate pair (keep Im ≥ 0); real eigenvalues each stand alone.
    chosen = [k for k in range(2 * n) if eigenvalues[k].imag > 1e-9 or abs(eigenvalues[k].imag) <= 1e-9]
    w0, phi0 = linalg.eigh(so.K, so.M)  # M-orthonormal undamped shapes
    f0 = np.sqrt(np.clip(w0, 0.0, None)) / (2 * math.pi)
    modes = []
    used: dict[str, int] = {}
    for k in chosen:
        lam = eigenvalues[k]
        shape = vectors[:n, k]
        energy = np.real(np.conj(shape) * (so.M @ shape))
        dominant = int(np.argmax(energy))
        real_shape = np.real(shape / shape[dominant])
        name = _name(module, coords, energy, real_shape)
        used[name] = used.get(name, 0) + 1
        if used[name] > 1:
            name = f"{name} #{used[name]}"
        modes.append(Mode(
            name=name,
            dominant=coords[dominant],
            energy_share=float(energy[dominant] / energy.sum()),
            frequency_hz=float(abs(lam) / (2 * math.pi)),
            damping_ratio=float(-lam.real / abs(lam)),
            damped_frequency_hz=float(abs(lam.imag) / (2 * math.pi)),
            undamped_frequency_hz=float(f0[_closest(phi0, so.M, real_shape)]),
            shape=tuple(float(x) for x in real_shape),
        ))
    modes.sort(key=lambda m: m.frequency_hz)
    return ModalAnalysis(module.MODEL, coords, modes)
