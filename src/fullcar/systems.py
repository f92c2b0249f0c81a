"""Composition of named python-control systems that keeps the signal names.

python-control 0.10's ``feedback`` and ``series`` return systems with generic
labels (``u[0]``, ``x[0]`` …). These wrappers call them for the mathematics
and put the names back: the state vector of ``feedback(a, b)`` and
``series(a, b)`` is [states of a, states of b], as python-control builds it
(the tests check that against ``control.interconnect``, which composes by name).
"""

from __future__ import annotations

import control

from fullcar.errors import InputError

__all__ = ["feedback", "series"]


def _states(*systems: control.StateSpace) -> list[str]:
    names = [f"{s.name}.{x}" if sum(x in t.state_labels for t in systems) > 1 else x
             for s in systems for x in s.state_labels]
    return names


def feedback(plant: control.StateSpace, controller: control.StateSpace, sign: int = -1,
             name: str | None = None) -> control.StateSpace:
    """Closed loop u = r + sign·controller(y), named like ``plant`` (inputs r, outputs y).

    ``controller`` maps the plant's outputs to its inputs, names in that order.

    Parameters
    ----------
    plant : control.StateSpace
        The plant, with named inputs, outputs and states.
    controller : control.StateSpace
        Inputs: the plant's outputs; outputs: the plant's inputs, in order.
    sign : {-1, 1}, optional
        Feedback sign; −1 for negative feedback.
    name : str, optional
        Name of the loop; default ``plant.name + "_closed"``.

    Returns
    -------
    control.StateSpace
        The loop, with the plant's input and output names and the states of
        plant then controller (prefixed by the system's name where they clash).

    Examples
    --------
    A sky-hook damper, u = −2000 N·s/m · ż_s, on the quarter car: the names
    survive, and the poles are those of A − B K:

    >>> import control
    >>> import numpy as np
    >>> from fullcar.systems import feedback
    >>> from fullcar.vehicle import Vehicle
    >>> car = Vehicle("quarter2")
    >>> plant = car.system(inputs="actuators")
    >>> K = np.array([[0.0, 0.0, 2000.0, 0.0]])
    >>> skyhook = control.ss([], [], [], K, inputs=plant.output_labels, outputs=plant.input_labels)
    >>> loop = feedback(plant, skyhook)
    >>> print(loop.name, loop.input_labels, loop.state_labels)
    quarter2_closed ['u'] ['z_s', 'z_u', 'z_s_dot', 'z_u_dot']
    >>> A, B, _ = car.state_space()
    >>> print(np.allclose(np.sort_complex(loop.poles()), np.sort_complex(np.linalg.eigvals(A - B @ K))))
    True
    """
    if list(controller.input_labels) != list(plant.output_labels) or list(controller.output_labels) != list(plant.input_labels):
        raise InputError(
            "controller: its inputs must be the plant's outputs and its outputs the plant's inputs, in order; "
            f"got inputs {controller.input_labels}, outputs {controller.output_labels}"
        )
    loop = control.feedback(plant, controller, sign=sign)
    return control.ss(loop.A, loop.B, loop.C, loop.D, inputs=plant.input_labels, outputs=plant.output_labels,
                      states=_states(plant, controller), name=name or f"{plant.name}_closed")


def series(first: control.StateSpace, second: control.StateSpace, name: str | None = None) -> control.StateSpace:
    """``second`` after ``first``: inputs of ``first``, outputs of ``second``; names must match in between.

    Parameters
    ----------
    first : control.StateSpace
        The first block.
    second : control.StateSpace
        The second block; its inputs are ``first``'s outputs, in order.
    name : str, optional
        Name of the chain; default ``first.name + "_" + second.name``.

    Returns
    -------
    control.StateSpace
        The chain, states of ``first`` then ``second``.

    Examples
    --------
    Two Padé delays in a row delay by the sum of theirs, 0.15 s:

    >>> import numpy as np
    >>> from fullcar.road import pade_delay
    >>> from fullcar.systems import series
    >>> first = pade_delay(0.10, 2, input="a", output="b", name="d1")
    >>> second = pade_delay(0.05, 2, input="b", output="c", name="d2")
    >>> chain = series(first, second)
    >>> print(chain.input_labels, chain.output_labels, chain.state_labels)
    ['a'] ['c'] ['d1_x0', 'd1_x1', 'd2_x0', 'd2_x1']
    >>> print(round(float(np.angle(chain(2j * np.pi * 1.0))), 3), round(-2 * np.pi * 1.0 * 0.15, 3))
    -0.942 -0.942
    """
    if list(first.output_labels) != list(second.input_labels):
        raise InputError(f"second: its inputs {second.input_labels} must be first's outputs {first.output_labels}")
    chain = control.series(first, second)
    return control.ss(chain.A, chain.B, chain.C, chain.D, inputs=first.input_labels, outputs=second.output_labels,
                      states=_states(first, second), name=name or f"{first.name}_{second.name}")
