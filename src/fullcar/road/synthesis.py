"""Random road profiles for the wheel tracks: harmonic superposition and IFFT.

Each track is a sum of harmonics z(x) = Re Σ_k C_k e^{i 2π n_k x} with
|C_k|² = 2 G_d(n_k) Δn (so each harmonic carries G_d Δn of variance) and
seeded random phases. Tracks at different lateral positions are correlated
per frequency by the coherency matrix Γ_ij(n) = ρ(n, |y_i − y_j|): C[:, k] =
|C_k| · L_k u_k with Γ = L Lᵀ (Cholesky, so the first track keeps the exact
spectrum) and u_k independent unit phasors. A wheel at x_i behind the front
axle sees its track's profile at X − (x_front − x_i): the delay is applied to
the harmonic coefficients (a phase e^{−i2πn·d}), so it is exact for both
methods, not rounded to the sample grid.

Methods: ``"ifft"`` puts the harmonics on the FFT grid of the profile
(n_k = k / length) and evaluates by ``numpy.fft.irfft``; ``"harmonic"`` uses
``n_harmonics`` frequencies at the midpoints of equal bins across the band and
evaluates the sum directly (any distance grid, no periodicity of the length).

One synthesiser: :func:`wheel_realisations` draws R independent roads under
the wheels at once (the time simulation's random roads); :func:`wheel_inputs`
is its single realisation with names, times and the harmonic description.
Wheels with the same y share a track; the tracks are drawn in order of
increasing y (the right-most first, whose spectrum is the exact one), the
order the time simulation's roads have always had, so that a seed keeps its road.
"""

from __future__ import annotations

import math
import sys
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from fullcar.errors import InputError
from fullcar.validation import (
    choice, contact_positions, finite, integer, positive, seed as check_seed, speed as check_speed,
)

from .coherence import COHERENCE, isotropic_coherence
from .iso8608 import RoadSpectrum, check_spectrum

__all__ = ["HarmonicTracks", "RoadProfile", "synthesize_tracks", "wheel_realisations", "wheel_inputs"]

METHODS = ("ifft", "harmonic")
#: Rows formatted per write of :meth:`RoadProfile.to_csv`.
CSV_CHUNK_ROWS = 65536
#: Most samples per track a road may have (500 km at dx = 0.05 m). Measured for
#: four wheels: 962 MB peak memory while it is built (14 s), 81 bytes of CSV a
#: row (810 MB) written at about 65,000 rows/s.
MAX_SAMPLES = 10_000_000
#: Most harmonic terms the ``"harmonic"`` method sums (samples × harmonics ×
#: tracks × realisations): about half a minute of work on a 2-core machine.
MAX_HARMONIC_TERMS = 250_000_000
#: Most harmonics of the ``"harmonic"`` method.
MAX_HARMONICS = 100_000


@dataclass(frozen=True)
class HarmonicTracks:
    """Track profiles as harmonic sums: z_j(x) = Re Σ_k coefficients[j, k] e^{i2π n_k x} (m).

    Attributes
    ----------
    frequencies : ndarray (K,)
        n_k, cycles/m.
    coefficients : ndarray (T, K), complex
        C_jk, m.
    lateral : ndarray (T,)
        Lateral position y of each track, m (positive left).

    Examples
    --------
    The first track carries G_d(n_k)·Δn of variance in each harmonic, so its
    variance is the band's, σ² = ∫ G_d dn, up to the frequency grid:

    >>> import numpy as np
    >>> from fullcar.road import RoadSpectrum, synthesize_tracks
    >>> road = RoadSpectrum.from_class("C")
    >>> tracks = synthesize_tracks(road, length=2000.0, dx=0.05, lateral=(0.8, -0.8), seed=1)
    >>> variance = (np.abs(tracks.coefficients[0]) ** 2 / 2).sum()
    >>> print(tracks.coefficients.shape, round(variance / road.variance(), 2))
    (2, 5639) 1.02
    >>> z = tracks.evaluate([0.0, 10.0, 20.0], track=0)
    >>> print(z.shape)
    (3,)
    """

    frequencies: np.ndarray
    coefficients: np.ndarray
    lateral: np.ndarray

    def evaluate(self, x, shift: float = 0.0, track: int = 0, block: int = 4096) -> np.ndarray:
        """z_track(x − shift) by direct summation (m); ``x`` and ``shift`` in m.

        Parameters
        ----------
        x : array_like
            Distances, m.
        shift : float, optional
            How far behind the profile's origin to read it, m.
        track : int, optional
            Which track (row of ``coefficients``).
        block : int, optional
            Samples summed at once (memory: block × K).

        Returns
        -------
        ndarray
            Elevation, m, the shape of ``x``.
        """
        return _harmonic_sum(self.frequencies, self.coefficients[track], np.asarray(x, dtype=float) - shift, block)


def _harmonic_sum(frequencies: np.ndarray, c: np.ndarray, x: np.ndarray, block: int = 4096) -> np.ndarray:
    """Re Σ_k c_k e^{i2π n_k x} at every x (m), ``block`` samples at a time (memory: block × K)."""
    out = np.empty(x.shape)
    flat, res = x.ravel(), out.ravel()
    for start in range(0, flat.size, block):
        phase = 2 * math.pi * np.outer(flat[start:start + block], frequencies)
        res[start:start + block] = np.cos(phase) @ c.real - np.sin(phase) @ c.imag
    return out


def _coherency(lateral: np.ndarray, n: np.ndarray, coherence: str, waviness: float) -> np.ndarray:
    """Γ(n) for every frequency: (K, T, T)."""
    t = lateral.size
    gamma = np.empty((n.size, t, t))
    for i in range(t):
        for j in range(t):
            if coherence == "identical" or i == j:
                gamma[:, i, j] = 1.0
            elif coherence == "none":
                gamma[:, i, j] = 0.0
            else:
                gamma[:, i, j] = isotropic_coherence(n, abs(lateral[i] - lateral[j]), waviness)
    return gamma


def _factor(gamma: np.ndarray) -> np.ndarray:
    """L with L Lᵀ = Γ per frequency; lower-triangular where Γ is definite."""
    try:
        return np.linalg.cholesky(gamma)
    except np.linalg.LinAlgError:
        # Fully coherent (identical) or numerically singular: an eigen factor
        # sorted so the first track still carries its exact amplitude.
        values, vectors = np.linalg.eigh(gamma)
        return vectors * np.sqrt(np.clip(values, 0.0, None))[:, None, :]


def synthesize_tracks(spectrum: RoadSpectrum, length: float, dx: float, lateral=(0.0,),
                      coherence: str = "isotropic", method: str = "ifft", n_harmonics: int = 1000,
                      seed: int | None = None) -> HarmonicTracks:
    """Draw the harmonic coefficients of parallel tracks.

    Parameters
    ----------
    spectrum : RoadSpectrum
        The PSD of every track.
    length : float
        Profile length, m (> 0). For ``"ifft"`` it sets the frequency grid 1/length.
    dx : float
        Sample spacing, m; must resolve the band (dx < 1 / (2 n2)).
    lateral : sequence of float
        Lateral position of each track, m.
    coherence : {"isotropic", "none", "identical"}
        Coherency between tracks: :func:`~fullcar.road.coherence.isotropic_coherence`,
        independent tracks, or one track repeated.
    method : {"ifft", "harmonic"}
        The frequency grid (see the module doc).
    n_harmonics : int
        Harmonics across the band for ``"harmonic"``.
    seed : int, optional
        Seed of ``numpy.random.default_rng``, an integer >= 0: the same seed gives the same road.

    Returns
    -------
    HarmonicTracks
        K frequencies (cycles/m) and the (T, K) complex coefficients (m) of T
        = ``len(lateral)`` tracks.

    Raises
    ------
    InputError
        A value outside its range, or a road of more than :data:`MAX_SAMPLES`
        samples (length / dx) or, for ``"harmonic"``, more than
        :data:`MAX_HARMONIC_TERMS` terms to sum.

    Examples
    --------
    Identical tracks have identical coefficients; the same seed, the same road:

    >>> import numpy as np
    >>> from fullcar.road import RoadSpectrum, synthesize_tracks
    >>> road = RoadSpectrum.from_class("B")
    >>> tracks = synthesize_tracks(road, 500.0, 0.05, lateral=(0.8, -0.8), coherence="identical", seed=3)
    >>> again = synthesize_tracks(road, 500.0, 0.05, lateral=(0.8, -0.8), coherence="identical", seed=3)
    >>> print(np.allclose(tracks.coefficients[0], tracks.coefficients[1]),
    ...       np.array_equal(tracks.coefficients, again.coefficients))
    True True
    """
    lateral = np.array([finite("lateral", y) for y in lateral])
    n, amplitude, _ = _harmonics(spectrum, length, dx, method, n_harmonics, lateral.size, 1)
    choice("coherence", coherence, COHERENCE)
    return HarmonicTracks(n, _coefficients(spectrum, n, amplitude, lateral, coherence, seed, 1)[0], lateral)


def _harmonics(spectrum, length, dx, method, n_harmonics, tracks: int, realisations: int):
    """(n_k in cycles/m, |C_k| in m, samples per track) of a road; every argument and size limit checked."""
    check_spectrum(spectrum)
    length = positive("length", length, "m")
    dx = positive("dx", dx, "m")
    choice("method", method, METHODS)
    n1, n2 = spectrum.band
    if dx >= 1.0 / (2.0 * n2):
        raise InputError(f"dx: must be < 1/(2·n2) = {1 / (2 * n2):.4g} m to resolve the band, got {dx}")
    if length < 2 * dx:
        raise InputError(f"length: must be at least two samples, 2·dx = {2 * dx:g} m, got {length:g} m")
    samples = length / dx
    if samples > MAX_SAMPLES:
        raise InputError(f"length: {length:g} m at dx = {dx:g} m is {samples:.3g} samples; at most {MAX_SAMPLES:,} "
                         f"fit in memory (length <= {MAX_SAMPLES * dx:g} m at this dx): synthesize it in pieces")
    count = int(round(length / dx))
    if method == "ifft":
        k = np.arange(1, count // 2)
        n = k / (count * dx)
        n = n[(n >= n1) & (n <= n2)]
    else:
        n_harmonics = integer("n_harmonics", n_harmonics, 1, MAX_HARMONICS)
        terms = samples * n_harmonics * max(tracks, 1) * realisations
        if terms > MAX_HARMONIC_TERMS:
            raise InputError(f"length: the harmonic method would sum {terms:.3g} terms (samples × harmonics × tracks "
                             f"× realisations), more than {MAX_HARMONIC_TERMS:.3g}; use method='ifft' or a shorter road")
        dn = (n2 - n1) / n_harmonics
        n = n1 + (np.arange(n_harmonics) + 0.5) * dn
    if n.size == 0:
        raise InputError(f"length: {length} m is too short to hold any harmonic of the band {n1}-{n2} cycles/m")
    psd = spectrum.spatial_psd(n)
    amplitude = np.sqrt(2.0 * psd / (count * dx)) if method == "ifft" else np.sqrt(2.0 * psd * dn)
    return n, amplitude, count


def _coefficients(spectrum, n, amplitude, lateral, coherence, seed, realisations: int) -> np.ndarray:
    """C (R, T, K), m: R independent draws of the harmonic coefficients of the tracks at ``lateral``."""
    rng = np.random.default_rng(check_seed("seed", seed))
    phasors = np.exp(1j * rng.uniform(0.0, 2.0 * math.pi, size=(realisations, n.size, lateral.size)))
    factor = _factor(_coherency(lateral, n, coherence, spectrum.waviness))
    return amplitude[None, None, :] * np.einsum("kij,rkj->rik", factor, phasors)


def wheel_realisations(spectrum: RoadSpectrum, positions, length: float, dx: float = 0.05, realisations: int = 1,
                       coherence: str = "isotropic", method: str = "ifft", n_harmonics: int = 1000,
                       seed: int | None = None) -> np.ndarray:
    """R independent random roads under every wheel: (R, N, r) elevations in m, every ``dx`` m for ``length`` m.

    The one synthesiser of random wheel inputs (see the module doc); the R
    sets of phases are drawn at once from ``numpy.random.default_rng(seed)``.

    Parameters
    ----------
    spectrum : RoadSpectrum
        The PSD of every track.
    positions : array_like (r, 2)
        (x, y) of each wheel's contact, m (x forward, y left), e.g. a
        vehicle's ``road_input_positions()``. Wheels with the same y share a track.
    length : float
        Distance covered, m; length / dx at most :data:`MAX_SAMPLES`.
    dx : float
        Distance step, m; must resolve the band (dx < 1 / (2 n2)).
    realisations : int, optional
        Number R of independent roads, >= 1.
    coherence, method, n_harmonics, seed
        As :func:`synthesize_tracks`.

    Returns
    -------
    ndarray (R, N, r)
        Road elevation under each wheel, m, at the distances k·dx travelled
        by the front-most wheel, N = round(length / dx).

    Examples
    --------
    The rear wheel (2.9 m behind: 29 samples of 0.1 m) sees the front wheel's
    track later, on each of three roads:

    >>> import numpy as np
    >>> from fullcar.road import RoadSpectrum, wheel_realisations
    >>> roads = wheel_realisations(RoadSpectrum.from_class("C"), [[1.2, 0.0], [-1.7, 0.0]], 200.0, 0.1,
    ...                            realisations=3, seed=1)
    >>> print(roads.shape, np.allclose(roads[:, 29:, 1], roads[:, :-29, 0]))
    (3, 2000, 2) True
    """
    return _realise(spectrum, positions, length, dx, realisations, coherence, method, n_harmonics, seed)[0]


def _realise(spectrum, positions, length, dx, realisations, coherence, method, n_harmonics, seed):
    """(inputs (R, N, r) in m, frequencies (K,), coefficients (R, T, K), lateral (T,), delays (r,) in m)."""
    positions = contact_positions("positions", positions)
    realisations = integer("realisations", realisations, 1)
    choice("coherence", coherence, COHERENCE)
    lateral, track_of = np.unique(np.round(positions[:, 1], 9), return_inverse=True)
    n, amplitude, count = _harmonics(spectrum, length, dx, method, n_harmonics, lateral.size, realisations)
    coefficients = _coefficients(spectrum, n, amplitude, lateral, coherence, seed, realisations)
    delays = positions[:, 0].max() - positions[:, 0]
    r = positions.shape[0]
    if method == "ifft":
        bins = np.zeros((realisations, r, count // 2 + 1), dtype=complex)
        k = np.rint(n * count * dx).astype(int)
        for i in range(r):
            bins[:, i, k] = coefficients[:, track_of[i]] * np.exp(-2j * math.pi * n * delays[i]) * count / 2
        inputs = np.swapaxes(np.fft.irfft(bins, n=count, axis=2), 1, 2)
    else:
        distance = np.arange(count) * dx
        inputs = np.empty((realisations, count, r))
        for q in range(realisations):
            for i in range(r):
                inputs[q, :, i] = _harmonic_sum(n, coefficients[q, track_of[i]], distance - delays[i])
    return inputs, n, coefficients, lateral, delays


@dataclass
class RoadProfile:
    """Road displacement under each wheel on a distance (and time) grid.

    Attributes
    ----------
    distance : ndarray (N,)
        Distance travelled by the front-most wheel, m.
    time : ndarray (N,)
        distance / speed, s.
    speed : float
        m/s.
    names : tuple of str
        Road input names (columns of ``inputs``).
    inputs : ndarray (N, r)
        Road elevation under each wheel, m.
    tracks : HarmonicTracks
        The harmonic description the inputs were evaluated from.
    delays : ndarray (r,)
        Distance of each wheel behind the front-most one, m.

    Examples
    --------
    >>> from fullcar.road import RoadSpectrum, wheel_inputs
    >>> wheels = [[1.2, 0.8], [1.2, -0.8], [-1.7, 0.8], [-1.7, -0.8]]
    >>> profile = wheel_inputs(RoadSpectrum.from_class("C"), wheels, speed=20.0, length=100.0, seed=1)
    >>> print(profile.inputs.shape, profile.names, profile.delays.tolist(), profile.time[1])
    (2000, 4) ('r1', 'r2', 'r3', 'r4') [0.0, 0.0, 2.9, 2.9] 0.0025
    """

    distance: np.ndarray
    time: np.ndarray
    speed: float
    names: tuple[str, ...]
    inputs: np.ndarray
    tracks: HarmonicTracks = field(repr=False)
    delays: np.ndarray = field(repr=False)

    def to_csv(self, path_or_file, progress: bool = False) -> None:
        """Write time (s), distance (m) and each input (m), with a header naming the units.

        ``path_or_file``: a path (written atomically: an interrupted or failed
        write leaves any old file as it was) or an open text file. Rows are
        formatted in chunks of :data:`CSV_CHUNK_ROWS`; ``progress`` reports the
        share written on standard error.

        Parameters
        ----------
        path_or_file : str, os.PathLike or text file
            Where to write.
        progress : bool, optional
            Report progress on standard error.
        """
        if isinstance(path_or_file, (str, Path)):
            from fullcar.files import atomic_file

            with atomic_file(path_or_file, "w", newline="") as handle:
                self.to_csv(handle, progress)
            return
        handle = path_or_file
        handle.write(",".join(["time [s]", "distance [m]"] + [f"{name} [m]" for name in self.names]) + "\n")
        row_format = ",".join(["%.9g", "%.9g"] + ["%.9e"] * len(self.names)) + "\n"
        total = len(self.time)
        for start in range(0, total, CSV_CHUNK_ROWS):
            stop = min(start + CSV_CHUNK_ROWS, total)
            block = np.column_stack([self.time[start:stop], self.distance[start:stop], self.inputs[start:stop]])
            handle.write("".join(row_format % tuple(row) for row in block.tolist()))
            if progress:
                print(f"\rwriting {stop / total:6.1%} of {total} rows", end="", file=sys.stderr, flush=True)
        if progress and total:
            print(file=sys.stderr)

    def to_pandas(self):
        """A pandas DataFrame indexed by time (s); needs pandas installed.

        Returns
        -------
        pandas.DataFrame
            The distance (m), then each input (m).

        Raises
        ------
        MissingDependencyError
            When pandas is not installed (``pip install 'fullcar[pandas]'``).
        """
        from fullcar.optional import pandas

        pd = pandas()

        frame = pd.DataFrame(self.inputs, columns=list(self.names), index=pd.Index(self.time, name="time [s]"))
        frame.insert(0, "distance [m]", self.distance)
        return frame

    def plot(self, ax=None):
        """Plot every input against distance; returns the matplotlib Axes.

        Parameters
        ----------
        ax : matplotlib.axes.Axes, optional
            The Axes to draw on; default those of a new 8 × 3 in figure.

        Returns
        -------
        matplotlib.axes.Axes
            Elevation (mm) against distance (m).
        """
        import matplotlib.pyplot as plt

        ax = ax or plt.subplots(figsize=(8, 3))[1]
        for name, column in zip(self.names, self.inputs.T):
            ax.plot(self.distance, column * 1e3, label=name, lw=0.8)
        ax.set_xlabel("distance [m]")
        ax.set_ylabel("road elevation [mm]")
        ax.legend(ncol=len(self.names), fontsize="small")
        return ax


def wheel_inputs(spectrum: RoadSpectrum, positions, speed: float, length: float, dx: float = 0.05,
                 coherence: str = "isotropic", method: str = "ifft", n_harmonics: int = 1000,
                 seed: int | None = None, names=None) -> RoadProfile:
    """Random road inputs under each wheel at constant speed.

    Parameters
    ----------
    spectrum : RoadSpectrum
        The PSD of every track.
    positions : array_like (r, 2)
        (x, y) of each wheel's contact, m (x forward, y left), e.g. a generated
        model's ``road_input_positions(params)``. Wheels with the same y share a track.
    speed : float
        m/s, within :data:`fullcar.validation.SPEED_RANGE`.
    length : float
        Distance covered, m; length / dx at most :data:`MAX_SAMPLES`.
    dx : float
        Distance step, m; the time step is dx / speed.
    coherence, method, n_harmonics, seed
        As :func:`synthesize_tracks`.
    names : sequence of str, optional
        Input names; default ``r1``, ``r2``, …

    Returns
    -------
    RoadProfile
        ``inputs`` of shape (round(length / dx), r), m, at times distance / speed (s).

    Examples
    --------
    The rear wheels see the front wheels' tracks 2.9 m (58 samples) later, and
    the RMS elevation is the ISO 8608 band's σ = √(∫ G_d dn):

    >>> import numpy as np
    >>> from fullcar.road import RoadSpectrum, wheel_inputs
    >>> road = RoadSpectrum.from_class("C")
    >>> wheels = [[1.2, 0.8], [1.2, -0.8], [-1.7, 0.8], [-1.7, -0.8]]
    >>> profile = wheel_inputs(road, wheels, speed=20.0, length=2000.0, dx=0.05, seed=1)
    >>> front_left, rear_left = profile.inputs[:, 0], profile.inputs[:, 2]
    >>> print(np.allclose(rear_left[58:], front_left[:-58]))
    True
    >>> print(round(front_left.std() / np.sqrt(road.variance()), 1))
    1.0
    """
    speed = check_speed("speed", speed)
    inputs, n, coefficients, lateral, delays = _realise(spectrum, positions, length, dx, 1, coherence, method,
                                                       n_harmonics, seed)
    r = inputs.shape[2]
    names = tuple(names) if names is not None else tuple(f"r{i + 1}" for i in range(r))
    if len(names) != r:
        raise InputError(f"names: expected {r} names, got {len(names)}")
    distance = np.arange(inputs.shape[1]) * dx
    return RoadProfile(distance, distance / speed, speed, names, np.ascontiguousarray(inputs[0]),
                       HarmonicTracks(n, coefficients[0], lateral), delays)
