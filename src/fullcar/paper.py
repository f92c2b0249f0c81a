"""Reproduction of Li & Chen (2002): model comparison, LQ control, random and step roads.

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

Figures (the paper's numbering):

* Fig. 2 — passive model comparison, PSD of body pitch and seat acceleration:
  the full 8-DOF model, the same without left/right coherence, without the
  front-to-rear delay, and the 7-DOF model (no seat);
* Fig. 4 — active (the paper's scheme as read, ``li-chen``) against passive,
  the same two PSDs;
* Fig. 5 — step response, body and seat acceleration, left and right front
  suspension working space;

and a table of RMS values on the random road and peaks in the step for the
passive car, each scheme, the Figs. 4/5 scheme designed on the 8-DOF car
itself (the paper's claim that the 7-DOF design model suffices) and under the
absolute law; and the control-law claims (conclusions 5b and 5c): the paper's
scheme designed without road knowledge, with wheelbase preview, and with
preview and left/right coherence in the law, both ways
(:func:`fullcar.design.evaluate.evaluate`).
"""

from __future__ import annotations

import csv
import json
import math
from dataclasses import asdict, dataclass, field
from pathlib import Path

import numpy as np

from fullcar.comfort import comfort_reactions, weighted_rms
from fullcar.design import Controller, design, scheme_names
from fullcar.design.evaluate import ComparisonTable, evaluate
from fullcar.errors import InputError
from fullcar.response import SpectralResponse, road_response
from fullcar.road import RoadSpectrum, class_gd0, step
from fullcar.simulate import EventResponse, road_event_response
from fullcar.validation import choice, positive
from fullcar.vehicle import Vehicle

__all__ = ["PaperSetup", "PaperResults", "reproduce", "ABSOLUTE", "EIGHT_DOF"]

#: Case labels beside the scheme names.
ABSOLUTE = "{scheme} [absolute law u = -Kx, unrealisable]"
EIGHT_DOF = "{scheme} (8-DOF design)"
#: Road models of the control-law comparison: (label, variant, coherence form).
LAW_VARIANTS = (("no road knowledge", "independent", None),
                ("wheelbase preview", "preview", None),
                ("preview + coherence (correlated noise)", "preview+coherence", "correlated"),
                ("preview + coherence (common/difference filters)", "preview+coherence", "filters"))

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
    scheme: str = "li-chen"              # the scheme of Figs. 4 and 5 (shipped: fullcar.design.scheme_names())
    f_min: float = 0.1                   # Hz (raised to the road band's lower edge n1·v)
    f_max: float = 50.0                  # Hz (lowered to n2·v)
    n_frequencies: int = 1500

    def __post_init__(self):
        class_gd0(self.road_class)
        positive("speed", self.speed, "m/s")
        positive("step_height", self.step_height, "m")
        positive("step_duration", self.step_duration, "s")
        positive("step_dt", self.step_dt, "s")
        positive("f_min", self.f_min, "Hz")
        if positive("f_max", self.f_max, "Hz") <= self.f_min:
            raise InputError(f"f_max: must exceed f_min = {self.f_min} Hz, got {self.f_max}")
        choice("scheme", self.scheme, tuple(scheme_names()))
        choice("seat_rule", self.seat_rule, ("drop", "lump"))
        choice("step_side", self.step_side, ("both", "left", "right"))
        if isinstance(self.n_frequencies, bool) or not isinstance(self.n_frequencies, int) or self.n_frequencies < 10:
            raise InputError(f"n_frequencies: must be an integer >= 10, got {self.n_frequencies!r}")


@dataclass
class PaperResults:
    setup: PaperSetup
    frequency: np.ndarray
    fig2: dict[str, SpectralResponse]
    passive_psd: SpectralResponse
    active_psd: dict[str, SpectralResponse]
    passive_step: EventResponse
    active_step: dict[str, EventResponse]
    designs: dict[str, Controller]
    control_laws: ComparisonTable | None = None
    files: list[Path] = field(default_factory=list)

    @property
    def absolute_case(self) -> str:
        """Label of the paper's literal absolute-state law, shown for contrast."""
        return ABSOLUTE.format(scheme=self.setup.scheme)

    def rms_table(self) -> list[dict]:
        """RMS on the random road and peak in the step, passive and every scheme."""
        rows = []
        cases = [("passive", self.passive_psd, self.passive_step)]
        cases += [(name, self.active_psd[name], self.active_step[name]) for name in self.active_psd]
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
            seat = f", seat {rms['y8_ddot']:.4g} m/s²" if "y8_ddot" in rms else ""
            lines.append(f"  {label:<38} pitch {rms['y7_ddot']:.4g} rad/s²{seat}")
        lines.append("")
        lines += block("RMS, random road", "rms ", REPORTED)
        lines += ["", "ISO 2631-1, Wk-weighted RMS seat acceleration a_w:"]
        for c in table:
            a_w = c["seat a_w (Wk)"]
            lines.append(f"  {c['case']:<{case_width}} {a_w:.3f} m/s²  ({', '.join(comfort_reactions(a_w))})")
        lines += [""] + block("peak, step", "step peak ", ("y5_ddot", "y8_ddot", "suspension1_travel"))
        if self.control_laws is not None:
            lines += ["", f"Control law of '{s.scheme}' (conclusions 5b, 5c), on full8 with isotropic coherence "
                      "and the exact delay:"]
            for row in self.control_laws.rows:
                lines.append(f"  {row['case']:<48} seat a_w {row['seat a_w Wk [m/s^2]']:.4f} m/s², "
                             f"pitch {row['y7_ddot rms [rad/s^2]']:.4f} rad/s², "
                             f"tyre load/static {row['tyre load rms / static max [-]']:.4f}")
        if self.files:
            lines += ["", "wrote: " + ", ".join(str(p) for p in self.files)]
        return "\n".join(lines)


def reproduce(setup: PaperSetup = PaperSetup(), out_dir: str | Path | None = None) -> PaperResults:
    """Run the reproduction; with ``out_dir``, write figures, CSV and JSON there."""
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
    designs = {name: design(design_model, name, speed=setup.speed, spectrum=spectrum) for name in scheme_names()}
    loops = {name: c.close(car) for name, c in designs.items()}
    # The paper's claim that the 7-DOF design suffices, against the same scheme designed on the 8-DOF car.
    full_design = EIGHT_DOF.format(scheme=setup.scheme)
    designs[full_design] = design(car, setup.scheme, speed=setup.speed, spectrum=spectrum)
    loops[full_design] = designs[full_design].close(car)
    absolute = ABSOLUTE.format(scheme=setup.scheme)
    loops[absolute] = designs[setup.scheme].close(car, law="absolute")
    passive_psd = road_response(car, spectrum, setup.speed, f, list(REPORTED))
    active_psd = {name: road_response(loop, spectrum, setup.speed, f, list(REPORTED)) for name, loop in loops.items()}
    t = np.arange(0.0, setup.step_duration + setup.step_dt / 2, setup.step_dt)
    event = step(setup.step_height, car.road_input_positions(), setup.speed, start=0.1, side=setup.step_side)
    passive_step = road_event_response(car, event, t, outputs=list(car.outputs))
    active_step = {name: road_event_response(loop, event, t, outputs=list(car.outputs)) for name, loop in loops.items()}
    laws = {"passive": car}
    for label, variant, coherence in LAW_VARIANTS:
        controller = design(design_model, setup.scheme, variant=variant, coherence=coherence, speed=setup.speed,
                            spectrum=spectrum)
        laws[label] = controller.close(car)
    control_laws = evaluate(laws, spectrum=spectrum, speed=setup.speed, f=f, duration=setup.step_duration,
                            dt=setup.step_dt)
    results = PaperResults(setup, f, fig2, passive_psd, active_psd, passive_step, active_step, designs, control_laws)
    if out_dir is not None:
        results.files = _write(results, Path(out_dir))
    return results


def _json_row(row: dict) -> dict:
    """Strict JSON: NaN (not applicable, e.g. a passive car's margins) as null, an unbounded margin as "inf"."""
    def value(v):
        if isinstance(v, float) and not math.isfinite(v):
            return "inf" if v > 0 else None
        return v

    return {k: value(v) for k, v in row.items()}


def _write(results: PaperResults, out: Path) -> list[Path]:
    from fullcar import plots

    out.mkdir(parents=True, exist_ok=True)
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
    if results.control_laws is not None:
        files.append(results.control_laws.to_csv(out / "control_laws.csv"))
    path = out / "summary.json"
    path.write_text(json.dumps({
        "setup": asdict(results.setup),
        "law": "road-relative u = -K(x - X_r r) unless the case says absolute",
        "schemes": {name: {"label": d.label, "output_weights": d.output_weights, "input_weights": d.input_weights,
                           "measured": d.measured_signals()}
                    for name, d in results.designs.items()},
        "table": table,
        "control_laws": [_json_row(r) for r in results.control_laws.rows] if results.control_laws is not None else [],
    }, indent=2, allow_nan=False), encoding="utf-8")
    files.append(path)
    return files
