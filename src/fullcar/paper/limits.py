"""The paper's step against the car's limits: the linear run's validity flags and the run with limits beside it.

The reproduction's step (Fig. 5) is linear: its tyre loads may fall below
zero (the tyre would pull the road) and its travels may pass the stops. This
section states both for the passive car and the paper's scheme, and runs the
same step with the default car's limits (:func:`fullcar.limits.default_limits`:
stops, tyre lift-off, the asymmetric dampers, 3 kN actuators) by
:func:`fullcar.analysis.nonlinear.simulate_limits`. It writes
``limits_step.csv`` (time histories, linear and limited) and
``fig_limits_step.png`` and ``.svg`` (:func:`fullcar.paper.figures.figure_limits_step`),
and returns the Markdown section of ``report.md``.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from fullcar.analysis.nonlinear import simulate_limits
from fullcar.files import atomic_file
from fullcar.limits import default_limits, static_element_forces
from fullcar.road import step
from fullcar.vehicle import Vehicle

__all__ = ["limits_study", "limits_section"]


def _linear(response, car, names):
    """(travel (N, c), total tyre load (N, c)) of a linear EventResponse."""
    module = car.module
    static = static_element_forces(car)[[module.ELEMENTS.index(c["tyre"]) for c in module.CORNERS]]
    travel = np.column_stack([response.of(f"{c['suspension']}_travel") for c in module.CORNERS])
    load = np.column_stack([response.of(f"{c['tyre']}_load") for c in module.CORNERS]) + static
    seat = np.abs(response.of(names[0])).max()
    return travel, load, seat


def limits_study(setup, step_start: float) -> dict:
    """The step against the default car's limits, computed from the setup alone (no headline run needed).

    ``fullcar paper`` runs it in the forked process beside the headline run
    (:func:`fullcar.paper.forked.beside`), so it costs no wall time; it
    designs the paper's scheme on the 7-DOF model as the headline run does
    (the same deterministic design) and applies it to the 8-DOF car.

    Parameters
    ----------
    setup : PaperSetup
        The headline's setup (scheme, road class and speed of the design; the step).
    step_start : float
        When the front wheels meet the step, s (the reproduction's ``STEP_START``).

    Returns
    -------
    dict
        Plain data (it crosses a pipe): ``lines`` (the Markdown section), ``t`` (s),
        ``tyres``, ``suspensions``, ``scheme``, and the scheme's ``load``/``travel`` (N, m) linear and
        ``limited_load``/``limited_travel`` with limits, each of shape (len(t), corners).

    Examples
    --------
    >>> from fullcar.paper.limits import limits_study
    >>> from fullcar.paper.reproduce import PaperSetup
    >>> study = limits_study(PaperSetup(step_duration=1.0), 0.1)  # doctest: +SKIP
    >>> study["lines"][1]  # doctest: +SKIP
    '## Limits: the step with bump stops, tyre lift-off and actuator limits'
    """
    from fullcar.analysis.events import road_event_response
    from fullcar.design import design
    from fullcar.road import RoadSpectrum

    car = Vehicle("full8")
    module = car.module
    limits = default_limits(car)
    controller = design(Vehicle("full7", seat=setup.seat_rule), setup.scheme, speed=setup.speed,
                        spectrum=RoadSpectrum.from_class(setup.road_class))
    event = step(setup.step_height, car.road_input_positions(), setup.speed, start=step_start, side=setup.step_side)
    t = np.arange(0.0, setup.step_duration + setup.step_dt / 2, setup.step_dt)
    seat = f"{module.SEATS[0]['coordinate']}_ddot"
    loop = controller.close(car)
    cases = {"passive": car, setup.scheme: loop}
    b, r = limits.corners[0].bump_clearance, limits.corners[0].rebound_clearance
    lines = ["", "## Limits: the step with bump stops, tyre lift-off and actuator limits", "",
             f"The step above is linear. With the default car's limits (bump stop {b * 1000:g} mm and rebound stop "
             f"{r * 1000:g} mm from the static ride height, a tyre that only pushes, asymmetric digressive dampers, "
             f"{limits.corners[0].force_limit:g} N actuators; all assumed, `docs/limits.md`) the same step runs by "
             "`fullcar.analysis.nonlinear.simulate_limits` (exact between switches, split at each).", "",
             "| case | run | min tyre load [N] | corner | lift-off | time off ground, worst tyre [ms] | travel peak [mm] | "
             "reaches a stop | peak seat [m/s^2] |", "|---|---|---|---|---|---|---|---|---|"]
    series = {}
    for label, system in cases.items():
        linear = road_event_response(system, event, t, outputs=list(car.outputs))
        travel, load, peak_seat = _linear(linear, car, [seat])
        corner = int(np.argmin(load.min(axis=0)))
        off = float(np.max(np.sum((load <= 0)[:-1] * np.diff(t)[:, None], axis=0)))
        stop = bool((travel < -b).any() or (travel > r).any())
        lines.append(f"| {label} | linear | {load.min():.1f} | {module.CORNERS[corner]['tyre']} | "
                     f"{'yes' if load.min() < 0 else 'no'} | {off * 1000:.0f} (load < 0) | "
                     f"{np.abs(travel).max() * 1000:.1f} | {'yes' if stop else 'no'} | {peak_seat:.3g} |")
        limited = simulate_limits(system, event, t, limits)
        lc = int(np.argmin(limited.tyre_load[0].min(axis=0)))
        names = list(limited.outputs)
        lines.append(f"| {label} | with limits | {limited.tyre_load.min():.1f} | {module.CORNERS[lc]['tyre']} | "
                     f"{'yes' if limited.tyre_load.min() <= 0 else 'no'} | "
                     f"{limited.time_off_ground()[0].max() * 1000:.0f} | {np.abs(limited.travel).max() * 1000:.1f} | "
                     f"{'yes' if np.abs(limited.stop_force).max() > 0 else 'no'} | "
                     f"{np.abs(limited.values[0, :, names.index(seat)]).max():.3g} |")
        series[label] = (travel, load, limited)
    travel, load, limited = series[setup.scheme]
    lines += ["", f"The linear `{setup.scheme}` step is outside the linear model where its tyre load is below 0 N: "
              f"the wheel would have to pull the road ({load.min():.1f} N). Files: `limits_step.csv`, "
              "`fig_limits_step.png`."]
    title = (f"{setup.scheme}: {setup.step_height * 1000:g} mm step at {setup.speed:g} m/s "
             f"({setup.speed * 3.6:g} km/h), linear and with limits")
    return {"lines": lines, "title": title, "t": t, "tyres": [c["tyre"] for c in module.CORNERS],
            "suspensions": [c["suspension"] for c in module.CORNERS], "scheme": setup.scheme,
            "travel": travel, "load": load, "limited_travel": limited.travel[0], "limited_load": limited.tyre_load[0]}


def limits_section(study: dict, out: str | Path | None = None, files: list | None = None) -> str:
    """The report's "Limits" section from :func:`limits_study`; with ``out``, also its CSV and figure.

    Parameters
    ----------
    study : dict
        What :func:`limits_study` returned.
    out : path, optional
        Folder to write ``limits_step.csv`` and ``fig_limits_step.png``/``.svg`` into.
    files : list, optional
        The reproduction's list of written files, extended with these.

    Returns
    -------
    str
        Markdown, starting with a blank line and ending in a newline.

    Examples
    --------
    ``fullcar paper`` appends it to ``report.md``:

    >>> from fullcar.paper.limits import limits_section, limits_study
    >>> from fullcar.paper.reproduce import PaperSetup
    >>> text = limits_section(limits_study(PaperSetup(), 0.1))  # doctest: +SKIP
    >>> text.splitlines()[1]  # doctest: +SKIP
    '## Limits: the step with bump stops, tyre lift-off and actuator limits'
    """
    if out is not None:
        written = _write(Path(out), study)
        if files is not None:
            files.extend(written)
    return "\n".join(study["lines"]) + "\n"


def _write(out: Path, study: dict) -> list[Path]:
    t, tyres, suspensions = study["t"], study["tyres"], study["suspensions"]
    travel, load = study["travel"], study["load"]
    header = (["time [s]"] + [f"linear | {n}_load total [N]" for n in tyres]
              + [f"with limits | {n}_load total [N]" for n in tyres]
              + [f"linear | {n}_travel [m]" for n in suspensions] + [f"with limits | {n}_travel [m]" for n in suspensions])
    data = np.column_stack([t, load, study["limited_load"], travel, study["limited_travel"]])
    csv_path = out / "limits_step.csv"
    line = ",".join(["%.6e"] * data.shape[1]) + "\n"
    with atomic_file(csv_path, "w", newline="") as handle:
        handle.write(",".join(header) + "\n")
        handle.writelines(line % tuple(row) for row in data)
    from fullcar.paper.figures import figure_limits_step, save  # matplotlib only when a figure is written

    return [csv_path, *save(figure_limits_step(study), out / "fig_limits_step", atomic=True)]
