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
matplotlib's default axes, text path and PNG encoder take for them): their
axes make no tick objects and one artist per axes draws the marks, grid lines
and tick labels from matplotlib's own locators and formatters
(:class:`_Ticks`, placed as matplotlib's axis places them); the PNG's
renderer lays each string out once (:class:`_Renderer`) and the PNG is
encoded with one row filter (:func:`_png`).
"""

from __future__ import annotations

import functools
import struct
import zlib
from pathlib import Path

import matplotlib as mpl
import numpy as np
from matplotlib.artist import Artist
from matplotlib.axes import Axes
from matplotlib.axis import XAxis, YAxis
from matplotlib.backends.backend_agg import FigureCanvasAgg, RendererAgg, get_hinting_flag
from matplotlib.figure import Figure
from matplotlib.path import Path as MplPath
from matplotlib.text import Text
from matplotlib.ticker import AutoLocator, LogFormatter, LogLocator, NullLocator, ScalarFormatter
from matplotlib.transforms import IdentityTransform

__all__ = ["WIDTH", "STYLES", "style", "figure_2", "figure_4", "figure_5", "figure_control_laws",
           "figure_limits_step", "paper_figures", "save"]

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
    axes = fig.subplots(rows, cols, sharex=sharex, squeeze=False, subplot_kw={"axes_class": _Axes})
    fig.subplots_adjust(left=0.1, right=0.98, bottom=bottom, top=top, wspace=0.3, hspace=0.35)
    return fig, axes


def _log_axes(ax, unit: str, title: str) -> None:
    ax.set_xscale("log")
    ax.set_yscale("log")
    _ticks(ax, log=True)
    ax.set_xlabel("frequency [Hz]")
    ax.set_ylabel(f"PSD [({unit})²/Hz]")
    ax.set_title(title)


def _ticks(ax, *, log: bool = False, grid: bool = True, xlabels: bool = True):
    """Give ``ax`` a :class:`_Ticks` artist in place of matplotlib's tick objects; returns it."""
    ticks = _Ticks(ax, log=log, grid=grid, xlabels=xlabels)
    ax.add_artist(ticks)
    return ticks


class _TicklessXAxis(XAxis):
    """An x axis that makes no tick objects: :class:`_Ticks` draws its ticks.

    matplotlib's axis makes one major and one minor tick (five artists each)
    when it is cleared, a fifth of the cost of making an Axes.
    """

    def reset_ticks(self):
        self.majorTicks, self.minorTicks = [], []


class _TicklessYAxis(YAxis):
    """A y axis that makes no tick objects (:class:`_TicklessXAxis`)."""

    def reset_ticks(self):
        self.majorTicks, self.minorTicks = [], []


class _Axes(Axes):
    """matplotlib's Axes with tickless axes; a :class:`_Ticks` artist draws the ticks."""

    def _init_axis(self):
        self.xaxis = _TicklessXAxis(self, clear=False)
        self.spines.bottom.register_axis(self.xaxis)
        self.spines.top.register_axis(self.xaxis)
        self.yaxis = _TicklessYAxis(self, clear=False)
        self.spines.left.register_axis(self.yaxis)
        self.spines.right.register_axis(self.yaxis)

    def clear(self):
        super().clear()
        # matplotlib places the spines when it makes the first tick; no tick is made here.
        for spine in self.spines.values():
            spine.set_position(("outward", 0.0))


class _Ticks(Artist):
    """One Axes' tick marks, grid lines and tick labels, drawn in one pass.

    matplotlib's Axis makes five artists per tick (a grid line, two marks,
    two labels), creates them at the first save and lays each out again at
    every save: two thirds of these figures' drawing time. This draws the
    same marks (outward, ``xtick.major.size`` long), grid lines and labels
    (``xtick.labelsize``, ``xtick.major.pad`` from the mark) from
    matplotlib's own locator and formatter, one path per kind and one text
    artist restamped per label, and places the axis labels clear of the
    tick labels as matplotlib does (``axes.labelpad`` beyond them).
    """

    def __init__(self, ax, *, log: bool, grid: bool, xlabels: bool):
        super().__init__()
        self.set_zorder(1.4)  # under the lines, and before the axes' axis labels, which it places
        self.grid, self.xlabels = grid, xlabels
        rc = mpl.rcParams
        self.fontsize = rc["xtick.labelsize"]
        self.size, self.width = rc["xtick.major.size"], rc["xtick.major.width"]
        self.pad, self.labelpad = rc["xtick.major.pad"], rc["axes.labelpad"]
        self.grid_color, self.grid_width = rc["grid.color"], 0.3
        self.tickers = []
        for axis in (ax.xaxis, ax.yaxis):
            locator = LogLocator(base=10.0, numticks=8) if log else AutoLocator()
            formatter = LogFormatter(labelOnlyBase=True) if log else ScalarFormatter(useOffset=False)
            locator.set_axis(axis)
            formatter.set_axis(axis)
            if not log:
                formatter.set_scientific(False)  # no offset text to place
            self.tickers.append((axis, locator, formatter))
            axis.set_major_locator(NullLocator())
            axis.set_minor_locator(NullLocator())
        # Fixed axis-label coordinates: matplotlib would otherwise measure every tick label (and make a tick) to place them.
        ax.xaxis.set_label_coords(0.5, 0.0)
        ax.yaxis.set_label_coords(0.0, 0.5)
        self.stamp = Text(fontsize=self.fontsize, color=rc["xtick.color"], transform=IdentityTransform())
        self.extents = {}
        self.drawn = []  # (label, x0, y0, x1, y1) of each label of the last draw, pixels

    def _extent(self, renderer, label: str):
        """(width, height, descent) of a tick label, pixels; measured once per renderer type and resolution."""
        key = (type(renderer), renderer.points_to_pixels(1.0), label)
        if key not in self.extents:
            self.extents[key] = renderer.get_text_width_height_descent(label, self.stamp.get_fontproperties(), False)
        return self.extents[key]

    def positions(self, which: int):
        """(values, labels) of the x (0) or y (1) axis's ticks inside its view."""
        axis, locator, formatter = self.tickers[which]
        low, high = sorted(axis.get_view_interval())
        values = locator.tick_values(low, high)
        ends = axis.get_transform().transform([low, high])
        at = axis.get_transform().transform(values)
        slack = 1e-10 * (ends[1] - ends[0])
        values = [v for v, t in zip(values, at) if ends[0] - slack <= t <= ends[1] + slack]
        return values, formatter.format_ticks(values)

    def draw(self, renderer):
        if not self.get_visible():
            return
        ax = self.axes
        dpi = ax.get_figure(root=True).dpi
        px = dpi / 72.0
        box = ax.bbox
        (xs, xlabels), (ys, ylabels) = self.positions(0), self.positions(1)
        x = ax.transData.transform([(v, 1.0) for v in xs])[:, 0] if xs else []
        y = ax.transData.transform([(1.0, v) for v in ys])[:, 1] if ys else []
        renderer.open_group("ticks", gid=self.get_gid())
        gc = renderer.new_gc()
        gc.set_antialiased(True)
        if self.grid:
            segments = [((u, box.y0), (u, box.y1)) for u in x] + [((box.x0, v), (box.x1, v)) for v in y]
            gc.set_linewidth(self.grid_width)
            gc.set_foreground(self.grid_color)
            gc.set_capstyle("projecting")
            renderer.draw_path(gc, _segments(segments), IdentityTransform())
        length = self.size * px
        segments = [((u, box.y0), (u, box.y0 - length)) for u in x] + [((box.x0, v), (box.x0 - length, v))
                                                                       for v in y]
        gc.set_linewidth(self.width)
        gc.set_foreground(self.stamp.get_color())
        gc.set_capstyle("butt")
        renderer.draw_path(gc, _segments(segments), IdentityTransform())
        gc.restore()
        # Each label drawn straight through the renderer, aligned as matplotlib's Text aligns one line
        # (its height at least that of "lp"); the stamp carries the alignment to the SVG writer.
        gap = (self.size + self.pad) * px
        stamp, prop = self.stamp, self.stamp.get_fontproperties()
        stamp.set_figure(ax.get_figure(root=True))
        gc = renderer.new_gc()
        gc.set_foreground(stamp.get_color())
        gc.set_antialiased(True)
        height = renderer.get_canvas_width_height()[1]
        _, lp_h, lp_d = self._extent(renderer, "lp")

        def put(x, y, label, ha, va):
            w, h, d = self._extent(renderer, label)
            h, d = max(h, lp_h), max(d, lp_d)
            stamp.set(x=x, y=y, text=label, ha=ha, va=va)
            x0 = x - (w / 2 if ha == "center" else w)
            base = y - (h - d) if va == "top" else y - (h - d) / 2  # "top" or "center_baseline"
            renderer.draw_text(gc, x0, height - base if renderer.flipy() else base, label, prop, 0.0, mtext=stamp)
            self.drawn.append((label, x0, base - d, x0 + w, base - d + h))
            return x0, base - d

        self.drawn = []
        low = box.y0
        if self.xlabels:
            for u, label in zip(x, xlabels):
                low = min(low, put(u, box.y0 - gap, label, "center", "top")[1])
        left = box.x0
        for v, label in zip(y, ylabels):
            left = min(left, put(box.x0 - gap, v, label, "right", "center_baseline")[0])
        gc.restore()
        renderer.close_group("ticks")
        ax.xaxis.label.set_y((low - self.labelpad * px - box.y0) / box.height)
        ax.yaxis.label.set_x((left - self.labelpad * px - box.x0) / box.width)
        self.stale = False


def _segments(segments) -> MplPath:
    """One path of separate straight segments ((x0, y0), (x1, y1)), display coordinates."""
    if not segments:
        return MplPath(np.zeros((0, 2)))
    vertices = np.asarray(segments, dtype=float).reshape(-1, 2)
    return MplPath(vertices, np.tile([MplPath.MOVETO, MplPath.LINETO], len(segments)).astype(MplPath.code_type))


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
        _ticks(ax, xlabels=i >= 2)  # the top row shares the bottom row's time axis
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
    _ticks(top, xlabels=False)
    _ticks(bottom)
    fig.suptitle(study["title"])
    return fig


def paper_figures(results, out: Path) -> list[Path]:
    """Write Figs. 2, 4 and 5 and the control-law figure into ``out``, each as PNG and SVG; returns the paths.

    Parameters
    ----------
    results : PaperResults
        From :func:`fullcar.paper.reproduce.reproduce` (a full run).
    out : Path
        An existing folder.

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
    makers = (("fig2_model_comparison", figure_2), ("fig4_active_passive_psd", figure_4),
              ("fig5_step_response", figure_5), ("fig_control_laws", figure_control_laws))
    for stem, make in makers:
        files += save(make(results), out / stem)
    return files


def save(fig, stem: Path, *, atomic: bool = False) -> list[Path]:
    """Write ``fig`` as ``stem.png`` (:data:`DPI`) and ``stem.svg`` (deterministic); returns both paths.

    The PNG is drawn by :class:`_Canvas` (matplotlib's Agg renderer, each
    unrotated string drawn in one piece) and written by :func:`_png`; the SVG
    by matplotlib's SVG backend with the rc of :data:`_RC` (text as text,
    fixed id salt) and no date.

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
    from fullcar.files import atomic_file

    def open_(path):
        return atomic_file(path, "wb") if atomic else open(path, "wb")

    png, svg = stem.with_name(stem.name + ".png"), stem.with_name(stem.name + ".svg")
    with mpl.rc_context(_RC):
        fig.set_dpi(DPI)
        canvas = _Canvas(fig)
        canvas.draw()
        with open_(png) as handle:
            handle.write(_png(np.asarray(canvas.buffer_rgba()), DPI))
        with open_(svg) as handle:
            fig.savefig(handle, format="svg", metadata={"Date": None})
    return [png, svg]


class _Renderer(RendererAgg):
    """matplotlib's Agg renderer, laying out each plain string once and drawing it as one bitmap.

    matplotlib 3.11 places every glyph from Python (about 0.15 ms a glyph)
    and lays a string out twice, to measure it and to draw it (FreeType and
    libraqm: 0.3-2 ms a string). Here FreeType lays out and renders each
    unrotated plain string once per process, when it is first measured, and
    drawing it copies the bitmap (matplotlib's own method up to 3.10): the
    same pixels, each string within the sub-pixel rounding of its position.
    """

    #: (string, font properties, dpi, hinting) -> (width, height, descent, bitmap, left, top), shared by every
    #: figure: the figures repeat their axis labels, tick labels and legend entries.
    _strings: dict = {}

    def _string(self, s: str, prop):
        """(width, height, descent, bitmap, left, top) of a plain string, pixels; laid out once per process."""
        flags = get_hinting_flag()
        key = (s, hash(prop), self.dpi, flags, mpl.rcParams["text.hinting_factor"])
        if key not in self._strings:
            if len(self._strings) > 4096:  # a bound for a long session; each entry is a few kB
                self._strings.clear()
            font = self._prepare_font(prop)
            font.set_text(s, 0.0, flags=flags)
            font.draw_glyphs_to_bitmap(antialiased=True)
            w, h = font.get_width_height()
            xo, yo = font.get_bitmap_offset()
            d = font.get_descent() / 64.0
            self._strings[key] = (w / 64.0, h / 64.0, d, np.array(font.get_image()), xo / 64.0, yo / 64.0 + d)
        return self._strings[key]

    def get_text_width_height_descent(self, s, prop, ismath):
        if ismath:
            return super().get_text_width_height_descent(s, prop, ismath)
        return self._string(s, prop)[:3]

    def draw_text(self, gc, x, y, s, prop, angle, ismath=False, mtext=None):
        if ismath or angle or not gc.get_antialiased():
            return super().draw_text(gc, x, y, s, prop, angle, ismath=ismath, mtext=mtext)
        *_, image, left, top = self._string(s, prop)
        # draw_text_image takes the bitmap's left and bottom edges, in pixels from the top.
        self._renderer.draw_text_image(image, round(x + left), round(y + top) + 1, 0, gc)


class _Canvas(FigureCanvasAgg):
    """An Agg canvas that draws with :class:`_Renderer`."""

    def get_renderer(self):
        w, h = self.get_width_height(physical=True)
        key = w, h, self.figure.dpi
        if self._lastKey != key:
            self.renderer = _Renderer(w, h, self.figure.dpi)
            self._lastKey = key
        return self.renderer


def _png(rgba: np.ndarray, dpi: float) -> bytes:
    """A PNG file of an (h, w, 4) uint8 image at ``dpi``: the "up" filter on every row, zlib level 1.

    PIL tries five filters on every row and keeps the best (three quarters
    of its time here); the "up" filter alone suits a plot (long runs of
    equal rows) and compresses as well.
    """
    height, width, _ = rgba.shape
    flat = rgba.reshape(height, 4 * width)
    raw = np.empty((height, 1 + 4 * width), np.uint8)
    raw[:, 0] = 2  # "up": each byte minus the one above (the row above the first is zero)
    raw[0, 1:] = flat[0]
    np.subtract(flat[1:], flat[:-1], out=raw[1:, 1:])

    def chunk(kind: bytes, data: bytes) -> bytes:
        return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data))

    per_metre = round(dpi / 0.0254)
    return b"".join((b"\x89PNG\r\n\x1a\n", chunk(b"IHDR", struct.pack(">IIBBBBB", width, height, 8, 6, 0, 0, 0)),
                     chunk(b"pHYs", struct.pack(">IIB", per_metre, per_metre, 1)),
                     chunk(b"IDAT", zlib.compress(raw, 1)), chunk(b"IEND", b"")))
