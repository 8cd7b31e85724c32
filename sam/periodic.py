"""Exactly periodic orbits from rest, found by root finding on ``mu``.

The SAM is reversible: ``t -> -t`` maps solutions to solutions, and so does
the reflection ``theta -> -theta`` combined with ``t -> -t``. An orbit from
rest at ``(r0, theta0)`` is therefore periodic when either

* **turn**: at an angular turning point (``thetadot = 0``) it is also at
  rest, ``rdot = 0``; it then retraces itself, period ``T = 2 t1``; or
* **axis**: it crosses the symmetry axis ``theta = k pi`` perpendicularly,
  ``rdot = 0``; it is then mirror-symmetric about the axis, comes to rest at
  ``-theta0`` (mod 2 pi) at ``2 t1`` and is back at the start at ``T = 4 t1``.

Either condition is one equation ``rdot(t_event; mu) = 0`` in one unknown,
``mu``, solved with :func:`scipy.optimize.brentq` on brackets found by
scanning a grid around the guess; the root nearest the guess (then the one
with the shortest period) is returned, among those with ``T <= max_period``
(periodic orbits of ever longer period lie arbitrarily close to any ``mu``,
so the period has to be capped). The orbit is then re-integrated for one
period and its distance from the initial state is reported as the residual.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .diagnostics import EVENT_AXIS, EVENT_TURN, _events, _integrate_to
from .integrate import build_run
from .params import check_finite

__all__ = ["PeriodicOrbit", "find_periodic_orbit", "state_distance"]

KINDS = ("axis", "turn")
#: Period as a multiple of the event time, per kind.
PERIOD_FACTOR = {EVENT_AXIS: 4.0, EVENT_TURN: 2.0}


def state_distance(a, b, r0, g):
    """Dimensionless distance between two states ``[r, rdot, theta, thetadot]``.

    ``d^2 = ((r_a - r_b)/r0)^2 + wrap(theta_a - theta_b)^2
    + ((rdot_a - rdot_b)^2 + (r_a thetadot_a - r_b thetadot_b)^2)/(g r0)``,
    the same norm as :func:`sam.diagnostics.return_distance`.
    """
    dth = math.remainder(a[2] - b[2], 2 * math.pi)
    return math.sqrt(
        ((a[0] - b[0]) / r0) ** 2
        + dth**2
        + ((a[1] - b[1]) ** 2 + (a[0] * a[3] - b[0] * b[3]) ** 2) / (g * r0)
    )


@dataclass(frozen=True)
class PeriodicOrbit:
    """Result of :func:`find_periodic_orbit`.

    Attributes
    ----------
    found : bool
        Whether a periodic orbit was found within the search window.
    mu_guess, mu : float
        The starting ``mu`` and the root ``mu*`` (``nan`` if not found).
    theta0, r0, g : float
        The orbit starts from rest at ``(r0, theta0)`` (radians, m, m/s^2).
    kind : str
        ``"axis"`` or ``"turn"`` (see the module docstring), ``""`` if not found.
    event_index : int
        Which event of that kind (1 = the first) closes the symmetry.
    event_time, period : float
        ``t1`` and ``T`` in s.
    event_residual : float
        ``|rdot| / sqrt(g r0)`` at the event at ``mu*`` (the root-finding residual).
    return_residual : float
        Dimensionless distance (:func:`state_distance`) between the state
        after one period and the initial state, re-integrated at ``dt``.
    turning_points : int
        Angular turning points per period (2 for the pendulum-like "smile").
    dt : float
        RK4 step used, s.
    """

    found: bool
    mu_guess: float
    mu: float
    theta0: float
    r0: float
    g: float
    kind: str
    event_index: int
    event_time: float
    period: float
    event_residual: float
    return_residual: float
    turning_points: int
    dt: float

    @property
    def offset(self) -> float:
        """``mu* - mu_guess``."""
        return self.mu - self.mu_guess


def _event_table(mu, theta0, r0, g, dt, t_search, r_stop, max_events=400):
    n = int(t_search / dt) + 1
    kind, out, m, code = _events(r0, 0.0, theta0, 0.0, mu, g, dt, n, max_events, r_stop)
    table = {}
    counts = [0, 0]
    for i in range(m):
        k = int(kind[i])
        counts[k] += 1
        t = out[4, i]
        if t * PERIOD_FACTOR[k] <= 2 * t_search:  # period <= max_period
            table[(k, counts[k])] = (t, out[1, i] / math.sqrt(g * r0))
    return table


def find_periodic_orbit(
    mu,
    *,
    theta0,
    r0=1.0,
    g=9.8,
    max_period=20.0,
    half_width=0.02,
    n_grid=41,
    dt=1e-3,
    threshold=0.01,
    xtol=1e-13,
) -> PeriodicOrbit:
    """The exactly periodic orbit from rest nearest a given ``mu``.

    Parameters
    ----------
    mu : float
        Starting mass ratio (> 0).
    theta0 : float
        Initial angle from the downward vertical, radians (from rest).
    r0, g : float
        Initial length (m) and gravity (m/s^2).
    max_period : float
        Largest period considered, s.
    half_width : float
        Half-width of the scanned window ``[mu - half_width, mu + half_width]``
        (clipped at ``mu > 0``); must be in ``(0, mu)``.
    n_grid : int
        Grid points of the bracket scan (>= 3).
    dt : float
        RK4 step, s. ``threshold`` (fraction of r0) stops singular orbits.
    xtol : float
        Absolute tolerance on ``mu*`` passed to ``brentq``.

    Returns
    -------
    PeriodicOrbit
    """
    from scipy.optimize import brentq

    params, initial, config = build_run(mu, theta0, r0, 0.0, 0.0, g, max_period, dt, threshold)
    half_width = check_finite("half_width", half_width)
    if not 0 < half_width < params.mu:
        raise ValueError(f"half_width must be in (0, mu) (got {half_width!r})")
    if int(n_grid) < 3:
        raise ValueError(f"n_grid must be >= 3 (got {n_grid!r})")
    th0, r0, g = initial.theta0, initial.r0, params.g
    t_search = config.t_max / 2
    r_stop = config.threshold * r0
    grid = np.linspace(params.mu - half_width, params.mu + half_width, int(n_grid))
    tables = [_event_table(m, th0, r0, g, dt, t_search, r_stop) for m in grid]

    brackets = []
    for i in range(len(grid) - 1):
        a, b = tables[i], tables[i + 1]
        for key in a.keys() & b.keys():
            (ta, fa), (tb, fb) = a[key], b[key]
            if fa == 0.0 or (fa > 0) != (fb > 0):
                lo, hi = grid[i], grid[i + 1]
                lower = 0.0 if lo <= params.mu <= hi else min(abs(lo - params.mu), abs(hi - params.mu))
                brackets.append((lower, PERIOD_FACTOR[key[0]] * min(ta, tb), lo, hi, key))
    brackets.sort()

    def residual(m, key):
        tab = _event_table(m, th0, r0, g, dt, t_search, r_stop)
        if key not in tab:
            return math.nan
        return tab[key][1]

    best = None
    for lower, _, lo, hi, key in brackets:
        if best is not None and lower > abs(best[0] - params.mu):
            break
        try:
            root = brentq(residual, lo, hi, args=(key,), xtol=xtol, maxiter=200)
        except (ValueError, RuntimeError):
            continue
        tab = _event_table(root, th0, r0, g, dt, t_search, r_stop)
        if key not in tab or abs(tab[key][1]) > 1e-6:
            continue  # a sign change across a discontinuity, not a root
        t1 = tab[key][0]
        cand = (root, PERIOD_FACTOR[key[0]] * t1, key, t1, abs(tab[key][1]))
        if best is None or (abs(root - params.mu), cand[1]) < (abs(best[0] - params.mu), best[1]):
            best = cand

    if best is None:
        nan = math.nan
        return PeriodicOrbit(False, params.mu, nan, th0, r0, g, "", 0, nan, nan, nan, nan, 0, dt)
    root, period, key, t1, ev_res = best
    y = _integrate_to(r0, 0.0, th0, 0.0, root, g, dt, period)
    ret = state_distance(y, (r0, 0.0, th0, 0.0), r0, g)
    n = int(period / dt) + 2
    kind, out, m, _ = _events(r0, 0.0, th0, 0.0, root, g, dt, n, 10_000, r_stop)
    # turning points strictly inside the period, plus the start (a rest point)
    turns = 1 + int(np.sum((kind == EVENT_TURN) & (out[4] < period - 0.5 * dt)))
    return PeriodicOrbit(
        True, params.mu, float(root), th0, r0, g, KINDS[key[0]], key[1], float(t1), float(period),
        float(ev_res), float(ret), turns, dt,
    )


def _cmd_periodic(args) -> int:
    p = find_periodic_orbit(
        args.mu, theta0=math.radians(args.theta0), r0=args.r0, g=args.g, max_period=args.max_period,
        half_width=args.half_width, dt=args.dt,
    )
    if not p.found:
        print(f"no periodic orbit from rest with period <= {args.max_period:g} s in "
              f"[{args.mu - args.half_width:g}, {args.mu + args.half_width:g}]")
        return 1
    print(f"mu* = {p.mu:.12g}  (mu* - mu = {p.offset:+.3e})")
    print(f"period = {p.period:.9g} s  ({p.kind} symmetry, event {p.event_index} at t = {p.event_time:.6g} s, "
          f"{p.turning_points} angular turning points per period)")
    print(f"residuals: event {p.event_residual:.2e}, return after one period {p.return_residual:.2e}")
    return 0


def register(subparsers) -> None:
    """Add the ``periodic`` sub-command to ``python -m sam``."""
    p = subparsers.add_parser(
        "periodic",
        help="find the exactly periodic orbit from rest nearest a given mu (root finding on mu)",
        description="Find mu* near MU at which the orbit from rest at (r0, theta0) is exactly periodic "
        "(a symmetric return to rest), with its period and residuals. Angles are in degrees.",
    )
    p.add_argument("--mu", type=float, required=True, help="starting mass ratio M/m (> 0)")
    p.add_argument("--theta0", type=float, required=True, help="release angle from the downward vertical, degrees")
    p.add_argument("--r0", type=float, default=1.0, help="initial length in m (> 0; default 1)")
    p.add_argument("--g", type=float, default=9.8, help="gravity in m/s^2 (> 0; default 9.8)")
    p.add_argument("--max-period", type=float, default=20.0, help="largest period considered, s (default 20)")
    p.add_argument("--half-width", type=float, default=0.02, help="half-width of the mu window (default 0.02)")
    p.add_argument("--dt", type=float, default=1e-3, help="RK4 step in s (default 0.001)")
    p.set_defaults(func=_cmd_periodic)
