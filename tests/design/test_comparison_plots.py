"""The comparison's plots (``fullcar compare``'s seat_psd.png and step.png) name real units and keep one
style per case: passive dashed, active solid, the same colour in both plots.

Reference: the units in the table's own column names (``seat rms [m/s^2]``) and matplotlib's artists.
"""

import matplotlib

matplotlib.use("Agg")

import pytest  # noqa: E402

from fullcar.design import Scheme, design  # noqa: E402
from fullcar.design.evaluate import evaluate  # noqa: E402
from fullcar.vehicle import Vehicle  # noqa: E402


@pytest.fixture(scope="module")
def table():
    car = Vehicle("quarter2")
    controller = design(car, Scheme("ride", {"z_s_ddot": 1.0, "suspension_travel": 0.05}, 1000.0))
    return evaluate({"passive": car, "LQ": controller.close(car)}, duration=1.0, dt=0.01)


def test_the_psd_plot_labels_the_signals_unit_not_unit_squared(table):
    import matplotlib.pyplot as plt

    fig = table.plot(table.setup["seat signal"])
    try:
        label = fig.axes[0].get_ylabel()
        assert "unit²" not in label and label.endswith("[(m/s^2)²/Hz]")
        sizes = [t.get_fontsize() for t in fig.axes[0].get_legend().get_texts()]
        assert min(sizes) >= 8
        styles = {line.get_label(): (line.get_color(), line.get_linestyle()) for line in fig.axes[0].get_lines()}
        assert styles["passive"][1] == "--" and styles["LQ"][1] == "-"
        for case, (color, ls) in styles.items():
            assert table.case_style(case)["color"] == color
    finally:
        plt.close(fig)


def test_units_come_from_the_tables_columns(table):
    assert table.unit(table.setup["seat signal"]) == "m/s^2"
    assert table.unit(table.setup["travel signals"][0]) == "m"
