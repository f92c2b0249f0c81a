"""A measured road profile from CSV: distance, left track, right track, units in the header.

The file::

    distance [m],left [mm],right [mm]
    0.0,0.0,0.1
    0.05,0.4,0.3
    ...

Columns in this order; each header names its unit in brackets, m or mm
(mm are converted to m). Distances increase strictly. A wheel on the left
track (y > 0) follows ``left``, on the right (y < 0) ``right``, on the
centre line (y = 0) their mean; the wheel a distance d behind the front-most
meets each point d/v later. Between measured points the profile is linear
(the first-order hold of :func:`fullcar.analysis.timesim.simulate`).
"""

from __future__ import annotations

import csv
import io
import re
from dataclasses import dataclass

import numpy as np

from fullcar.errors import InputError
from fullcar.files import read_text
from fullcar.validation import contact_positions, positive

__all__ = ["MeasuredProfile", "read_profile"]

_UNITS = {"m": 1.0, "mm": 1e-3}
_PROBLEMS = "problem(s) in the road profile"


@dataclass(frozen=True)
class MeasuredProfile:
    """A measured two-track profile, m.

    Attributes
    ----------
    distance : ndarray (n,)
        Along the road, m, increasing.
    left : ndarray (n,)
        Elevation of the left track, m.
    right : ndarray (n,)
        Elevation of the right track, m.
    source : str
        The file.

    Examples
    --------
    >>> import numpy as np
    >>> from fullcar.road.measured import MeasuredProfile
    >>> profile = MeasuredProfile(np.array([0.0, 1.0, 2.0]), np.array([0.0, 0.01, 0.0]), np.zeros(3))
    >>> profile.wheel_inputs([[1.0, 0.8], [-1.0, -0.8]], speed=10.0, fs=20.0).round(4)[:4].tolist()
    [[0.0, 0.0], [0.005, 0.0], [0.01, 0.0], [0.005, 0.0]]
    """

    distance: np.ndarray
    left: np.ndarray
    right: np.ndarray
    source: str = ""

    def wheel_inputs(self, positions, speed: float, fs: float) -> np.ndarray:
        """Road displacement under each wheel at t_k = k/fs while the front-most wheel covers the profile.

        Parameters
        ----------
        positions : array_like (r, 2)
            (x, y) of each road contact, m.
        speed : float
            m/s.
        fs : float
            Sampling rate, Hz.

        Returns
        -------
        ndarray (N, r)
            m; a wheel before the profile's start sees its first value.
        """
        positions = contact_positions("positions", positions)
        v, fs = positive("speed", speed, "m/s"), positive("fs", fs, "Hz")
        t = np.arange(0.0, (self.distance[-1] - self.distance[0]) / v, 1.0 / fs)
        x, y = positions[:, 0], positions[:, 1]
        out = np.empty((t.size, x.size))
        for j in range(x.size):
            track = self.left if y[j] > 0 else self.right if y[j] < 0 else (self.left + self.right) / 2
            s = self.distance[0] + v * t - (x.max() - x[j])
            out[:, j] = np.interp(s, self.distance, track)
        return out


def read_profile(path) -> MeasuredProfile:
    """Read a measured profile CSV (format in the module docstring); every problem reported at once.

    Parameters
    ----------
    path : str or Path
        The CSV file.

    Returns
    -------
    MeasuredProfile
        In m.

    Raises
    ------
    InputError
        A header without three columns in m or mm, a value that is not a finite number (row named),
        distances that do not increase, fewer than two rows.

    Examples
    --------
    >>> from pathlib import Path
    >>> from fullcar.road.measured import read_profile
    >>> _ = Path("track.csv").write_text("distance [m],left [mm],right [mm]\\n0,0,1\\n0.5,2,3\\n")
    >>> read_profile("track.csv").right.tolist()
    [0.001, 0.003]
    """
    text = read_text(path, what="road profile")
    rows = list(csv.reader(io.StringIO(text)))
    problems: list[str] = []
    if not rows or len(rows[0]) != 3:
        raise InputError.from_problems(str(path), ["header: expected three columns, distance [m], left [m], "
                                                   "right [m] (units m or mm)"], _PROBLEMS)
    scales = []
    for k, (cell, what) in enumerate(zip(rows[0], ("distance", "left", "right"))):
        match = re.fullmatch(r"\s*(\w+)\s*\[\s*(\w+)\s*\]\s*", cell)
        if not match or match.group(2) not in _UNITS:
            problems.append(f"header column {k + 1} {cell!r}: expected '{what} [m]' or '{what} [mm]'")
            scales.append(1.0)
        else:
            scales.append(_UNITS[match.group(2)])
    values = []
    for line, row in enumerate(rows[1:], start=2):
        if not row:
            continue
        try:
            numbers = [float(v) for v in row]
        except ValueError:
            numbers = None
        if numbers is None or len(numbers) != 3 or not np.all(np.isfinite(numbers)):
            problems.append(f"line {line}: expected three finite numbers, got {row!r}"[:200])
            continue
        values.append(numbers)
    data = np.array(values, dtype=float).reshape(-1, 3) * np.array(scales)
    if data.shape[0] < 2:
        problems.append(f"expected at least two rows of values, got {data.shape[0]}")
    elif np.any(np.diff(data[:, 0]) <= 0):
        k = int(np.flatnonzero(np.diff(data[:, 0]) <= 0)[0])
        problems.append(f"distance must increase strictly; it does not after {data[k, 0]:g} m")
    if problems:
        raise InputError.from_problems(str(path), problems, _PROBLEMS)
    return MeasuredProfile(data[:, 0], data[:, 1], data[:, 2], str(path))
