"""The SAM with linear damping on the string (Pujol et al., Physica D 239 (2010) 1067-1081).

Model
-----
Pujol, Pérez, Ramis, Simó, Simon and Weil measured an exponential decay
of the energy of their swinging Atwood's machine and modelled the friction
of the string on its pulleys. The simplest such friction is linear in the
string's speed ``r'``: a Rayleigh dissipation function ``F = gamma r'^2 / 2``
(per unit swinging mass) added to the SAM's Lagrangian (per unit swinging
mass, ``mu = M/m``)::

    L = 1/2 (1 + mu) r'^2 + 1/2 r^2 theta'^2 - g r (mu - cos theta)
    d/dt dL/dq' - dL/dq = -dF/dq'

gives the SAM's equations with ``-gamma r'`` in the radial one::

    (1 + mu) r'' = r theta'^2 + g cos(theta) - g mu - gamma r'
    r theta''    = -g sin(theta) - 2 r' theta'

``gamma`` (1/s) is the friction force per unit swinging mass and unit string
speed, ``gamma >= 0``. The energy ``E/m`` of the SAM
(:func:`sam.core.model.energy`) is then not conserved but decays,
``dE/dt = -gamma r'^2 <= 0`` (:func:`damped_energy_rate`), so the energy bound
of a start from rest (:func:`sam.core.model.energy_bound`) still holds.

Arithmetic
----------
:func:`damped_accel` is the SAM's :func:`sam.core.model.accel` (the paper's
operation order) with ``(gamma r') / (1 + mu)`` subtracted from ``r''``. At
``gamma = 0`` the subtracted term is a zero and ``x - 0 = x``, so every array
of a run is bit-for-bit the SAM's (``tests/core/test_damped.py``; the one
exception, never met in a run, is the sign of an ``r''`` that is exactly
``-0.0``).

The model is :data:`DAMPED` (a :class:`sam.core.models.Model`): the paper's
RK4 (:func:`simulate_damped`), DOP853 on the same grid
(:func:`simulate_damped_reference`, scipy's or the compiled one).
"""

from __future__ import annotations

from dataclasses import KW_ONLY, dataclass

import numba
import numpy as np

from sam.core import model as sam_model
from sam.core.dop853 import dop853_loop
from sam.core.models import SAM_KEYWORDS, Keywords, Model, check_engine, check_tolerance
from sam.core.params import SAMParams, one_mass_run
from sam.core.rk4 import first_length, rk4_loop
from sam.core.runspec import G, check_finite
from sam.core.trajectory import Trajectory, pointwise

__all__ = [
    "GAMMA_MAX",
    "DampedParams",
    "check_gamma",
    "damped_accel",
    "damped_rhs",
    "damped_energy",
    "damped_energy_rate",
    "dissipates",
    "DampedTrajectory",
    "DAMPED",
    "DAMPED_KEYWORDS",
    "simulate_damped",
    "simulate_damped_reference",
]

#: Largest damping rate ``gamma`` in 1/s. Pujol et al.'s machine decays over tens of seconds (a rate
#: far below 1/s); at ``1e6`` 1/s the radial motion relaxes in under a microsecond, a thousandth of the
#: paper's step, past which the explicit RK4 is unstable and every run overflows.
GAMMA_MAX = 1e6


def check_gamma(gamma, name: str = "gamma") -> float:
    """``gamma`` as a float in ``[0, GAMMA_MAX]`` 1/s, else ``ValueError`` naming ``name`` and the range."""
    x = check_finite(name, gamma)
    if not 0 <= x <= GAMMA_MAX:
        raise ValueError(
            f"{name} must be in [0, {GAMMA_MAX:g}] 1/s (got {gamma!r}); "
            f"allowed range: 0 <= {name} <= {GAMMA_MAX:g} (linear damping rate of the string, 1/s)"
        )
    return x


@dataclass(frozen=True)
class DampedParams:
    """Physical parameters of the SAM with linear damping on the string.

    Parameters
    ----------
    mu : float
        Mass ratio ``M/m > 0`` (validated as :class:`sam.core.params.SAMParams` does).
    g : float, default 9.8
        Gravity in m/s^2, ``> 0``.
    gamma : float, default 0
        Damping rate of the string in 1/s, in ``[0, GAMMA_MAX]`` (:func:`check_gamma`);
        0 is the paper's SAM.
    """

    mu: float
    g: float = G
    gamma: float = 0.0

    def __post_init__(self):
        sam = SAMParams(mu=self.mu, g=self.g)  # the SAM's checks and messages for mu and g
        object.__setattr__(self, "mu", sam.mu)
        object.__setattr__(self, "g", sam.g)
        object.__setattr__(self, "gamma", check_gamma(self.gamma))


@numba.njit(cache=True, inline="always")
def damped_accel(radius, radiusdot, theta, thetadot, mu, g, gamma):
    """``(r', r'', theta', theta'')`` of the damped SAM: :func:`sam.core.model.accel`, then
    ``r'' - (gamma r') / (1 + mu)`` (module docstring)."""
    rd, rdd, thd, thdd = sam_model.accel(radius, radiusdot, theta, thetadot, mu, g)
    return rd, rdd - (gamma * radiusdot) / (1 + mu), thd, thdd


@numba.njit(cache=True, inline="always")
def _damped_f(y, p):
    """:func:`damped_accel` on the state tuple ``y`` and ``p = (mu, g, gamma)`` (:mod:`sam.core.rk4`)."""
    return damped_accel(y[0], y[1], y[2], y[3], p[0], p[1], p[2])


def _pack(params: DampedParams) -> tuple:
    return (params.mu, params.g, params.gamma)


def damped_rhs(t, y, params: DampedParams):
    """Right-hand side ``dy/dt`` for ``scipy.integrate``; ``y = [r, r', theta, theta']`` (``t`` unused)."""
    r, rd, th, thd = np.asarray(y, dtype=np.float64).tolist()
    return np.array(damped_accel(r, rd, th, thd, params.mu, params.g, params.gamma))


def damped_energy(y, params: DampedParams):
    """The SAM's energy per unit swinging mass ``E/m`` in J/kg (:func:`sam.core.model.energy`); it decays
    along a damped run at the rate :func:`damped_energy_rate`."""
    return sam_model.energy(y, params)


def damped_energy_rate(y, params: DampedParams):
    """``dE/dt = -gamma r'^2`` in W/kg along the flow, for a state (4,) or states (4, n)."""
    r, rd, th, thd = sam_model._columns(y)
    return -params.gamma * rd**2


def dissipates(params: DampedParams) -> bool:
    """Whether the string's friction takes energy out of a run: ``gamma > 0``
    (:attr:`sam.core.models.Model.dissipates`)."""
    return params.gamma > 0


@dataclass(frozen=True, eq=False)
class DampedTrajectory(Trajectory):
    """A run of the damped SAM on the paper's grid: a :class:`sam.core.trajectory.Trajectory` (the same
    arrays, messages, energy, energy bound and figure) whose ``params`` is a :class:`DampedParams`.

    ``method`` is ``"rk4-damped"`` for the paper's RK4, ``"dop853"`` / ``"dop853-compiled"`` for the
    reference. The energy is not conserved: :meth:`energy_drift` measures the damping as well as the
    integrator's error; :meth:`energy_rate` is the exact rate.
    """

    _: KW_ONLY
    params: DampedParams
    method: str = "rk4-damped"

    energy_rate = pointwise(damped_energy_rate, "``dE/dt = -gamma r'^2`` at every point (W/kg).")

    def string_tension(self) -> np.ndarray:
        """String tension per unit swinging mass (N/kg) at the swinging mass, ``T/m = r theta'^2 + g cos theta
        - r''`` (the SAM's formula does not hold with friction on the string)."""
        r, rd, th, thd = self.r, self.rdot, self.theta, self.thetadot
        rdd = np.array(
            [
                damped_accel(*s, self.params.mu, self.params.g, self.params.gamma)[1]
                for s in zip(r.tolist(), rd.tolist(), th.tolist(), thd.tolist(), strict=True)
            ]
        )
        return r * thd**2 + self.params.g * np.cos(th) - rdd

    def _describe_params(self) -> str:
        return f"mu={self.mu:g} gamma={self.params.gamma:g} 1/s"

    def summary(self) -> str:
        return f"gamma={self.params.gamma:g} 1/s " + super().summary()

    def to_dict(self) -> dict:
        """:meth:`sam.core.trajectory.Trajectory.to_dict` and ``gamma``."""
        return {**super().to_dict(), "gamma": self.params.gamma}


# --- compiled kernels -------------------------------------------------------


@numba.njit(cache=True, error_model="numpy")
def _rk4_damped(y0, p, dt, n, stops):
    """The paper's RK4 loop (:func:`sam.core.rk4.rk4_loop`) on :func:`damped_accel`, ``p = (mu, g, gamma)``,
    ``stops = (threshold * r0,)``. Returns ``(states[4, n], m, code)``."""
    return rk4_loop(_damped_f, first_length, y0, p, dt, n, stops)


@numba.njit(cache=True, error_model="numpy")
def _dop853_damped(y0, p, n, dt, stops, rtol, atol, store, times):
    """The compiled DOP853 (:func:`sam.core.dop853.dop853_loop`) on :func:`damped_accel`, ``p = (mu, g, gamma)``."""
    return dop853_loop(_damped_f, first_length, y0, p, n, dt, stops, rtol, atol, store, times)


#: The damped SAM as :class:`sam.core.models.Model`: state ``[r, rdot, theta, thetadot]``, ``p = (mu, g, gamma)``.
DAMPED = Model(
    name="damped",
    f=_damped_f,
    kernel=_rk4_damped,
    pack=_pack,
    rhs=damped_rhs,
    energy=damped_energy,
    trajectory=DampedTrajectory,
    method="rk4-damped",
    accurate=_dop853_damped,
    parameters=DampedParams,
    extra=(("gamma", 0.0),),
    api=("sam.core.damped:simulate_damped", "sam.core.damped:simulate_damped_reference"),
    dissipates=dissipates,
)


# --- Python API -------------------------------------------------------------

#: :data:`sam.core.models.SAM_KEYWORDS` and ``gamma`` (1/s, default 0).
DAMPED_KEYWORDS = Keywords((("gamma", 0.0),)) + SAM_KEYWORDS


def _build(mu, gamma, theta0, r0, rdot0, thetadot0, g, t_max, dt, threshold):
    return DampedParams(mu=mu, g=g, gamma=gamma), *one_mass_run(theta0, r0, rdot0, thetadot0, t_max, dt, threshold)


@DAMPED_KEYWORDS
def simulate_damped(mu, **run) -> DampedTrajectory:
    """The damped SAM with the paper's RK4 (compiled); :func:`sam.simulate`'s keywords and ``gamma`` (1/s, >= 0).

    Raises ``ValueError`` naming the first bad parameter and its allowed range, before any work. At
    ``gamma = 0`` the arrays are :func:`sam.simulate`'s, bit for bit.
    """
    params, initial, config = _build(mu, **DAMPED_KEYWORDS.bind("simulate_damped", run))
    return DAMPED.simulate(params, initial, config)


@DAMPED_KEYWORDS
def simulate_damped_reference(mu, *, rtol=1e-12, atol=1e-12, engine="scipy", **run) -> DampedTrajectory:
    """The same problem with DOP853 on the same grid (:meth:`sam.core.models.Model.reference`)."""
    params, initial, config = _build(mu, **DAMPED_KEYWORDS.bind("simulate_damped_reference", run))
    check_tolerance("rtol", rtol)
    check_tolerance("atol", atol)
    check_engine(engine)
    return DAMPED.reference(params, initial, config, rtol, atol, engine=engine)
