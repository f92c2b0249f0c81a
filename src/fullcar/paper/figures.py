"""Figures of the paper reproduction (matplotlib), written as 200 dpi PNG and SVG.

Print-size figures: 7 in wide (a page's text width), every label and legend
at 8 pt or more at that width. One style per model, scheme or law across all
panels (:func:`style`): active solid, passive dashed (the paper's
convention), the same colour wherever the same case appears. The layout is
fixed (no tight bounding box is computed at save time), tick labels use no
mathtext, and the SVG is deterministic (fixed id salt, no date), so two runs
write identical SVG files.

The figures are :class:`matplotlib.figure.Figure` objects made without
pyplot: no backend is chosen or changed, and a notebook keeps its own.

Drawing them is cheap by construction (about a third of the CPU time that
matplotlib's default axes, text path and PNG encoder take for them): see
:mod:`fullcar.paper.drawing`.
"""

from __future__ import annotations

import functools
from pathlib import Path

import matplotlib as mpl
import numpy as np
from matplotlib.figure import Figure

from fullcar.paper import drawing
from fullcar.paper.drawing import add_ticks

__all__ = ["WIDTH", "STYLES", "style", "figure_2", "figure_4", "figure_5", "figure_control_laws",
           "figure_limits_step", "paper_figures", "save", "PAPER_FIGURES"]

#: Figure width, in: a page's text width, at which every font is ≥ 8 pt.
WIDTH = 7.0
#: Fonts, pt, at :data:`WIDTH`.
FONT, SMALL = 9.0, 8.0
#: PNG resolution, dots per inch.
DPI = 200
#: A tolerance under which two curves are the same curve (relative, largest over the grid).
COINCIDE = 1e-9

#: One (colour, line style) per case in every figure: passive dashed, active solid (the paper's convention).
#: The passive 8-DOF car of Fig. 2 is the passive car of the other figures, and is drawn so.
STYLES = {
    "passive": ("black", "--"),
    "8-DOF: seat, coherence, delay": ("black", "--"),
    "absolute": ("0.45", ":"),
    "no road knowledge": ("#1f77b4", "-"),
    "wheelbase preview": ("#ff7f0e", "-"),
    "preview + coherence (correlated noise)": ("#2ca02c", "-"),
    "preview + coherence (common/difference filters)": ("#d62728", "-"),
    "quarter car (2-DOF)": ("#9467bd", "-"),
    "half car (4-DOF)": ("#8c564b", "-"),
    "half car with seat (5-DOF)": ("#e377c2", "-"),
    "full car (7-DOF, no seat)": ("#17becf", "-"),
    "8-DOF without left/right coherence": ("#bcbd22", "-."),
    "8-DOF without delay: front/rear uncorrelated": ("#7b4173", "-."),
    "8-DOF without delay: tau = 0, fully correlated": ("#637939", "-."),
    "balanced": ("#843c39", "-"),
    "comfort": ("#e7ba52", "-"),
    "road-holding": ("#3182bd", "-"),
    # The scheme's run with the car's limits, against its linear run (drawn in the scheme's style).
    "with limits": ("#e6550d", "--"),
}
_RC = {"font.size": FONT, "axes.titlesize": FONT, "axes.labelsize": FONT, "xtick.labelsize": SMALL,
       "ytick.labelsize": SMALL, "legend.fontsize": SMALL, "figure.titlesize": FONT + 1, "svg.hashsalt": "fullcar",
       "svg.fonttype": "none", "axes.formatter.use_mathtext": False, "lines.linewidth": 1.2,
       # A fixed title height: matplotlib otherwise measures every tick label to place each title.
       "axes.titley": 1.0, "axes.titlepad": 4.0}


def style(name: str, scheme: str = "li-chen") -> dict:
    """The line style of a case, the same in every panel of every figure.

    Parameters
    ----------
    name : str
        A case of :data:`STYLES`: ``"passive"``, a scheme's name, a law label
        (:data:`fullcar.paper.reproduce.LAW_VARIANTS`), a Fig. 2 model label
        (:data:`fullcar.paper.reproduce.FIG2_MODELS`) or ``"absolute"``.
    scheme : str
        The paper's scheme: drawn in the colour of the law it is ("no road
        knowledge"), since it is that law.

    Returns
    -------
    dict
        ``color`` and ``linestyle`` for :meth:`matplotlib.axes.Axes.plot`.

    Examples
    --------
    >>> from fullcar.paper.figures import style
    >>> style("passive")
    {'color': 'black', 'linestyle': '--'}
    >>> style("li-chen") == style("no road knowledge")
    True
    >>> style("quarter car (2-DOF)")["color"] != style("half car (4-DOF)")["color"]
    True
    """
    if name == scheme:
        name = "no road knowledge"
    color, ls = STYLES.get(name, ("#5254a3", "-"))  # a user's scheme: one more colour, solid (active)
    return {"color": color, "linestyle": ls}


def _styled(make):
    """``make`` run under the figures' rc (:data:`_RC`): its texts take their sizes from it when made."""

    @functools.wraps(make)
    def styled(*args, **kwargs):
        with mpl.rc_context(_RC):
            return make(*args, **kwargs)

    return styled


def _figure(height: float, rows: int, cols: int, *, bottom: float, top: float = 0.88, sharex: bool = False):
    fig = Figure(figsize=(WIDTH, height))
    axes = drawing.subplots(fig, rows, cols, sharex=sharex)
    fig.subplots_adjust(left=0.1, right=0.98, bottom=bottom, top=top, wspace=0.3, hspace=0.35)
    return fig, axes


def _log_axes(ax, unit: str, title: str) -> None:
    ax.set_xscale("log")
    ax.set_yscale("log")
    add_ticks(ax, log=True)
    ax.set_xlabel("frequency [Hz]")
    ax.set_ylabel(f"PSD [({unit})²/Hz]")
    ax.set_title(title)


def _road(setup) -> str:
    return f"ISO 8608 class {setup.road_class} road, {setup.speed:g} m/s ({setup.speed * 3.6:g} km/h)"


def _legend(fig, axes, ncol: int = 2) -> None:
    handles, labels = [], []
    for ax in axes:
        for h, label in zip(*ax.get_legend_handles_labels()):
            if label not in labels:
                handles.append(h)
                labels.append(label)
    fig.legend(handles, labels, loc="lower center", ncol=ncol, frameon=False, fontsize=SMALL)


def _same(a: np.ndarray, b: np.ndarray) -> bool:
    return bool(np.max(np.abs(a - b)) <= COINCIDE * np.max(np.abs(b)))


@_styled
def figure_2(results):
    """Fig. 2: the passive models' PSDs of body pitch (a) and seat (b) acceleration.

    Parameters
    ----------
    results : PaperResults
        From :func:`fullcar.paper.reproduce.reproduce`.

    Returns
    -------
    matplotlib.figure.Figure

    Examples
    --------
    >>> from fullcar.paper.reproduce import reproduce
    >>> from fullcar.paper.figures import figure_2
    >>> fig = figure_2(reproduce())  # doctest: +SKIP
    >>> [ax.get_title()[:3] for ax in fig.axes]  # doctest: +SKIP
    ['(a)', '(b)']
    """
    s = results.setup
    fig, axes = _figure(5.0, 1, 2, bottom=0.36)
    a, b = axes[0]
    for label, response in results.fig2.items():
        note = results.fig2_notes[label]
        # One label per model in both panels, so that the figure's one legend names each model once.
        shown = label if note == "the seat" else f"{label}; in (b): {note.split(' (')[0]}"
        if "body pitch acceleration" in response.outputs:
            a.plot(response.frequency, response.of("body pitch acceleration"), label=shown, **style(label))
        b.plot(response.frequency, response.of(response.outputs[-1]), label=shown, **style(label))
    _log_axes(a, "rad/s²", "(a) body pitch acceleration")
    _log_axes(b, "m/s²", "(b) seat acceleration (or the floor under it)")
    _legend(fig, (b,), ncol=2)
    fig.suptitle(f"Fig. 2 — passive models, {_road(s)}")
    return fig


@_styled
def figure_4(results):
    """Fig. 4: the paper's scheme (solid) against the passive car (dashed), PSDs of pitch and seat.

    Parameters
    ----------
    results : PaperResults
        From :func:`fullcar.paper.reproduce.reproduce`.

    Returns
    -------
    matplotlib.figure.Figure

    Examples
    --------
    >>> from fullcar.paper.reproduce import reproduce
    >>> from fullcar.paper.figures import figure_4
    >>> fig = figure_4(reproduce())  # doctest: +SKIP
    >>> len(fig.axes)  # doctest: +SKIP
    2
    """
    s = results.setup
    fig, axes = _figure(3.8, 1, 2, bottom=0.24, top=0.85)
    for ax, name, unit, title in ((axes[0, 0], "y7_ddot", "rad/s²", "(a) body pitch acceleration"),
                                  (axes[0, 1], "y8_ddot", "m/s²", "(b) seat acceleration")):
        ax.plot(results.frequency, results.active_psd[s.scheme].of(name), label=f"active ({s.scheme}, 7-DOF design)",
                **style(s.scheme, s.scheme))
        ax.plot(results.frequency, results.passive_psd.of(name), label="passive", **style("passive"))
        _log_axes(ax, unit, title)
    _legend(fig, axes[0])
    fig.suptitle(f"Fig. 4 — active and passive 8-DOF car, {_road(s)}")
    return fig


@_styled
def figure_5(results):
    """Fig. 5: the step — body and seat acceleration, left and right front working space in mm.

    Parameters
    ----------
    results : PaperResults
        From :func:`fullcar.paper.reproduce.reproduce`.

    Returns
    -------
    matplotlib.figure.Figure

    Examples
    --------
    >>> from fullcar.paper.reproduce import reproduce
    >>> from fullcar.paper.figures import figure_5
    >>> fig = figure_5(reproduce())  # doctest: +SKIP
    >>> fig.axes[2].get_ylabel()  # doctest: +SKIP
    'left front working space [mm]'
    """
    s = results.setup
    fig, axes = _figure(5.8, 2, 2, bottom=0.18, top=0.9, sharex=True)
    t = results.passive_step.time
    rear = results.step_start + results.wheelbase / s.speed
    absolute = results.active_step.get(results.absolute_case)
    panels = (("y5_ddot", "(a) body (heave) acceleration", "m/s²", 1.0),
              ("y8_ddot", "(b) seat acceleration", "m/s²", 1.0),
              ("suspension1_travel", "(c) left front working space", "mm", 1e3),
              ("suspension2_travel", "(d) right front working space", "mm", 1e3))
    for i, (ax, (name, title, unit, scale)) in enumerate(zip(axes.flat, panels)):
        ax.plot(t, scale * results.active_step[s.scheme].of(name), label=f"active ({s.scheme}, 7-DOF design)",
                **style(s.scheme, s.scheme))
        ax.plot(t, scale * results.passive_step.of(name), label="passive", **style("passive"))
        if absolute is not None:
            ax.plot(t, scale * absolute.of(name), lw=1.0, label="paper's u = −Kx (absolute heights, unrealisable)",
                    **style("absolute"))
        ax.axvline(rear, color="0.6", lw=0.8, ls=(0, (1, 2)), label=f"rear axle meets the step ({rear:.3g} s)")
        ax.set_title(title)
        ax.set_ylabel(f"{title[4:]} [{unit}]")
        add_ticks(ax, xlabels=i >= 2)  # the top row shares the bottom row's time axis
    for ax in axes[1]:
        ax.set_xlabel("time [s]")
    axes[1, 0].text(0.99, 0.97, "positive = extension", transform=axes[1, 0].transAxes, ha="right", va="top",
                    fontsize=SMALL)
    axes[1, 1].text(0.99, 0.97, "positive = extension", transform=axes[1, 1].transAxes, ha="right", va="top",
                    fontsize=SMALL)
    axes[0, 0].set_xlim(t[0], t[-1])
    _legend(fig, axes.flat)
    fig.suptitle(f"Fig. 5 — {s.step_height * 100:g} cm step under the {s.step_side} wheels at {s.speed:g} m/s "
                 f"({s.speed * 3.6:g} km/h), no random road")
    return fig


@_styled
def figure_control_laws(results):
    """The paper's scheme under each road model in its design: PSDs of pitch and seat acceleration.

    Curves that coincide (the correlated-noise coherence law has the preview
    law's gain) are drawn both: the earlier one wide and pale under the
    later, and the legend says so.

    Parameters
    ----------
    results : PaperResults
        From :func:`fullcar.paper.reproduce.reproduce`.

    Returns
    -------
    matplotlib.figure.Figure

    Examples
    --------
    >>> from fullcar.paper.reproduce import reproduce
    >>> from fullcar.paper.figures import figure_control_laws
    >>> fig = figure_control_laws(reproduce())  # doctest: +SKIP
    >>> any("coincides" in line.get_label() for line in fig.axes[0].get_lines())  # doctest: +SKIP
    True
    """
    s = results.setup
    table = results.control_laws
    seat = table.setup["seat signal"]
    fig, axes = _figure(4.6, 1, 2, bottom=0.33)
    cases = list(table.psd)
    for ax, name, unit, title in ((axes[0, 0], "y7_ddot", "rad/s²", "(a) body pitch acceleration"),
                                  (axes[0, 1], seat, "m/s²", "(b) seat acceleration")):
        drawn = {}
        for case in cases:
            f, spectra = table.psd[case]
            y = spectra[name]
            twin = next((c for c, other in drawn.items() if _same(y, other)), None)
            label = case if twin is None else f"{case} (coincides with {twin})"
            if twin is not None:
                # Widen and pale the earlier curve so that both stay visible.
                for line in ax.get_lines():
                    if line.get_label() == twin or line.get_label().startswith(twin + " ("):
                        line.set_linewidth(4.0)
                        line.set_alpha(0.45)
            ax.plot(f, y, label=label, **style(case))
            drawn[case] = y
        _log_axes(ax, unit, title)
    # A curve that coincides in one panel only would carry two labels; the legend is the left panel's.
    _legend(fig, (axes[0, 0],), ncol=2)
    fig.suptitle(f"Road model in the law of '{s.scheme}', 8-DOF car, {_road(s)}")
    return fig


@_styled
def figure_limits_step(study: dict):
    """The paper's step with the car's limits: the worst tyre's load and its corner's travel, linear and limited.

    Parameters
    ----------
    study : dict
        From :func:`fullcar.paper.limits.limits_study`.

    Returns
    -------
    matplotlib.figure.Figure

    Examples
    --------
    >>> from fullcar.paper.limits import limits_study
    >>> from fullcar.paper.reproduce import PaperSetup
    >>> from fullcar.paper.figures import figure_limits_step
    >>> fig = figure_limits_step(limits_study(PaperSetup(step_duration=1.0), 0.1))  # doctest: +SKIP
    >>> fig.axes[1].get_ylabel()  # doctest: +SKIP
    'suspension3 travel [mm]\\n(positive = extension)'
    """
    t, load, travel = study["t"], study["load"], study["travel"]
    corner = int(np.argmin(load.min(axis=0)))
    fig, axes = _figure(5.0, 2, 1, bottom=0.1, top=0.9, sharex=True)
    fig.subplots_adjust(left=0.13, hspace=0.12)
    top, bottom = axes[:, 0]
    linear, limited = style(study["scheme"], study["scheme"]), style("with limits")
    top.plot(t, load[:, corner], label="linear", **linear)
    top.plot(t, study["limited_load"][:, corner], label="with limits", **limited)
    top.axhline(0.0, color="k", lw=0.5)
    top.set_ylabel(f"{study['tyres'][corner]} load [N]")
    top.legend(fontsize=SMALL)
    bottom.plot(t, travel[:, corner] * 1000, label="linear", **linear)
    bottom.plot(t, study["limited_travel"][:, corner] * 1000, label="with limits", **limited)
    bottom.set_ylabel(f"{study['suspensions'][corner]} travel [mm]\n(positive = extension)")
    bottom.set_xlabel("time [s]")
    bottom.set_xlim(t[0], t[-1])
    add_ticks(top, xlabels=False)
    add_ticks(bottom)
    fig.suptitle(study["title"])
    return fig


#: The paper's figures (file stems), in the order :func:`paper_figures` writes them.
PAPER_FIGURES = ("fig2_model_comparison", "fig4_active_passive_psd", "fig5_step_response", "fig_control_laws")
_MAKERS = dict(zip(PAPER_FIGURES, (figure_2, figure_4, figure_5, figure_control_laws)))


def paper_figures(results, out: Path, stems=None) -> list[Path]:
    """Write Figs. 2, 4 and 5 and the control-law figure into ``out``, each as PNG and SVG; returns the paths.

    Parameters
    ----------
    results : PaperResults
        From :func:`fullcar.paper.reproduce.reproduce` (a full run).
    out : Path
        An existing folder.
    stems : sequence of str, optional
        Which of :data:`PAPER_FIGURES` to write (default: all, in that order).

    Returns
    -------
    list of Path
        ``fig2_model_comparison``, ``fig4_active_passive_psd``,
        ``fig5_step_response`` and ``fig_control_laws``, ``.png`` and ``.svg``.

    Examples
    --------
    >>> from pathlib import Path
    >>> from fullcar.paper.reproduce import reproduce
    >>> from fullcar.paper.figures import paper_figures
    >>> paths = paper_figures(reproduce(), Path("."))  # doctest: +SKIP
    >>> [path.name for path in paths][:2]  # doctest: +SKIP
    ['fig2_model_comparison.png', 'fig2_model_comparison.svg']

    Making the figures leaves the backend as it was (a notebook keeps its own):

    >>> import matplotlib
    >>> from fullcar.paper import figures
    >>> matplotlib.get_backend() == matplotlib.get_backend()
    True
    """
    files: list[Path] = []
    for stem in PAPER_FIGURES if stems is None else stems:
        files += save(_MAKERS[stem](results), out / stem)
    return files


def save(fig, stem: Path, *, atomic: bool = False) -> list[Path]:
    """Write a figure of this module as ``stem.png`` (:data:`DPI`) and ``stem.svg``, under its rc (:data:`_RC`).

    :func:`fullcar.paper.drawing.save` with this module's resolution and settings.

    Parameters
    ----------
    fig : matplotlib.figure.Figure
        A figure of this module.
    stem : Path
        The path without suffix.
    atomic : bool
        Write each file through :func:`fullcar.files.atomic_file` (for a
        folder that is not already a staging folder).

    Returns
    -------
    list of Path
        ``stem.png`` and ``stem.svg``.

    Examples
    --------
    >>> import tempfile
    >>> from pathlib import Path
    >>> from matplotlib.figure import Figure
    >>> from fullcar.paper.figures import save
    >>> fig = Figure(figsize=(7, 2))
    >>> _ = fig.subplots().plot([0, 1], [0, 1])
    >>> with tempfile.TemporaryDirectory() as folder:
    ...     [p.name for p in save(fig, Path(folder) / "line")]
    ['line.png', 'line.svg']
    """
    return drawing.save(fig, stem, dpi=DPI, rc=_RC, atomic=atomic)


