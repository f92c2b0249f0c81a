"""The result family of every analysis: named signals with their units, along one axis or none.

Every analysis result derives from :class:`Result`, which holds what they
share, written once: the signals' names (``outputs``) and units,
:meth:`Result.of` (one signal's data, with one error for an unknown name),
:meth:`Result.to_pandas` and :meth:`Result.plot`. A subclass says only what
differs:

- ``axis``: what its samples run along, as tables and plots label it
  ("time [s]", "frequency [Hz]", "set"), or None when each signal has one
  value (an RMS); ``_samples()`` gives the samples' coordinates;
- ``_data()``: its array, the signals on the last axis and the samples on
  the one before; anything in front (realisations, road inputs) makes one
  curve each in the plot, named by ``_traces()``;
- where it must: ``data_units`` (a PSD is in unit²/Hz), ``log`` (log-log
  plots), ``quantity`` (what a value without an axis is) and ``_columns()``
  (the table's columns, name → column).

The results of the lower layers keep their own shapes: a
:class:`fullcar.modes.ModalAnalysis` is a list of mode records (frequency,
damping, shape) looked up by mode name, and a
:class:`fullcar.road.RoadProfile` belongs to the road layer, which the
analysis layer builds on; neither is a set of output signals of a system.
"""

from __future__ import annotations

from typing import ClassVar

import numpy as np

from fullcar.errors import ArgumentTypeError, InputError

__all__ = ["Result"]


class Result:
    """Named signals (``outputs``, in ``units``) sampled along one axis, or one value each.

    Subclasses set ``axis`` and give ``_samples()`` and ``_data()`` (see the
    module doc); everything else is here.

    Attributes
    ----------
    outputs : tuple of str (ny,)
        The signals' names.
    units : tuple of str (ny,)
        The SI unit of each signal.
    axis : str or None
        What the samples run along, with its unit ("time [s]"); None: one value per signal.

    Examples
    --------
    Every result answers the same way, whatever it holds:

    >>> import numpy as np
    >>> from fullcar.analysis import Result, covariance_rms, road_response
    >>> from fullcar.road import RoadSpectrum
    >>> from fullcar.vehicle import Vehicle
    >>> car, road = Vehicle("quarter2"), RoadSpectrum.from_class("C")
    >>> spectral = road_response(car, road, 20.0, np.linspace(0.5, 20.0, 40), ["z_s_ddot", "suspension_travel"])
    >>> exact = covariance_rms(car, road, 20.0, ["z_s_ddot", "suspension_travel"])
    >>> print([isinstance(r, Result) for r in (spectral, exact)], spectral.axis, exact.axis)
    [True, True] frequency [Hz] None
    >>> print(spectral.of("z_s_ddot").shape, round(exact.of("z_s_ddot"), 3), spectral.data_units[0])
    (40,) 0.817 (m/s^2)^2/Hz
    >>> exact.of("z_s")
    Traceback (most recent call last):
    ...
    fullcar.errors.InputError: output: 'z_s' is not one of z_s_ddot, suspension_travel
    """

    axis: ClassVar[str | None] = None
    #: Log-log plots (spectra and frequency responses).
    log: ClassVar[bool] = False
    #: What a value is, for a result without an axis ("rms").
    quantity: ClassVar[str] = "value"

    outputs: tuple[str, ...]
    units: tuple[str, ...]

    def _samples(self):
        """The samples' coordinates along ``axis`` (N,)."""
        raise NotImplementedError

    def _data(self) -> np.ndarray:
        """The data, (..., N, ny) along an axis, (ny,) without."""
        raise NotImplementedError

    def _traces(self) -> tuple[str, ...]:
        """A name for each curve a signal draws (the entries in front of the samples); "" for just one."""
        count = int(np.prod(self._data().shape[:-2]))
        return ("",) if count == 1 else tuple(f"#{k + 1}" for k in range(count))

    @property
    def data_units(self) -> tuple[str, ...]:
        """The unit of each signal's data (its own unit unless the data are, e.g., a PSD)."""
        return self.units

    def _index(self, name: str, names: tuple[str, ...] | None = None, what: str = "output") -> int:
        names = self.outputs if names is None else names
        if not isinstance(name, str) or name not in names:
            raise InputError(f"{what}: {name!r} is not one of {', '.join(names)}")
        return names.index(name)

    def of(self, name: str):
        """The data of output ``name``.

        Parameters
        ----------
        name : str
            One of ``outputs``.

        Returns
        -------
        ndarray (..., N) or float
            Its data in its ``data_units`` entry: along the axis, or one value.

        Raises
        ------
        InputError
            When ``name`` is not one of ``outputs``.
        """
        value = self._data()[..., self._index(name)]
        return float(value) if value.ndim == 0 else value

    def _columns(self) -> dict:
        """The table's columns, name → values (one per sample, or one per signal without an axis)."""
        data = self._data()
        if self.axis is None:
            return {self.quantity: data, "unit": list(self.units)}
        return {f"{n} [{u}]": data[..., k] for k, (n, u) in enumerate(zip(self.outputs, self.data_units))}

    def _frame(self, columns: dict):
        from fullcar.optional import pandas

        pd = pandas()

        index = pd.Index(self.outputs, name="output") if self.axis is None else pd.Index(self._samples(), name=self.axis)
        return pd.DataFrame(columns, index=index)

    def to_pandas(self):
        """The result as a pandas DataFrame; needs pandas.

        Returns
        -------
        pandas.DataFrame
            Indexed by the samples (named by ``axis``), one column per signal
            ("name [unit]"); without an axis, one row per signal.

        Raises
        ------
        MissingDependencyError
            When pandas is not installed (``pip install 'fullcar[pandas]'``).
        """
        return self._frame(self._columns())

    def plot(self, outputs=None, axes=None, label: str = "", **style):
        """One Axes per output against the axis, or one bar chart of the values without one; returns the Axes.

        Spectra and frequency responses are drawn on log-log axes; complex
        data (a frequency response) as a magnitude and, below it, a phase
        (degrees, unwrapped), so two Axes per output.

        Parameters
        ----------
        outputs : str or list of str, optional
            The outputs to draw; default all.
        axes : sequence of matplotlib.axes.Axes, optional
            Where to draw, as a previous call returned them (to draw another
            case over it); default a new figure.
        label : str, optional
            Legend label of what is drawn (a case's name).
        **style
            Passed to ``Axes.plot`` (``Axes.bar`` without an axis).

        Returns
        -------
        list of matplotlib.axes.Axes
            The Axes drawn on.
        """
        import matplotlib.pyplot as plt

        names = list(self.outputs) if outputs is None else [outputs] if isinstance(outputs, str) else list(outputs)
        indices = [self._index(name) for name in names]
        data = self._data()
        panels = 2 if np.iscomplexobj(data) else 1
        if axes is not None:
            axes = _checked_axes(axes, 1 if self.axis is None else panels * len(names))
        if self.axis is None:
            ax = plt.subplots(figsize=(7, 3))[1] if axes is None else axes[0]
            ax.bar(range(len(names)), [self.of(name) for name in names], label=label or None, **style)
            ax.set_xticks(range(len(names)), [f"{n} [{self.data_units[k]}]" for n, k in zip(names, indices)],
                          rotation=45, ha="right", fontsize="small")
            ax.set_ylabel(self.quantity)
            if label:
                ax.legend(fontsize="small")
            return [ax]
        if axes is None:
            rows = panels * len(names)
            axes = list(plt.subplots(rows, 1, sharex=True, squeeze=False, figsize=(7, 1.2 + 1.8 * rows))[1][:, 0])
        x = np.asarray(self._samples())
        scale = "log" if self.log else "linear"
        for i, (name, k) in enumerate(zip(names, indices)):
            curves = data[..., k].reshape(-1, x.size)
            ax = axes[panels * i]
            for trace, y in zip(self._traces(), np.abs(curves) if panels == 2 else curves):
                ax.plot(x, y, label=" ".join(filter(None, (label, trace))) or None, **style)
            ax.set(xscale=scale, yscale=scale)
            ax.set_ylabel(f"{f'|{name}|' if panels == 2 else name}\n[{self.data_units[k]}]", fontsize="small")
            if ax.get_legend_handles_labels()[1]:
                ax.legend(fontsize="small")
            if panels == 2:
                below = axes[panels * i + 1]
                below.plot(x, np.degrees(np.unwrap(np.angle(curves), axis=-1)).T, **style)
                below.set_xscale(scale)
                below.set_ylabel(f"phase {name}\n[deg]", fontsize="small")
        axes[-1].set_xlabel(self.axis)
        return axes


def _checked_axes(axes, needed: int) -> list:
    """``axes`` as a list of ``needed`` matplotlib Axes (what a previous ``plot`` call returned)."""
    from matplotlib.axes import Axes

    given = [axes] if isinstance(axes, Axes) else axes
    try:
        axes = list(given)
    except TypeError:
        raise ArgumentTypeError(f"axes: expected a list of matplotlib Axes, got {type(axes).__name__}") from None
    wrong = [type(a).__name__ for a in axes if not isinstance(a, Axes)]
    if wrong:
        raise ArgumentTypeError(f"axes: expected matplotlib Axes, got {', '.join(sorted(set(wrong)))}")
    if len(axes) != needed:
        raise InputError(f"axes: expected {needed} Axes (one per panel, as a previous plot() returned them), "
                         f"got {len(axes)}")
    return given if isinstance(given, list) else axes  # the caller's own list, drawn on again
