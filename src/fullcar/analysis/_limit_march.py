"""The march of a simulation with limits: whole stretches in one mode at once, split at each switch.

Between two switches the car is linear: over an interval of length τ the
state [z, e] (e the road's exosystem) moves by the mode's matrix exponential,
z_{k+1} = Φ z_k + Γ e_k, the same discretisation at every step of a stretch
with one interval length. So a block of steps is advanced at once (the
recursion by a doubling scan, log₂ of the block's length matrix products,
for one or two realisations; by a loop of one product per step for a batch),
all of its states are tested against the boundaries of the pieces it started
on, and it is kept up to the first step that leaves them. That step is split
at the switching instant (``split``) and the next block starts there in
the new mode; a block that stays inside doubles the next one's length (48 to
4096 steps). A state that moves to other pieces without leaving its own by
more than the tolerance starts a new block there, as a step-by-step march
would. Realisations march on their own, and those at the same step in the
same mode share a block.

A step whose end leaves the pieces it started on is split at the switching
instant: the state inside the step is a Taylor series of the mode's
exponential about its start (its terms built until one, looked at every
fourth, falls below 1e-17 of the first; the interval halved when more than
40 would be needed), each channel's boundary a polynomial in time, located
by a sign scan of that polynomial on 16 points then Brent's method to
1e-15 s; the new mode starts from there. After 24 splits in one step the rest of it is finished in the
piece it is on (a trajectory running along a boundary).
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from scipy import linalg

from fullcar.errors import NumericalError
from fullcar.road.events import RoadEvent

from ._limit_modes import Plan

__all__ = ["Road", "march", "sampled_road", "event_road"]

_TERMS, _SCAN, _MAX_SWITCHES, _GRAZING = 40, 16, 200, 24
_FIRST, _LONGEST, _BUFFER = 48, 4096, 1 << 20  # block lengths (steps); numbers in a block's states
_GRID = np.linspace(0.0, 1.0, _SCAN + 1)
_VANDER = _GRID[:, None] ** np.arange(_TERMS + 1)[None]


class Road(NamedTuple):
    """Intervals of a march: length, exosystem (S, T: Y = T [z, e]) id, exo at each start (R, ne), jumps."""

    steps: np.ndarray          # (K,) s
    kinds: np.ndarray          # (K,) index into exo
    exo: list                  # [(S (ne, ne), Tw (nw+1, ne))]
    starts: np.ndarray         # (K, R, ne) exo state at each interval's start
    jumps: dict                # interval index → (R, r) Δr applied at its start


class _Mode:
    """One mode's discretisation over one interval length: Φ, Γ and Φ^(2^s) as the scan asks for them."""

    def __init__(self, exponential: np.ndarray, nz: int):
        self.Phi, self.Gamma = exponential[:nz, :nz], exponential[:nz, nz:]
        self.powers = [self.Phi.T.copy()]

    def power(self, s: int) -> np.ndarray:
        """(Φ^(2^s))ᵀ."""
        while len(self.powers) <= s:
            self.powers.append(self.powers[-1] @ self.powers[-1])
        return self.powers[s]


def _stretches(road: Road) -> tuple[np.ndarray, np.ndarray]:
    """One interval length per stretch of equal steps (to round-off of the times), and the stretches' starts.

    A grid such as ``np.arange(0, T, dt)`` has steps that differ in their last
    bits; each stretch takes their mean, so that its end time is the grid's.
    """
    steps, K = road.steps, road.steps.size
    tol = 64 * np.finfo(float).eps * max(float(steps.sum()), float(steps.max()))
    new = np.ones(K, dtype=bool)
    new[1:] = (np.abs(np.diff(steps)) > tol) | (road.kinds[1:] != road.kinds[:-1])
    starts = np.flatnonzero(new)
    tau = steps.copy()
    single = []
    for a, b in zip(starts, np.append(starts[1:], K)):
        mean = steps[a:b].sum() / (b - a)
        if np.abs(steps[a:b] - mean).max() <= tol:
            tau[a:b] = mean
        else:  # steps that drift: every one on its own
            single.append(np.arange(a, b))
    if single:
        starts = np.union1d(starts, np.concatenate(single))
    return tau, starts


def _recur(y: np.ndarray, mode: _Mode) -> None:
    """y_j ← Σ_{i≤j} Φ^(j−i) y_i in place, y (L+1, n, nz): y₀ the start, y_j (j ≥ 1) the forcing Γ e_(j−1)."""
    n, width = y.shape[0], y.shape[1]
    if width <= 2:  # a doubling scan: log₂ n products instead of n
        flat = y.reshape(-1, y.shape[2])  # 2-D products: one BLAS call, not one per step
        d, s = 1, 0
        while d < n:
            flat[d * width:] += flat[:-d * width] @ mode.power(s)
            d, s = 2 * d, s + 1
        return
    step = mode.powers[0]
    for j in range(1, n):
        y[j] += y[j - 1] @ step


def march(plan: Plan, road: Road, z0: np.ndarray):
    """z at every interval boundary (K+1, R, nz) and the number of split steps."""
    K, R = road.steps.size, z0.shape[0]
    nz, nY = plan.nz, plan.nY
    z = np.empty((K + 1, R, nz))
    z[0] = z0
    if K == 0:  # a single sample time: the start
        return z, 0
    tau, stretch = _stretches(road)
    breaks = np.union1d(np.union1d(stretch, np.array(sorted(road.jumps), dtype=np.int64)), [K])
    next_break = breaks[np.searchsorted(breaks, np.arange(K), side="right")]
    ends = road.starts.copy()  # the exosystem at each interval's end
    for a, b in zip(stretch, np.append(stretch[1:], K)):
        S = road.exo[int(road.kinds[a])][0]
        if np.any(S):
            ends[a:b] = road.starts[a:b] @ linalg.expm(S * tau[a]).T
    augmented: dict = {}
    modes: dict = {}
    switches = 0

    def aug(code, kind):
        key = (code, kind)
        if key not in augmented:
            S, Tw = road.exo[kind]
            ne = S.shape[0]
            T = np.zeros((nY, nz + ne))
            T[:nz, :nz] = np.eye(nz)
            T[nz:, nz:] = Tw
            Maug = np.zeros((nz + ne, nz + ne))
            Maug[:nz] = plan.matrix(code) @ T
            Maug[nz:, nz:] = S
            augmented[key] = (Maug, T)
        return augmented[key]

    def discretised(code, kind, h):
        key = (code, kind, h)
        if key not in modes:
            modes[key] = _Mode(linalg.expm(aug(code, kind)[0] * h), nz)
        return modes[key]

    boundaries: dict = {}

    def walls(code, kind, pieces):
        """The boundaries of a mode's pieces over [z, e]: values z @ Bz + e @ Be, and their tolerances."""
        key = (code, kind)
        if key not in boundaries:
            rows, tols, _ = plan.boundary_rows(pieces)
            boundaries[key] = rows[:, :nz].T.copy(), (rows[:, nz:] @ road.exo[kind][1]).T.copy(), tols
        return boundaries[key]

    pending: dict = {0: (np.arange(R), _FIRST)}

    def later(k, members, length):
        if k >= K:
            return
        if k in pending:
            others, other_length = pending[k]
            members, length = np.concatenate([others, members]), min(length, other_length)
        pending[k] = (members, length)

    while pending:
        k0 = min(pending)
        members, length = pending.pop(k0)
        kind, h = int(road.kinds[k0]), float(tau[k0])
        Tw = road.exo[kind][1]
        if k0 in road.jumps:  # states are reported right-continuous, as the linear event response does
            w0 = road.starts[k0, members] @ Tw.T
            z[k0, members] = _jump(plan, z[k0, members], road.jumps[k0][members], w0)
        stop = int(next_break[k0])
        start = z[k0, members]
        pieces = plan.pieces(np.concatenate([start, road.starts[k0, members] @ Tw.T], axis=1))
        codes = pieces @ plan.strides if pieces.shape[1] else np.zeros(members.size, dtype=np.int64)
        for code in (codes if members.size == 1 else np.unique(codes)):
            pick = np.flatnonzero(codes == code) if members.size > 1 else np.zeros(1, dtype=np.int64)
            sub, P, nb = members[pick], pieces[pick], pick.size
            L = int(min(length, stop - k0, max(1, _BUFFER // (nb * nz))))
            mode = discretised(int(code), kind, h)
            y = np.empty((L + 1, nb, nz))
            y[0] = start[pick]
            ne = road.starts.shape[2]
            y[1:] = (road.starts[k0:k0 + L, sub].reshape(-1, ne) @ mode.Gamma.T).reshape(L, nb, nz)
            _recur(y, mode)
            nel = P.shape[1]
            Bz, Be, tols = walls(int(code), kind, P[0])
            # Every boundary of the block's pieces at every step's end: the first below −tol leaves them.
            Vz = y[1:].reshape(-1, nz) @ Bz
            V = (Vz + ends[k0:k0 + L, sub].reshape(-1, ne) @ Be).reshape(L, nb, -1)
            out = (V < -tols).any(axis=2)
            leave = np.where(out.any(axis=0), out.argmax(axis=0) + 1, L + 1)
            move = np.full(nb, L + 1)  # the first step that starts on other pieces (within the tolerance)
            if L > 1 and nel:
                near = ((Vz[:-nb] + road.starts[k0 + 1:k0 + L, sub].reshape(-1, ne) @ Be) <= 0).any(axis=1)
                near = near.reshape(L - 1, nb)
                if near.any():  # strictly inside every boundary is on the same pieces; else ask
                    j, i = np.nonzero(near)
                    Ys = np.concatenate([y[1 + j, i], road.starts[k0 + 1 + j, sub[i]] @ Tw.T], axis=1)
                    changed = np.zeros_like(near)
                    changed[j, i] = (plan.pieces(Ys) != P[i]).any(axis=1)
                    move = np.where(changed.any(axis=0), changed.argmax(axis=0) + 1, L + 1)
            whole = (leave > L) & (move > L)
            if whole.any():
                z[k0 + 1:k0 + L + 1, sub[whole]] = y[1:, whole]
                later(k0 + L, sub[whole], min(2 * length, _LONGEST))
            for i in np.flatnonzero(~whole):
                m = sub[i]
                if leave[i] <= move[i]:
                    n = int(leave[i]) - 1
                    z[k0 + 1:k0 + n + 1, m] = y[1:n + 1, i]
                    s = k0 + n
                    z[s + 1, m] = split(plan, y[n, i], road.starts[s, m], h, kind, aug, P[i])
                    switches += 1
                    later(s + 1, np.array([m]), _FIRST)
                else:
                    n = int(move[i])
                    z[k0 + 1:k0 + n + 1, m] = y[1:n + 1, i]
                    later(k0 + n, np.array([m]), _FIRST)
    return z, switches


def _jump(plan, z, dr, w0):
    """z += E Δr at an ideal step, except for a lifted tyre and, for a tyre that only pushes, a step down.

    ``w0`` (n, nw+1): [w, 1] just before the step.
    """
    z = z.copy()
    for j, lift in enumerate(plan.lift_off):
        col = plan.road_of_corner[j]
        h = dr[:, col]
        if not lift:
            z += np.outer(h, plan.E_rate[:, col])
            continue
        Y = np.concatenate([z, w0], axis=1)
        loaded = Y @ plan.load_rows[j] + plan.static_load[j] > 0
        z += np.outer(np.where(loaded & (h > 0), h, 0.0), plan.E_rate[:, col])
    others = [c for c in range(plan.nr) if c not in plan.road_of_corner]
    for col in others:
        z += np.outer(dr[:, col], plan.E_rate[:, col])
    return z


def _taylor(Maug, Z, tau):
    """Krylov terms v_n τⁿ/n! of e^(M τ) Z, or None when more than _TERMS would be needed."""
    terms = [Z]
    scale = np.abs(Z).max() or 1.0
    Mh = Maug * tau
    v = Z
    for n in range(1, _TERMS + 1):
        v = (Mh @ v) / n
        terms.append(v)
        if n % 4 == 0 and np.abs(v).max() <= 1e-17 * scale:  # checked every fourth term: a few smaller ones more
            return np.array(terms)
    return None


def split(plan, z, e, tau, kind, aug, pieces):
    """Advance one realisation over [0, τ], splitting at every switching instant."""
    # Here, not at the top: importing scipy.optimize costs ~0.3 s, which `import fullcar` should not pay.
    from scipy.optimize import brentq

    Z = np.concatenate([z, e])
    left = tau
    for count in range(_MAX_SWITCHES):
        code = plan.mode(pieces)
        Maug, T = aug(code, kind)
        h = left
        terms = _taylor(Maug, Z, h)
        while terms is None:
            h /= 2
            terms = _taylor(Maug, Z, h)
        powers = np.arange(terms.shape[0])
        rows, tols, owners = plan.boundary_rows(pieces)
        first, forced = math.inf, None
        # A trajectory that runs along a boundary (both pieces give the same force there, and each sends it
        # back to the other) is finished in the current piece: the force is continuous, so the error is of
        # the size of the excursion, below the boundaries' tolerance times the pieces' slopes.
        if rows.size and count < _GRAZING:
            g = (terms @ T.T) @ rows.T  # (n, nb): each boundary's coefficients in s = t/h
            scan = _VANDER[:, :powers.size] @ g
            for b in np.nonzero((scan < -tols).any(axis=0))[0]:
                values = scan[:, b]
                j = int(np.argmax(values < 0))  # the first sign change brackets the crossing
                if j == 0:  # already (within the tolerance) on the far side: the element moves on now
                    first, forced = 0.0, (owners[b], _GRID[int(np.argmax(values < -tols[b]))])
                    break
                gb = g[:, b].copy()
                root = brentq(lambda s: (s ** powers) @ gb, _GRID[j - 1], _GRID[j], xtol=1e-15 / h)
                first = min(first, root)
        if not math.isfinite(first):
            Z = (np.ones(powers.size) @ terms)
            left -= h
            if left <= 1e-15:
                return Z[:plan.nz]
            continue
        Z = (first ** powers) @ terms
        left -= first * h
        # The new pieces: where the trajectory goes just past the switch.
        if forced is not None:
            owner, at = forced
            pieces = pieces.copy()
            pieces[owner] = plan.pieces((T @ ((at ** powers) @ terms))[None])[0][owner]
        else:
            ahead = ((first + 1e-7) ** powers) @ terms if first + 1e-7 < 1 else Z + 1e-7 * h * (Maug @ Z)
            pieces = plan.pieces((T @ ahead)[None])[0]
        if left <= 1e-15:
            return Z[:plan.nz]
    raise NumericalError(f"limits: more than {_MAX_SWITCHES} switches within one step of {tau:g} s "
                         "(a chattering contact); take a smaller step")


# -- roads ------------------------------------------------------------------------------------------------

def sampled_road(r: np.ndarray, dt: float, hold: str, nr: int) -> Road:
    """A sampled road: exo e = [r, s, 1], r piecewise linear (FOH, slope s) or constant with jumps (ZOH)."""
    R, N, _ = r.shape
    ne = 2 * nr + 1
    S = np.zeros((ne, ne))
    if hold == "foh":
        S[:nr, nr:2 * nr] = np.eye(nr)
        slope = np.diff(r, axis=1) / dt
    else:
        slope = np.zeros((R, N - 1, nr))
    starts = np.concatenate([r[:, :-1], slope, np.ones((R, N - 1, 1))], axis=2).transpose(1, 0, 2)
    Tw = np.eye(ne)
    jumps = {k: r[:, k] - r[:, k - 1] for k in range(1, N - 1)} if hold == "zoh" else {}
    return Road(np.full(N - 1, dt), np.zeros(N - 1, dtype=int), [(S, Tw)], starts, jumps)


def event_road(event: RoadEvent, t: np.ndarray, nr: int):
    """An event: exo e = [1, cos Ωt, sin Ωt] on a grid of ``t`` and the event's breakpoints."""
    from .events import _breakpoints, _coefficients, _frequency

    omega = _frequency(event)
    S3 = np.array([[0.0, 0.0, 0.0], [0.0, 0.0, -omega], [0.0, omega, 0.0]])
    breaks = _breakpoints(event)
    grid = np.unique(np.concatenate([[0.0], t, breaks[breaks < t[-1]]]))
    steps = np.diff(grid)
    piece_of = np.searchsorted(breaks, grid[:-1], side="right")
    exo, kinds = [], np.empty(steps.size, dtype=int)
    seen = {}
    for k, p in enumerate(piece_of):
        if p not in seen:
            P = _coefficients(event, grid[k] + 0.5 * steps[k], omega)
            Tw = np.zeros((2 * nr + 1, 3))
            Tw[:nr], Tw[nr:2 * nr], Tw[-1, 0] = P, P @ S3, 1.0
            seen[p] = len(exo)
            exo.append((S3, Tw))
        kinds[k] = seen[p]
    starts = np.stack([np.ones_like(grid[:-1]), np.cos(omega * grid[:-1]), np.sin(omega * grid[:-1])], axis=1)
    jumps = {}
    for when, column, height in event.jumps():
        k = int(np.searchsorted(grid, when))
        jumps.setdefault(k, np.zeros((1, nr)))[0, column] += height
    return Road(steps, kinds, exo, starts[:, None, :], jumps), grid
