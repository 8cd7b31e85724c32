"""The integrable case ``mu = 3``: Tufillaro's invariant and collision orbits.

* :func:`invariant_drift` measures how Tufillaro's integral
  (:func:`sam.tufillaro_invariant`) changes along a computed orbit and
  compares it with the time integral of the closed-form rate
  (:func:`sam.tufillaro_invariant_rate`) along the same orbit.
* :func:`collision_return` launches an orbit from near the pivot
  (``r = eps`` moving outward at ``speed`` with no angular velocity, the
  launch of the catalogue's ``pivot`` group) and measures when and at which
  angle it comes back to the pivot.
* :func:`collision_peak` follows the return through the near-collision with
  DOP853 and locates the closest approach by an event, to measure the string
  tension there: the launch from ``r = eps`` (not 0) leaves a tiny angular
  momentum, so the mass whips round the pivot at ``r_min << eps``, and the
  tension peak grows without bound as ``eps -> 0``.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .integrate import build_run, simulate
from .model import rhs, string_tension, tufillaro_invariant, tufillaro_invariant_rate
from .params import SAMParams

__all__ = [
    "InvariantDrift",
    "invariant_drift",
    "invariant_rate_at",
    "CollisionReturn",
    "collision_return",
    "CollisionPeak",
    "collision_peak",
]


@dataclass(frozen=True)
class InvariantDrift:
    """Change of Tufillaro's invariant along an orbit over ``[0, window]``.

    Attributes
    ----------
    mu, window : float
        Mass ratio and time window (s).
    measured_rate : float
        ``(I(window) - I(0)) / window`` on the RK4 orbit (m^3/s^3 per s).
    closed_form_rate : float
        ``(1/window) * integral of dI/dt`` (closed form) along the same orbit
        (trapezoid rule on the RK4 grid).
    max_relative_change : float
        ``max |I(t) - I(0)| / max |I|`` over the whole run.
    """

    mu: float
    window: float
    measured_rate: float
    closed_form_rate: float
    max_relative_change: float


def invariant_drift(mu, *, theta0, r0=1.0, rdot0=0.0, thetadot0=0.0, g=9.8, window=1.0, t_max=20.0, dt=1e-3):
    """Measure the drift of Tufillaro's invariant (see :class:`InvariantDrift`).

    Parameters are those of :func:`sam.simulate` (radians, SI); ``window``
    (s, ``dt < window <= t_max``) is the interval of the rate.
    """
    traj = simulate(mu, theta0=theta0, r0=r0, rdot0=rdot0, thetadot0=thetadot0, g=g, t_max=t_max, dt=dt, threshold=0.0)
    if not dt < window <= t_max:
        raise ValueError(f"window must be in (dt, t_max] s (got {window!r})")
    inv = traj.tufillaro_invariant()
    k = min(int(round(window / dt)), len(traj.t) - 1)
    rate = tufillaro_invariant_rate(traj.state[:, : k + 1], traj.params)
    w = traj.t[k]
    closed = float(np.trapezoid(rate, traj.t[: k + 1]) / w)
    scale = float(np.max(np.abs(inv))) or 1.0
    return InvariantDrift(
        mu=traj.mu,
        window=float(w),
        measured_rate=float((inv[k] - inv[0]) / w),
        closed_form_rate=closed,
        max_relative_change=float(np.max(np.abs(inv - inv[0])) / scale),
    )


def invariant_rate_at(state, mu, *, g=9.8, h=1e-4):
    """Instantaneous ``dI/dt`` at one state: measured and closed form.

    The measured rate is the central difference ``(I(y(h)) - I(y(-h))) / (2 h)``
    along the flow, one RK4 step of ``+h`` and one of ``-h`` from ``state``;
    the closed form is :func:`sam.tufillaro_invariant_rate`. At a fixed state
    the closed form is exactly proportional to ``(mu - 3)/(mu + 1)``.

    Returns ``(measured, closed_form)``.
    """
    from .diagnostics import _rk4_step

    params = SAMParams(mu, g)
    y = tuple(float(v) for v in state)
    fwd = np.array(_rk4_step(*y, params.mu, params.g, h))
    bwd = np.array(_rk4_step(*y, params.mu, params.g, -h))
    measured = (tufillaro_invariant(fwd, params) - tufillaro_invariant(bwd, params)) / (2 * h)
    return float(measured), float(tufillaro_invariant_rate(np.array(y), params))


@dataclass(frozen=True)
class CollisionReturn:
    """Return of an orbit launched from near the pivot.

    Attributes
    ----------
    launch_angle, speed, eps, mu : float
        Launch angle from the downward vertical (rad), launch speed (m/s),
        launch radius (m) and mass ratio.
    returned : bool
        The orbit came back within ``threshold * eps`` of the pivot.
    return_time : float
        Time of the return, s (the RK4 grid point where the threshold fired).
    return_angle : float
        Angle at the return, wrapped to ``(-pi, pi]``, rad.
    asymmetry : float
        ``wrap(return_angle + launch_angle)``, rad: 0 for a symmetric return.
    tension_at_return, tension_max : float
        String tension per unit mass (N/kg) at the return and its maximum
        along the orbit before it.
    r_max : float
        Largest radius, m.
    traj : Trajectory
        The orbit (the catalogue's pivot launch when the parameters agree).
    """

    launch_angle: float
    speed: float
    eps: float
    mu: float
    returned: bool
    return_time: float
    return_angle: float
    asymmetry: float
    tension_at_return: float
    tension_max: float
    r_max: float
    traj: object


def collision_return(launch_angle, *, speed, eps, dt, threshold, mu=3.0, g=9.8, t_max=None) -> CollisionReturn:
    """Launch from ``r = eps`` outward at ``speed`` and measure the return.

    Parameters
    ----------
    launch_angle : float
        Radians from the downward vertical.
    speed, eps : float
        Launch speed (m/s, > 0) and launch radius (m, > 0).
    dt, threshold : float
        RK4 step (s) and the stop fraction of ``eps`` (as :func:`sam.simulate`).
    mu, g : float
        Mass ratio and gravity.
    t_max : float, optional
        Time limit, s; default ``10 speed / g``.
    """
    if not (isinstance(speed, (int, float)) and math.isfinite(speed) and speed > 0):
        raise ValueError(f"speed must be > 0 m/s (got {speed!r})")
    t_max = 10 * speed / g if t_max is None else t_max
    traj = simulate(mu, theta0=launch_angle, r0=eps, rdot0=speed, thetadot0=0.0, g=g, t_max=t_max, dt=dt, threshold=threshold)
    tension = traj.string_tension()
    ret = traj.status == "singular"
    ang = math.remainder(float(traj.theta[-1]), 2 * math.pi)
    return CollisionReturn(
        launch_angle=float(launch_angle),
        speed=float(speed),
        eps=float(eps),
        mu=traj.mu,
        returned=ret,
        return_time=float(traj.t_end) if ret else math.nan,
        return_angle=ang if ret else math.nan,
        asymmetry=math.remainder(ang + launch_angle, 2 * math.pi) if ret else math.nan,
        tension_at_return=float(tension[-1]) if ret else math.nan,
        tension_max=float(np.max(tension)),
        r_max=float(np.max(traj.r)),
        traj=traj,
    )


@dataclass(frozen=True)
class CollisionPeak:
    """Closest approach to the pivot on the return, followed with DOP853.

    Attributes
    ----------
    eps : float
        Launch radius, m.
    r_min, t_min : float
        Closest approach (m) and its time (s), located by an event
        (``rdot`` crossing zero upward near the pivot).
    tension_peak : float
        String tension per unit mass at the closest approach, N/kg.
    """

    eps: float
    r_min: float
    t_min: float
    tension_peak: float


def collision_peak(launch_angle, *, speed, eps, mu=3.0, g=9.8, t_max=None, rtol=1e-12, atol=1e-14) -> CollisionPeak:
    """Closest approach and peak string tension of the near-collision.

    DOP853 (``scipy``) on :func:`sam.rhs`, without a threshold, from the
    launch of :func:`collision_return`; the closest approach is the first
    upward zero of ``rdot`` with ``r < eps`` after the orbit has been out
    (``r > 10 eps``).
    """
    from scipy.integrate import solve_ivp

    t_max = 10 * speed / g if t_max is None else t_max
    params, initial, _ = build_run(mu, launch_angle, eps, speed, 0.0, g, t_max, t_max / 10, 0.0)
    far = 10 * eps

    def fun(t, y):
        return rhs(t, y, params)

    def turn(t, y):
        return y[1]

    turn.direction = 1

    with np.errstate(all="ignore"):
        sol = solve_ivp(fun, (0.0, t_max), np.array(initial.as_tuple()), method="DOP853", rtol=rtol, atol=atol,
                        events=turn, dense_output=True)
    # the first upward rdot zero near the pivot once the orbit has been out
    for t_ev, y_ev in zip(sol.t_events[0], sol.y_events[0]):
        ts = np.linspace(0.0, t_ev, 200)
        if y_ev[0] < eps and np.max(sol.sol(ts)[0]) > far:
            return CollisionPeak(eps=float(eps), r_min=float(y_ev[0]), t_min=float(t_ev),
                                 tension_peak=float(string_tension(y_ev, params)))
    return CollisionPeak(eps=float(eps), r_min=math.nan, t_min=math.nan, tension_peak=math.nan)
