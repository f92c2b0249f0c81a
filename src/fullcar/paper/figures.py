"""Figures of the paper reproduction (matplotlib, written as PNG).

No backend is chosen here: a notebook keeps its own. The CLI, which only
writes files, selects the non-interactive Agg backend for itself.
"""

from __future__ import annotations

from pathlib import Path

__all__ = ["paper_figures"]

_LABELS = {
    "y5_ddot": "body acceleration [m/s²]",
    "y7_ddot": "pitch acceleration [rad/s²]",
    "y8_ddot": "seat acceleration [m/s²]",
    "suspension1_travel": "left front working space [m]",
    "suspension2_travel": "right front working space [m]",
}


def _psd_axes(ax, unit: str, title: str) -> None:
    ax.set_xlabel("frequency [Hz]")
    ax.set_ylabel(f"PSD [({unit})²/Hz]")
    ax.set_title(title, fontsize="medium")
    ax.grid(True, which="both", lw=0.3)


def _save(fig, path: Path, files: list[Path]) -> None:
    import matplotlib.pyplot as plt

    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    files.append(path)


def paper_figures(results, out: Path) -> list[Path]:
    """Write Figs. 2, 4 and 5 and the control-law figure into ``out``; returns the paths.

    Line styles follow the paper: active solid, passive dashed. The figures
    are drawn with whatever matplotlib backend is active; this module selects
    none.

    Parameters
    ----------
    results : PaperResults
        From :func:`fullcar.paper.reproduce`.
    out : Path
        An existing folder.

    Returns
    -------
    list of Path
        ``fig2_model_comparison.png``, ``fig4_active_passive_psd.png``,
        ``fig5_step_response.png`` and ``fig_control_laws.png`` in ``out``.

    Examples
    --------
    >>> from pathlib import Path
    >>> from fullcar.paper.reproduce import reproduce
    >>> from fullcar.paper.figures import paper_figures
    >>> paths = paper_figures(reproduce(), Path("."))  # doctest: +SKIP
    >>> [path.name for path in paths]  # doctest: +SKIP
    ['fig2_model_comparison.png', 'fig4_active_passive_psd.png', 'fig5_step_response.png', 'fig_control_laws.png']

    Importing the module leaves the backend as it was (a notebook keeps its own):

    >>> import importlib
    >>> import matplotlib
    >>> import fullcar.paper.figures
    >>> backend = matplotlib.get_backend()
    >>> _ = importlib.reload(fullcar.paper.figures)
    >>> matplotlib.get_backend() == backend
    True
    """
    import matplotlib.pyplot as plt

    files: list[Path] = []
    s = results.setup
    fig, axes = plt.subplots(1, 2, figsize=(12, 4.5))
    for label, response in results.fig2.items():
        style = {"ls": "--"} if not label.startswith("8-DOF") else {}
        if "body pitch acceleration" in response.outputs:
            axes[0].loglog(response.frequency, response.of("body pitch acceleration"), label=label, lw=1, **style)
        note = results.fig2_notes[label]
        seat_label = label if note == "the seat" else f"{label}: {note}"
        axes[1].loglog(response.frequency, response.of(response.outputs[-1]), label=seat_label, lw=1, **style)
    _psd_axes(axes[0], "rad/s²", "(a) body pitch acceleration (the quarter car has none)")
    _psd_axes(axes[1], "m/s²", "(b) seat acceleration, or the nearest equivalent")
    axes[0].legend(fontsize="xx-small")
    axes[1].legend(fontsize="xx-small")
    fig.suptitle(f"Fig. 2 — passive models, ISO class {s.road_class}, {s.speed:g} m/s")
    _save(fig, out / "fig2_model_comparison.png", files)

    scheme = s.scheme
    fig, axes = plt.subplots(1, 2, figsize=(11, 4))
    for ax, name, title in ((axes[0], "y7_ddot", "(a) body pitch acceleration"), (axes[1], "y8_ddot", "(b) seat acceleration")):
        ax.loglog(results.frequency, results.active_psd[scheme].of(name), "-", label=f"active ({scheme})")
        ax.loglog(results.frequency, results.passive_psd.of(name), "--", label="passive")
        _psd_axes(ax, _LABELS[name].split("[")[1].rstrip("]"), title)
        ax.legend(fontsize="small")
    fig.suptitle("Fig. 4 — active (LQ on the 7-DOF model, road-relative law) and passive, 8-DOF car")
    _save(fig, out / "fig4_active_passive_psd.png", files)

    fig, axes = plt.subplots(2, 2, figsize=(11, 7), sharex=True)
    absolute = results.active_step.get(results.absolute_case)
    for ax, name, title in zip(axes.flat, ("y5_ddot", "y8_ddot", "suspension1_travel", "suspension2_travel"),
                               ("(a)", "(b)", "(c)", "(d)")):
        ax.plot(results.passive_step.time, results.active_step[scheme].of(name), "-", label=f"active ({scheme})")
        ax.plot(results.passive_step.time, results.passive_step.of(name), "--", label="passive")
        if absolute is not None:
            ax.plot(absolute.time, absolute.of(name), ":", color="0.4", lw=1,
                    label="paper's u = -Kx (absolute heights, unrealisable)")
        ax.set_ylabel(_LABELS[name])
        ax.set_title(f"{title} {_LABELS[name].split(' [')[0]}", fontsize="medium")
        ax.grid(True, lw=0.3)
    for ax in axes[1]:
        ax.set_xlabel("time [s]")
    axes[0, 0].legend(fontsize="small")
    fig.suptitle(f"Fig. 5 — {s.step_height * 100:g} cm step under the {s.step_side} wheels at {s.speed:g} m/s")
    _save(fig, out / "fig5_step_response.png", files)

    table = results.control_laws
    seat = table.setup["seat signal"]
    fig, axes = plt.subplots(1, 2, figsize=(11, 4))
    for case, (f, spectra) in table.psd.items():
        style = "--" if case == "passive" else "-"
        axes[0].loglog(f, spectra["y7_ddot"], style, lw=1, label=case)
        axes[1].loglog(f, spectra[seat], style, lw=1, label=case)
    _psd_axes(axes[0], "rad/s²", "(a) body pitch acceleration")
    _psd_axes(axes[1], "m/s²", "(b) seat acceleration")
    axes[1].legend(fontsize="x-small")
    fig.suptitle(f"Control law of '{scheme}': road knowledge in the design (conclusions 5b, 5c), 8-DOF car")
    _save(fig, out / "fig_control_laws.png", files)
    return files
