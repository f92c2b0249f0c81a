"""The paper's figures read at print size: one colour per case across every panel, legends that name them,
active solid and passive dashed (the paper's convention), fonts of 8 pt or more at 7 in, travel in mm.

Reference: the figures' own artists (matplotlib's Line2D and legend objects) and the PNG's pixel size; the
paper's legend convention "Active ——— Passive - - - - -" (Fig. 4).
"""

import numpy as np
import pytest

from fullcar.paper import figures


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
