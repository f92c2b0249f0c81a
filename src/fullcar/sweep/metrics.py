"""Sweep metrics beyond stationary RMS: ISO 2631-1 weighted RMS, expected peaks and closed-loop margins.

A spec's ``metrics`` list holds output names (their stationary RMS, as
before) and tables, one metric each (SI units)::

    metrics = [
      "y8_ddot",                                        # RMS: "y8_ddot rms [m/s^2]"
      {weighted = "y8_ddot", weighting = "Wk"},         # ISO 2631-1 a_w: "y8_ddot a_w Wk [m/s^2]"
      {peak = "suspension1_travel", duration = 60.0},   # expected largest |y| in 60 s: "... peak 60 s [m]"
      {peak = "tyre1_deflection", sigma = 3.0},         # 3 σ: "tyre1_deflection peak 3 sigma [m]"
      {margin = "sigma_min"},                           # min_f σ_min(I + L): "sigma_min(I+L) [-]"
      {exceed = "suspension1_travel", level = -0.08},   # share of time below: "P(suspension1_travel < -0.08) [-]"
    ]

All are exact for the sweep's road model, the one :func:`~fullcar.analysis.covariance.covariance_rms`
uses (ISO 8608 road, isotropic coherence, Padé wheelbase delay):

* **weighted**: a_w = (∫|W(i2πf)|² S_y(f) df)^½ with the weighting of
  :mod:`fullcar.comfort` (default Wk for m/s², We for rad/s²), from the
  stationary covariance of the system in series with a state-space
  realisation of W (:func:`weighting_system`): no frequency grid, no band
  limit. The weighting's low-pass makes a_w finite even where the RMS is not
  (wheel accelerations under tyre damping).
* **peak**: with ``duration`` T, the expected largest |y| over T of the
  stationary Gaussian response (Davenport's peak factor on Rice's crossing
  rate, :func:`davenport_peak`): σ_y (√(2 ln N) + γ/√(2 ln N)), N = 2ν₀T,
  ν₀ = σ_ẏ/(2π σ_y). It needs a finite σ_ẏ: an output whose rate has a white
  part (body accelerations when the tyres have damping, on a road whose rate
  is white) fails with a message asking for ``rate_cutoff``; so does N < e.
  With ``sigma`` k: k σ_y.
* **exceed**: the validity flag of a linear result (:mod:`fullcar.limits`): the share of time
  the stationary Gaussian output passes ``level`` (in its unit; below a negative level, above a
  positive one), ½ erfc(|level| / (σ√2)): a travel against a stop's clearance, a dynamic tyre
  load against minus the static load (lift-off), a command against the actuator's limit.
* **margin**: at the plant input, from :func:`fullcar.design.evaluate.margins`
  (``sigma_min``, ``gain_low``, ``gain_high``, ``phase``). A passive car has
  no loop (L = 0): σ_min(I + L) = 1 and no gain or phase change of its absent
  actuators can destabilise it, so its margins are gain [0, ∞] and phase
  180°, never NaN.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

__all__ = ["KINDS", "MARGINS", "Metric", "parse_metrics", "weighting_system", "davenport_peak",
           "spec_metrics", "stationary_metrics", "margin_metrics", "case_metrics", "batch_metrics", "EULER_GAMMA"]

KINDS = ("rms", "weighted", "peak", "margin", "exceed")
#: Margin name → (column, the passive car's value, larger is better).
MARGINS = {"sigma_min": ("sigma_min(I+L) [-]", 1.0, True),
           "gain_low": ("gain margin low [-]", 0.0, False),
           "gain_high": ("gain margin high [-]", math.inf, True),
           "phase": ("phase margin [deg]", 180.0, True)}
#: Output unit → the ISO 2631-1 weighting a ``weighted`` metric takes by default.
DEFAULT_WEIGHTING = {"m/s^2": "Wk", "rad/s^2": "We"}
#: Weightings of rotational accelerations; the others weigh translations.
_ROTATIONAL = ("We",)
EULER_GAMMA = 0.5772156649015329
#: Davenport's factor is asymptotic in the number of crossings N; below e (√(2 ln N) < √2) it is refused.
MIN_CROSSINGS = math.e
_KEYS = {"rms": {"rms"}, "weighted": {"weighted", "weighting"}, "peak": {"peak", "duration", "sigma"},
         "margin": {"margin"}, "exceed": {"exceed", "level"}}


@dataclass(frozen=True)
class Metric:
    """One metric of a sweep (see the module docstring).

    Attributes
    ----------
    kind : {"rms", "weighted", "peak", "margin", "exceed"}
    output : str
        The output or state measured ("" for a margin).
    weighting : str
        ISO 2631-1 weighting of a ``weighted`` metric, else "".
    duration : float
        s, the exposure of a Davenport ``peak``, else 0.
    sigma : float
        The multiple of σ of a k-sigma ``peak``, else 0.
    margin : str
        One of :data:`MARGINS` for a ``margin``, else "".
    level : float
        The level of an ``exceed``, in the output's unit, else 0.

    Examples
    --------
    >>> Metric.from_data({"kind": "peak", "output": "y8_ddot", "duration": 60.0, "sigma": 0.0}).column("m/s^2")
    'y8_ddot peak 60 s [m/s^2]'
    """

    kind: str
    output: str = ""
    weighting: str = ""
    duration: float = 0.0
    sigma: float = 0.0
    margin: str = ""
    level: float = 0.0

    @classmethod
    def from_data(cls, data) -> Metric:
        """The metric of a normalised spec entry: an output name (RMS) or a table from :func:`parse_metrics`.

        Parameters
        ----------
        data : str or dict
            An entry of the normalised spec's ``metrics`` or ``extra_metrics``.

        Returns
        -------
        Metric

        Examples
        --------
        >>> Metric.from_data("y8_ddot").kind
        'rms'
        """
        if isinstance(data, str):
            return cls("rms", data)
        return cls(**data)

    def column(self, unit: str) -> str:
        """The results column: what, and its SI unit.

        Parameters
        ----------
        unit : str
            The unit of the measured output (ignored for margins).

        Returns
        -------
        str

        Examples
        --------
        >>> Metric("weighted", "y8_ddot", weighting="Wk").column("m/s^2")
        'y8_ddot a_w Wk [m/s^2]'
        """
        if self.kind == "rms":
            return f"{self.output} rms [{unit}]"
        if self.kind == "weighted":
            return f"{self.output} a_w {self.weighting} [{unit}]"
        if self.kind == "peak":
            what = f"{self.duration:g} s" if self.duration else f"{self.sigma:g} sigma"
            return f"{self.output} peak {what} [{unit}]"
        if self.kind == "exceed":
            return f"P({self.output} {'<' if self.level < 0 else '>'} {self.level:g}) [-]"
        return MARGINS[self.margin][0]

    @property
    def larger_is_better(self) -> bool:
        """True for the margins that a design wants large (the Pareto front maximises them)."""
        return self.kind == "margin" and MARGINS[self.margin][2]


def spec_metrics(spec: dict) -> list[Metric]:
    """Every metric of a normalised spec, in the order of its columns: the RMS ones, then the tables.

    Parameters
    ----------
    spec : dict
        The normalised spec (:attr:`fullcar.sweep.SweepSpec.data`).

    Returns
    -------
    list of Metric

    Examples
    --------
    >>> from fullcar.sweep import parse_spec
    >>> spec = parse_spec({"model": "quarter2", "metrics": [{"margin": "phase"}, "tyre_deflection"]})
    >>> [m.kind for m in spec_metrics(spec.data)]
    ['rms', 'margin']
    """
    return [Metric.from_data(m) for m in list(spec["metrics"]) + list(spec.get("extra_metrics", []))]


def _positive(where: str, value, problems: list[str]) -> float:
    ok = isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value) and value > 0
    if not ok:
        problems.append(f"{where}: expected a positive finite number, got {value!r}")
        return 0.0
    return float(value)


def _one(index: int, entry, module, problems: list[str]):
    """The normalised form of one ``metrics`` entry (a name, or a table with its kind's keys), or None."""
    from fullcar.comfort import WEIGHTINGS

    where = f"metrics[{index}]"
    if isinstance(entry, str):
        entry = {"rms": entry}
    if not isinstance(entry, dict):
        problems.append(f"{where}: expected an output name or a table, got {entry!r}"[:300])
        return None
    kinds = [k for k in KINDS if k in entry]
    if len(kinds) != 1:
        problems.append(f"{where}: a metric table names exactly one of {', '.join(KINDS)}, got keys "
                        f"{sorted(entry)}")
        return None
    kind = kinds[0]
    for key in sorted(set(entry) - _KEYS[kind]):
        problems.append(f"{where}.{key}: unknown key of a {kind} metric (allowed: {', '.join(sorted(_KEYS[kind]))})")
    if kind == "margin":
        name = entry["margin"]
        if not isinstance(name, str) or name not in MARGINS:
            problems.append(f"{where}.margin: must be one of {', '.join(MARGINS)}, got {name!r}")
            return None
        return {"kind": "margin", "margin": name}
    output = entry[kind]
    known = list(module.OUTPUTS) + list(module.STATES) if module is not None else None
    if not isinstance(output, str) or (known is not None and output not in known):
        model = module.MODEL if module is not None else "the model"
        problems.append(f"{where}: {output!r} is not an output or state of {model}"
                        + (f" (outputs: {', '.join(module.OUTPUTS)})" if module is not None else ""))
        return None
    if kind == "rms":
        return output
    if kind == "exceed":
        level = entry.get("level")
        if isinstance(level, bool) or not isinstance(level, (int, float)) or not math.isfinite(level) or level == 0:
            problems.append(f"{where}.level: expected a finite, non-zero number in {output!r}'s unit "
                            f"(negative: the share of time below it), got {level!r}")
            return None
        return {"kind": "exceed", "output": output, "level": float(level)}
    unit = module.UNITS.get(output, "") if module is not None else ""
    if kind == "weighted":
        if module is None:  # the model itself is wrong (reported): its units are unknown
            return None
        if "weighting" not in entry and unit not in DEFAULT_WEIGHTING:
            problems.append(f"{where}: {output!r} is in {unit!r}; ISO 2631-1 weightings apply to accelerations "
                            f"({', '.join(DEFAULT_WEIGHTING)})")
            return None
        weighting = entry.get("weighting", DEFAULT_WEIGHTING.get(unit))
        if not isinstance(weighting, str) or weighting not in WEIGHTINGS:
            problems.append(f"{where}.weighting: must be one of {', '.join(WEIGHTINGS)}, got {weighting!r}")
            return None
        wants = "rad/s^2" if weighting in _ROTATIONAL else "m/s^2"
        if unit != wants:
            problems.append(f"{where}: weighting {weighting} applies to accelerations in {wants}; {output!r} is "
                            f"in {unit!r}")
            return None
        return {"kind": "weighted", "output": output, "weighting": weighting}
    has_duration, has_sigma = "duration" in entry, "sigma" in entry
    if has_duration == has_sigma:
        problems.append(f"{where}: a peak needs exactly one of duration (s, Davenport) or sigma (k-sigma)")
        return None
    value = _positive(f"{where}.{'duration' if has_duration else 'sigma'}",
                      entry["duration" if has_duration else "sigma"], problems)
    if not value:
        return None
    return {"kind": "peak", "output": output, "duration": value if has_duration else 0.0,
            "sigma": 0.0 if has_duration else value}


def parse_metrics(value, module, problems: list[str]) -> tuple[list[str], list[dict]]:
    """Validate a spec's ``metrics``; (RMS output names, the other metrics' tables), problems appended.

    Parameters
    ----------
    value : list
        The spec's ``metrics``: output names and metric tables (see the module docstring).
    module : module or None
        The plant's generated module (None when the model itself is invalid: names are not checked).
    problems : list of str
        Where every problem found is appended.

    Returns
    -------
    rms : list of str
        Outputs whose stationary RMS is measured, in the spec's order.
    extra : list of dict
        The normalised weighted, peak and margin metrics (:meth:`Metric.from_data`), in the spec's order.

    Examples
    --------
    >>> from fullcar.models import resolve
    >>> problems = []
    >>> parse_metrics(["z_s_ddot", {"weighted": "z_s_ddot"}], resolve("quarter2"), problems)
    (['z_s_ddot'], [{'kind': 'weighted', 'output': 'z_s_ddot', 'weighting': 'Wk'}])
    >>> parse_metrics([{"peak": "tyre_load"}], resolve("quarter2"), problems)
    ([], [])
    >>> problems
    ['metrics[0]: a peak needs exactly one of duration (s, Davenport) or sigma (k-sigma)']
    """
    if not isinstance(value, list) or not value:
        problems.append(f"metrics: expected a non-empty list of output names and metric tables, got {value!r}"[:300])
        return [], []
    rms, extra = [], []
    for index, entry in enumerate(value):
        metric = _one(index, entry, module, problems)
        if isinstance(metric, str):
            rms.append(metric)
        elif metric is not None:
            extra.append(metric)
    if module is not None:
        columns = [Metric.from_data(m).column(module.UNITS.get(Metric.from_data(m).output, "")) for m in rms + extra]
        twice = sorted({c for c in columns if columns.count(c) > 1})
        if twice:
            problems.append(f"metrics: listed twice: {', '.join(twice)}")
    return rms, extra


def _section(n2: float, n1: float, n0: float, w: float, q: float):
    """(a, b, c, d) of (n2 s² + n1 s + n0)/(s² + (w/q) s + w²), states scaled [x, ẋ/w] to keep entries ~w."""
    a = np.array([[0.0, w], [-w, -w / q]])
    b = np.array([[0.0], [w]])
    c = np.array([[(n0 - n2 * w * w) / (w * w), (n1 - n2 * w / q) / w]])
    return a, b, c, np.array([[n2]])


def weighting_system(name: str):
    """A state-space realisation (A, B, C, D) of an ISO 2631-1 / ISO 8041 weighting W(s) (:mod:`fullcar.comfort`).

    The factors (band-limiting high- and low-pass, the acceleration-velocity
    transition and the upward step) are second-order sections in series,
    each with its states scaled so that no coefficient exceeds ~ω (a product
    polynomial would span 20 decades).

    Parameters
    ----------
    name : str
        A weighting of :data:`fullcar.comfort.WEIGHTINGS` ("Wk", "Wd", "We", …).

    Returns
    -------
    tuple of ndarray
        A (n, n), B (n, 1), C (1, n), D (1, 1): W(s) = C (sI − A)⁻¹ B + D, dimensionless.

    Examples
    --------
    >>> import numpy as np
    >>> from fullcar.comfort import weighting_response
    >>> A, B, C, D = weighting_system("Wk")
    >>> s = 2j * np.pi * 4.0
    >>> W = (C @ np.linalg.solve(s * np.eye(len(A)) - A, B) + D)[0, 0]
    >>> print(f"{abs(W):.4f} {abs(weighting_response('Wk', [4.0])[0]):.4f}")
    0.9672 0.9672
    """
    from fullcar.comfort import WEIGHTINGS
    from fullcar.validation import choice

    p = WEIGHTINGS[choice("weighting", name, tuple(WEIGHTINGS))]
    tau = 2 * math.pi
    w1, w2 = tau * p.f1, tau * p.f2
    sections = [_section(1.0, 0.0, 0.0, w1, 1 / math.sqrt(2)), _section(0.0, 0.0, w2 * w2, w2, 1 / math.sqrt(2))]
    if not math.isinf(p.f4):
        w4 = tau * p.f4
        sections.append(_section(0.0, 0.0 if math.isinf(p.f3) else w4 * w4 / (tau * p.f3), w4 * w4, w4, p.q4))
    if not math.isinf(p.f5):
        w5, w6 = tau * p.f5, tau * p.f6
        sections.append(_section(1.0, w5 / p.q5, w5 * w5, w6, p.q6))
    A, B, C, D = sections[0]
    for a, b, c, d in sections[1:]:
        A = np.block([[A, np.zeros((A.shape[0], 2))], [b @ C, a]])
        B = np.vstack([B, b @ D])
        C = np.hstack([d @ C, c])
        D = d @ D
    return A, B, p.gain * C, p.gain * D


def davenport_peak(sigma, sigma_rate, duration):
    """Expected largest |y| over ``duration`` of a stationary Gaussian y: Davenport's peak factor times σ.

    With Rice's zero up-crossing rate ν₀ = σ_ẏ/(2πσ_y) and N = 2ν₀T crossings
    of zero (|y| peaks on both sides), E[max |y|] ≈ σ_y (√(2 ln N) + γ/√(2 ln N)),
    γ Euler's constant (A. G. Davenport, Proc. ICE 28, 1964).

    Parameters
    ----------
    sigma : array_like
        σ_y, the output's unit.
    sigma_rate : array_like
        σ_ẏ, the output's unit per s.
    duration : float
        T, s.

    Returns
    -------
    ndarray
        The expected peak, the output's unit; NaN where N < e (too few crossings for the asymptotic form).

    Examples
    --------
    One crossing rate of 1 Hz over 500 s (N = 1000): 3.72 + 0.155 = 3.87 σ.

    >>> import math
    >>> print(f"{float(davenport_peak(1.0, 2 * math.pi, 500.0)):.3f}")
    3.872
    """
    sigma = np.asarray(sigma, dtype=float)
    crossings = 2.0 * np.asarray(sigma_rate, dtype=float) / (2 * math.pi * np.where(sigma > 0, sigma, 1.0)) * duration
    with np.errstate(divide="ignore", invalid="ignore"):
        root = np.sqrt(2.0 * np.log(crossings))
        peak = sigma * (root + EULER_GAMMA / root)
    return np.where(crossings >= MIN_CROSSINGS, peak, np.nan)


def _covariance(A, G, C, D, road, labels, feedback: bool, rates: bool = False):
    """Σ (N, ny, ny) of output rows C, D over the sweep's road model (:func:`~fullcar.analysis.lyapunov.road_covariance`)."""
    from fullcar.analysis.covariance import augmented_system
    from fullcar.analysis.lyapunov import road_covariance, road_modes

    _, B1, C2 = augmented_system(A, G, C, D, road, labels)
    if rates:
        _refuse_white_rates(C, B1, C2, road, labels)
    return road_covariance(A, G, B1, C, D, road_modes(road), feedback=feedback, rates=rates)


def _weighted(A, G, c, d, road, weighting: str, label: str, feedback: bool) -> np.ndarray:
    """a_w (N,) of the output rows c (N, n), d (N, 2r) through weighting ``weighting``."""
    Af, Bf, Cf, Df = weighting_system(weighting)
    # Scaling the filter's states by s (input s·B_f, output C_f/s) leaves W unchanged; with the coupling
    # block B_f c of order one the eigenvectors of the series system stay as well conditioned as the car's
    # (κ ≈ 6·10² for full8 instead of 2·10⁴), so the fast eigenbasis solve applies (lyapunov.CASCADE_CONDITION_LIMIT).
    s = 1.0 / max(np.abs(Bf).max() * np.abs(c).max(), 1e-300)
    Bf, Cf = s * Bf, Cf / s
    N, n, nf = A.shape[0], A.shape[1], Af.shape[0]
    A_big = np.zeros((N, n + nf, n + nf))
    A_big[:, :n, :n] = A
    A_big[:, n:, :n] = Bf[None, :, 0:1] * c[:, None, :]
    A_big[:, n:, n:] = Af
    G_big = np.concatenate([G, Bf[None, :, 0:1] * d[:, None, :]], axis=1)
    C_big = np.concatenate([Df[0, 0] * c, np.broadcast_to(Cf[0], (N, nf))], axis=1)[:, None, :]
    D_big = Df[0, 0] * d[:, None, :]
    cov = _covariance(A_big, G_big, C_big, D_big, road, [label], feedback)
    return np.sqrt(np.clip(cov[:, 0, 0], 0.0, None))


def _refuse_white_rates(C, B1, C2, road, names) -> None:
    """InputError naming the outputs whose rate has a white part: ẏ = C A z̃ + (C M + C₂ A_w) ζ + (C B₁ + C₂ B_w) n."""
    from fullcar.errors import InputError

    top = {"axis": (0, 2), "initial": 0.0}  # the road model may have no states (one track, waviness 2)
    white = np.abs(C @ B1 + C2 @ road.B).max(**top)
    scale = (np.abs(C).max(**top) * np.abs(B1).max(initial=0.0)
             + np.abs(C2).max(**top) * np.abs(road.B).max(initial=0.0) + 1e-300)
    bad = [names[i] for i in np.flatnonzero(white > 1e-9 * scale)]
    if bad:
        raise InputError(f"peak: the rate of {', '.join(bad)} has a white part on this road (its spectrum falls as "
                         "1/f, so the crossing rate is unbounded); give rate_cutoff (Hz) to band-limit the road, or "
                         "use a k-sigma peak")


def _sigmas(A, G, C, D, road, names, feedback: bool) -> tuple[np.ndarray, np.ndarray]:
    """(σ_y, σ_ẏ) (N, ny) of the output rows; raises InputError naming outputs whose rate has a white part."""
    var = np.clip(np.diagonal(_covariance(A, G, C, D, road, names, feedback, rates=True), axis1=1, axis2=2), 0.0, None)
    ny = C.shape[1]
    return np.sqrt(var[:, :ny]), np.sqrt(var[:, ny:])


def stationary_metrics(A, G, C, D, road, names, metrics, *, feedback: bool = False) -> np.ndarray:
    """Weighted and peak metrics (N, len(metrics)) of N systems ż = A z + G w, y = C z + D w on a road model.

    Parameters
    ----------
    A : ndarray (N, n, n)
        Dynamics, 1/s.
    G : ndarray (N, n, 2r)
        Road displacement then rate inputs, as in :class:`fullcar.vehicle.RoadMatrices`.
    C : ndarray (N, len(names), n)
        Output rows on the states.
    D : ndarray (N, len(names), 2r)
        Output rows on the road displacements and rates.
    road : RoadRateModel
        :func:`fullcar.road.road_rate_model` of the systems' contacts.
    names : list of str
        The outputs of the rows of C and D.
    metrics : list of Metric
        Weighted and peak metrics of those outputs (margins are :func:`margin_metrics`).
    feedback : bool
        The systems are loops (:class:`fullcar.loop.RoadSystem`): the
        covariance takes the block solve (:func:`~fullcar.analysis.lyapunov.road_covariance`).

    Returns
    -------
    ndarray (N, len(metrics))
        Each metric in its output's unit; NaN for a Davenport peak with too few crossings.

    Raises
    ------
    InputError
        An output whose variance (or, for a Davenport peak, whose rate's variance) is unbounded.

    Examples
    --------
    A 3-sigma peak is three times the RMS (quarter car on an ISO 8608 class C road at 20 m/s):

    >>> from fullcar.analysis.covariance import covariance_rms
    >>> from fullcar.road import RoadSpectrum, road_rate_model
    >>> from fullcar.vehicle import Vehicle
    >>> car, road = Vehicle("quarter2"), RoadSpectrum.from_class("C")
    >>> rm = car.road_matrices(["suspension_travel"])
    >>> model = road_rate_model(road, car.road_input_positions(), 20.0)
    >>> peak = stationary_metrics(rm.A[None], rm.G[None], rm.C[None], rm.D[None], model, ["suspension_travel"],
    ...                           [Metric("peak", "suspension_travel", sigma=3.0)])
    >>> rms = covariance_rms(car, road, 20.0, ["suspension_travel"]).of("suspension_travel")
    >>> print(f"{peak[0, 0] / rms:.6f}")
    3.000000
    """
    N = A.shape[0]
    out = np.full((N, len(metrics)), np.nan)
    peaks = [j for j, m in enumerate(metrics) if m.kind in ("peak", "exceed")]
    if peaks:
        rows = sorted({names.index(metrics[j].output) for j in peaks})
        davenport = [names[i] for i in rows if any(metrics[j].duration and metrics[j].output == names[i]
                                                   for j in peaks)]
        plain = [i for i in rows if names[i] not in davenport]
        if plain:
            cov = _covariance(A, G, C[:, plain], D[:, plain], road, [names[i] for i in plain], feedback)
            sigma = {names[i]: np.sqrt(np.clip(cov[:, k, k], 0.0, None)) for k, i in enumerate(plain)}
        else:
            sigma = {}
        rate = {}
        if davenport:
            index = [names.index(n) for n in davenport]
            s, r = _sigmas(A, G, C[:, index], D[:, index], road, davenport, feedback)
            sigma |= {n: s[:, k] for k, n in enumerate(davenport)}
            rate = {n: r[:, k] for k, n in enumerate(davenport)}
        for j in peaks:
            m = metrics[j]
            if m.kind == "exceed":
                from scipy.special import erfc

                with np.errstate(divide="ignore"):
                    out[:, j] = 0.5 * erfc(abs(m.level) / (sigma[m.output] * math.sqrt(2.0)))
                continue
            out[:, j] = davenport_peak(sigma[m.output], rate[m.output], m.duration) if m.duration \
                else m.sigma * sigma[m.output]
            few = np.flatnonzero(np.isnan(out[:, j]))
            if m.duration and few.size:
                # A NaN without a reason is a silently wrong number: the case fails with this message
                # (a batch is then retried case by case, so only these cases carry it).
                from fullcar.errors import InputError

                raise InputError(f"peak of {m.output} over {m.duration:g} s: fewer than {MIN_CROSSINGS:.3g} expected "
                                 "zero crossings, too few for Davenport's peak factor; give a longer duration or a "
                                 "k-sigma peak")
    for j, m in enumerate(metrics):
        if m.kind == "weighted":
            i = names.index(m.output)
            out[:, j] = _weighted(A, G, C[:, i], D[:, i], road, m.weighting, m.output, feedback)
    return out


def margin_metrics(system, metrics) -> np.ndarray:
    """Margins (len(metrics),) of one system at the plant input; a passive car's values are stated, not NaN.

    Parameters
    ----------
    system : Vehicle or ClosedLoop
        A closed loop (``feedback``, :class:`fullcar.loop.RoadSystem`) or a passive car.
    metrics : list of Metric
        Margin metrics.

    Returns
    -------
    ndarray (len(metrics),)
        In the units of their columns (:data:`MARGINS`): dimensionless, degrees for the phase.

    Examples
    --------
    >>> from fullcar.vehicle import Vehicle
    >>> margin_metrics(Vehicle("quarter2"), [Metric("margin", margin=m) for m in MARGINS]).tolist()
    [1.0, 0.0, inf, 180.0]
    """
    if not system.feedback:
        return np.array([MARGINS[m.margin][1] for m in metrics], dtype=float)
    from fullcar.design.evaluate import margins

    found = margins(system)
    value = {"sigma_min": found["sigma_min"], "gain_low": found["gain_margin"][0],
             "gain_high": found["gain_margin"][1], "phase": found["phase_margin_deg"]}
    return np.array([value[m.margin] for m in metrics], dtype=float)


def _road_model(spec: dict, road: str, positions, speed: float):
    from fullcar.road import RoadSpectrum, road_rate_model

    return road_rate_model(RoadSpectrum.from_class(road), positions, speed, rate_cutoff=spec["rate_cutoff"])


def _table_metrics(spec: dict) -> tuple[list, list[int], list[str]]:
    """The spec's metrics but RMS, the positions of the stationary ones (weighted, peak) and the outputs they read."""
    metrics = [m for m in spec_metrics(spec) if m.kind != "rms"]
    stationary = [j for j, m in enumerate(metrics) if m.kind != "margin"]
    return metrics, stationary, list(dict.fromkeys(metrics[j].output for j in stationary))


def case_metrics(spec: dict, system, road: str, speed: float) -> np.ndarray:
    """The spec's weighted, peak and margin metrics (len(extra_metrics),) of one passive car or closed loop.

    Parameters
    ----------
    spec : dict
        The normalised spec (:attr:`fullcar.sweep.SweepSpec.data`).
    system : Vehicle or ClosedLoop
        The case's system.
    road : str
        ISO 8608 class.
    speed : float
        m/s.

    Returns
    -------
    ndarray (len(extra_metrics),)
        In the units of their columns.

    Examples
    --------
    >>> from fullcar.sweep import parse_spec
    >>> from fullcar.vehicle import Vehicle
    >>> spec = parse_spec({"model": "quarter2", "metrics": [{"margin": "phase"}]})
    >>> case_metrics(spec.data, Vehicle("quarter2"), "C", 20.0).tolist()
    [180.0]
    """
    metrics, stationary, names = _table_metrics(spec)
    out = np.full(len(metrics), np.nan)
    if stationary:
        rm = system.road_matrices(names)
        model = _road_model(spec, road, system.road_input_positions(), speed)
        out[stationary] = stationary_metrics(rm.A[None], rm.G[None], rm.C[None], rm.D[None], model, names,
                                             [metrics[j] for j in stationary], feedback=system.feedback)[0]
    margin = [j for j, m in enumerate(metrics) if m.kind == "margin"]
    if margin:
        out[margin] = margin_metrics(system, [metrics[j] for j in margin])
    return out


def batch_metrics(spec: dict, params: dict, road: str, speed: float) -> np.ndarray:
    """The spec's weighted, peak and margin metrics (N, len(extra_metrics)) of N passive cars at once.

    The batched builders of the model (``state_space_batch`` and
    :func:`fullcar.analysis.batch.output_rows_batch`), one road model per
    contact geometry, one batched solve per metric group.

    Parameters
    ----------
    spec : dict
        As in :func:`case_metrics`.
    params : dict
        Parameter name → (N,) array, SI units (every parameter of the model).
    road, speed
        As in :func:`case_metrics`.

    Returns
    -------
    ndarray (N, len(extra_metrics))

    Examples
    --------
    >>> import numpy as np
    >>> from fullcar.parameters import default_parameters
    >>> from fullcar.sweep import parse_spec
    >>> spec = parse_spec({"model": "quarter2", "metrics": [{"peak": "suspension_travel", "sigma": 2.0}]})
    >>> params = {k: np.full(3, v) for k, v in default_parameters("quarter2").items()}
    >>> params["c_s"] = np.array([1000.0, 1500.0, 2000.0])
    >>> print(np.round(batch_metrics(spec.data, params, "C", 20.0)[:, 0] * 1e3, 2))
    [32.16 26.28 22.77]
    """
    from fullcar.analysis.batch import contact_geometries, output_rows_batch
    from fullcar.models import resolve

    module = resolve(spec["model"])
    metrics, stationary, names = _table_metrics(spec)
    N = len(next(iter(params.values())))
    out = np.full((N, len(metrics)), np.nan)
    if stationary:
        A, B, G = module.state_space_batch(params)
        C, D = output_rows_batch(module, params, names, A, B, G)
        geometries, group = contact_geometries(module, params, N)
        for g, positions in enumerate(geometries):
            sel = np.flatnonzero(group == g)
            out[np.ix_(sel, stationary)] = stationary_metrics(A[sel], G[sel], C[sel], D[sel],
                                                              _road_model(spec, road, positions, speed), names,
                                                              [metrics[j] for j in stationary])
    for j, m in enumerate(metrics):
        if m.kind == "margin":
            out[:, j] = MARGINS[m.margin][1]
    return out
