"""One interface for the package's models: what the integrators, the CSV writer and the book need of each.

A :class:`Model` names a model's state, its parameters' packing for the
compiled code, its pure right-hand side ``fun(t, y)`` for ``scipy``, its
compiled right-hand side and threshold lengths for :mod:`sam.rk4`, its
compiled RK4 kernel, its energy, its trajectory class and how to draw a run.
:meth:`Model.simulate` (the paper's RK4) and :meth:`Model.reference` (DOP853
on the same grid, :func:`dop853_on_grid`) are then the same code for every
model. The package's models: ``sam.integrate.SAM`` (the paper's machine),
``sam.pulleys.PULLEYS`` (massive pulleys) and ``sam.twoswing.TWOSWING`` (two
swinging masses).

A new model needs, in its own module: a parameters dataclass (with its
validation), an initial-state dataclass with ``as_tuple()`` (or
:class:`sam.params.InitialState`), the compiled right-hand side on tuples
``f(y, p)``, its threshold lengths ``lengths(y, p)`` (or
:func:`sam.rk4.first_length`), a one-line kernel
``@numba.njit(cache=True, error_model="numpy") def kernel(y0, p, dt, n, stops):
return rk4_loop(f, lengths, y0, p, dt, n, stops)``, a
:class:`sam.trajectory.GridTrajectory` subclass naming its arrays, and a
:class:`Model` that ties them together.
"""
from __future__ import annotations

import importlib
import math
from dataclasses import dataclass
from typing import Callable

import numpy as np

from .params import RunConfig
from .rk4 import STATUSES

__all__ = ["Model", "dop853_on_grid", "check_tolerance"]


def check_tolerance(name, tol) -> float:
    """``rtol`` / ``atol`` of a DOP853 reference: a number in ``(0, 1)``, else ``ValueError`` naming it."""
    if not (isinstance(tol, (int, float)) and math.isfinite(tol) and 0 < tol < 1):
        raise ValueError(f"{name} must be in (0, 1) (got {tol!r})")
    return tol


def dop853_on_grid(fun, y0, config: RunConfig, r_stop_event, rtol, atol):
    """Shared DOP853 driver: dense output on the RK4 grid, a terminal event.

    Returns ``(t, y[k, n], status, t_end)`` with the semantics of
    :func:`sam.simulate_reference`: a ``"singular"`` run keeps the grid
    points before the event and ``t_end`` is the event time (``"singular"``
    at ``t = 0`` when the event is already ``<= 0`` there, as the paper
    stops before the first step); ``"overflow"`` on solver failure.
    ``r_stop_event(t, y)`` is negative past the threshold.
    """
    from scipy.integrate import solve_ivp

    check_tolerance("rtol", rtol)
    check_tolerance("atol", atol)
    grid = np.arange(config.n_points) * config.dt
    y0 = np.asarray(y0, dtype=float)
    if r_stop_event(0.0, y0) <= 0:
        return grid[:1], y0[:, None], "singular", 0.0
    r_stop_event.terminal = True
    r_stop_event.direction = -1
    with np.errstate(all="ignore"):
        sol = solve_ivp(fun, (0.0, grid[-1]), y0, method="DOP853", t_eval=grid, rtol=rtol, atol=atol,
                        events=r_stop_event)
    if sol.status == 1:
        return sol.t, sol.y, "singular", float(sol.t_events[0][0])
    if sol.status == 0:
        return sol.t, sol.y, "completed", float(grid[-1])
    return sol.t, sol.y, "overflow", float(sol.t[-1]) if len(sol.t) else 0.0


@dataclass(frozen=True)
class Model:
    """What the integrators need to know about one model.

    Attributes
    ----------
    name : str
        Short name (``"sam"``, ``"pulleys"``, ``"twoswing"``).
    state_names : tuple of str
        The state coordinates in order, as the trajectory's array attributes.
    f : numba function
        Compiled right-hand side ``f(y, p)`` on the state tuple ``y`` and the
        parameter tuple ``p`` (:mod:`sam.rk4`).
    lengths : numba function
        ``lengths(y, p)``: the lengths the singularity threshold applies to.
    kernel : numba function
        ``kernel(y0, p, dt, n, stops) -> (states[k, n], m, code)``: the
        model's cached call of :func:`sam.rk4.rk4_loop` on ``f`` and ``lengths``.
    pack : callable
        ``pack(params)``: the parameter tuple ``p`` of ``f`` and ``lengths``.
    initial_lengths : callable
        ``initial_lengths(initial)``: the initial value of each length; the
        threshold stops a run at ``threshold`` times it.
    rhs : callable
        The pure right-hand side ``rhs(t, y, params)`` (``scipy``'s convention
        once ``params`` is bound).
    energy : callable
        ``energy(y, params)`` for a state (k,) or states (k, n).
    trajectory : type
        The :class:`sam.trajectory.GridTrajectory` subclass of a run.
    method : str
        The trajectory's ``method`` for an RK4 run.
    draw : str
        ``"module:function"`` that draws one trajectory (imported on demand by
        :meth:`drawer`, so that integrating never imports matplotlib).
    """

    name: str
    state_names: tuple
    f: Callable
    lengths: Callable
    kernel: Callable
    pack: Callable
    initial_lengths: Callable
    rhs: Callable
    energy: Callable
    trajectory: type
    method: str
    draw: str

    def __post_init__(self):
        if tuple(self.trajectory._ARRAYS[1:]) != tuple(self.state_names):
            raise ValueError(f"{self.trajectory.__name__}'s arrays {self.trajectory._ARRAYS[1:]} are not the "
                             f"state {self.state_names} of model {self.name!r}")

    def stops(self, initial, config: RunConfig) -> tuple:
        """``threshold * L0`` for every length: the run stops before a step when a length is at or below it."""
        return tuple(config.threshold * x for x in self.initial_lengths(initial))

    def simulate(self, params, initial, config: RunConfig):
        """The paper's RK4 on validated parameters (:func:`sam.rk4.rk4_loop`); a :attr:`trajectory`."""
        n = config.n_points
        out, m, code = self.kernel(tuple(initial.as_tuple()), self.pack(params), config.dt, n,
                                   self.stops(initial, config))
        if m < n:
            out = out[:, :m].copy()
        return self.trajectory(np.arange(m) * config.dt, *out, status=STATUSES[code], t_end=(m - 1) * config.dt,
                               params=params, initial=initial, config=config, method=self.method)

    def reference(self, params, initial, config: RunConfig, rtol, atol):
        """The same problem with scipy's DOP853 on the same grid (:func:`dop853_on_grid`).

        The threshold is a terminal event on the smallest ``length - stop``
        (evaluated by the plain-Python body of :attr:`lengths`).
        """
        stops = self.stops(initial, config)
        p = self.pack(params)
        lengths = self.lengths.py_func

        def fun(t, y):
            return self.rhs(t, y, params)

        def hit(t, y):
            return min(ell - s for ell, s in zip(lengths(y, p), stops))

        t, y, status, t_end = dop853_on_grid(fun, initial.as_tuple(), config, hit, rtol, atol)
        return self.trajectory(t, *y, status=status, t_end=t_end, params=params, initial=initial,
                               config=config, method="dop853")

    def drawer(self) -> Callable:
        """The function named by :attr:`draw` (imports its module)."""
        module, name = self.draw.split(":")
        return getattr(importlib.import_module(module), name)
