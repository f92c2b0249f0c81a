"""The paper's step against the car's limits: the linear run's validity flags and the run with limits beside it.

The reproduction's step (Fig. 5) is linear: its tyre loads may fall below
zero (the tyre would pull the road) and its travels may pass the stops. This
section states both for the passive car and the paper's scheme, and runs the
same step with the default car's limits (:func:`fullcar.limits.default_limits`:
stops, tyre lift-off, the asymmetric dampers, 3 kN actuators) by
:func:`fullcar.analysis.nonlinear.simulate_limits`. It writes
``limits_step.csv`` (time histories, linear and limited) and
``fig_limits_step.png``, and returns the Markdown section of ``report.md``.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from fullcar.analysis.nonlinear import simulate_limits
from fullcar.files import atomic_file
from fullcar.limits import default_limits, static_element_forces
from fullcar.road import step
from fullcar.vehicle import Vehicle

__all__ = ["limits_section"]


def _linear(response, car, names):
    """(travel (N, c), total tyre load (N, c)) of a linear EventResponse."""
    module = car.module
    static = static_element_forces(car)[[module.ELEMENTS.index(c["tyre"]) for c in module.CORNERS]]
    travel = np.column_stack([response.of(f"{c['suspension']}_travel") for c in module.CORNERS])
    load = np.column_stack([response.of(f"{c['tyre']}_load") for c in module.CORNERS]) + static
    seat = np.abs(response.of(names[0])).max()
    return travel, load, seat


def limits_section(results, out: str | Path | None = None, files: list | None = None) -> str:
    """The report's "Limits" section for a reproduction; with ``out``, also its CSV and figure.

    Parameters
    ----------
    results : PaperResults
        The reproduction (its setup, step responses and the design of its scheme are read).
    out : path, optional
        Folder to write ``limits_step.csv`` and ``fig_limits_step.png`` into.
    files : list, optional
        The reproduction's list of written files, extended with these.

    Returns
    -------
    str
        Markdown, starting with a blank line and ending in a newline.

    Examples
    --------
    ``fullcar paper`` appends it to ``report.md``:

    >>> from fullcar.paper.limits import limits_section
    >>> from fullcar.paper.reproduce import reproduce
    >>> text = limits_section(reproduce())  # doctest: +SKIP
    >>> text.splitlines()[1]  # doctest: +SKIP
    '## Limits: the step with bump stops, tyre lift-off and actuator limits'
    """
    setup = results.setup
    car = Vehicle("full8")
    module = car.module
    limits = default_limits(car)
    event = step(setup.step_height, car.road_input_positions(), setup.speed, start=0.1, side=setup.step_side)
    t = results.passive_step.time
    seat = f"{module.SEATS[0]['coordinate']}_ddot"
    loop = results.designs[setup.scheme].close(car)
    cases = {"passive": (car, results.passive_step), setup.scheme: (loop, results.active_step[setup.scheme])}
    b, r = limits.corners[0].bump_clearance, limits.corners[0].rebound_clearance
    lines = ["", "## Limits: the step with bump stops, tyre lift-off and actuator limits", "",
             f"The step above is linear. With the default car's limits (bump stop {b * 1000:g} mm and rebound stop "
             f"{r * 1000:g} mm from the static ride height, a tyre that only pushes, asymmetric digressive dampers, "
             f"{limits.corners[0].force_limit:g} N actuators; all assumed, `docs/limits.md`) the same step runs by "
             "`fullcar.analysis.nonlinear.simulate_limits` (exact between switches, split at each).", "",
             "| case | run | min tyre load [N] | corner | lift-off | time off ground, worst tyre [ms] | travel peak [mm] | "
             "reaches a stop | peak seat [m/s^2] |", "|---|---|---|---|---|---|---|---|---|"]
    series = {}
    for label, (system, linear) in cases.items():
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
    if out is not None:
        written = _write(Path(out), t, module, setup.scheme, travel, load, limited)
        if files is not None:
            files.extend(written)
    return "\n".join(lines) + "\n"


def _write(out: Path, t, module, scheme, travel, load, limited) -> list[Path]:
    tyres = [c["tyre"] for c in module.CORNERS]
    suspensions = [c["suspension"] for c in module.CORNERS]
    header = (["time [s]"] + [f"linear | {n}_load total [N]" for n in tyres]
              + [f"with limits | {n}_load total [N]" for n in tyres]
              + [f"linear | {n}_travel [m]" for n in suspensions] + [f"with limits | {n}_travel [m]" for n in suspensions])
    data = np.column_stack([t, load, limited.tyre_load[0], travel, limited.travel[0]])
    csv_path = out / "limits_step.csv"
    with atomic_file(csv_path, "w", newline="") as handle:
        handle.write(",".join(header) + "\n")
        for row in data:
            handle.write(",".join(f"{v:.6e}" for v in row) + "\n")
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    corner = int(np.argmin(load.min(axis=0)))
    fig, axes = plt.subplots(2, 1, figsize=(7, 5), sharex=True)
    axes[0].plot(t, load[:, corner], label="linear")
    axes[0].plot(t, limited.tyre_load[0, :, corner], "--", label="with limits")
    axes[0].axhline(0.0, color="k", lw=0.5)
    axes[0].set_ylabel(f"{tyres[corner]} load [N]")
    axes[0].legend()
    axes[1].plot(t, travel[:, corner] * 1000, label="linear")
    axes[1].plot(t, limited.travel[0, :, corner] * 1000, "--", label="with limits")
    axes[1].set_ylabel(f"{suspensions[corner]} travel [mm]")
    axes[1].set_xlabel("time [s]")
    fig.suptitle(f"{scheme}: the step, linear and with limits")
    fig_path = out / "fig_limits_step.png"
    try:
        with atomic_file(fig_path, "wb") as handle:
            fig.savefig(handle, format="png", dpi=110)
    finally:
        plt.close(fig)
    return [csv_path, fig_path]
