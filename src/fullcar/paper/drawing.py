"""Fixed-layout drawing for the paper's figures: tickless axes with one tick artist, a string-caching Agg
renderer, a one-filter PNG writer.

matplotlib's defaults spend most of a print figure's drawing time on what a
fixed layout does not need: its Axis makes five artists per tick and lays
them out again at every save; its Agg renderer places each glyph from Python
and lays each string out twice; Pillow tries five PNG row filters. Here
tickless axes (:func:`subplots`) make no tick objects and one tick artist per
axes draws the marks, grid lines and tick labels from matplotlib's own
locators and formatters, placed as matplotlib's axis places them;
the PNG's renderer (:func:`draw`) lays each plain string out once per process;
:func:`png_bytes` encodes with the "up" filter. :func:`save` writes a figure
as PNG and deterministic SVG.

It relies on matplotlib internals (``Axes._init_axis``, ``Axis.reset_ticks``,
``RendererAgg._prepare_font``, ``draw_text_image``, ``FigureCanvasAgg._lastKey``)
of the version in ``constraints.txt``; ``tests/paper/test_figures.py`` checks
the tick labels' positions against a stock axis, so a change there fails a test.
"""

from __future__ import annotations

import struct
import zlib
from pathlib import Path

import matplotlib as mpl
import numpy as np
from matplotlib.artist import Artist
from matplotlib.axes import Axes
from matplotlib.axis import XAxis, YAxis
from matplotlib.backends.backend_agg import FigureCanvasAgg, RendererAgg, get_hinting_flag
from matplotlib.path import Path as MplPath
from matplotlib.text import Text
from matplotlib.ticker import AutoLocator, LogFormatter, LogLocator, NullLocator, ScalarFormatter
from matplotlib.transforms import IdentityTransform

from fullcar.files import atomic_file

__all__ = ["subplots", "add_ticks", "draw", "save", "png_bytes"]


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


class _TicklessAxes(Axes):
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


def subplots(fig, rows: int, cols: int, **kwargs):
    """``fig.subplots(rows, cols, squeeze=False, ...)`` with axes that make no tick objects (see :func:`add_ticks`).

    Parameters
    ----------
    fig : matplotlib.figure.Figure
        The figure.
    rows, cols : int
        The grid.
    **kwargs
        Passed to :meth:`matplotlib.figure.Figure.subplots` (e.g. ``sharex``).

    Returns
    -------
    ndarray of Axes, shape (rows, cols)
        The axes; give each an :func:`add_ticks` artist, or it shows no ticks.

    Examples
    --------
    >>> from matplotlib.figure import Figure
    >>> from fullcar.paper.drawing import subplots
    >>> axes = subplots(Figure(), 2, 1, sharex=True)
    >>> axes.shape, axes[0, 0].xaxis.majorTicks
    ((2, 1), [])
    """
    return fig.subplots(rows, cols, squeeze=False, subplot_kw={"axes_class": _TicklessAxes}, **kwargs)


def draw(fig):
    """Draw ``fig`` at its dpi with the string-caching Agg renderer; returns the renderer.

    Parameters
    ----------
    fig : matplotlib.figure.Figure
        The figure.

    Returns
    -------
    matplotlib.backends.backend_agg.RendererAgg
        The renderer, holding the image (``buffer_rgba()``), for measuring
        what was drawn (``get_window_extent(renderer)``).

    Examples
    --------
    >>> import numpy as np
    >>> from matplotlib.figure import Figure
    >>> from fullcar.paper.drawing import draw
    >>> fig = Figure(figsize=(2, 1), dpi=100)
    >>> _ = fig.text(0.5, 0.5, "fullcar")
    >>> np.asarray(draw(fig).buffer_rgba()).shape
    (100, 200, 4)
    """
    canvas = _Canvas(fig)
    canvas.draw()
    return canvas.get_renderer()


def add_ticks(ax, *, log: bool = False, grid: bool = True, xlabels: bool = True):
    """Give ``ax`` (one of :func:`subplots`' axes) one artist that draws its ticks, grid lines and tick labels.

    Parameters
    ----------
    ax : matplotlib.axes.Axes
        An axes of :func:`subplots`.
    log : bool
        Decade ticks labelled at powers of ten (log axes), else matplotlib's automatic ticks.
    grid : bool
        Draw grid lines at the ticks.
    xlabels : bool
        Label the x ticks (False for a panel whose time axis the panel below labels).

    Returns
    -------
    matplotlib.artist.Artist
        The artist; after a draw, its ``drawn`` lists (label, x0, y0, x1, y1)
        of every tick label, pixels.

    Examples
    --------
    >>> from matplotlib.figure import Figure
    >>> from fullcar.paper.drawing import add_ticks, draw, subplots
    >>> fig = Figure(figsize=(4, 3), dpi=100)
    >>> (ax,), = subplots(fig, 1, 1)
    >>> _ = ax.plot([0.0, 1.0], [0.0, 2.0])
    >>> ticks = add_ticks(ax)
    >>> _ = draw(fig)
    >>> [label for label, *_ in ticks.drawn][:3]
    ['0.0', '0.2', '0.4']
    """
    ticks = _Ticks(ax, log=log, grid=grid, xlabels=xlabels)
    ax.add_artist(ticks)
    return ticks


def save(fig, stem: Path, *, dpi: float, rc: dict, atomic: bool = False) -> list[Path]:
    """Write ``fig`` as ``stem.png`` at ``dpi`` and ``stem.svg`` (deterministic); returns both paths.

    The PNG is drawn by :func:`draw` (matplotlib's Agg renderer, each
    unrotated string drawn in one piece) and written by :func:`png_bytes`; the SVG
    by matplotlib's SVG backend under ``rc`` (the figures' own: text as text,
    fixed id salt) and no date.

    Parameters
    ----------
    fig : matplotlib.figure.Figure
        The figure.
    stem : Path
        The path without suffix.
    dpi : float
        The PNG's resolution, dots per inch.
    rc : dict
        matplotlib rc settings to draw under.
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
    >>> from fullcar.paper.drawing import save
    >>> fig = Figure(figsize=(7, 2))
    >>> _ = fig.subplots().plot([0, 1], [0, 1])
    >>> with tempfile.TemporaryDirectory() as folder:
    ...     [p.name for p in save(fig, Path(folder) / "line", dpi=200, rc={"svg.hashsalt": "x"})]
    ['line.png', 'line.svg']
    """
    def open_(path):
        return atomic_file(path, "wb") if atomic else open(path, "wb")

    png, svg = stem.with_name(stem.name + ".png"), stem.with_name(stem.name + ".svg")
    with mpl.rc_context(rc):
        fig.set_dpi(dpi)
        renderer = draw(fig)
        with open_(png) as handle:
            handle.write(png_bytes(np.asarray(renderer.buffer_rgba()), dpi))
        with open_(svg) as handle:
            fig.savefig(handle, format="svg", metadata={"Date": None})
    return [png, svg]


class _StringCachingRenderer(RendererAgg):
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
    """An Agg canvas that draws with :class:`_StringCachingRenderer`."""

    def get_renderer(self):
        w, h = self.get_width_height(physical=True)
        key = w, h, self.figure.dpi
        if self._lastKey != key:
            self.renderer = _StringCachingRenderer(w, h, self.figure.dpi)
            self._lastKey = key
        return self.renderer


def png_bytes(rgba: np.ndarray, dpi: float) -> bytes:
    """A PNG file of an (h, w, 4) uint8 image at ``dpi``: the "up" filter on every row, zlib level 1.

    PIL tries five filters on every row and keeps the best (three quarters
    of its time here); the "up" filter alone suits a plot (long runs of
    equal rows) and compresses as well.

    Parameters
    ----------
    rgba : ndarray, shape (h, w, 4), uint8
        The image, rows from the top.
    dpi : float
        Resolution recorded in the file (its pHYs chunk), dots per inch.

    Returns
    -------
    bytes
        The PNG file.

    Examples
    --------
    >>> import numpy as np
    >>> from fullcar.paper.drawing import png_bytes
    >>> data = png_bytes(np.zeros((2, 3, 4), np.uint8), 200.0)
    >>> data[1:4], len(data) > 50
    (b'PNG', True)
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
