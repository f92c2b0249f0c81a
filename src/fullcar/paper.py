"""Reproduction of Li & Chen (2002): model comparison, LQ control, random and step roads.

The paper gives no numbers, so this pipeline states every choice it makes
(:class:`PaperSetup`): the default passenger car (docs/parameters.md), an ISO
8608 class C road at the paper's 72 km/h, an isotropic left/right coherence
and the exact wheelbase delay, a 5 cm step under the left wheels, and three LQ
schemes designed on the 7-DOF model (seat lumped into the body, as the
paper's Fig. 3 neglects only the seat's own motion) and applied to the 8-DOF
car through the state map.

Figures (the paper's numbering):

* Fig. 2 — passive model comparison, PSD of body pitch and seat acceleration:
  the full 8-DOF model, the same without left/right coherence, without the
  front-to-rear delay, and the 7-DOF model (no seat);
* Fig. 4 — active against passive, the same two PSDs;
* Fig. 5 — step response, body and seat acceleration, left and right front
  suspension working space;

and a table of RMS values on the random road and peaks in the step for the
passive car, each scheme, and the Figs. 4/5 scheme designed on the 8-DOF car
itself (the paper's claim that the 7-DOF design model suffices).
"""

from __future__ import annotations

import csv
import math
from dataclasses import asdict, dataclass, field
from pathlib import Path

import numpy as np

from fullcar.comfort import comfort_reactions, weighted_rms
from fullcar.design import LQRDesign, lqr_design
from fullcar.errors import ArgumentTypeError, InputError
from fullcar.files import json_text
from fullcar.response import SpectralResponse, road_response
from fullcar.road import DEFAULT_BAND, RoadSpectrum, class_gd0, step
from fullcar.simulate import EventResponse, road_event_response
from fullcar.validation import MAX_WEIGHT, choice, in_range, integer, positive, speed as check_speed
from fullcar.vehicle import Vehicle

__all__ = ["PaperSetup", "PaperResults", "SCHEMES", "reproduce"]

# Reference magnitudes for the LQ weights (Bryson's rule: weight = 1/ref²):
# what counts as "large" for each signal on a passenger car.
_ACCEL_REF = 1.0        # m/s², rad/s²
_TRAVEL_REF = 0.05      # m, suspension working space
_TYRE_REF = 0.005       # m, dynamic tyre deflection
_FORCE_REF = 1000.0     # N

#: Largest step height, m: a kerb; beyond it a linear ride model says little.
MAX_STEP_HEIGHT = 0.5
#: Most time samples of the step simulation.
MAX_STEP_SAMPLES = 1_000_000
#: Most points of the frequency grid.
MAX_FREQUENCIES = 100_000

#: The control schemes compared: which outputs each penalises.
SCHEMES: dict[str, dict[str, float]] = {
    "comfort": {"y5_ddot": _ACCEL_REF**-2, "y6_ddot": _ACCEL_REF**-2, "y7_ddot": _ACCEL_REF**-2},
    "comfort+travel": {"y5_ddot": _ACCEL_REF**-2, "y6_ddot": _ACCEL_REF**-2, "y7_ddot": _ACCEL_REF**-2,
                       **{f"suspension{i}_travel": _TRAVEL_REF**-2 for i in range(1, 5)}},
    "comfort+travel+tyre": {"y5_ddot": _ACCEL_REF**-2, "y6_ddot": _ACCEL_REF**-2, "y7_ddot": _ACCEL_REF**-2,
                            **{f"suspension{i}_travel": _TRAVEL_REF**-2 for i in range(1, 5)},
                            **{f"tyre{i}_deflection": _TYRE_REF**-2 for i in range(1, 5)}},
}

#: Outputs reported for every case (8-DOF names).
REPORTED = ("y5_ddot", "y6_ddot", "y7_ddot", "y8_ddot", "suspension1_travel", "suspension2_travel",
            "tyre1_load", "u1_force")


@dataclass(frozen=True)
class PaperSetup:
    """Every choice of the reproduction (SI units)."""

    speed: float = 20.0                  # m/s (72 km/h, the paper's)
    road_class: str = "C"                # ISO 8608
    step_height: float = 0.05            # m
    step_side: str = "left"
    step_duration: float = 3.0           # s
    step_dt: float = 0.001               # s
    seat_rule: str = "lump"              # how the 7-DOF design model treats the seat
    scheme: str = "comfort+travel"       # the scheme of Figs. 4 and 5
    input_weight: float = _FORCE_REF**-2  # 1/N² per actuator
    f_min: float = 0.1                   # Hz (raised to the road band's lower edge n1·v)
    f_max: float = 50.0                  # Hz (lowered to n2·v)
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

        check(class_gd0, self.road_class)
        speed = check(check_speed, "speed", self.speed)
        check(in_range, "step_height", self.step_height, 0.0, MAX_STEP_HEIGHT, "m", low_open=True)
        duration = check(positive, "step_duration", self.step_duration, "s")
        dt = check(positive, "step_dt", self.step_dt, "s")
        if duration is not None and dt is not None and duration / dt > MAX_STEP_SAMPLES:
            problems.append(f"step_dt: step_duration / step_dt = {duration / dt:.3g} samples, more than "
                            f"{MAX_STEP_SAMPLES:,}; take a larger step_dt or a shorter step_duration")
        check(in_range, "input_weight", self.input_weight, 0.0, MAX_WEIGHT, "1/N^2", low_open=True)
        f_min = check(positive, "f_min", self.f_min, "Hz")
        f_max = check(positive, "f_max", self.f_max, "Hz")
        if f_min is not None and f_max is not None and f_max <= f_min:
            problems.append(f"f_max: must exceed f_min = {f_min:g} Hz, got {f_max:g}")
        elif speed is not None and f_min is not None and f_max is not None:
            n1, n2 = DEFAULT_BAND
            if max(f_min, n1 * speed) >= min(f_max, n2 * speed):
                problems.append(f"speed: at {speed:g} m/s the road's band {n1 * speed:.3g}-{n2 * speed:.3g} Hz "
                                f"misses the frequency grid f_min..f_max = {f_min:g}-{f_max:g} Hz")
        check(choice, "scheme", self.scheme, tuple(SCHEMES))
        check(choice, "seat_rule", self.seat_rule, ("drop", "lump"))
        check(choice, "step_side", self.step_side, ("both", "left", "right"))
        check(integer, "n_frequencies", self.n_frequencies, 10, MAX_FREQUENCIES)
        if problems:
            raise InputError("; ".join(problems))


@dataclass
class PaperResults:
    setup: PaperSetup
    frequency: np.ndarray
    fig2: dict[str, SpectralResponse]
    passive_psd: SpectralResponse
    active_psd: dict[str, SpectralResponse]
    passive_step: EventResponse
    active_step: dict[str, EventResponse]
    designs: dict[str, LQRDesign]
    files: list[Path] = field(default_factory=list)

    def rms_table(self) -> list[dict]:
        """RMS on the random road and peak in the step, passive and every scheme."""
        rows = []
        cases = [("passive", self.passive_psd, self.passive_step)]
        cases += [(name, self.active_psd[name], self.active_step[name]) for name in self.designs]
        for name, psd, stepped in cases:
            rms = psd.rms()
            row = {"case": name}
            for out in REPORTED:
                row[f"rms {out}"] = rms[out]
            row["seat a_w (Wk)"] = weighted_rms(psd.frequency, psd.of("y8_ddot"), "Wk")
            for out in ("y5_ddot", "y8_ddot", "suspension1_travel"):
                row[f"step peak {out}"] = float(np.abs(stepped.output(out)).max())
            rows.append(row)
        return rows

    def summary(self) -> str:
        """The terminal summary: setup, the scheme table, the files written."""
        s = self.setup
        lines = [
            "Li & Chen (2002) reproduction — full8 car, LQ designed on full7 "
            f"(seat {s.seat_rule}), applied to full8",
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
            seat = f", seat {rms['y8_ddot']:.4g} m/s²" if "y8_ddot" in rms else ""
            lines.append(f"  {label:<38} pitch {rms['y7_ddot']:.4g} rad/s²{seat}")
        lines.append("")
        lines += block("RMS, random road", "rms ", REPORTED)
        lines += ["", "ISO 2631-1, Wk-weighted RMS seat acceleration a_w:"]
        for c in table:
            a_w = c["seat a_w (Wk)"]
            lines.append(f"  {c['case']:<{case_width}} {a_w:.3f} m/s²  ({', '.join(comfort_reactions(a_w))})")
        lines += [""] + block("peak, step", "step peak ", ("y5_ddot", "y8_ddot", "suspension1_travel"))
        if self.files:
            lines += ["", "wrote: " + ", ".join(str(p) for p in self.files)]
        return "\n".join(lines)


def reproduce(setup: PaperSetup = PaperSetup(), out_dir: str | Path | None = None) -> PaperResults:
    """Run the reproduction; with ``out_dir``, write figures, CSV and JSON there.

    ``out_dir`` is checked before any work and written as a set: a failed or
    interrupted run leaves its old files as they were.
    """
    if out_dir is not None:
        from fullcar.files import check_output_dir

        check_output_dir(out_dir)
    car = Vehicle("full8")
    design_model = Vehicle("full7", seat=setup.seat_rule)
    spectrum = RoadSpectrum.from_class(setup.road_class)
    # The road has no content outside its band: the grid covers the band's image at this speed.
    low = max(setup.f_min, spectrum.band[0] * setup.speed)
    high = min(setup.f_max, spectrum.band[1] * setup.speed)
    f = np.logspace(math.log10(low), math.log10(high), setup.n_frequencies)
    fig2_outputs = ["y7_ddot", "y8_ddot"]
    fig2 = {
        "8-DOF: seat, coherence, delay": road_response(car, spectrum, setup.speed, f, fig2_outputs),
        "8-DOF without left/right coherence": road_response(car, spectrum, setup.speed, f, fig2_outputs, coherence="none"),
        "8-DOF without front/rear delay": road_response(car, spectrum, setup.speed, f, fig2_outputs, front_rear="independent"),
        "7-DOF (no seat)": road_response(design_model, spectrum, setup.speed, f, ["y7_ddot"]),
    }
    designs = {name: lqr_design(design_model, weights, setup.input_weight) for name, weights in SCHEMES.items()}
    gains = {name: d.gain_for(car) for name, d in designs.items()}
    # The paper's claim that the 7-DOF design suffices, against the same scheme designed on the 8-DOF car.
    full_design = f"{setup.scheme} (8-DOF design)"
    designs[full_design] = lqr_design(car, SCHEMES[setup.scheme], setup.input_weight)
    gains[full_design] = designs[full_design].gain
    passive_psd = road_response(car, spectrum, setup.speed, f, list(REPORTED))
    active_psd = {name: road_response(car, spectrum, setup.speed, f, list(REPORTED), gain=K) for name, K in gains.items()}
    t = np.arange(0.0, setup.step_duration + setup.step_dt / 2, setup.step_dt)
    event = step(setup.step_height, car.road_input_positions(), setup.speed, start=0.1, side=setup.step_side)
    passive_step = road_event_response(car.module, car.params, event, t)
    active_step = {name: road_event_response(car.module, car.params, event, t, gain=K) for name, K in gains.items()}
    results = PaperResults(setup, f, fig2, passive_psd, active_psd, passive_step, active_step, designs)
    if out_dir is not None:
        results.files = _write(results, Path(out_dir))
    return results


def _write(results: PaperResults, out: Path) -> list[Path]:
    """Write every output to a staging folder, then move them into ``out`` as a
    set (:func:`fullcar.files.atomic_directory`): a failed or interrupted run
    leaves the old set of files, never a mixture of old and new."""
    from fullcar.files import atomic_directory

    with atomic_directory(out) as staging:
        written = _write_files(results, staging)
    return [out / path.relative_to(staging) for path in written]


def _write_files(results: PaperResults, out: Path) -> list[Path]:
    from fullcar import plots

    files = plots.paper_figures(results, out)
    table = results.rms_table()
    path = out / "schemes.csv"
    with open(path, "w", newline="", encoding="utf-8") as handle:
        writer = csv.DictWriter(handle, fieldnames=list(table[0]))
        writer.writeheader()
        writer.writerows(table)
    files.append(path)
    path = out / "psd.csv"
    with open(path, "w", newline="", encoding="utf-8") as handle:
        writer = csv.writer(handle)
        cases = [("passive", results.passive_psd)] + list(results.active_psd.items())
        writer.writerow(["frequency [Hz]"] + [f"{c} {o} [({u})^2/Hz]" for c, r in cases for o, u in zip(r.outputs, r.units)])
        for k, freq in enumerate(results.frequency):
            writer.writerow([f"{freq:.6g}"] + [f"{r.psd[k, j]:.6e}" for _, r in cases for j in range(len(r.outputs))])
    files.append(path)
    path = out / "summary.json"
    path.write_text(json_text({
        "setup": asdict(results.setup),
        "schemes": {name: {"output_weights": d.output_weights, "input_weights": d.input_weights}
                    for name, d in results.designs.items()},
        "table": table,
    }, what="summary.json"), encoding="utf-8")
    files.append(path)
    return files
