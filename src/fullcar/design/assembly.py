"""The blocks a design model and a loop are assembled from: lagged actuators and sensor low-passes.

A lagged actuator (time constant τ > 0, s) makes its force a state,
ḟ = (u − f)/τ: the plant's B moves into the [x, f] block of A, and a signal's
force term D u becomes a term D f on the new state. A sensor of finite
bandwidth f_c (Hz) low-passes its signal y = C x + D u + H w into a state of
its own, ṡ = ω (y − s) with ω = 2π f_c (rad/s), and reads s; an ideal sensor
(f_c = ∞) reads y itself. The LQ design problem, the Kalman filter's model,
the output-feedback loop and the discrete design's plant are built from these.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from fullcar.errors import InputError
from fullcar.validation import non_negative

__all__ = ["actuator_lag", "force_rows", "SensorLags", "sensor_lags"]


def actuator_lag(A: np.ndarray, B: np.ndarray, time_constant: float) -> tuple[np.ndarray, np.ndarray]:
    """(A, B) of the state [x, f] of a plant whose m actuators lag by ``time_constant``; (A, B) as they are at 0.

    Parameters
    ----------
    A : ndarray (n, n)
        The plant's dynamics, 1/s.
    B : ndarray (n, m)
        Its force inputs.
    time_constant : float
        τ ≥ 0, s; 0 for ideal actuators (f = u).

    Returns
    -------
    A : ndarray (n + m, n + m), or (n, n) at τ = 0
        [[A, B], [0, −I/τ]].
    B : ndarray (n + m, m), or (n, m)
        [0; I/τ]: the commands drive the forces.

    Raises
    ------
    InputError
        A time constant that is negative or not finite.

    Examples
    --------
    A unit mass pushed through a 10 ms lag:

    >>> import numpy as np
    >>> A, B = actuator_lag(np.array([[0.0, 1.0], [0.0, 0.0]]), np.array([[0.0], [1.0]]), 0.01)
    >>> A.tolist(), B.ravel().tolist()
    ([[0.0, 1.0, 0.0], [0.0, 0.0, 1.0], [0.0, 0.0, -100.0]], [0.0, 0.0, 100.0])
    """
    time_constant = non_negative("time_constant", time_constant, "s")
    if time_constant == 0:
        return A, B
    n, m = B.shape
    A_a, B_a = np.zeros((n + m, n + m)), np.zeros((n + m, m))
    A_a[:n, :n] = A
    A_a[:n, n:] = B
    A_a[n:, n:] = -np.eye(m) / time_constant
    B_a[n:] = np.eye(m) / time_constant
    return A_a, B_a


def force_rows(C: np.ndarray, D: np.ndarray, lagged: bool) -> tuple[np.ndarray, np.ndarray]:
    """Rows of y = C x + D f on the state [x, f] and on the commands u (lagged actuators), or (C, D) (ideal).

    Parameters
    ----------
    C : ndarray (ny, n)
        The signals' rows on the plant's state.
    D : ndarray (ny, m)
        Their rows on the actuator forces.
    lagged : bool
        The forces are states (:func:`actuator_lag` with τ > 0).

    Returns
    -------
    C : ndarray (ny, n + m), or (ny, n)
    D : ndarray (ny, m)
        Zero when the forces are states: no command reaches a signal directly.

    Examples
    --------
    >>> import numpy as np
    >>> C, D = force_rows(np.array([[1.0, 0.0]]), np.array([[2.0]]), True)
    >>> C.tolist(), D.tolist()
    ([[1.0, 0.0, 2.0]], [[0.0]])
    """
    if not lagged:
        return C, D
    return np.hstack([C, D]), np.zeros_like(D)


@dataclass(frozen=True)
class SensorLags:
    """A state space with its sensors' low-passes appended (:func:`sensor_lags`), state [z, s].

    Parameters
    ----------
    A, B, G : ndarray
        (n + ns, n + ns), (n + ns, m), (n + ns, nw).
    C, D, H : ndarray
        (ny, n + ns), (ny, m), (ny, nw): what each sensor reads, its low-pass's
        state or (ideal) its signal.
    lagged, ideal : ndarray of int
        The sensors with a low-pass, in the order of their states s, and the others.

    Examples
    --------
    >>> import numpy as np
    >>> lags = sensor_lags(-np.eye(2), np.ones((2, 1)), np.zeros((2, 1)), np.eye(2), np.zeros((2, 1)),
    ...                    np.zeros((2, 1)), np.array([np.inf, 5.0]))
    >>> lags.A.shape, lags.lagged.tolist(), lags.ideal.tolist()
    ((3, 3), [1], [0])
    """

    A: np.ndarray
    B: np.ndarray
    G: np.ndarray
    C: np.ndarray
    D: np.ndarray
    H: np.ndarray
    lagged: np.ndarray
    ideal: np.ndarray


def sensor_lags(A: np.ndarray, B: np.ndarray, G: np.ndarray, C: np.ndarray, D: np.ndarray, H: np.ndarray,
                bandwidth: np.ndarray) -> SensorLags:
    """ż = A z + B u + G w with the low-passes ṡ = ω (C z + D u + H w − s) of its sensors of finite bandwidth.

    Parameters
    ----------
    A, B, G : ndarray (n, n), (n, m), (n, nw)
        The system: state z, inputs u, disturbances w.
    C, D, H : ndarray (ny, n), (ny, m), (ny, nw)
        Each sensor's signal.
    bandwidth : ndarray (ny,)
        Each sensor's corner frequency f_c > 0, Hz; ``inf`` for an ideal sensor.

    Returns
    -------
    SensorLags

    Raises
    ------
    InputError
        A corner frequency that is not > 0 (NaN included), naming the sensors.

    Examples
    --------
    One state seen by a 10 Hz sensor and an ideal one:

    >>> import numpy as np
    >>> lags = sensor_lags(-np.eye(1), np.ones((1, 1)), np.zeros((1, 1)), np.array([[2.0], [3.0]]),
    ...                    np.zeros((2, 1)), np.zeros((2, 1)), np.array([10.0, np.inf]))
    >>> omega = 2 * np.pi * 10.0
    >>> bool(np.allclose(lags.A, [[-1.0, 0.0], [2 * omega, -omega]])), lags.C.tolist()
    (True, [[0.0, 1.0], [3.0, 0.0]])
    """
    bandwidth = np.asarray(bandwidth, dtype=float)
    bad = np.flatnonzero(np.isnan(bandwidth) | (bandwidth <= 0))
    if bad.size:
        raise InputError(f"bandwidth: each sensor's corner frequency must be > 0 Hz (inf: an ideal sensor); "
                         f"sensor(s) {bad.tolist()[:5]} have {bandwidth[bad].tolist()[:5]}")
    lagged = np.flatnonzero(np.isfinite(bandwidth))
    ideal = np.flatnonzero(~np.isfinite(bandwidth))
    n, ns, ny = A.shape[0], lagged.size, C.shape[0]
    omega = 2 * np.pi * bandwidth[lagged]
    A_s = np.zeros((n + ns, n + ns))
    A_s[:n, :n] = A
    A_s[n:, :n] = omega[:, None] * C[lagged]
    A_s[n:, n:] = -np.diag(omega)
    B_s = np.vstack([B, omega[:, None] * D[lagged]])
    G_s = np.vstack([G, omega[:, None] * H[lagged]])
    C_s, D_s, H_s = np.zeros((ny, n + ns)), np.zeros((ny, B.shape[1])), np.zeros((ny, G.shape[1]))
    C_s[lagged, n + np.arange(ns)] = 1.0
    C_s[ideal, :n], D_s[ideal], H_s[ideal] = C[ideal], D[ideal], H[ideal]
    return SensorLags(A_s, B_s, G_s, C_s, D_s, H_s, lagged, ideal)
