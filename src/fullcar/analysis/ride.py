"""A random-road ride: one time simulation, its ISO 2631-1 metrics, and the files that record it.

:func:`ride` simulates a system (a Vehicle or a closed loop) on an ISO 8608
road (:func:`fullcar.analysis.timesim.simulate_road`) and evaluates the
accelerations ISO 2631-1 rates, those of the seat and the body (not the
wheels, the coordinates the model's ``CORNERS`` name as wheels):
translations (unit m/s²) with Wk, rotations (rad/s²) with We (seat-surface
weightings, the weighting chosen from the output's unit in the model's
metadata). It also reports each corner's suspension travel and tyre load
(RMS, peak, the smallest total load) and, given the car's limits, the
Gaussian probabilities of leaving the linear model
(:func:`fullcar.analysis.validity.gaussian_flags`). Without a seed it draws
one and records it, so the same road can be run again (passive and active
alike). The occupant is the first of the
model's ``SEATS`` (else the body the first corner carries, ``CORNERS``);
its vertical acceleration (z) and its carrier's roll (rx) and pitch (ry)
accelerations (``BODIES``) give the point vibration total value with the
seat-surface factors (:data:`fullcar.comfort.SEAT_SURFACE`). Which output is
a coordinate's acceleration is read off the matrices: its output row equals
the state-derivative row of the coordinate's velocity. :meth:`RideReport.write` writes
``ride.csv`` (time histories), ``ride.png`` and ``summary.json`` (strict
JSON) as one set (:func:`fullcar.files.atomic_directory`): a failure leaves the
old set.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from fullcar.comfort import SEAT_SURFACE, point_vibration_total_value, vibration_metrics
from fullcar.errors import InputError
from fullcar.files import atomic_directory, json_text
from fullcar.limits import static_element_forces
from fullcar.road.iso8608 import RoadSpectrum
from fullcar.validation import non_negative, positive, seed as check_seed

from .results import Result
from .timesim import TimeResponse, simulate_road

__all__ = ["RideReport", "ride", "WEIGHTING_BY_UNIT"]

#: Output unit → ISO 2631-1 weighting applied to it.
WEIGHTING_BY_UNIT = {"m/s^2": "Wk", "rad/s^2": "We"}


@dataclass
class RideReport(Result):
    """A simulated ride and its metrics.

    Attributes
    ----------
    response : TimeResponse
        The simulated time histories.
    metrics : dict
        Output name → ISO 2631-1 metrics (:class:`fullcar.comfort.VibrationMetrics` as a dict,
        plus the unweighted RMS), for every acceleration output.
    occupant : dict
        Axis ("z", "rx", "ry") → output used, and ``a_v``, the point vibration total value (m/s²).
    setup : dict
        What was simulated (model, road, speed, duration, sampling, the seed used, controller).
    corners : dict
        ``travel`` and ``tyre_load``: output name → statistics (m; N, with the static and smallest total
        load), and with limits ``validity`` (Gaussian probabilities); empty for a system with no corners.
    outputs : tuple of str
        The acceleration outputs evaluated (the keys of ``metrics``).
    units : tuple of str
        Their units; ``of(name)`` is the weighted RMS a_w, in the output's unit.
    labels : dict
        Output → a readable name from the model's metadata, for :meth:`figure`.

    Examples
    --------
    >>> from fullcar.analysis.ride import ride
    >>> from fullcar.road import RoadSpectrum
    >>> from fullcar.vehicle import Vehicle
    >>> report = ride(Vehicle("quarter2"), RoadSpectrum.from_class("C"), 20.0, 10.0, fs=200.0, seed=1)
    >>> print(sorted(report.summary()), report.setup["speed_m_s"], report.setup["fs_Hz"])
    ['metrics', 'occupant', 'setup', 'travel', 'tyre_load'] 20.0 200.0
    >>> print(report.outputs, report.of("z_s_ddot") == report.metrics["z_s_ddot"]["rms"])
    ('z_s_ddot',) True
    """

    response: TimeResponse
    metrics: dict
    setup: dict
    occupant: dict
    corners: dict = None
    #: Output → a readable name for plots ("seat acceleration", "wheel 1 (left front) acceleration").
    labels: dict = field(default_factory=dict, repr=False)

    axis = None
    quantity = "ISO 2631-1 weighted rms"

    @property
    def outputs(self) -> tuple[str, ...]:
        """The acceleration outputs evaluated."""
        return tuple(self.metrics)

    @property
    def units(self) -> tuple[str, ...]:
        """Their units."""
        return tuple(m["unit"] for m in self.metrics.values())

    def _data(self) -> np.ndarray:
        return np.array([m["rms"] for m in self.metrics.values()])

    def _columns(self) -> dict:
        """Every metric of every output: its unit, weighting, a_w, MTVV, VDV, … ."""
        keys = next(iter(self.metrics.values()), {"unit": ""})
        return {key: [m[key] for m in self.metrics.values()] for key in keys}

    def summary(self) -> dict:
        """The JSON summary: setup, metrics, and actuator force statistics (N) for a closed loop.

        Returns
        -------
        dict
            Keys ``setup``, ``occupant``, ``metrics``, ``travel``, ``tyre_load`` (and ``validity`` with limits)
            and, for a closed loop, ``forces``.
        """
        out = {"setup": self.setup, "occupant": self.occupant, "metrics": self.metrics, **(self.corners or {})}
        if self.response.forces is not None:
            forces = self.response.forces[0]
            out["forces"] = {"rms_N": np.sqrt(np.mean(forces**2, axis=0)).tolist(),
                             "max_abs_N": np.abs(forces).max(axis=0).tolist(),
                             "saturated_fraction": self.response.saturated}
        return out

    def write(self, directory: str | Path) -> list[Path]:
        """Write ride.csv, ride.png and summary.json into ``directory`` (created) as one set; returns the paths.

        The three files are written to a staging folder inside ``directory`` and
        moved in together (:func:`fullcar.files.atomic_directory`): a failure or
        an interrupt at any point leaves the old set, never a new ``ride.csv``
        beside an old ``ride.png``.

        Parameters
        ----------
        directory : str or os.PathLike
            The output folder, created if missing.

        Returns
        -------
        list of pathlib.Path
            The three files written.
        """
        names = ["ride.csv", "ride.png", "summary.json"]
        with atomic_directory(directory, flag="directory") as staging:
            with open(staging / names[0], "w", encoding="utf-8", newline="") as handle:
                self.response.to_pandas(0).to_csv(handle, float_format="%.9e")
            self.figure().savefig(staging / names[1], format="png", dpi=200)
            (staging / names[2]).write_text(json_text(self.summary(), what="summary.json"), encoding="utf-8")
        return [Path(directory) / name for name in names]


    def figure(self, window: float = 5.0):
        """ride.png: per output, a ``window``-s excerpt (left) and the 1 s running RMS over the ride (right).

        A long random record drawn whole is a solid block; the excerpt shows the
        signal, the running RMS how steady it is, the dashed line its RMS over
        the evaluated record. Names are readable (:attr:`labels`), units SI.

        Parameters
        ----------
        window : float
            Length of the excerpt, s, from the start of the evaluated record.

        Returns
        -------
        matplotlib.figure.Figure
            Made without pyplot (no backend is chosen).

        Examples
        --------
        >>> from fullcar.analysis.ride import ride
        >>> from fullcar.road import RoadSpectrum
        >>> from fullcar.vehicle import Vehicle
        >>> report = ride(Vehicle("quarter2"), RoadSpectrum.from_class("C"), 20.0, 10.0, fs=200.0, seed=1)
        >>> fig = report.figure()
        >>> fig.axes[0].get_title(loc="left"), fig.axes[0].get_ylabel()
        ('body heave acceleration', '[m/s^2]')
        """
        from matplotlib.figure import Figure

        names = list(self.metrics) or list(self.response.outputs)
        t = self.response.time
        skip = float(self.setup.get("skip_s", 0.0) or 0.0)
        fs = 1.0 / float(t[1] - t[0]) if t.size > 1 else 1.0
        height = 1.2 + 1.3 * len(names)
        fig = Figure(figsize=(7.0, height))
        axes = fig.subplots(len(names), 2, squeeze=False, sharex="col")
        fig.subplots_adjust(left=0.1, right=0.98, bottom=0.6 / height, top=1 - 0.75 / height, wspace=0.25,
                            hspace=0.6)
        keep = t >= skip
        excerpt = keep & (t <= skip + window)
        n = max(1, int(round(fs)))
        for row, name in zip(axes, names):
            y = self.response.of(name)[0]
            unit = self.metrics.get(name, {}).get("unit") or self.response.units[self.response.outputs.index(name)]
            row[0].plot(t[excerpt], y[excerpt], lw=0.8, color="C0")
            running = np.sqrt(np.convolve(y[keep] ** 2, np.ones(n) / n, mode="valid"))
            row[1].plot(t[keep][n - 1:], running, lw=0.8, color="C0")
            row[1].axhline(float(np.sqrt(np.mean(y[keep] ** 2))), color="black", ls="--", lw=0.8)
            row[0].set_ylabel(f"[{unit}]", fontsize=8)
            row[0].set_title(self.labels.get(name, name), loc="left", fontsize=8)
            for ax in row:
                ax.tick_params(labelsize=8)
                ax.grid(True, lw=0.3)
        axes[0, 0].set_title(f"first {window:g} s", loc="right", fontsize=8)
        axes[0, 1].set_title("1 s running RMS; dashed: RMS of the ride", fontsize=8)
        for ax in axes[-1]:
            ax.set_xlabel("time [s]", fontsize=9)
        fig.suptitle(f"ride: G_d(n0) = {self.setup.get('gd0_m3', 0):.3g} m³, {self.setup.get('speed_m_s', 0):g} m/s, "
                     f"{self.setup.get('duration_s', 0):g} s", fontsize=9)
        return fig


def _readable(system, names) -> dict:
    """Output → "<body> <motion> acceleration" from the plant's metadata (BODIES, SEATS, DESCRIPTIONS)."""
    module = getattr(getattr(system, "plant", None), "module", None)
    if module is None:
        return {}
    seats = {seat["body"] for seat in getattr(module, "SEATS", ())}
    carried = {corner["body"] for corner in getattr(module, "CORNERS", ())}
    by_coordinate = {}
    for body, roles in module.BODIES.items():
        for role in ("heave", "roll", "pitch"):
            if roles.get(role):
                if body in seats:
                    what = "seat"
                elif body in carried:
                    what = f"body {role}"
                else:
                    what = module.DESCRIPTIONS.get(roles["mass"], body).split(", ")[-1]
                by_coordinate[roles[role]] = f"{what} acceleration"
    return {name: by_coordinate.get(name.removesuffix("_ddot"), name) for name in names}


def ride(system, spectrum: RoadSpectrum, speed: float, duration: float, *, fs: float = 500.0,
         seed: int | None = None, coherence: str = "isotropic", hold: str = "foh", label: str = "",
         skip: float = 0.0, added=None, limits=None) -> RideReport:
    """Simulate ``system`` for ``duration`` s at ``speed`` m/s on ``spectrum`` and evaluate ISO 2631-1 metrics.

    ``skip`` (s): the metrics leave out the first seconds (the start from rest).

    Parameters
    ----------
    system : Vehicle or ClosedLoop
        The road-driven system; its acceleration outputs are evaluated.
    spectrum : RoadSpectrum
        The PSD of each track.
    speed : float
        Forward speed, m/s.
    duration : float
        Ride length, s.
    fs : float, optional
        Sampling rate, Hz.
    seed : int, optional
        Seed of the road phases (>= 0); default one drawn afresh, recorded in ``setup``.
    coherence : {"isotropic", "none", "identical"}, optional
        Coherency between tracks.
    hold : {"foh", "zoh"}, optional
        How the road moves between samples.
    label : str, optional
        What to call the system in ``setup``; default its ``repr``.
    skip : float, optional
        Seconds left out of the metrics at the start, s.
    added : callable, optional
        ``added(time, names)`` → (N, len(names)) signals added to the
        simulated outputs before the metrics: a loop's response to something
        the road does not drive (an output feedback's sensor noise,
        :func:`fullcar.design.estimation_cost.sensor_noise`).
    limits : Limits, optional
        The car's limits (:mod:`fullcar.limits`): adds the Gaussian validity flags.

    Returns
    -------
    RideReport
        The time response, per-output ISO 2631-1 metrics and the occupant's
        point vibration total value.

    Examples
    --------
    The quarter car's occupant is its body (no seat in the model): a_v is the
    Wk-weighted RMS of the body's vertical acceleration, below its unweighted RMS:

    >>> from fullcar.analysis.ride import ride
    >>> from fullcar.road import RoadSpectrum
    >>> from fullcar.vehicle import Vehicle
    >>> report = ride(Vehicle("quarter2"), RoadSpectrum.from_class("C"), 20.0, 10.0, fs=200.0, seed=1, skip=1.0)
    >>> body = report.metrics["z_s_ddot"]
    >>> print(list(report.metrics), report.occupant["z"], body["weighting"])
    ['z_s_ddot'] z_s_ddot Wk
    >>> print(report.occupant["a_v"] == body["rms"], f"{body['rms']:.2f} < {body['unweighted_rms']:.2f} m/s^2")
    True 0.61 < 0.82 m/s^2
    """
    if non_negative("skip", skip, "s") >= positive("duration", duration, "s"):
        raise InputError(f"skip: must be shorter than the ride's duration ({duration:g} s), got {skip:g} s")
    seed = check_seed("seed", seed)
    if seed is None:
        seed = int(np.random.SeedSequence().generate_state(1)[0])
    names = _rated(system)
    travel, loads = _corner_outputs(system)
    simulated = names + travel + loads
    response = simulate_road(system, spectrum, speed, duration, simulated, fs=fs, seed=seed,
                             coherence=coherence, hold=hold)
    if added is not None:
        response.values[...] += added(response.time, simulated)[None]
    keep = response.time >= skip
    metrics = {}
    for name in names:
        x = response.of(name)[0, keep]
        m = vibration_metrics(x, fs, WEIGHTING_BY_UNIT[system.unit(name)]).to_dict()
        metrics[name] = {"unit": system.unit(name), **m, "unweighted_rms": float(np.sqrt(np.mean(x**2)))}
    occupant = _occupant(system, metrics)
    setup = {"system": label or repr(system), "gd0_m3": spectrum.gd0, "waviness": spectrum.waviness,
             "band_cycles_per_m": list(spectrum.band), "speed_m_s": speed, "duration_s": duration,
             "fs_Hz": fs, "seed": seed, "coherence": coherence, "hold": hold, "skip_s": skip}
    return RideReport(response, metrics, setup, occupant, _corners(system, response, keep, travel, loads, limits),
                      _readable(system, names))


def _rated(system) -> list[str]:
    """The acceleration outputs ISO 2631-1 rates: every one but the wheels' (``CORNERS``)."""
    names = [n for n in system.road_matrices("all").outputs if system.unit(n) in WEIGHTING_BY_UNIT]
    vehicle = system.plant
    if vehicle is None:
        return names
    wheels = {_acceleration_outputs(vehicle).get(c["wheel"]) for c in vehicle.module.CORNERS}
    return [n for n in names if n not in wheels]


def _corner_outputs(system) -> tuple[list[str], list[str]]:
    """Each corner's ``<suspension>_travel`` and ``<tyre>_load`` outputs (those the model builds)."""
    vehicle = system.plant
    if vehicle is None:
        return [], []
    known = set(system.road_matrices("all").outputs)
    corners = vehicle.module.CORNERS
    travel = [f"{c['suspension']}_travel" for c in corners if f"{c['suspension']}_travel" in known]
    loads = [f"{c['tyre']}_load" for c in corners if f"{c['tyre']}_load" in known]
    return travel, loads


def _corners(system, response, keep, travel, loads, limits) -> dict:
    """Travel and tyre-load statistics, and with limits the Gaussian validity flags."""
    from .validity import gaussian_flags

    if not travel and not loads:
        return {}
    vehicle = system.plant
    module = vehicle.module
    static = static_element_forces(vehicle)
    n0 = [float(static[module.ELEMENTS.index(c["tyre"])]) for c in module.CORNERS]
    out = {"travel": {}, "tyre_load": {}}
    for name in travel:
        x = response.of(name)[0, keep]
        out["travel"][name] = {"rms_m": float(np.sqrt(np.mean(x**2))), "peak_m": float(np.abs(x).max())}
    for name, static_load in zip(loads, n0):
        x = response.of(name)[0, keep]
        out["tyre_load"][name] = {"rms_N": float(np.sqrt(np.mean(x**2))), "static_N": static_load,
                                  "min_total_N": float(static_load + x.min())}
    if limits is not None and len(travel) == len(loads) == len(limits.corners):
        rms = [[out["travel"][n]["rms_m"] for n in travel], [out["tyre_load"][n]["rms_N"] for n in loads]]
        out["validity"] = gaussian_flags(limits, n0, *rms)
    return out


def _acceleration_outputs(vehicle) -> dict[str, str]:
    """Coordinate → the output that is its acceleration (its row equals the velocity state's derivative)."""
    A, B, G = vehicle.state_space()
    names, C, D, D_road = vehicle.output_rows("all")
    n = len(vehicle.coordinates)
    block = np.hstack([C, D, D_road])
    found = {}
    for i, coordinate in enumerate(vehicle.coordinates):
        row = np.concatenate([A[n + i], B[n + i], G[n + i]])
        match = np.flatnonzero(np.abs(block - row).max(axis=1) <= 1e-12 * max(np.abs(row).max(), 1e-300))
        if match.size:
            found[coordinate] = names[int(match[0])]
    return found


def _occupant(system, metrics: dict) -> dict:
    """The occupant's axes and point vibration total value (see the module doc); {} without a seat or a corner.

    The axes come from the metadata of the system's plant (fullcar.loop.RoadSystem); a system built on no
    model has no occupant.
    """
    vehicle = system.plant
    if vehicle is None:
        return {}
    seats, corners, bodies = vehicle.module.SEATS, vehicle.module.CORNERS, vehicle.module.BODIES
    if not seats and not corners:
        return {}
    carrier = seats[0]["carrier"] if seats else corners[0]["body"]
    vertical = seats[0]["coordinate"] if seats else bodies[carrier]["heave"]
    accelerations = _acceleration_outputs(vehicle)
    axes = {"z": vertical, "rx": bodies[carrier]["roll"], "ry": bodies[carrier]["pitch"]}
    chosen = {axis: accelerations.get(c) for axis, c in axes.items() if c is not None}
    chosen = {axis: name for axis, name in chosen.items() if name in metrics}
    a_v = point_vibration_total_value({axis: metrics[name]["rms"] for axis, name in chosen.items()})
    return {**chosen, "a_v": a_v, "a_v_unit": "m/s^2", "factors": {a: SEAT_SURFACE[a][1] for a in chosen}}

