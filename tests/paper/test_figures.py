"""The paper's figures read at print size: one colour per case across every panel, legends that name them,
active solid and passive dashed (the paper's convention), fonts of 8 pt or more at 7 in, travel in mm.

Reference: the figures' own artists (matplotlib's Line2D and legend objects) and the PNG's pixel size; the
paper's legend convention "Active ——— Passive - - - - -" (Fig. 4).
"""

import numpy as np
import pytest

from fullcar.paper import drawing, figures


@pytest.fixture(scope="module")
def made(paper_run):
    import matplotlib

    res, _ = paper_run
    with matplotlib.rc_context(figures._RC):
        return res, {name: make(res) for name, make in (("fig2", figures.figure_2), ("fig4", figures.figure_4),
                                                         ("fig5", figures.figure_5),
                                                         ("laws", figures.figure_control_laws))}


def _case(label: str) -> str:
    """The case a label names: the legend's remarks after ': ' or ' (coincides' are not part of it."""
    return label.split(" (coincides")[0].split("; in (b):")[0]


def _lines(fig):
    return [(ax_index, line) for ax_index, ax in enumerate(fig.axes) for line in ax.get_lines()
            if not line.get_label().startswith("_")]


def test_one_colour_and_line_style_per_case_across_every_panel_and_figure(made):
    res, figs = made
    seen = {}
    for name, fig in figs.items():
        for _, line in _lines(fig):
            case = _case(line.get_label())
            if case.startswith("active (") or case == res.setup.scheme:
                case = "no road knowledge"  # the paper's scheme is the law without road knowledge
            if case == "8-DOF: seat, coherence, delay":
                case = "passive"  # Fig. 2's passive 8-DOF car is the other figures' passive car
            if case.startswith("rear axle"):
                continue
            drawn = (line.get_color(), line.get_linestyle())
            assert seen.setdefault(case, drawn) == drawn, (name, case)
    colours = {c for c, _ in seen.values()}
    assert len(colours) == len(seen) >= 12  # no two cases share a colour
    assert seen["passive"] == ("black", "--")


def test_each_legend_names_every_curve_with_its_colour(made):
    """The legend's entries are the figure's labelled lines, with the same colours; Fig. 2's quarter car,
    which has no pitch, keeps its colour in panel (b)."""
    _, figs = made
    for name, fig in figs.items():
        (legend,) = fig.legends
        entries = {text.get_text(): handle.get_color() for text, handle in zip(legend.get_texts(),
                                                                                 legend.legend_handles)}
        lines = {line.get_label(): line.get_color() for _, line in _lines(fig)}
        if name == "laws":  # the legend is panel (a)'s; panel (b) has the same cases
            lines = {line.get_label(): line.get_color() for line in fig.axes[0].get_lines()}
        assert entries == lines, name


def test_active_is_solid_and_passive_dashed(made):
    res, figs = made
    for name in ("fig4", "fig5"):
        for _, line in _lines(figs[name]):
            if line.get_label() == "passive":
                assert line.get_linestyle() == "--"
            elif line.get_label().startswith("active"):
                assert line.get_linestyle() == "-"


def test_every_text_is_8_pt_or_more_at_7_inches(made):
    from matplotlib.text import Text

    _, figs = made
    for name, fig in figs.items():
        assert fig.get_figwidth() == figures.WIDTH == 7.0
        sizes = [t.get_fontsize() for t in fig.findobj(Text) if t.get_text().strip()]
        assert sizes and min(sizes) >= 8.0, name


def test_titles_state_road_class_and_speed(made):
    res, figs = made
    s = res.setup
    for name, fig in figs.items():
        title = fig._suptitle.get_text()
        assert f"{s.speed:g} m/s" in title, name
        assert (f"class {s.road_class}" in title) or name == "fig5", name
    assert "no random road" in figs["fig5"]._suptitle.get_text()


def test_fig5_travel_in_mm_long_enough_to_settle_and_marks_the_rear_axle(made):
    from fullcar.paper.reproduce import STEP_START

    res, figs = made
    fig = figs["fig5"]
    travel = fig.axes[2]
    assert travel.get_ylabel() == "left front working space [mm]"
    active = next(line for line in travel.get_lines() if line.get_label().startswith("active"))
    peak = np.abs(res.active_step[res.setup.scheme].of("suspension1_travel")).max()
    assert np.abs(active.get_ydata()).max() == pytest.approx(1e3 * peak)
    rear = next(line for line in travel.get_lines() if line.get_label().startswith("rear axle"))
    # The default car's wheelbase a + b = 1.189 + 1.696 m (docs/parameters.md); the step meets the front at STEP_START.
    assert rear.get_xdata()[0] == pytest.approx(STEP_START + (1.189 + 1.696) / res.setup.speed)
    # The passive car settles inside the window: its working space ends within 1 % of its peak.
    passive = res.passive_step.of("suspension1_travel")
    assert abs(passive[-1]) < 0.01 * np.abs(passive).max()
    assert any("positive = extension" in t.get_text() for t in travel.texts)


def test_coinciding_laws_are_both_drawn_and_the_legend_says_so(made):
    _, figs = made
    lines = figs["laws"].axes[0].get_lines()
    twin = [line for line in lines if "coincides with" in line.get_label()]
    assert [line.get_label() for line in twin] == [
        "preview + coherence (correlated noise) (coincides with wheelbase preview)"]
    under = next(line for line in lines if line.get_label() == "wheelbase preview")
    assert under.get_linewidth() > twin[0].get_linewidth() and under.get_alpha() < 1


def test_pngs_are_200_dpi_at_7_inches_and_every_figure_has_an_svg(paper_run):
    from PIL import Image

    from fullcar.paper.report import FIGURES

    res, out = paper_run
    for stem, _ in FIGURES:
        with Image.open(out / f"{stem}.png") as image:
            assert image.size[0] == 7 * 200
        assert (out / f"{stem}.svg").read_text(encoding="utf-8").startswith("<?xml")


def test_the_report_references_every_figure_with_a_caption(paper_run):
    from fullcar.paper.report import FIGURES

    _, out = paper_run
    report = (out / "report.md").read_text(encoding="utf-8")
    for stem, caption in FIGURES:
        assert f"]({stem}.png)" in report and f"*{caption}*" in report


def test_every_shipped_case_has_its_own_style():
    from fullcar.design import scheme_names
    from fullcar.paper.reproduce import FIG2_MODELS, LAW_VARIANTS

    cases = [label for label, *_ in FIG2_MODELS] + [label for label, *_ in LAW_VARIANTS] + list(scheme_names())
    assert set(cases) - {"li-chen"} <= set(figures.STYLES)
    drawn = {figures.style(c)["color"] for c in cases if c not in ("8-DOF: seat, coherence, delay", "li-chen")}
    assert len(drawn) == len(cases) - 2


def _stock_and_ours(log: bool):
    """The same curve and labels on a stock matplotlib Axes (its own Axis and Tick objects) and on the
    figures' tickless Axes with their tick artist, both drawn at 200 dpi under the figures' rc."""
    import matplotlib as mpl
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure
    from matplotlib.ticker import LogFormatter, LogLocator, NullLocator

    x = np.geomspace(0.2, 60.0, 200) if log else np.linspace(-0.3, 5.0, 200)
    y = 1e-2 * x ** -3 if log else 70.0 * np.sin(3 * x) * np.exp(-x)
    with mpl.rc_context(figures._RC):
        drawn = []
        for stock in (True, False):
            fig = Figure(figsize=(7.0, 3.0), dpi=figures.DPI)
            ax = fig.add_subplot() if stock else drawing.subplots(fig, 1, 1)[0, 0]
            ax.plot(x, y)
            if log:
                ax.set_xscale("log")
                ax.set_yscale("log")
            ax.set_xlabel("frequency [Hz]")
            ax.set_ylabel("PSD [(m/s²)²/Hz]")
            if stock and log:
                for axis in (ax.xaxis, ax.yaxis):
                    axis.set_major_locator(LogLocator(base=10.0, numticks=8))
                    axis.set_major_formatter(LogFormatter(labelOnlyBase=True))
                    axis.set_minor_locator(NullLocator())
            if not stock:
                drawing.add_ticks(ax, log=log)
            if stock:
                canvas = FigureCanvasAgg(fig)
                canvas.draw()
                renderer = canvas.get_renderer()
            else:
                renderer = drawing.draw(fig)
            drawn.append((fig, ax, renderer))
    return drawn


@pytest.mark.parametrize("log", [False, True], ids=["linear", "log"])
def test_tick_labels_and_axis_labels_sit_where_matplotlibs_own_axis_puts_them(log):
    """Reference: matplotlib's own Axis on the same data (tick values and texts from the same locator and
    formatter, each label's box and each axis label's box within one pixel of matplotlib's)."""
    (_, stock, r_stock), (_, ours, r_ours) = _stock_and_ours(log)
    (ticks,) = ours.artists
    expected = []
    for axis, index in ((stock.xaxis, 0), (stock.yaxis, 1)):
        low, high = sorted(axis.get_view_interval())
        for label in axis.get_majorticklabels():
            at = label.get_position()[index]
            if label.get_text() and low - 1e-9 * (high - low) <= at <= high + 1e-9 * (high - low):
                expected.append((label.get_text(), label.get_window_extent(r_stock).extents))
    assert [text for text, _ in expected] == [text for text, *_ in ticks.drawn]
    assert len(expected) >= 8
    for (_, box), (_, *ours_box) in zip(expected, ticks.drawn):
        np.testing.assert_allclose(ours_box, box, atol=1.0)
    for a, b in ((stock.xaxis.label, ours.xaxis.label), (stock.yaxis.label, ours.yaxis.label)):
        np.testing.assert_allclose(b.get_window_extent(r_ours).extents, a.get_window_extent(r_stock).extents, atol=1.0)


def test_tick_labels_are_8_pt_and_the_axes_make_no_tick_objects(made):
    from matplotlib.axis import Tick

    _, figs = made
    for name, fig in figs.items():
        for ax in fig.axes:
            (ticks,) = ax.artists
            assert ticks.stamp.get_fontsize() == figures.SMALL >= 8.0, name
        assert not fig.findobj(Tick), name  # the one tick artist per axes draws them


def test_the_png_writer_writes_the_canvas_pixels_at_200_dpi():
    """Reference: Pillow's PNG decoder reads back the exact RGBA buffer and the pHYs resolution."""
    import io

    from PIL import Image

    rgba = np.random.default_rng(0).integers(0, 256, size=(37, 53, 4), dtype=np.uint8)
    with Image.open(io.BytesIO(drawing.png_bytes(rgba, figures.DPI))) as image:
        assert image.mode == "RGBA" and image.size == (53, 37)
        assert np.array_equal(np.asarray(image), rgba)
        assert image.info["dpi"] == pytest.approx((200.0, 200.0), abs=1e-3)


def test_the_limits_figure_is_print_size_with_travel_as_extension(paper_run):
    from matplotlib.text import Text
    from PIL import Image

    from fullcar.paper.limits import limits_study
    from fullcar.paper.reproduce import STEP_START, PaperSetup

    _, out = paper_run
    with Image.open(out / "fig_limits_step.png") as image:
        assert image.size[0] == 7 * 200
    assert (out / "fig_limits_step.svg").read_text(encoding="utf-8").startswith("<?xml")
    fig = figures.figure_limits_step(limits_study(PaperSetup(step_duration=0.5), STEP_START))
    assert fig.get_figwidth() == 7.0
    assert min(t.get_fontsize() for t in fig.findobj(Text) if t.get_text().strip()) >= 8.0
    assert "positive = extension" in fig.axes[1].get_ylabel() and "[mm]" in fig.axes[1].get_ylabel()
    assert [line.get_label() for line in fig.axes[0].get_lines()][:2] == ["linear", "with limits"]
