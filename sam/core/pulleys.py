"""The SAM with massive pulleys (Pujol et al., Physica D 239 (2010) 1067).

Model
-----
Two identical pulleys of radius ``R`` and moment of inertia ``I_p``; massless
inextensible string, no slip, no friction. The swinging mass ``m`` hangs from
the free string segment of length ``r`` that leaves its pulley tangentially;
``theta`` is the angle of that segment from the downward vertical, positive
on the side *away* from the counterweight's pulley (the convention of the
physics notes; ``R != 0`` breaks the ``theta -> -theta`` symmetry). With the
pulley's centre at the origin the mass is at
``(R cos theta + r sin theta, R sin theta - r cos theta)``. When the mass
swings, string winds onto / off the pulley, so the counterweight's height is
``r - R theta + const`` and both pulleys turn at ``(r' - R theta') / R``.

With ``mu = M/m``, ``M_t = M + m + 2 I_p / R^2`` and ``mu_t = M_t / m``::

    mu_t (r'' - R theta'') = r theta'^2 + g (cos theta - mu)
    r theta''              = -2 r' theta' + R theta'^2 - g sin theta

The system is triangular, so the explicit form (:func:`pulley_accel`, the one
home of these formulas) is ``theta''`` from the second line and then
``r'' = R theta'' + (r theta'^2 + g (cos theta - mu)) / mu_t``. The SymPy
derivation from the Lagrangian is :func:`sam.analysis.symbolic_extensions.pulley_equations`.
Energy (conserved, in J)::

    E = 1/2 M_t (r' - R theta')^2 + 1/2 m r^2 theta'^2 + g r (M - m cos theta)
        + g R (m sin theta - M theta)

``R = 0``: a point pulley has no rotational kinetic energy, so ``I_p`` must be
0 and ``M_t = M + m`` (``I_p > 0`` with ``R = 0`` is rejected). **The R = 0
case is dispatched to :func:`sam.simulate`** with ``mu = M/m``, so it is
bit-identical to the pulley-less SAM by construction; the pulley formula
itself converges to it as ``R -> 0`` (``kernel="pulley"`` forces it; both are
tested in ``tests/core/test_pulleys.py``).

Integration: :func:`simulate_pulleys` runs the package's one RK4
(:func:`sam.core.rk4.rk4_loop`, the loop of :func:`sam.core.integrate.simulate`) on
:func:`pulley_accel`: the same grid ``t_i = i dt``, ``n = int(t_max/dt)``, the
same stage arithmetic, the same threshold test (stop before a step when
``r <= threshold * r0``) and the same overflow rule (:data:`PULLEYS`, a
:class:`sam.core.models.Model`). :func:`simulate_pulleys_reference`
is the DOP853 cross-check. :func:`section_crossings`, :func:`return_map` and
:func:`find_fixed_points` give the Poincaré section ``theta = 0 mod 2 pi``,
``theta' > 0`` in ``(r, p_r)``, ``p_r = M_t (r' - R theta')``.
"""

from __future__ import annotations

import math
import warnings
from dataclasses import KW_ONLY, dataclass

import numba
import numpy as np

from sam.core.dop853 import dop853_loop
from sam.core.integrate import EquilibriumWarning, warn_equilibrium
from sam.core.models import SAM_KEYWORDS, Model, check_tolerance, dop853_on_grid  # noqa: F401  (dop853_on_grid: its former home)
from sam.core.params import InitialState, check_finite, check_positive, one_mass_run
from sam.core.rk4 import first_length, rk4_loop, rk4_step
from sam.core.runspec import G, check_nonnegative
from sam.core.trajectory import PolarTrajectory, pointwise

__all__ = [
    "PulleyParams",
    "PARAM_RANGE",
    "CLI_OPTIONS",
    "check_pulley_params",
    "PulleyTrajectory",
    "pulley_accel",
    "pulley_rhs",
    "pulley_energy",
    "momentum_r",
    "mass_position",
    "simulate_pulleys",
    "simulate_pulleys_reference",
    "section_crossings",
    "section_state",
    "section_bounds",
    "reduced_energy",
    "return_map",
    "return_map_reference",
    "scan_return_map",
    "seeds_from_scan",
    "find_fixed_points",
    "PULLEYS",
]

TWO_PI = 2.0 * math.pi


#: Allowed range of the masses ``m``, ``M`` (kg), the radius ``R`` (m, besides 0) and the moment of
#: inertia ``I_p`` (kg m^2, besides 0). Physical pulleys lie many orders inside; at the ends every
#: derived quantity the kernels use, ``M/m``, ``R^2``, ``2 I_p / R^2``, ``M_t`` and ``M_t / m``, is
#: still a finite, nonzero float64 (within 1e-100 .. 3e200), so no parameter overflows, underflows
#: to zero or divides by zero before the run (the run itself may still overflow; its status says so).
PARAM_RANGE = (1e-50, 1e50)

#: The command line's option for each parameter (``python -m sam pulleys``).
CLI_OPTIONS = {"m": "--m", "M": "--M", "R": "--R", "I_p": "--I-p", "g": "--g"}


def _in_range(label, value, unit, zero_ok):
    lo, hi = PARAM_RANGE
    x = check_finite(label, value)
    if (x == 0 and zero_ok) or lo <= x <= hi:
        return x
    allowed = f"0 or [{lo:g}, {hi:g}] {unit}" if zero_ok else f"[{lo:g}, {hi:g}] {unit}"
    if x < 0 or (x == 0 and not zero_ok):
        rule = ">= 0" if zero_ok else "> 0"
    else:
        rule = f"<= {hi:g} {unit}" if x > hi else f"0 or >= {lo:g} {unit}" if zero_ok else f">= {lo:g} {unit}"
    raise ValueError(f"{label} must be {rule} (got {value!r}); allowed range: {allowed}")


def check_pulley_params(m, M, R=0.0, I_p=0.0, g=G, names=None) -> tuple:
    """Validate the parameters of :class:`PulleyParams`; return them as floats ``(m, M, R, I_p, g)``.

    ``names`` maps a parameter to the name a message uses for it (the command
    line passes :data:`CLI_OPTIONS`, so a message names the option the user
    typed); by default the parameter's own name. Ranges: ``m, M`` in
    :data:`PARAM_RANGE` kg, ``R`` 0 or in :data:`PARAM_RANGE` m, ``I_p`` 0 or in
    :data:`PARAM_RANGE` kg m^2 (0 when ``R = 0``), ``g > 0`` finite.

    Raises
    ------
    ValueError
        Naming the first bad parameter and its allowed range.
    """

    def label(name):
        return (names or {}).get(name, name)

    m = _in_range(label("m"), m, "kg", zero_ok=False)
    M = _in_range(label("M"), M, "kg", zero_ok=False)
    R = _in_range(label("R"), R, "m", zero_ok=True)
    I_p = _in_range(label("I_p"), I_p, "kg m^2", zero_ok=True)
    g = check_finite(label("g"), g)
    if g <= 0:
        raise ValueError(f"{label('g')} must be > 0 (got {g!r}); allowed range: (0, inf)")
    if R == 0 and I_p != 0:
        raise ValueError(
            f"{label('I_p')} must be 0 when {label('R')} = 0 (got {label('I_p')} = {I_p!r}): a pulley of zero "
            f"radius has no rotational kinetic energy; allowed range with {label('R')} = 0: {label('I_p')} = 0"
        )
    return m, M, R, I_p, g


@dataclass(frozen=True)
class PulleyParams:
    """Physical parameters of the SAM with two massive pulleys.

    Parameters
    ----------
    m : float
        Swinging mass in kg, in :data:`PARAM_RANGE` (``[1e-50, 1e50]``).
    M : float
        Counterweight in kg, in :data:`PARAM_RANGE`.
    R : float, default 0
        Pulley radius in m, 0 or in :data:`PARAM_RANGE`.
    I_p : float, default 0
        Moment of inertia of each pulley in kg m^2, 0 or in :data:`PARAM_RANGE`;
        must be 0 when ``R = 0`` (a point pulley carries no rotational energy).
    g : float, default 9.8
        Gravity in m/s^2, ``> 0``.

    Validated by :func:`check_pulley_params`.
    """

    m: float
    M: float
    R: float = 0.0
    I_p: float = 0.0
    g: float = G

    def __post_init__(self):
        values = check_pulley_params(self.m, self.M, self.R, self.I_p, self.g)
        for name, value in zip(("m", "M", "R", "I_p", "g"), values, strict=True):
            object.__setattr__(self, name, value)

    @property
    def mu(self) -> float:
        """Mass ratio ``M/m``."""
        return self.M / self.m

    @property
    def M_t(self) -> float:
        """Total inertial mass ``M + m + 2 I_p / R^2`` in kg (``M + m`` at ``R = 0``)."""
        if self.R == 0:
            return self.M + self.m
        return self.M + self.m + 2 * self.I_p / self.R**2

    @property
    def mu_t(self) -> float:
        """``M_t / m``."""
        return self.M_t / self.m


@numba.njit(cache=True, inline="always")
def pulley_accel(r, rd, th, thd, R, mu, mu_t, g):
    """Time derivative ``(r', r'', theta', theta'')`` of the massive-pulley SAM.

    The explicit solution of the notes' 2x2 system (solved symbolically in
    :func:`sam.analysis.symbolic_extensions.pulley_accelerations`).
    """
    thdd = (R * thd * thd - g * math.sin(th) - 2.0 * rd * thd) / r
    rdd = R * thdd + (r * thd * thd + g * (math.cos(th) - mu)) / mu_t
    return rd, rdd, thd, thdd


@numba.njit(cache=True, inline="always")
def _pulley_f(y, p):
    """:func:`pulley_accel` on the state tuple ``y`` and ``p = (R, mu, mu_t, g)`` (:mod:`sam.core.rk4`)."""
    return pulley_accel(y[0], y[1], y[2], y[3], p[0], p[1], p[2], p[3])


def _pack(params: PulleyParams) -> tuple:
    return (params.R, params.mu, params.mu_t, params.g)


def pulley_rhs(t, y, params: PulleyParams):
    """Right-hand side ``dy/dt`` for ``scipy.integrate``; ``y = [r, r', theta, theta']``."""
    r, rd, th, thd = (float(v) for v in y)
    return np.array(pulley_accel(r, rd, th, thd, params.R, params.mu, params.mu_t, params.g))


def _columns(y):
    y = np.asarray(y, dtype=float)
    if y.shape[0] != 4:
        raise ValueError(f"state must have 4 rows [r, rdot, theta, thetadot] (got shape {y.shape})")
    return y[0], y[1], y[2], y[3]


def pulley_energy(y, params: PulleyParams):
    """Total energy in J (formula in the module docstring); ``y`` of shape (4,) or (4, n).

    ``theta`` is the unwrapped angle: the term ``-g R M theta`` is the
    counterweight's rise as string winds onto the pulley.
    """
    r, rd, th, thd = _columns(y)
    p = params
    return (
        0.5 * p.M_t * (rd - p.R * thd) ** 2
        + 0.5 * p.m * r**2 * thd**2
        + p.g * r * (p.M - p.m * np.cos(th))
        + p.g * p.R * (p.m * np.sin(th) - p.M * th)
    )


def momentum_r(y, params: PulleyParams):
    """Canonical momentum ``p_r = M_t (r' - R theta')`` in kg m/s."""
    r, rd, th, thd = _columns(y)
    return params.M_t * (rd - params.R * thd)


def mass_position(r, theta, R):
    """Position ``(x, y)`` in m of the swinging mass, pulley centre at the origin.

    ``x = R cos theta + r sin theta``, ``y = R sin theta - r cos theta``; the
    counterweight's pulley is on the side ``x < 0``.
    """
    r = np.asarray(r, dtype=float)
    theta = np.asarray(theta, dtype=float)
    return R * np.cos(theta) + r * np.sin(theta), R * np.sin(theta) - r * np.cos(theta)


@dataclass(frozen=True, eq=False)
class PulleyTrajectory(PolarTrajectory):
    """A trajectory of the massive-pulley SAM on the RK4 grid.

    Same fields and validation as :class:`sam.Trajectory` (both are
    :class:`sam.core.trajectory.PolarTrajectory`), so :func:`sam.core.figures.paper_figure`
    can draw it; ``params`` is a :class:`PulleyParams` and :meth:`energy` is
    in J (not per unit mass). ``method`` is ``"rk4-paper"`` when ``R = 0`` was
    dispatched to :func:`sam.simulate`, ``"rk4-pulleys"`` for the pulley
    kernel and ``"dop853"`` for the reference.
    """

    _: KW_ONLY
    params: PulleyParams
    initial: InitialState
    method: str = "rk4-pulleys"

    energy = pointwise(pulley_energy, "Total energy in J at every point.")
    p_r = pointwise(momentum_r, "Canonical momentum ``p_r`` in kg m/s at every point.")

    def position(self):
        """``(x, y)`` of the swinging mass in m (see :func:`mass_position`)."""
        return mass_position(self.r, self.theta, self.params.R)

    def _describe_params(self) -> str:
        p = self.params
        return f"m={p.m:g} kg M={p.M:g} kg R={p.R:g} m I_p={p.I_p:g} kg m^2"


# --- compiled kernels -------------------------------------------------------


@numba.njit(cache=True, error_model="numpy")
def _rk4_pulleys(y0, p, dt, n, stops):
    """The paper's RK4 loop (:func:`sam.core.rk4.rk4_loop`) on :func:`pulley_accel`, ``p = (R, mu, mu_t, g)``,
    ``stops = (threshold * r0,)``. Returns ``(states[4, n], m, code)``."""
    return rk4_loop(_pulley_f, first_length, y0, p, dt, n, stops)


@numba.njit(cache=True, inline="always")
def _theta_deriv(r, rd, thd, th, R, mu, mu_t, g):
    """``d(r, r', theta', t)/d theta`` (Henon's trick: theta as the independent variable)."""
    f0, f1, f2, f3 = pulley_accel(r, rd, th, thd, R, mu, mu_t, g)
    return f0 / thd, f1 / thd, f3 / thd, 1.0 / thd


@numba.njit(cache=True)
def _henon_step(r, rd, th, thd, t, h, R, mu, mu_t, g):
    """One RK4 step of size ``h`` in theta from ``(r, r', theta', t)`` at angle ``th``."""
    k0, k1, k2, k3 = _theta_deriv(r, rd, thd, th, R, mu, mu_t, g)
    l0, l1, l2, l3 = _theta_deriv(r + h * k0 / 2, rd + h * k1 / 2, thd + h * k2 / 2, th + h / 2, R, mu, mu_t, g)
    m0, m1, m2, m3 = _theta_deriv(r + h * l0 / 2, rd + h * l1 / 2, thd + h * l2 / 2, th + h / 2, R, mu, mu_t, g)
    n0, n1, n2, n3 = _theta_deriv(r + h * m0, rd + h * m1, thd + h * m2, th + h, R, mu, mu_t, g)
    return (
        r + h * (k0 + 2 * l0 + 2 * m0 + n0) / 6,
        rd + h * (k1 + 2 * l1 + 2 * m1 + n1) / 6,
        thd + h * (k2 + 2 * l2 + 2 * m2 + n2) / 6,
        t + h * (k3 + 2 * l3 + 2 * m3 + n3) / 6,
    )


@numba.njit(cache=True, error_model="numpy")
def _crossings(r0, rdot0, theta0, thetadot0, R, mu, mu_t, g, dt, n_steps, r_stop, max_cross, only_k0):
    """Upward crossings of ``theta = 2 pi k`` along an RK4 run of at most ``n_steps`` steps.

    Each crossing is refined with one Henon step (RK4 in theta); with
    ``only_k0`` only crossings of ``theta = 0`` itself are kept. Returns
    ``(rows[max_cross, 5], count, code)``; a row is ``(t, r, r', theta', k)``;
    code 0: step budget used, 1: ``r <= r_stop``, 2: overflow, 3: ``max_cross`` reached.
    """
    rows = np.empty((max_cross, 5))
    count = 0
    y0 = r0
    y1 = rdot0
    y2 = theta0
    y3 = thetadot0
    code = 0
    for i in range(n_steps):
        if y0 <= r_stop:
            code = 1
            break
        z0, z1, z2, z3 = rk4_step(_pulley_f, (y0, y1, y2, y3), (R, mu, mu_t, g), dt)
        if not (math.isfinite(z0) and math.isfinite(z1) and math.isfinite(z2) and math.isfinite(z3)):
            code = 2
            break
        k_old = math.floor(y2 / TWO_PI)
        k_new = math.floor(z2 / TWO_PI)
        if k_new > k_old and z3 > 0 and y3 > 0 and (k_new == 0 or not only_k0):
            target = k_new * TWO_PI
            a, b, c, d = _henon_step(y0, y1, y2, y3, i * dt, target - y2, R, mu, mu_t, g)
            rows[count, 0] = d
            rows[count, 1] = a
            rows[count, 2] = b
            rows[count, 3] = c
            rows[count, 4] = k_new
            count += 1
            if count == max_cross:
                code = 3
                break
        y0 = z0
        y1 = z1
        y2 = z2
        y3 = z3
    return rows, count, code


@numba.njit(cache=True, error_model="numpy")
def _dop853_pulleys(y0, p, n, dt, stops, rtol, atol, store, times):
    """The compiled DOP853 (:func:`sam.core.dop853.dop853_loop`) on :func:`pulley_accel`, ``p = (R, mu, mu_t, g)``."""
    return dop853_loop(_pulley_f, first_length, y0, p, n, dt, stops, rtol, atol, store, times)


#: The massive-pulley SAM as :class:`sam.core.models.Model`: state ``[r, r', theta, theta']``, ``p = (R, mu, mu_t, g)``.
PULLEYS = Model(
    name="pulleys",
    f=_pulley_f,
    kernel=_rk4_pulleys,
    pack=_pack,
    rhs=pulley_rhs,
    energy=pulley_energy,
    trajectory=PulleyTrajectory,
    method="rk4-pulleys",
    accurate=_dop853_pulleys,
)


# --- Python API -------------------------------------------------------------


def _build(m, M, R, I_p, g, theta0, r0, rdot0, thetadot0, t_max, dt, threshold):
    return PulleyParams(m=m, M=M, R=R, I_p=I_p, g=g), *one_mass_run(theta0, r0, rdot0, thetadot0, t_max, dt, threshold)


_KERNELS = ("auto", "pulley")


@SAM_KEYWORDS
def simulate_pulleys(m, M, *, R=0.0, I_p=0.0, kernel="auto", **run) -> PulleyTrajectory:
    """Integrate the massive-pulley SAM with the paper's fixed-step RK4 (compiled).

    Parameters
    ----------
    m, M : float
        Swinging mass and counterweight in kg, ``> 0``.
    R : float, default 0
        Pulley radius in m, ``>= 0``.
    I_p : float, default 0
        Moment of inertia of each pulley in kg m^2, ``>= 0`` (0 if ``R = 0``).
    theta0 : float
        Initial angle in radians (positive away from the counterweight's
        pulley), integrated as given.
    r0, rdot0, thetadot0, g, t_max, dt, threshold
        As in :func:`sam.simulate` (m, m/s, rad/s, m/s^2, s, s, fraction of r0).
    kernel : {"auto", "pulley"}, default "auto"
        ``"auto"`` dispatches ``R = 0`` to :func:`sam.simulate` with
        ``mu = M/m`` (bit-identical to the pulley-less SAM) and uses the
        pulley kernel otherwise; ``"pulley"`` always uses the pulley formula.

    Returns
    -------
    PulleyTrajectory

    Raises
    ------
    ValueError
        Naming the first bad parameter and its allowed range.
    """
    params, initial, config = _build(m, M, R, I_p, **SAM_KEYWORDS.bind("simulate_pulleys", run))
    if kernel not in _KERNELS:
        raise ValueError(f"kernel must be one of {_KERNELS} (got {kernel!r})")
    if params.R == 0 and kernel == "auto":
        from sam.core.integrate import run_keywords, simulate

        with warnings.catch_warnings():
            warnings.simplefilter("ignore", EquilibriumWarning)
            tr = simulate(params.mu, **run_keywords(params, initial, config))
        warn_equilibrium(initial, 3)
        return PulleyTrajectory.from_trajectory(tr, params=params, initial=initial, config=config, method="rk4-paper")
    warn_equilibrium(initial, 3)
    return PULLEYS.simulate(params, initial, config)


@SAM_KEYWORDS
def simulate_pulleys_reference(m, M, *, R=0.0, I_p=0.0, rtol=1e-12, atol=1e-12, **run) -> PulleyTrajectory:
    """The same problem with scipy's DOP853 (dense output on the RK4 grid).

    Same parameters as :func:`simulate_pulleys` plus ``rtol``, ``atol`` in
    ``(0, 1)``; the threshold is a terminal event (``t_end`` = event time).
    """
    params, initial, config = _build(m, M, R, I_p, **SAM_KEYWORDS.bind("simulate_pulleys_reference", run))
    return PULLEYS.reference(params, initial, config, rtol, atol)


def section_crossings(params: PulleyParams, y0, *, n_cross, dt=0.001, t_max=1000.0, r_stop=0.0, winding="zero"):
    """Poincare section ``theta = 0 mod 2 pi``, ``theta' > 0`` of the orbit from ``y0``.

    With ``R > 0`` the energy contains ``-g R M theta``: a crossing of
    ``theta = 2 pi k`` lies on the level ``E + 2 pi k g R M`` of the reduced
    energy :func:`reduced_energy`, so only the ``k = 0`` crossings lie on the
    orbit's own energy level. ``winding="zero"`` (default) keeps those, for
    every ``R`` (so the section is the same surface for ``R = 0`` and
    ``R > 0``); ``winding="any"`` keeps every crossing of ``theta = 0 mod 2 pi``.

    Parameters
    ----------
    params : PulleyParams
    y0 : sequence of 4 floats
        Initial ``[r, r', theta, theta']`` (m, m/s, rad, rad/s).
    n_cross : int
        Number of crossings wanted (``>= 1``).
    dt : float
        RK4 step in s; each crossing is refined by one RK4 step in theta
        (Henon's trick), so crossings are accurate to the RK4 order.
    t_max : float
        Time budget in s.
    r_stop : float
        Stop when ``r <= r_stop`` (m).
    winding : {"zero", "any"}
        See above.

    Returns
    -------
    dict
        ``t, r, rdot, thetadot, p_r, k`` (arrays, one entry per crossing; ``k``
        is the winding number, ``theta = 2 pi k``) and ``code``
        (``"budget"``, ``"singular"``, ``"overflow"`` or ``"done"``).
    """
    if winding not in ("zero", "any"):
        raise ValueError(f"winding must be 'zero' or 'any' (got {winding!r})")
    n_cross = int(n_cross)
    if n_cross < 1:
        raise ValueError(f"n_cross must be >= 1 (got {n_cross!r})")
    dt = check_positive("dt", dt)
    t_max = check_positive("t_max", t_max)
    r_stop = check_nonnegative("r_stop", r_stop)
    r0, rd0, th0, thd0 = (check_finite(nm, v) for nm, v in zip(("r0", "rdot0", "theta0", "thetadot0"), y0, strict=True))
    only_k0 = winding == "zero"
    rows, count, code = _crossings(
        r0, rd0, th0, thd0, params.R, params.mu, params.mu_t, params.g, dt, int(t_max / dt), r_stop, n_cross, only_k0
    )
    rows = rows[:count]
    return dict(
        t=rows[:, 0],
        r=rows[:, 1],
        rdot=rows[:, 2],
        thetadot=rows[:, 3],
        p_r=params.M_t * (rows[:, 2] - params.R * rows[:, 3]),
        k=rows[:, 4].astype(np.int64),
        code=("budget", "singular", "overflow", "done")[code],
    )


def reduced_energy(params: PulleyParams, r, p_r, thetadot):
    """Energy on the section ``theta = 0``: ``p_r^2/(2 M_t) + m r^2 theta'^2/2 + g r (M - m)`` (J)."""
    return p_r**2 / (2 * params.M_t) + 0.5 * params.m * r**2 * thetadot**2 + params.g * r * (params.M - params.m)


def section_state(params: PulleyParams, energy, r, p_r):
    """State ``[r, r', 0, theta']`` on the section with ``theta' > 0`` at the given energy (J).

    Solves :func:`reduced_energy` for ``theta'``. Raises ``ValueError`` if
    ``(r, p_r)`` is outside the energy surface.
    """
    r = check_positive("r", r)
    kin = energy - reduced_energy(params, r, p_r, 0.0)
    if not kin > 0:
        raise ValueError(f"(r={r!r}, p_r={p_r!r}) is not on the section at energy {energy!r} J (no theta' > 0)")
    thd = math.sqrt(2 * kin / (params.m * r**2))
    return np.array([r, p_r / params.M_t + params.R * thd, 0.0, thd])


def section_bounds(params: PulleyParams, energy):
    """``(r_max, p_max)``: the section at ``energy`` lies in ``0 < r < r_max``, ``|p_r| < p_max``."""
    return energy / (params.g * (params.M - params.m)) if params.M > params.m else math.inf, math.sqrt(
        2 * params.M_t * energy
    )


def return_map(params: PulleyParams, energy, r, p_r, *, dt=0.001, t_max=50.0, r_stop=1e-3):
    """First return ``(r, p_r, t)`` to the section at the same energy, from ``(r, p_r)``.

    Returns ``None`` if the orbit does not return within ``t_max`` s or
    reaches ``r <= r_stop`` (m) first. Raises ``ValueError`` off the energy surface.
    """
    y = section_state(params, energy, r, p_r)
    s = section_crossings(params, y, n_cross=1, dt=dt, t_max=t_max, r_stop=r_stop)
    if len(s["r"]) == 0:
        return None
    return float(s["r"][0]), float(s["p_r"][0]), float(s["t"][0])


def return_map_reference(params: PulleyParams, energy, r, p_r, *, t_max=50.0, r_stop=1e-3, rtol=1e-12, atol=1e-12):
    """The return map of :func:`return_map` computed with scipy's DOP853 (an independent check).

    Integrates from the section state (:func:`section_state`) with a terminal
    event on ``theta = 0`` crossed upwards (so, like :func:`return_map`, only
    the ``k = 0`` sheet counts), after a first leg of ``1e-3`` s without the
    event so that the start itself is not taken for a return.

    Returns ``(r, p_r, t)`` at the first return, or ``None`` if there is none
    within ``t_max`` s or ``r`` reaches ``r_stop`` (m) first. Raises
    ``ValueError`` off the energy surface or for ``rtol``, ``atol`` outside ``(0, 1)``.
    """
    from scipy.integrate import solve_ivp

    check_tolerance("rtol", rtol)
    check_tolerance("atol", atol)
    t_max = check_positive("t_max", t_max)
    r_stop = check_nonnegative("r_stop", r_stop)
    y = section_state(params, energy, r, p_r)

    def fun(t, z):
        return pulley_rhs(t, z, params)

    def up(t, z):
        return z[2]

    def hit(t, z):
        return z[0] - r_stop

    up.terminal, up.direction = True, 1
    hit.terminal, hit.direction = True, -1
    first = 1e-3
    with np.errstate(all="ignore"):
        a = solve_ivp(fun, (0.0, first), y, method="DOP853", rtol=rtol, atol=atol, events=hit)
        if a.status != 0:
            return None
        b = solve_ivp(fun, (first, t_max), a.y[:, -1], method="DOP853", rtol=rtol, atol=atol, events=(up, hit))
    if b.status != 1 or len(b.t_events[0]) == 0:
        return None
    z = b.y_events[0][0]
    return float(z[0]), float(params.M_t * (z[1] - params.R * z[3])), float(b.t_events[0][0])


def scan_return_map(params: PulleyParams, energy, *, n=30, dt=0.001, t_max=50.0, r_stop=1e-3):
    """Displacement ``|P(x) - x|`` of the return map on an ``n x n`` grid of the section.

    Returns ``(r, p_r, D)``: grid axes and ``D[i, j]`` for ``(r[i], p_r[j])``,
    with ``r`` scaled by ``r_max`` and ``p_r`` by ``p_max`` (:func:`section_bounds`);
    ``nan`` where the point is off the energy surface or does not return.
    """
    r_max, p_max = section_bounds(params, energy)
    if not math.isfinite(r_max):
        raise ValueError("the section is unbounded for M <= m; scan_return_map needs M > m")
    rs = np.linspace(0.0, r_max, n + 2)[1:-1]
    ps = np.linspace(-p_max, p_max, n + 2)[1:-1]
    D = np.full((n, n), np.nan)
    for i, r in enumerate(rs):
        for j, p in enumerate(ps):
            if reduced_energy(params, r, p, 0.0) >= energy:
                continue
            out = return_map(params, energy, r, p, dt=dt, t_max=t_max, r_stop=r_stop)
            if out is not None:
                D[i, j] = math.hypot((out[0] - r) / r_max, (out[1] - p) / p_max)
    return rs, ps, D


def find_fixed_points(params: PulleyParams, energy, seeds, *, dt=0.001, t_max=50.0, r_stop=1e-3, tol=1e-12):
    """Fixed points of the return map at fixed energy, by 2-D root finding.

    ``R != 0`` breaks the reversing symmetry ``theta -> -theta``, so a fixed
    point is not confined to ``p_r = 0``: solve ``P(r, p_r) - (r, p_r) = 0``
    with ``scipy.optimize.root`` (hybrid method) from each seed and keep the
    converged, distinct roots.

    Returns
    -------
    list of dict, sorted by ``r``
        ``r`` (m), ``p_r`` (kg m/s), ``residual`` (max abs of ``P(x) - x``),
        ``period`` (return time in s), ``thetadot`` (rad/s on the section).
    """
    from scipy.optimize import root

    def resid(x):
        try:
            out = return_map(params, energy, x[0], x[1], dt=dt, t_max=t_max, r_stop=r_stop)
        except ValueError:
            out = None
        if out is None:
            return np.array([1e3, 1e3])
        return np.array([out[0] - x[0], out[1] - x[1]])

    found = []
    for seed in seeds:
        sol = root(resid, np.asarray(seed, dtype=float), method="hybr", options={"xtol": tol})
        res = resid(sol.x)
        if not np.max(np.abs(res)) < 1e-9:
            continue
        if any(abs(f["r"] - sol.x[0]) < 1e-6 and abs(f["p_r"] - sol.x[1]) < 1e-6 for f in found):
            continue
        y = section_state(params, energy, sol.x[0], sol.x[1])
        out = return_map(params, energy, sol.x[0], sol.x[1], dt=dt, t_max=t_max, r_stop=r_stop)
        found.append(
            dict(
                r=float(sol.x[0]),
                p_r=float(sol.x[1]),
                residual=float(np.max(np.abs(res))),
                period=out[2],
                thetadot=float(y[3]),
            )
        )
    found.sort(key=lambda f: f["r"])
    return found


def seeds_from_scan(rs, ps, D, n_seeds=12):
    """The ``n_seeds`` grid points of :func:`scan_return_map` with the smallest displacement."""
    flat = np.nan_to_num(D, nan=np.inf).ravel()
    idx = np.argsort(flat, kind="stable")[: int(n_seeds)]
    return [(float(rs[k // D.shape[1]]), float(ps[k % D.shape[1]])) for k in idx if math.isfinite(flat[k])]
