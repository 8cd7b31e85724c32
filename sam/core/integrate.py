"""The paper's fixed-step RK4, compiled, and an independent DOP853 reference.

:func:`simulate` follows the semantics of the seed paper's Program 1 exactly:

* a grid of ``n = int(t_max / dt)`` points ``t_i = i * dt``;
* before each step ``i``, stop when ``r_i <= threshold * r0``
  (outcome ``"singular"``, ``t_end = i * dt``, points ``0..i`` kept);
* a floating-point overflow or invalid value during step ``i`` ends the run
  (outcome ``"overflow"``, points ``0..i`` kept, the failed step dropped);
* otherwise the whole grid is integrated (``"completed"``).

The stage arithmetic is the paper's: ``k = dt * f(y)``, stage inputs
``y + k1/2``, ``y + k2/2``, ``y + k3`` and the update
``y + k1/6 + k2/3 + k3/3 + k4/6`` evaluated left to right. Step and loop are
the package's one RK4, :func:`sam.core.rk4.rk4_step` and :func:`sam.core.rk4.rk4_loop`,
on :func:`sam.core.model.accel`; its tableau is stored as divisors rather than as
fractions because ``k / 6`` and ``k * (1/6)`` differ in the last bit; with it,
the compiled loop reproduces the paper's numpy arithmetic bit for bit (tested
against :mod:`sam.analysis.paper`).

One deliberate difference: the paper calls ``numpy.seterr(all='raise')``,
which also aborts on *underflow* to a subnormal number. Underflow does not
corrupt a trajectory, so neither ``sam`` nor its plain-Python reference
treats it as a failure.
"""

from __future__ import annotations

import math
import warnings

import numba

from sam.core import rk4
from sam.core.dop853 import dop853_loop
from sam.core.model import accel_yp, energy, rhs
from sam.core.models import SAM_KEYWORDS, Model, check_engine, check_tolerance
from sam.core.params import InitialState, RunConfig, SAMParams, one_mass_run
from sam.core.rk4 import RK4_C, RK4_STAGE_DIVISORS, RK4_WEIGHT_DIVISORS, STATUSES, first_length, rk4_loop
from sam.core.trajectory import Trajectory

__all__ = [
    "simulate",
    "run_keywords",
    "simulate_reference",
    "reference_summary",
    "EquilibriumWarning",
    "RK4_C",
    "RK4_STAGE_DIVISORS",
    "RK4_WEIGHT_DIVISORS",
    "build_run",
    "rk4_step",
]

#: The outcome of compiled-loop code 0, 1, 2 (:data:`sam.core.rk4.STATUSES`; kept under this name).
STATUS_CODES = STATUSES


class EquilibriumWarning(UserWarning):
    """The initial state is an equilibrium (theta0 = 0 at rest, or theta0 = pi).

    The paper prints "Unstable or stable equilibrium chosen as initial value.
    Results may be unintended." in this case.
    """


@numba.njit(cache=True, inline="always", error_model="numpy")
def rk4_step(y0, y1, y2, y3, mu, g, dt):
    """One step of the paper's RK4 for the SAM, in the paper's arithmetic.

    :func:`sam.core.rk4.rk4_step` on :func:`sam.core.model.accel`
    (:func:`sam.core.model.accel_yp`): ``k = dt * f(y)``;
    stage inputs ``y + k1/2``, ``y + k2/2``, ``y + k3``; update
    ``y + k1/6 + k2/3 + k3/3 + k4/6`` left to right (the divisors are
    :data:`RK4_STAGE_DIVISORS` and :data:`RK4_WEIGHT_DIVISORS`). Every
    compiled kernel that steps the SAM (this module's loop through
    :func:`sam.core.rk4.rk4_loop`, the sweeps, the diagnostics) uses this
    arithmetic, so they all agree bit for bit with the paper's Program 1.
    """
    return rk4.rk4_step(accel_yp, (y0, y1, y2, y3), (mu, g), dt)


@numba.njit(cache=True, error_model="numpy")
def _rk4_paper(y0, p, dt, n, stops):
    """The SAM's compiled loop: :func:`sam.core.rk4.rk4_loop` on :func:`sam.core.model.accel`, ``p = (mu, g)``,
    ``stops = (threshold * r0,)``. Returns ``(states[4, n], m, code)``."""
    return rk4_loop(accel_yp, first_length, y0, p, dt, n, stops)


@numba.njit(cache=True, error_model="numpy")
def _dop853_sam(y0, p, n, dt, stops, rtol, atol, store, times):
    """The SAM's compiled DOP853: :func:`sam.core.dop853.dop853_loop` on :func:`sam.core.model.accel`,
    ``p = (mu, g)``, ``stops = (threshold * r0,)``."""
    return dop853_loop(accel_yp, first_length, y0, p, n, dt, stops, rtol, atol, store, times)


#: The paper's SAM as :class:`sam.core.models.Model`: state ``[r, rdot, theta, thetadot]``, ``p = (mu, g)``.
SAM = Model(
    name="sam",
    f=accel_yp,
    kernel=_rk4_paper,
    pack=lambda params: (params.mu, params.g),
    rhs=rhs,
    energy=energy,
    trajectory=Trajectory,
    method="rk4-paper",
    accurate=_dop853_sam,
    parameters=SAMParams,
    api=("sam.core.integrate:simulate", "sam.core.integrate:simulate_reference"),
)


def build_run(mu, theta0, r0, rdot0, thetadot0, g, t_max, dt, threshold):
    """Validate every input; return ``(SAMParams, InitialState, RunConfig)``.

    Raises ``ValueError`` naming the first bad parameter and its allowed range.
    """
    return SAMParams(mu=mu, g=g), *one_mass_run(theta0, r0, rdot0, thetadot0, t_max, dt, threshold)


def run_keywords(params, initial: InitialState, config: RunConfig) -> dict:
    """The keywords of :func:`simulate` that give this run again: the other way of :func:`build_run`.

    Parameters
    ----------
    params : SAMParams or any model's parameters with ``g``
        Gravity (``params.g``); the mass ratio is not a keyword.
    initial : InitialState
    config : RunConfig

    Returns
    -------
    dict
        ``theta0``, ``r0``, ``rdot0``, ``thetadot0``, ``g``, ``t_max``, ``dt``, ``threshold``, in the order of
        :data:`sam.core.models.SAM_KEYWORDS`.
    """
    return dict(
        theta0=initial.theta0,
        r0=initial.r0,
        rdot0=initial.rdot0,
        thetadot0=initial.thetadot0,
        g=params.g,
        t_max=config.t_max,
        dt=config.dt,
        threshold=config.threshold,
    )


def warn_equilibrium(initial: InitialState, stacklevel: int) -> None:
    """Warn (:class:`EquilibriumWarning`) when ``initial`` is at rest at ``theta0 = 0`` or at ``theta0 = pi``.

    The paper's test, on the angle as given; the SAM's and the massive pulleys' (``theta'' = 0`` there for any
    ``R``) and the sweeps' warning. ``stacklevel`` as :func:`warnings.warn`'s, counted from this function.
    """
    if (initial.theta0 == 0 and initial.thetadot0 == 0) or initial.theta0 == math.pi:
        warnings.warn(
            "Unstable or stable equilibrium chosen as initial value "
            f"(theta0={initial.theta0!r}, thetadot0={initial.thetadot0!r}). "
            "Results may be unintended.",
            EquilibriumWarning,
            stacklevel=stacklevel,
        )


@SAM_KEYWORDS
def simulate(mu, **run) -> Trajectory:
    """Integrate the SAM with the paper's fixed-step RK4 (compiled).

    Parameters
    ----------
    mu : float
        Mass ratio ``M/m > 0``.
    theta0 : float
        Initial angle from the downward vertical, in radians, integrated as
        given (the paper negates it; :func:`sam.core.figures.paper_figure` does
        that for display).
    r0 : float, default 1.0
        Initial length in m, ``> 0``.
    rdot0, thetadot0 : float, default 0.0
        Initial radial (m/s) and angular (rad/s) velocities.
    g : float, default 9.8
        Gravity in m/s^2, ``> 0``.
    t_max : float, default 20.0
        Maximum time in s; the grid has ``int(t_max / dt)`` points.
    dt : float, default 0.001
        Step in s, ``0 < dt < t_max``.
    threshold : float, default 0.01
        Singularity threshold, a fraction of ``r0`` in ``[0, 1)``.

    Returns
    -------
    Trajectory
        With ``status`` ``"completed"``, ``"singular"`` or ``"overflow"``.

    Raises
    ------
    ValueError
        For any parameter outside its allowed range, before any work.

    Warns
    -----
    EquilibriumWarning
        When the initial state is an equilibrium, as the paper does.
    """
    params, initial, config = build_run(mu, **SAM_KEYWORDS.bind("simulate", run))
    return _simulate(params, initial, config, _stacklevel=4)


def _simulate(params: SAMParams, initial: InitialState, config: RunConfig, _stacklevel: int = 3) -> Trajectory:
    """Run the compiled loop on validated parameters."""
    warn_equilibrium(initial, _stacklevel)
    return SAM.simulate(params, initial, config)


@SAM_KEYWORDS
def simulate_reference(mu, *, rtol=1e-12, atol=1e-12, engine="scipy", **run) -> Trajectory:
    """Integrate the same problem with DOP853 at tight tolerances.

    The independent cross-check of :func:`simulate`: same signature and the
    same grid (dense output sampled at ``t_i = i * dt``); the threshold is a
    terminal event, so a ``"singular"`` run keeps the grid points before the
    event and ``t_end`` is the event time. A solver failure (step size
    underflow near ``r = 0``) gives ``"overflow"``.

    Parameters
    ----------
    rtol, atol : float, default 1e-12
        Tolerances; both must be in ``(0, 1)``.
    engine : {"scipy", "compiled"}, default "scipy"
        ``"scipy"``: ``scipy.integrate.solve_ivp(method="DOP853")`` driving
        the compiled right-hand side (``method`` ``"dop853"``).
        ``"compiled"``: the same algorithm compiled whole with numba
        (:mod:`sam.core.dop853`, ``method`` ``"dop853-compiled"``), a hundred
        times faster, agreeing with scipy's to round-off
        (``tests/core/test_dop853.py``).
    """
    params, initial, config = build_run(mu, **SAM_KEYWORDS.bind("simulate_reference", run))
    check_tolerance("rtol", rtol)
    check_tolerance("atol", atol)
    check_engine(engine)
    warn_equilibrium(initial, 3)
    return SAM.reference(params, initial, config, rtol, atol, engine=engine)


@SAM_KEYWORDS
def reference_summary(mu, *, rtol=1e-12, atol=1e-12, times=(), **run):
    """The compiled DOP853 run of :func:`simulate_reference` without its samples, for sweeps.

    Same parameters as :func:`simulate_reference` (``engine="compiled"``);
    nothing is stored per step.

    Parameters
    ----------
    times : sequence of float, default ()
        Times in s, in ``[0, (n - 1) dt]``, at which to return the state
        (from the dense output, as the grid samples are).

    Returns
    -------
    sam.core.dop853.ReferenceSummary
        ``status``, ``t_end``, ``r_min`` and ``r_max`` (over the grid samples),
        ``states`` at ``times`` (NaN after the run ended), step counts.
    """
    params, initial, config = build_run(mu, **SAM_KEYWORDS.bind("reference_summary", run))
    check_tolerance("rtol", rtol)
    check_tolerance("atol", atol)
    warn_equilibrium(initial, 3)
    return SAM.reference_summary(params, initial, config, rtol, atol, times)
