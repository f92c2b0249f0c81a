"""Reproduction of Li & Chen (2002): model comparison, LQ control, random and step roads, the claims.

The paper gives no numbers, so this pipeline states every choice it makes
(:class:`PaperSetup`): the default passenger car (docs/parameters.md), an ISO
8608 class C road at the paper's 72 km/h, an isotropic left/right coherence
and the exact wheelbase delay, a 5 cm step under the left wheels, and the
shipped LQ schemes (``fullcar.design``) designed on the 7-DOF model (seat
lumped into the body, as the paper's Fig. 3 neglects only the seat's own
motion) and applied to the 8-DOF car through the kinematic map of the shared
elements. Every gain is applied road-relative, u = −K(x − X r), which a car
can measure; the paper's literal u = −Kx, which needs absolute heights, is
shown once for contrast and labelled so.

Figures (the paper's numbering), each with the CSV behind it:

* Fig. 2 — passive models on the same road: quarter car (2-DOF), half car
  (4-DOF), half car with seat (5-DOF), full car (7-DOF) and the 8-DOF car,
  plus the 8-DOF car without coherence and without the delay under both
  readings (front and rear uncorrelated; τ = 0, fully correlated). Models
  without a seat show the floor under the seat mount, the quarter car its
  sprung mass (``fig2.csv``);
* Fig. 4 — active (the paper's scheme as read, ``li-chen``) against passive
  (``psd.csv``);
* Fig. 5 — the step: body and seat acceleration, left and right front working
  space, with the absolute law dotted (``step.csv``);
* control laws — the paper's scheme without road knowledge, with wheelbase
  preview, and with preview and coherence both ways (``control_laws_psd.csv``).

``results.csv`` holds every number the report (:mod:`fullcar.paper.report`) quotes;
the claims' rules are :mod:`fullcar.paper.claims`, judged again at other speeds
and road classes by :mod:`fullcar.paper.robustness`; the files are written by
:mod:`fullcar.paper.output`.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from fullcar.comfort import comfort_reactions, weighted_rms
from fullcar.design import Controller, design, scheme_names
from fullcar.design.evaluate import ComparisonTable, evaluate
from fullcar.errors import ArgumentTypeError, InputError
from fullcar.analysis import EventResponse, SpectralResponse, road_event_response, road_response
from fullcar.parameters import SEAT_RULES
from fullcar.road import DEFAULT_BAND, SIDES, RoadSpectrum, class_gd0, class_letter, step
from fullcar.validation import choice, in_range, integer, positive, speed as check_speed
from fullcar.vehicle import RoadMatrices, Vehicle

__all__ = ["PaperSetup", "PaperResults", "reproduce", "ABSOLUTE", "EIGHT_DOF", "FIG2_MODELS", "LAW_VARIANTS"]

#: Case labels beside the scheme names.
ABSOLUTE = "{scheme} [absolute law u = -Kx, unrealisable]"
EIGHT_DOF = "{scheme} (8-DOF design)"
#: The control-law section's estimation cost (:func:`fullcar.design.estimation_cost.estimation_cost`): the
#: paper's scheme and these, each as full-state LQ, LQG with the sensor set and that LQG at the rate (Hz).
ESTIMATION_SCHEMES = ("balanced",)
ESTIMATION_SENSORS = "production"
ESTIMATION_RATE = 1000.0
#: Its columns as results.csv rows: column → (signal, statistic, unit). "covariance rms": on the white-noise
#: road model of ``estimation_cost`` (rates low-passed at 50 Hz), not the spectral band of the other tables.
ESTIMATION_COLUMNS = {
    "comfort rms [m/s^2]": ("seat acceleration", "covariance rms", "m/s^2"),
    "pitch rms [rad/s^2]": ("body pitch acceleration", "covariance rms", "rad/s^2"),
    "travel rms max [m]": ("working space", "largest covariance rms", "m"),
    "tyre load rms / static max [-]": ("dynamic tyre load / static load", "largest covariance rms", "-"),
    "comfort rms / LQ [-]": ("seat acceleration", "covariance rms / full-state LQ", "-"),
    "travel rms max / LQ [-]": ("working space", "largest covariance rms / full-state LQ", "-"),
    "tyre load rms / static max / LQ [-]": ("dynamic tyre load / static load",
                                            "largest covariance rms / full-state LQ", "-"),
    "sigma_min(I+L) [-]": ("loop at the actuators", "sigma_min(I+L)", "-"),
}
#: Road models of the control-law comparison: (label, variant, coherence form).
LAW_VARIANTS = (("no road knowledge", "independent", None),
                ("wheelbase preview", "preview", None),
                ("preview + coherence (correlated noise)", "preview+coherence", "correlated"),
                ("preview + coherence (common/difference filters)", "preview+coherence", "filters"))
#: Fig. 2: (label, model, coherence, front_rear).
FIG2_MODELS = (("quarter car (2-DOF)", "quarter2", "isotropic", "delay"),
               ("half car (4-DOF)", "half4", "isotropic", "delay"),
               ("half car with seat (5-DOF)", "half5", "isotropic", "delay"),
               ("full car (7-DOF, no seat)", "full7", "isotropic", "delay"),
               ("8-DOF: seat, coherence, delay", "full8", "isotropic", "delay"),
               ("8-DOF without left/right coherence", "full8", "none", "delay"),
               ("8-DOF without delay: front/rear uncorrelated", "full8", "isotropic", "independent"),
               ("8-DOF without delay: tau = 0, fully correlated", "full8", "isotropic", "simultaneous"))

#: Fig. 2's models the claims' rules read (a claims-only run computes these only).
CLAIM_FIG2 = tuple(m for m in FIG2_MODELS if m[0] in ("full car (7-DOF, no seat)", "8-DOF: seat, coherence, delay",
                                                      "8-DOF without left/right coherence",
                                                      "8-DOF without delay: front/rear uncorrelated"))
#: Window of the control-law table's own events (a step and a bump under every wheel), s.
LAW_EVENT_DURATION = 3.0

#: Outputs reported for every control case (the paper's 8-DOF symbols).
REPORTED = ("y5_ddot", "y6_ddot", "y7_ddot", "y8_ddot", "suspension1_travel", "suspension2_travel",
            "tyre1_load", "u1_force")
#: Names in results.csv of the reported outputs.
SIGNALS = {"y5_ddot": "body heave acceleration", "y6_ddot": "body roll acceleration",
           "y7_ddot": "body pitch acceleration", "y8_ddot": "seat acceleration",
           "suspension1_travel": "left front working space", "suspension2_travel": "right front working space",
           "tyre1_load": "left front dynamic tyre load", "u1_force": "left front actuator force"}

#: Physical units of the reported outputs.
UNITS = {"y5_ddot": "m/s^2", "y6_ddot": "rad/s^2", "y7_ddot": "rad/s^2", "y8_ddot": "m/s^2",
         "suspension1_travel": "m", "suspension2_travel": "m", "tyre1_load": "N", "u1_force": "N"}
#: Outputs whose peak in the step is reported (Fig. 5 and the body's pitch).
STEP_PEAKS = ("y5_ddot", "y7_ddot", "y8_ddot", "suspension1_travel", "suspension2_travel")
#: Outputs whose settling after the step is reported.
STEP_SETTLING = ("y5_ddot", "y7_ddot", "y8_ddot")
#: Frequencies, Hz, at which Fig. 2's seat PSDs are quoted: the seat mode and the wheel hop.
SPOT_FREQUENCIES = (4.0, 12.0)

#: When the front wheels meet the step, s.
STEP_START = 0.1

#: Largest step height, m: a kerb; beyond it a linear ride model says little.
MAX_STEP_HEIGHT = 0.5
#: Most time samples of the step simulation.
MAX_STEP_SAMPLES = 1_000_000
#: Most points of the frequency grid.
MAX_FREQUENCIES = 100_000
#: Settling: the time after which the body acceleration stays within this share of its peak.
SETTLING_SHARE = 0.05


@dataclass(frozen=True)
class PaperSetup:
    """Every choice of the reproduction (SI units).

    Every field is checked on construction, all problems reported at once.

    Parameters
    ----------
    speed : float
        Vehicle speed, m/s (20 m/s = 72 km/h, the paper's).
    road_class : str
        ISO 8608 road class, ``"A"`` to ``"H"``.
    step_height : float
        Height of the step of Fig. 5, m, in (0, 0.5].
    step_side : {"left", "right", "both"}
        Which wheels meet the step.
    step_duration : float
        Length of the step simulation, s (5 s: the passive car settles).
    step_dt : float
        Its sampling interval, s.
    seat_rule : {"lump", "drop"}
        How the 7-DOF design model treats the seat: its mass lumped into the
        body, or dropped.
    scheme : str
        The shipped scheme of Figs. 4 and 5 (:func:`fullcar.design.scheme_names`).
    f_min, f_max : float or None
        Frequency grid, Hz, clipped to the road band's image n₁v..n₂v
        (``None``: the band's edge itself, so the RMS integrates exactly n₁v..n₂v).
    n_frequencies : int
        Points of the (log-spaced) grid, 10 to 100 000.

    Raises
    ------
    InputError
        A field outside its domain; the message lists every problem.

    Examples
    --------
    >>> from fullcar.paper.reproduce import PaperSetup
    >>> setup = PaperSetup()
    >>> f"{setup.speed * 3.6:g} km/h, class {setup.road_class}, {setup.step_height * 100:g} cm step, {setup.scheme}"
    '72 km/h, class C, 5 cm step, li-chen'
    >>> PaperSetup(speed=0.0, road_class="Z")
    Traceback (most recent call last):
    ...
    fullcar.errors.InputError: paper setup: 2 problem(s):
      - road_class: ...
      - speed: must be > 0 m/s, got 0.0
    """

    speed: float = 20.0                  # m/s (72 km/h, the paper's)
    road_class: str = "C"                # ISO 8608
    step_height: float = 0.05            # m
    step_side: str = "left"
    step_duration: float = 5.0           # s
    step_dt: float = 0.001               # s
    seat_rule: str = "lump"              # how the 7-DOF design model treats the seat
    scheme: str = "li-chen"              # the scheme of Figs. 4 and 5 (shipped: fullcar.design.scheme_names())
    f_min: float | None = None           # Hz (None: the road band's lower edge n1·v; raised to it)
    f_max: float | None = None           # Hz (None: the road band's upper edge n2·v; lowered to it)
    n_frequencies: int = 1500

    def __post_init__(self):
        """Every field within its domain (``docs/errors.md``); all problems are reported at once."""
        problems = []

        def check(test, *args, **kwargs):
            try:
                return test(*args, **kwargs)
            except (InputError, ArgumentTypeError) as exc:
                problems.append(str(exc))
                return None

        if check(class_gd0, self.road_class) is not None:  # "c" and "C" are one road, reported as "C"
            object.__setattr__(self, "road_class", class_letter(self.road_class))
        speed = check(check_speed, "speed", self.speed)
        check(in_range, "step_height", self.step_height, 0.0, MAX_STEP_HEIGHT, "m", low_open=True)
        duration = check(positive, "step_duration", self.step_duration, "s")
        dt = check(positive, "step_dt", self.step_dt, "s")
        if duration is not None and dt is not None and duration / dt > MAX_STEP_SAMPLES:
            problems.append(f"step_dt: step_duration / step_dt = {duration / dt:.3g} samples, more than "
                            f"{MAX_STEP_SAMPLES:,}; take a larger step_dt or a shorter step_duration")
        f_min = 0.0 if self.f_min is None else check(positive, "f_min", self.f_min, "Hz")
        f_max = math.inf if self.f_max is None else check(positive, "f_max", self.f_max, "Hz")
        if f_min is not None and f_max is not None and f_max <= f_min:
            problems.append(f"f_max: must exceed f_min = {f_min:g} Hz, got {f_max:g}")
        elif speed is not None and f_min is not None and f_max is not None:
            n1, n2 = DEFAULT_BAND
            if max(f_min, n1 * speed) >= min(f_max, n2 * speed):
                problems.append(f"speed: at {speed:g} m/s the road's band {n1 * speed:.3g}-{n2 * speed:.3g} Hz "
                                f"misses the frequency grid f_min..f_max = {f_min:g}-{f_max:g} Hz")
        check(choice, "scheme", self.scheme, tuple(scheme_names()))
        check(choice, "seat_rule", self.seat_rule, SEAT_RULES)
        check(choice, "step_side", self.step_side, SIDES)
        check(integer, "n_frequencies", self.n_frequencies, 10, MAX_FREQUENCIES)
        if problems:
            raise InputError.from_problems("paper setup", problems)


class _BodySignals:
    """A car's sprung-body heave and pitch and its seat (or the floor under the seat mount), as outputs.

    ``system`` is a Vehicle or a closed loop around one. Built from the
    model's metadata: the body the corners carry, its heave and pitch
    coordinates, and its seat; a model without a seat gets the floor
    acceleration at the 8-DOF car's seat mount, a point at (x, y) from its
    centre of mass, z̈ = z̈_heave + y φ̈ − x θ̈.
    """

    def __init__(self, system, seat_point: tuple[float, float]):
        self.system = system
        # A road system (fullcar.loop.RoadSystem) on the same plant, under the same law.
        self.feedback, self.road_inputs, self.plant = system.feedback, system.road_inputs, system.plant
        self.law, self.realisable = system.law, system.realisable
        module = self.plant.module
        body = module.BODIES[module.CORNERS[0]["body"]]
        index = {c: i for i, c in enumerate(module.COORDINATES)}
        self.rows = {"body heave acceleration": {index[body["heave"]]: 1.0}}
        if body["pitch"] is not None:
            self.rows["body pitch acceleration"] = {index[body["pitch"]]: 1.0}
        if module.SEATS:
            self.rows["seat acceleration"] = {index[module.SEATS[0]["coordinate"]]: 1.0}
            self.seat_note = "the seat"
        else:
            x, y = seat_point
            floor = {index[body["heave"]]: 1.0}
            if body["pitch"] is not None:
                floor[index[body["pitch"]]] = -x
            if body["roll"] is not None:
                floor[index[body["roll"]]] = y
            if len(floor) > 1:
                self.rows["floor acceleration under the seat"] = floor
                self.seat_note = "the floor under the seat mount (no seat in this model)"
            else:
                self.rows["sprung mass acceleration"] = floor
                self.seat_note = "the sprung mass (no seat and no pitch in this model)"
        self.outputs = tuple(self.rows)
        # Each signal's unit is its leading coordinate's (the heave's for the floor), per s².
        self._units = {name: module.UNITS[module.COORDINATES[next(iter(row))]] + "/s^2"
                       for name, row in self.rows.items()}

    def road_matrices(self, outputs):
        # Accelerations are rows of the (closed-loop) dynamics: the velocity half of ż.
        rm = self.system.road_matrices("states")
        n = len(self.plant.coordinates)
        C = np.array([sum(w * rm.A[n + i] for i, w in self.rows[o].items()) for o in outputs])
        D = np.array([sum(w * rm.G[n + i] for i, w in self.rows[o].items()) for o in outputs])
        return RoadMatrices(rm.A, rm.G, C, D, rm.states, tuple(outputs), tuple(self.unit(o) for o in outputs))

    def road_input_positions(self):
        return self.plant.road_input_positions()

    def unit(self, name: str) -> str:
        return self._units[name]

    def loop_matrices(self, outputs):
        return None  # only the closed matrices: no commands to saturate


@dataclass
class PaperResults:
    """Everything the reproduction computed; :meth:`results` is the table the report quotes.

    Made by :func:`reproduce`; every field is also a constructor argument.
    Case names are scheme names, ``"<scheme> (8-DOF design)"`` (:data:`EIGHT_DOF`)
    and the absolute-law contrast (:data:`ABSOLUTE`).

    Attributes
    ----------
    setup : PaperSetup
        The choices of the run.
    frequency : ndarray, shape (F,)
        The frequency grid, Hz.
    fig2 : dict of str to SpectralResponse
        Fig. 2: passive model label (:data:`FIG2_MODELS`) → PSDs of body and
        seat (or nearest equivalent) accelerations.
    fig2_notes : dict of str to str
        Label → which signal stands in for the seat.
    passive_psd : SpectralResponse
        The passive 8-DOF car's PSDs of the reported outputs.
    active_psd : dict of str to SpectralResponse
        Case → the same for each closed loop.
    passive_step : EventResponse
        The passive 8-DOF car's response to the step.
    active_step : dict of str to EventResponse
        Case → the same for each closed loop.
    designs : dict of str to Controller
        Scheme → its design on the 7-DOF model, and the 8-DOF design.
    control_laws : ComparisonTable or None
        The paper's scheme under each road model (:data:`LAW_VARIANTS`), with
        margins and events (``None`` in a run for the claims only).
    law_psd : dict of str to SpectralResponse
        The same laws' PSDs of body pitch and seat acceleration (the claims'
        numbers, computed alike in every run).
    effects : dict of str to dict of str to (float, float)
        Section 4.2 a: case → signal → (active, passive) RMS, SI units.
    findings : list of dict or None
        The paper check's findings, for the errata table.
    wheelbase : float
        The 8-DOF car's wheelbase, m: the rear wheels meet the step L/v after the front.
    step_start : float
        When the front wheels meet the step, s.
    claims : list of Claim
        The claims evaluated on :meth:`results` (:mod:`fullcar.paper.claims`;
        a full run only).
    robustness : Robustness or None
        The claims at every operating condition (:mod:`fullcar.paper.robustness`;
        a full run only).
    estimation : list of dict
        The control-law section's estimation cost, the rows of
        :func:`fullcar.design.estimation_cost.estimation_cost` (a full run only).
    limits : dict or None
        The step against the car's limits, :func:`fullcar.paper.limits.limits_study` (a full run only).
    files : list of Path
        The files written (empty without ``out_dir``).

    Examples
    --------
    >>> from fullcar.paper.reproduce import reproduce
    >>> results = reproduce()  # doctest: +SKIP
    >>> active, passive = results.effects["8-DOF car"]["seat acceleration"]  # doctest: +SKIP
    >>> round(active / passive, 2)  # doctest: +SKIP
    0.53

    The case label of the paper's literal law, which ``absolute_case`` gives:

    >>> from fullcar.paper.reproduce import ABSOLUTE, PaperSetup
    >>> ABSOLUTE.format(scheme=PaperSetup().scheme)
    'li-chen [absolute law u = -Kx, unrealisable]'
    """

    setup: PaperSetup
    frequency: np.ndarray
    fig2: dict[str, SpectralResponse]
    fig2_notes: dict[str, str]
    passive_psd: SpectralResponse
    active_psd: dict[str, SpectralResponse]
    passive_step: EventResponse
    active_step: dict[str, EventResponse]
    designs: dict[str, Controller]
    control_laws: ComparisonTable | None
    law_psd: dict[str, SpectralResponse]
    effects: dict[str, dict[str, tuple[float, float]]]
    findings: list | None = None
    wheelbase: float = math.nan
    step_start: float = STEP_START
    claims: list = field(default_factory=list)
    robustness: object = None
    estimation: list = field(default_factory=list)
    limits: dict | None = None
    files: list[Path] = field(default_factory=list)

    @property
    def absolute_case(self) -> str:
        """Label of the paper's literal absolute-state law, shown for contrast.

        Examples
        --------
        A method of the results of the full run:

        >>> from fullcar.paper.reproduce import reproduce
        >>> results = reproduce()  # doctest: +SKIP
        >>> results.absolute_case  # doctest: +SKIP
        'li-chen [absolute law u = -Kx, unrealisable]'
        """
        return ABSOLUTE.format(scheme=self.setup.scheme)

    def rms_table(self) -> list[dict]:
        """RMS on the random road and peak in the step, passive and every scheme.

        Returns
        -------
        list of dict
            One row per case (``case``, ``rms <output>``, ``seat a_w (Wk)``,
            ``step peak <output>``, ...), SI units; ``schemes.csv``.

        Examples
        --------
        A method of the results of the full run:

        >>> from fullcar.paper.reproduce import reproduce
        >>> results = reproduce()  # doctest: +SKIP
        >>> [row["case"] for row in results.rms_table()][:3]  # doctest: +SKIP
        ['passive', 'balanced', 'comfort']
        """
        rows = []
        cases = [("passive", self.passive_psd, self.passive_step, None)]
        cases += [(name, self.active_psd[name], self.active_step[name], self.road_model(name))
                  for name in self.active_psd]
        for name, psd, stepped, road_model in cases:
            rms = psd.rms()
            row = {"case": name, "road model in the design": road_model or "none (passive)"}
            for out in REPORTED:
                row[f"rms {out}"] = rms[out]
            row["seat a_w (Wk)"] = weighted_rms(psd.frequency, psd.of("y8_ddot"), "Wk")
            for out in STEP_PEAKS:
                row[f"step peak {out}"] = float(np.abs(stepped.of(out)).max())
            for out in STEP_SETTLING:
                row[f"step settling {out}"] = _settling(stepped.time, stepped.of(out))
            row["step end suspension1_travel"] = float(stepped.of("suspension1_travel")[-1])
            rows.append(row)
        return rows

    def road_model(self, case: str) -> str:
        """The road model a case's law was designed with (``"independent"``, ``"preview"``, ...).

        Parameters
        ----------
        case : str
            A case of ``results.csv``: a scheme, the 8-DOF design, the absolute
            law, ``"law: <label>"`` (:data:`LAW_VARIANTS`), ``"effect: <car>"``
            (the paper's scheme) or a passive case.

        Returns
        -------
        str
            The design's road-model variant (``fullcar.design``), with "absolute
            law" added for the paper's literal law; ``"none (passive)"`` for a
            passive car.

        Examples
        --------
        >>> from fullcar.paper.reproduce import reproduce
        >>> results = reproduce()  # doctest: +SKIP
        >>> results.road_model("li-chen"), results.road_model("balanced")  # doctest: +SKIP
        ('independent', 'preview')
        """
        if case.startswith("law: "):
            return {label: variant for label, variant, _ in LAW_VARIANTS}.get(case[5:], "none (passive)")
        if case.startswith("effect: "):
            case = self.setup.scheme
        if case not in self.designs and case != self.absolute_case:
            return "none (passive)"
        scheme = self.setup.scheme if case == self.absolute_case else case
        variant = self.designs[scheme].road_model.variant
        return f"{variant}, absolute law" if case == self.absolute_case else variant

    def results(self) -> list[dict]:
        """Every quoted number: rows of case, signal, statistic, unit, value (SI units).

        Returns
        -------
        list of dict
            The rows of ``results.csv``, which :func:`fullcar.paper.claims.evaluate_claims` reads;
            each (case, signal, statistic) once.

        Examples
        --------
        A method of the results of the full run:

        >>> from fullcar.paper.reproduce import reproduce
        >>> results = reproduce()  # doctest: +SKIP
        >>> results.results()[0]["case"]  # doctest: +SKIP
        'fig2: quarter car (2-DOF)'
        """
        rows = []

        def add(case, signal, statistic, unit, value):
            rows.append({"case": case, "signal": signal, "statistic": statistic, "unit": unit, "value": float(value)})

        for label, response in self.fig2.items():
            for name, value in response.rms().items():
                add(f"fig2: {label}", name, "rms", response.units[response.outputs.index(name)], value)
            seat = response.outputs[-1]
            add(f"fig2: {label}", seat, "a_w Wk", "m/s^2", weighted_rms(response.frequency, response.of(seat), "Wk"))
            for f0 in SPOT_FREQUENCIES:
                add(f"fig2: {label}", seat, f"psd at {f0:g} Hz", "(m/s^2)^2/Hz", _psd_at(response, seat, f0))
        for row in self.rms_table():
            case = row["case"]
            for out in REPORTED:
                add(case, SIGNALS[out], "rms", UNITS[out], row[f"rms {out}"])
            add(case, "seat acceleration", "a_w Wk", "m/s^2", row["seat a_w (Wk)"])
            for out in STEP_PEAKS:
                add(case, SIGNALS[out], "step peak", UNITS[out], row[f"step peak {out}"])
            for out in STEP_SETTLING:
                add(case, SIGNALS[out], "step settling", "s", row[f"step settling {out}"])
            add(case, "left front working space", "end of step window", "m", row["step end suspension1_travel"])
        for label, response in self.law_psd.items():
            add(f"law: {label}", "seat acceleration", "a_w Wk", "m/s^2",
                weighted_rms(response.frequency, response.of("y8_ddot"), "Wk"))
            add(f"law: {label}", "body pitch acceleration", "rms", "rad/s^2", response.rms()["y7_ddot"])
        # The law's margins and road holding: the comparison table's (not needed by the claims).
        columns = {"travel rms max [m]": ("working space", "largest rms", "m"),
                   "tyre load rms / static max [-]": ("dynamic tyre load / static load", "largest rms", "-"),
                   "sigma_min(I+L) [-]": ("loop at the actuators", "sigma_min(I+L)", "-"),
                   "phase margin [deg]": ("loop at the actuators", "phase margin", "deg"),
                   "wheel hop damping [-]": ("wheel hop", "damping ratio", "-")}
        for row in self.control_laws.rows if self.control_laws is not None else ():
            for column, (signal, statistic, unit) in columns.items():
                value = row.get(column, math.nan)
                if math.isfinite(value):
                    add(f"law: {row['case']}", signal, statistic, unit, value)
        for row in self.estimation:
            for column, (signal, statistic, unit) in ESTIMATION_COLUMNS.items():
                value = row.get(column, math.nan)
                if math.isfinite(value):  # the sampled loop states no sigma_min
                    add(f"estimation: {row['scheme']}: {row['case']}", signal, statistic, unit, value)
        for case, signals in self.effects.items():
            for signal, (active, passive) in signals.items():
                unit = "rad/s^2" if "pitch" in signal else "m/s^2"
                add(f"effect: {case}", signal, "active rms", unit, active)
                add(f"effect: {case}", signal, "passive rms", unit, passive)
                add(f"effect: {case}", signal, "active / passive", "-", active / passive)
        return rows

    def summary(self) -> str:
        """The terminal summary: setup, the scheme table, the files written.

        Returns
        -------
        str
            What ``fullcar paper`` prints.

        Examples
        --------
        A method of the results of the full run:

        >>> from fullcar.paper.reproduce import reproduce
        >>> results = reproduce()  # doctest: +SKIP
        >>> print(results.summary().splitlines()[0])  # doctest: +SKIP
        Li & Chen (2002) reproduction — full8 car, LQ designed on full7 (seat lump), applied to full8 ...
        """
        s = self.setup
        lines = [
            "Li & Chen (2002) reproduction — full8 car, LQ designed on full7 "
            f"(seat {s.seat_rule}), applied to full8 road-relative, u = -K(x - X_r r)",
            f"road: ISO 8608 class {s.road_class}, {s.speed:g} m/s, isotropic left/right coherence, "
            f"exact wheelbase delay; step: {s.step_height * 100:g} cm under the {s.step_side} wheels",
            "",
        ]
        table = self.rms_table()
        units = {"y5_ddot": "m/s²", "y6_ddot": "rad/s²", "y7_ddot": "rad/s²", "y8_ddot": "m/s²",
                 "suspension1_travel": "mm", "suspension2_travel": "mm", "tyre1_load": "N", "u1_force": "N"}
        case_width = max(len(c["case"]) for c in table) + 2

        def block(title: str, key: str, outputs) -> list[str]:
            head = f"{title:<{case_width}}" + "".join(f"{out:>20}" for out in outputs)
            unit_row = f"{'':<{case_width}}" + "".join(f"{'[' + units[out] + ']':>20}" for out in outputs)
            rows = [head, unit_row, "-" * len(head)]
            for c in table:
                cells = "".join(f"{c[key + out] * (1e3 if units[out] == 'mm' else 1.0):>20.4g}" for out in outputs)
                rows.append(f"{c['case']:<{case_width}}" + cells)
            return rows

        lines.append("Fig. 2, passive, RMS on the random road:")
        for label, response in self.fig2.items():
            rms = response.rms()
            pitch = f"pitch {rms['body pitch acceleration']:.4g} rad/s², " if "body pitch acceleration" in rms else ""
            lines.append(f"  {label:<48} {pitch}seat {rms[response.outputs[-1]]:.4g} m/s² "
                         f"({self.fig2_notes[label]})")
        lines.append("")
        lines += block("RMS, random road", "rms ", REPORTED)
        lines += ["", "ISO 2631-1, Wk-weighted RMS seat acceleration a_w:"]
        for c in table:
            a_w = c["seat a_w (Wk)"]
            lines.append(f"  {c['case']:<{case_width}} {a_w:.3f} m/s²  ({', '.join(comfort_reactions(a_w))})")
        lines += [""] + block("peak, step", "step peak ", ("y5_ddot", "y8_ddot", "suspension1_travel"))
        lines += ["", f"Control law of '{s.scheme}' (conclusions 5b, 5c), on full8 with isotropic coherence "
                  "and the exact delay:"]
        for row in self.control_laws.rows:
            lines.append(f"  {row['case']:<48} seat a_w {row['seat a_w Wk [m/s^2]']:.4f} m/s², "
                         f"pitch {row['y7_ddot rms [rad/s^2]']:.4f} rad/s², "
                         f"tyre load/static {row['tyre load rms / static max [-]']:.4f}")
        if self.claims:
            lines += ["", "Verdicts (report.md: rules, factors, robustness at 10-30 m/s and road classes B-D):"]
            lines += [f"  {c.id:<5} {c.verdict}" for c in self.claims]
            lines += [f"  changes: {change}" for change in self.robustness.changes()]
        if self.files:
            lines += ["", "wrote: " + ", ".join(str(p) for p in self.files)]
        return "\n".join(lines)


def _psd_at(response: SpectralResponse, name: str, f0: float) -> float:
    """The PSD of ``name`` at ``f0`` Hz, interpolated linearly between grid points."""
    return float(np.interp(f0, response.frequency, response.of(name)))


def _settling(t: np.ndarray, y: np.ndarray) -> float:
    """Time after which |y| stays below SETTLING_SHARE of its peak, s."""
    above = np.flatnonzero(np.abs(y) > SETTLING_SHARE * np.abs(y).max())
    return float(t[above[-1]]) if above.size else 0.0


def _seat_point(car: Vehicle) -> tuple[float, float, float]:
    """(x, y) of the 8-DOF car's seat mount from its body's centre of mass, m, and its front axle's x."""
    module = car.module
    mount = module.point_positions(car.params)[module.POINTS.index(module.SEATS[0]["mount"])]
    return float(mount[0]), float(mount[1]), float(car.road_input_positions()[:, 0].max())


def reproduce(setup: PaperSetup = PaperSetup(), out_dir: str | Path | None = None,
              findings: list | None = None, *, full: bool = True) -> PaperResults:
    """Run the reproduction; with ``out_dir``, write figures, CSVs, ``report.md`` and JSON there.

    With ``full=False`` only what the claims' rules read is computed (the
    paper's scheme, its 8-DOF design and the law variants, without the other
    schemes, the absolute law and the laws' margins and events); every number
    both runs compute is computed the same way, so a claim's numbers do not
    depend on which run gave them (:mod:`fullcar.paper.robustness`).

    Parameters
    ----------
    setup : PaperSetup
        Every choice of the run (default: the paper's, as read).
    out_dir : str or Path, optional
        Written as a set: a failed or interrupted run leaves the old files.
    findings : list of dict, optional
        The paper check's findings (``fullcar check-paper --json``), for the
        report's errata table.
    full : bool
        Compute everything (default), or only the claims' numbers.

    Returns
    -------
    PaperResults
        Every response, design and table; ``files`` lists what was written.

    Examples
    --------
    The full run takes several seconds (``fullcar paper`` is this call):

    >>> from fullcar.paper.reproduce import PaperSetup, reproduce
    >>> results = reproduce(PaperSetup(), out_dir="paper")  # doctest: +SKIP
    >>> sorted(path.name for path in results.files)  # doctest: +SKIP
    ['claims.csv', 'control_laws.csv', 'control_laws_psd.csv', 'fig2.csv', 'fig2_model_comparison.png',
     'fig4_active_passive_psd.png', 'fig5_step_response.png', 'fig_control_laws.png', 'fig_limits_step.png',
     'limits_step.csv', 'psd.csv', 'report.md', 'results.csv', 'schemes.csv', 'step.csv', 'summary.json']
    >>> seat = results.passive_psd.rms()["y8_ddot"], results.active_psd["li-chen"].rms()["y8_ddot"]  # doctest: +SKIP
    >>> [round(rms, 3) for rms in seat]  # m/s^2, passive and active  # doctest: +SKIP
    [0.664, 0.354]

    Fig. 2's models, the cases ``results.fig2`` holds, are fixed in advance:

    >>> from fullcar.paper.reproduce import FIG2_MODELS
    >>> [model for _, model, _, _ in FIG2_MODELS][:5]
    ['quarter2', 'half4', 'half5', 'full7', 'full8']
    """
    if full:
        from fullcar.paper.forked import beside
        from fullcar.paper.robustness import other_conditions

        # The other operating conditions, the estimation cost and the step with limits need nothing of this
        # run: they start now, beside it, in two processes.
        others, side = beside(other_conditions, setup, _claims_only), beside(_side_work, setup)
    car = Vehicle("full8")
    design_model = Vehicle("full7", seat=setup.seat_rule)
    spectrum = RoadSpectrum.from_class(setup.road_class)
    # The road has no content outside its band: the grid covers the band's image at this speed.
    low = max(setup.f_min or 0.0, spectrum.band[0] * setup.speed)
    high = min(setup.f_max or math.inf, spectrum.band[1] * setup.speed)
    f = np.logspace(math.log10(low), math.log10(high), setup.n_frequencies)
    seat_x, seat_y, front_x = _seat_point(car)
    fig2, notes = {}, {}
    for label, model, coherence, front_rear in FIG2_MODELS if full else CLAIM_FIG2:
        vehicle = car if model == "full8" else Vehicle(model, seat=setup.seat_rule)
        # The seat mount, from this model's own centre of mass (its front axle moves with the lumped seat).
        shift = float(vehicle.road_input_positions()[:, 0].max()) - front_x
        signals = _BodySignals(vehicle, (seat_x + shift, seat_y))
        fig2[label] = road_response(signals, spectrum, setup.speed, f, list(signals.outputs), coherence=coherence,
                                    front_rear=front_rear)
        notes[label] = signals.seat_note
    names = scheme_names() if full else [setup.scheme]
    designs = {name: design(design_model, name, speed=setup.speed, spectrum=spectrum) for name in names}
    loops = {name: c.close(car) for name, c in designs.items()}
    # The paper's claim that the 7-DOF design suffices, against the same scheme designed on the 8-DOF car.
    full_design = EIGHT_DOF.format(scheme=setup.scheme)
    designs[full_design] = design(car, setup.scheme, speed=setup.speed, spectrum=spectrum)
    loops[full_design] = designs[full_design].close(car)
    if full:
        loops[ABSOLUTE.format(scheme=setup.scheme)] = designs[setup.scheme].close(car, law="absolute")
    passive_psd = road_response(car, spectrum, setup.speed, f, list(REPORTED))
    active_psd = {name: road_response(loop, spectrum, setup.speed, f, list(REPORTED)) for name, loop in loops.items()}
    t = np.arange(0.0, setup.step_duration + setup.step_dt / 2, setup.step_dt)
    event = step(setup.step_height, car.road_input_positions(), setup.speed, start=STEP_START, side=setup.step_side)
    passive_step = road_event_response(car, event, t, outputs=list(car.outputs))
    active_step = {name: road_event_response(loop, event, t, outputs=list(car.outputs)) for name, loop in loops.items()}
    laws = {"passive": car}
    for label, variant, coherence_form in LAW_VARIANTS:
        controller = design(design_model, setup.scheme, variant=variant, coherence_form=coherence_form,
                            speed=setup.speed, spectrum=spectrum)
        laws[label] = controller.close(car)
    law_psd = {label: road_response(loop, spectrum, setup.speed, f, ["y7_ddot", "y8_ddot"])
               for label, loop in laws.items() if label != "passive"}
    control_laws = (evaluate(laws, spectrum=spectrum, speed=setup.speed, f=f, duration=LAW_EVENT_DURATION,
                             dt=setup.step_dt) if full else None)
    effects = _control_effects(designs[setup.scheme], car, design_model, spectrum, setup, f, (seat_x, seat_y, front_x))
    results = PaperResults(setup, f, fig2, notes, passive_psd, active_psd, passive_step, active_step, designs,
                           control_laws, law_psd, effects, findings,
                           float(np.ptp(car.road_input_positions()[:, 0])))
    pending = None
    if full:
        from fullcar.paper.claims import evaluate_claims

        results.claims = evaluate_claims(results.results(), setup.scheme)
        pending = functools.partial(_complete, others=others, side=side)
    if out_dir is not None:
        from fullcar.paper.output import write

        # The figures are drawn while the forked process finishes; what it computed is waited for after them.
        results.files = write(results, Path(out_dir), pending=pending)
    elif pending is not None:
        pending(results)
    return results


def _complete(results: PaperResults, others, side) -> None:
    """Fill in what the forked processes computed (:func:`fullcar.paper.forked.beside`'s ``finish`` callables)."""
    from fullcar.paper.robustness import assemble

    results.robustness = assemble(results.setup, results.claims, others())
    results.estimation, results.limits = side()


def _claims_only(setup: PaperSetup) -> PaperResults:
    """A run for the claims' numbers only (:mod:`fullcar.paper.robustness`)."""
    return reproduce(setup, full=False)


def _side_work(setup: PaperSetup) -> tuple[list[dict], dict]:
    """What a forked process computes beside the headline run: the estimation cost and the step with limits
    (:func:`fullcar.paper.limits.limits_study`)."""
    from fullcar.paper.limits import limits_study

    return _estimation_cost(setup), limits_study(setup, STEP_START)


def _estimation_cost(setup: PaperSetup) -> list[dict]:
    """The control-law section's estimation cost: per scheme (the paper's, then :data:`ESTIMATION_SCHEMES`),
    full-state LQ, LQG with :data:`ESTIMATION_SENSORS` and that LQG at :data:`ESTIMATION_RATE`, designed on
    the 7-DOF model and applied to the 8-DOF car, at the headline's road class and speed."""
    from fullcar.design.estimation_cost import estimation_cost

    schemes = [setup.scheme] + [s for s in ESTIMATION_SCHEMES if s != setup.scheme]
    return estimation_cost(Vehicle("full7", seat=setup.seat_rule), schemes, ESTIMATION_SENSORS,
                           plant=Vehicle("full8"), rate=ESTIMATION_RATE,
                           spectrum=RoadSpectrum.from_class(setup.road_class), speed=setup.speed)


def _control_effects(controller, car, design_model, spectrum, setup, f, seat) -> dict[str, dict]:
    """Section 4.2 a: the scheme's effect (active and passive RMS of body pitch and of the seat, or the floor
    under it) on the 8-DOF car, on the 7-DOF model it was designed on, and on the 8-DOF car without coherence
    or without the delay."""
    seat_x, seat_y, front_x = seat
    shift = float(design_model.road_input_positions()[:, 0].max()) - front_x
    cases = {"8-DOF car": (car, "isotropic", "delay"),
             "7-DOF design model (floor under the seat)": (design_model, "isotropic", "delay"),
             "8-DOF car without coherence": (car, "none", "delay"),
             "8-DOF car without delay (uncorrelated)": (car, "isotropic", "independent")}
    out = {}
    for label, (plant, coherence, front_rear) in cases.items():
        point = (seat_x + (shift if plant is design_model else 0.0), seat_y)
        passive = _BodySignals(plant, point)
        names = ["body pitch acceleration", passive.outputs[-1]]  # the seat, or the floor under it
        rms = [road_response(system, spectrum, setup.speed, f, names, coherence=coherence,
                             front_rear=front_rear).rms()
               for system in (_BodySignals(controller.close(plant), point), passive)]
        out[label] = {name: (rms[0][name], rms[1][name]) for name in names}
    return out

