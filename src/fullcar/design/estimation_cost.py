"""What estimation costs: full-state LQ against LQG with a sensor set, continuous and at a sample rate.

Two evaluations, each exact for its road model:

* :func:`ride_measures`, spectral: the road's PSD through the loop
  (:func:`fullcar.analysis.road_response`, isotropic coherence and the exact
  wheelbase delay) plus the sensor noise's (:func:`noise_psd`), on the
  evaluation band of :func:`fullcar.design.evaluate.evaluate`; gives the
  ISO 2631 weighted a_w.
* :func:`estimation_cost`, covariance: the same white-noise road model (rates
  low-passed at ``rate_cutoff``) for LQ (:func:`fullcar.analysis.covariance_rms`),
  continuous LQG and the sampled-data loop (:mod:`fullcar.design.discrete`),
  so the three cases are compared like for like, per scheme.

The signals are read from the plant's metadata: the seat's acceleration
(or the sprung body's heave acceleration when there is no seat), the body's
pitch acceleration, every suspension travel and tyre load.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from fullcar.errors import InputError

__all__ = ["noise_psd", "ride_measures", "estimation_cost", "write_estimation_cost", "ride_signals", "sensor_noise"]


def ride_signals(plant) -> dict:
    """The evaluation signals of ``plant`` by role, from its metadata.

    Parameters
    ----------
    plant : Vehicle
        The car.

    Returns
    -------
    dict
        ``comfort`` (seat or body heave acceleration), ``pitch`` (or None),
        ``travel`` and ``loads`` (lists) and ``static`` (static tyre loads, N).

    Examples
    --------
    >>> from fullcar.design.estimation_cost import ride_signals
    >>> from fullcar.vehicle import Vehicle
    >>> signals = ride_signals(Vehicle("full8"))
    >>> signals["comfort"], signals["pitch"], signals["travel"][0]
    ('y8_ddot', 'y7_ddot', 'suspension1_travel')
    """
    from .evaluate import static_tyre_loads, structure

    module = plant.module
    st = structure(plant)
    wheels = {c["wheel_body"] for c in getattr(module, "CORNERS", ())}
    seats = {s["body"] for s in getattr(module, "SEATS", ())}
    sprung = [b for b in module.BODIES if b not in wheels and b not in seats]
    body = module.BODIES[sprung[0]] if sprung else None
    comfort = (f"{module.COORDINATES[st.seats[0]]}_ddot" if st.seats
               else f"{body['heave']}_ddot" if body else f"{module.COORDINATES[st.body[0]]}_ddot")
    pitch = f"{body['pitch']}_ddot" if body and body.get("pitch") else None
    return {"comfort": comfort, "pitch": pitch,
            "travel": [f"{module.ELEMENTS[e]}_travel" for e in st.suspensions],
            "loads": [f"{module.ELEMENTS[e]}_load" for e in st.tyres], "static": static_tyre_loads(plant)}


def noise_psd(loop, outputs, f) -> np.ndarray:
    """One-sided PSD of ``outputs`` of an output-feedback loop from its sensors' noise, unit²/Hz.

    Parameters
    ----------
    loop : ClosedLoop
        Made by :meth:`~fullcar.design.estimation.OutputFeedback.close`.
    outputs : sequence of str
        The loop's outputs.
    f : array_like
        Frequencies, Hz.

    Returns
    -------
    ndarray, shape (F, len(outputs))
        Σ_j |H_ij(i2πf)|² S_j with H the noise-to-output response.

    Examples
    --------
    >>> import numpy as np
    >>> from fullcar.design import lqg
    >>> from fullcar.design.estimation_cost import noise_psd
    >>> from fullcar.vehicle import Vehicle
    >>> loop = lqg(Vehicle("full7"), "li-chen", "production").close()
    >>> noise_psd(loop, ["y5_ddot"], [1.0, 10.0]).shape
    (2, 1)
    """
    controller = loop.controller
    parts = loop.loop_matrices(list(outputs))
    A = parts.A - parts.B @ parts.K
    C = parts.C - parts.D_u @ parts.K
    B_v = controller.noise_input(loop)
    s = 2j * np.pi * np.asarray(f, dtype=float)
    n = A.shape[0]
    X = np.linalg.solve(s[:, None, None] * np.eye(n) - A, np.broadcast_to(B_v, (s.size,) + B_v.shape))
    H = np.einsum("pz,fzj->fpj", C, X)
    return np.einsum("fpj,j->fp", np.abs(H) ** 2, controller.noise_psd())


def ride_measures(system, *, spectrum=None, speed: float = 20.0, f=None) -> dict:
    """Comfort, pitch, travel and road holding of a car or loop on a random road, sensor noise included.

    Parameters
    ----------
    system : Vehicle or ClosedLoop
        A passive car, an LQ loop or an output-feedback loop.
    spectrum : RoadSpectrum, optional
        Default ISO 8608 class C.
    speed : float
        m/s.
    f : array_like, optional
        Hz; default the band of :func:`fullcar.design.evaluate.evaluate`.

    Returns
    -------
    dict
        ``comfort [m/s^2]`` (ISO 2631 Wk-weighted a_w of the comfort signal),
        ``comfort rms [m/s^2]``, ``pitch rms [rad/s^2]``, ``travel rms max [m]``,
        ``tyre load rms / static max [-]``, and for an output-feedback loop
        ``noise share of comfort [-]`` (of the variance).

    Examples
    --------
    >>> from fullcar.design.estimation_cost import ride_measures
    >>> from fullcar.vehicle import Vehicle
    >>> round(ride_measures(Vehicle("full7"))["comfort [m/s^2]"], 3)  # the body's heave, Wk-weighted
    0.414
    """
    from fullcar.analysis import road_response
    from fullcar.comfort import weighted_rms
    from fullcar.road import RoadSpectrum

    spectrum = RoadSpectrum.from_class("C") if spectrum is None else spectrum
    if f is None:
        low, high = spectrum.band[0] * speed, min(50.0, spectrum.band[1] * speed)
        f = np.logspace(math.log10(low), math.log10(high), 1200)
    f = np.asarray(f, dtype=float)
    plant = system.plant
    sig = ride_signals(plant)
    names = [sig["comfort"]] + ([sig["pitch"]] if sig["pitch"] else []) + sig["travel"] + sig["loads"]
    psd = road_response(system, spectrum, speed, f, names, coherence="isotropic", front_rear="delay")
    spectra = np.column_stack([psd.of(n) for n in names])
    noisy = getattr(getattr(system, "controller", None), "noise_input", None) is not None
    road_only = spectra.copy()
    if noisy:
        spectra = spectra + noise_psd(system, names, f)
    rms = dict(zip(names, np.sqrt(np.trapezoid(spectra, f, axis=0))))
    out = {"comfort [m/s^2]": weighted_rms(f, spectra[:, 0], "Wk"), "comfort rms [m/s^2]": float(rms[sig["comfort"]])}
    if sig["pitch"]:
        out["pitch rms [rad/s^2]"] = float(rms[sig["pitch"]])
    out["travel rms max [m]"] = float(max(rms[n] for n in sig["travel"]))
    out["tyre load rms / static max [-]"] = float(max(rms[n] / s for n, s in zip(sig["loads"], sig["static"])))
    if noisy:
        total = np.trapezoid(spectra[:, 0], f)
        out["noise share of comfort [-]"] = float((total - np.trapezoid(road_only[:, 0], f)) / total)
    return out


def estimation_cost(vehicle, schemes=("li-chen", "balanced"), sensors="production", *, plant=None,
                    rate: float = 1000.0, spectrum=None, speed: float = 20.0, rate_cutoff: float = 50.0) -> list[dict]:
    """Per scheme: full-state LQ, LQG with ``sensors`` and that LQG at ``rate`` Hz, on one road model.

    The function the paper's control-law section can call: one row per
    scheme and case, the covariance RMS of the ride signals (see the module
    docstring) and their ratio to the full-state LQ's.

    Parameters
    ----------
    vehicle : Vehicle
        The design model.
    schemes : sequence of str or Scheme
        The schemes.
    sensors : str or SensorSet
        The sensor set of the LQG cases.
    plant : Vehicle, optional
        Default the design model.
    rate : float
        Sample rate of the discrete case, Hz.
    spectrum : RoadSpectrum, optional
        Default ISO 8608 class C.
    speed : float
        m/s.
    rate_cutoff : float
        Hz: first-order low-pass of the road rates of the covariance road model.

    Returns
    -------
    list of dict
        Keys ``scheme``, ``case``, then ``<signal> rms [unit]``, ``... / LQ [-]``
        and ``sigma_min(I+L) [-]`` at the plant input (NaN for the sampled loop).

    Examples
    --------
    >>> from fullcar.design.estimation_cost import estimation_cost
    >>> from fullcar.vehicle import Vehicle
    >>> rows = estimation_cost(Vehicle("full7"), ["li-chen"])
    >>> [row["case"] for row in rows]
    ['full-state LQ', 'LQG (production)', 'LQG (production) at 1000 Hz']
    """
    from fullcar.analysis import covariance_rms
    from fullcar.road import RoadSpectrum

    from .discrete import continuous_covariance, discretise, sampled_covariance
    from .evaluate import margins
    from .estimation import input_margins
    from .synthesis import lqg

    spectrum = RoadSpectrum.from_class("C") if spectrum is None else spectrum
    plant = plant or vehicle
    sig = ride_signals(plant)
    names = [sig["comfort"]] + ([sig["pitch"]] if sig["pitch"] else []) + sig["travel"] + sig["loads"]
    rows = []
    for scheme in schemes:
        controller = lqg(vehicle, scheme, sensors, speed=speed)
        lq = controller.lq  # the full-state design the LQG was built on: the same gain, not designed again
        label = controller.sensors.name
        cases = {"full-state LQ": covariance_rms(lq.close(plant), spectrum, speed, names,
                                                 rate_cutoff=rate_cutoff).rms(),
                 f"LQG ({label})": continuous_covariance(controller, plant, names, spectrum=spectrum, speed=speed,
                                                         rate_cutoff=rate_cutoff),
                 f"LQG ({label}) at {rate:g} Hz": sampled_covariance(discretise(controller, rate), plant, names,
                                                                    spectrum=spectrum, speed=speed,
                                                                    rate_cutoff=rate_cutoff)}
        alpha = {"full-state LQ": margins(lq.close(plant))["sigma_min"],
                 f"LQG ({label})": input_margins(controller.close(plant))["sigma_min"]}
        base = None
        for case, rms in cases.items():
            values = {"comfort rms [m/s^2]": float(rms[sig["comfort"]])}
            if sig["pitch"]:
                values["pitch rms [rad/s^2]"] = float(rms[sig["pitch"]])
            values["travel rms max [m]"] = float(max(rms[n] for n in sig["travel"]))
            values["tyre load rms / static max [-]"] = float(max(rms[n] / s for n, s in zip(sig["loads"], sig["static"])))
            base = base or values
            row = {"scheme": getattr(scheme, "name", scheme), "case": case, **values}
            row.update({f"{k.split(' [')[0]} / LQ [-]": v / base[k] for k, v in values.items()})
            # The sampled loop's margins are not those of an LTI loop: not stated.
            row["sigma_min(I+L) [-]"] = alpha.get(case, math.nan)
            rows.append(row)
    return rows


def sensor_noise(loop, seed: int | None = None):
    """A realisation of ``loop``'s response to its sensors' noise, for :func:`fullcar.analysis.ride.ride`'s ``added``.

    Each sensor's noise is white of one-sided PSD S up to the Nyquist
    frequency of the time grid: a sequence of variance S·fs/2 held over each
    sample, passed through the loop exactly (zero-order hold).

    Parameters
    ----------
    loop : ClosedLoop
        An output-feedback loop (:meth:`~fullcar.design.estimation.OutputFeedback.close`) without a force
        limit: the noise response is superposed on the road's, exact for a linear loop only.
    seed : int, optional
        Seed of the noise (independent of the road's).

    Returns
    -------
    callable
        ``f(time, names)`` → (N, len(names)), the outputs' noise response.

    Raises
    ------
    InputError
        The controller has a force limit (its saturation would not act on the noise).

    Examples
    --------
    >>> import numpy as np
    >>> from fullcar.design import lqg
    >>> from fullcar.design.estimation_cost import sensor_noise
    >>> from fullcar.vehicle import Vehicle
    >>> loop = lqg(Vehicle("full7"), "li-chen", "production").close()
    >>> sensor_noise(loop, seed=1)(np.arange(0.0, 1.0, 0.002), ["suspension1_travel"]).shape
    (500, 1)
    """
    from scipy import linalg

    controller = loop.controller
    if controller.force_limit > 0:
        # The noise response is added to the road's, which is exact by superposition for a linear loop only.
        raise InputError(f"controller: {controller.label} saturates its commands at {controller.force_limit:g} N, and "
                         "the sensor noise's response is added after the simulation, outside that saturation: give "
                         "the controller force_limit_N = 0 (a linear loop) to simulate it with its sensor noise")

    def realise(time, names):
        time = np.asarray(time, dtype=float)
        dt = float(time[1] - time[0])
        parts = loop.loop_matrices(list(names))
        A = parts.A - parts.B @ parts.K
        C = parts.C - parts.D_u @ parts.K
        B_v = controller.noise_input(loop)
        n, ny = B_v.shape
        M = np.zeros((n + ny, n + ny))
        M[:n, :n], M[:n, n:] = A * dt, B_v * dt
        E = linalg.expm(M)
        Phi, Gam = E[:n, :n], E[:n, n:]
        rng = np.random.default_rng(np.random.SeedSequence(seed).spawn(2)[1] if seed is not None else None)
        v = rng.standard_normal((time.size, ny)) * np.sqrt(controller.noise_psd() / (2 * dt))
        x = np.zeros(n)
        out = np.empty((time.size, len(names)))
        for k in range(time.size):
            out[k] = C @ x
            x = Phi @ x + Gam @ v[k]
        return out

    return realise


def write_estimation_cost(rows: list[dict], path) -> Path:
    """Write :func:`estimation_cost`'s rows as CSV (six significant digits); returns the path.

    Parameters
    ----------
    rows : list of dict
        The rows.
    path : str or Path
        The file (replaced as a whole).

    Returns
    -------
    Path
        ``path``.

    Examples
    --------
    >>> from fullcar.design.estimation_cost import write_estimation_cost
    >>> print(write_estimation_cost([{"scheme": "s", "case": "LQ", "comfort rms [m/s^2]": 0.36066732}],
    ...                             "cost.csv").read_text(), end="")
    scheme,case,comfort rms [m/s^2]
    s,LQ,0.360667
    """
    import csv

    from fullcar.files import atomic_file

    path = Path(path)
    with atomic_file(path, "w", flag="-o", newline="") as handle:
        writer = csv.DictWriter(handle, fieldnames=list(rows[0]), lineterminator="\n")
        writer.writeheader()
        for row in rows:
            writer.writerow({k: (f"{v:.6g}" if isinstance(v, float) else v) for k, v in row.items()})
    return path
