"""ride.png reads at print size: readable names from the model's metadata, a short excerpt instead of a
60 s block, the running RMS beside it, fonts of 8 pt or more.

Reference: the model's metadata (BODIES, SEATS, DESCRIPTIONS) for the names; the record's own RMS for the
dashed line.
"""

import numpy as np

from fullcar.analysis.ride import ride
from fullcar.road import RoadSpectrum
from fullcar.vehicle import Vehicle


def test_ride_figure_names_each_output_and_shows_an_excerpt_and_the_running_rms():
    from matplotlib.text import Text

    report = ride(Vehicle("full8"), RoadSpectrum.from_class("C"), 20.0, 8.0, fs=200.0, seed=1)
    fig = report.figure(window=2.0)
    names = [ax.get_title(loc="left") for ax in fig.axes[0::2]]
    # ISO 2631-1 rates the seat and the body, not the wheels: only those are simulated for the metrics and drawn.
    assert names[0] == "body heave acceleration" and not any(n.startswith("wheel") for n in names)
    assert names[-1] == "seat acceleration" and not any("_ddot" in n for n in names)
    excerpt = fig.axes[0].get_lines()[0].get_xdata()
    assert excerpt.max() <= 2.0 + 1e-12
    seat = report.response.of("y8_ddot")[0]
    dashed = fig.axes[-1].get_lines()[-1]
    assert dashed.get_linestyle() == "--" and dashed.get_ydata()[0] == np.sqrt(np.mean(seat**2))
    assert min(t.get_fontsize() for t in fig.findobj(Text) if t.get_text().strip()) >= 8
