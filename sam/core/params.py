"""Validated, immutable parameters of a SAM run.

Every public entry point (``sam.simulate``, ``sam.simulate_reference``, the
command line, the notebook templates) builds these objects, so a bad value is
rejected in one place with a message that names the parameter and the allowed
range, before any work is done.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields

from sam.core.runspec import DT, NAMES, T_MAX, THRESHOLD, G, check_finite, check_positive, parameter

__all__ = [
    "MAX_POINTS",
    "MAX_ANGLE",
    "SAMParams",
    "InitialState",
    "RunConfig",
    "one_mass_run",
    "RunSpec",
    "check_finite",
    "check_positive",
    "check_angle",
    "check_fields",
    "check_sequence",
    "forwarded",
]

#: Largest time grid (number of points) a single run may allocate. Five float64
#: arrays of this length take 800 MB; beyond it, use a larger ``dt``.
MAX_POINTS = 20_000_000

#: Largest initial angle magnitude in rad (about 1592 turns, 572,958 degrees). The
#: angle is integrated as given, not reduced modulo 2 pi (that would change
#: the arithmetic of every run); beyond this bound the spacing of float64
#: numbers near theta0 (above 2e-12 rad) is no longer small against an RK4
#: step's change of angle, so a run would return rounding noise labelled a
#: successful calculation.
MAX_ANGLE = 1e4


def check_angle(name: str, value) -> float:
    """An initial angle in rad: finite and ``|value| <= MAX_ANGLE``, else ``ValueError`` naming ``name``
    (the one check of every model's initial angles: the SAM's, the pulleys', the two-swing's)."""
    x = check_finite(name, value)
    if abs(x) > MAX_ANGLE:
        raise ValueError(
            f"{name} must be in [-{MAX_ANGLE:g}, {MAX_ANGLE:g}] rad, i.e. within "
            f"{math.degrees(MAX_ANGLE):,.0f} degrees either way (got {value!r} rad = "
            f"{math.degrees(x):.6g} degrees); "
            f"the angle is not reduced modulo 360 degrees: give the equivalent angle in that range"
        )
    return x


def check_fields(obj, check, names) -> None:
    """Validate the fields ``names`` of the frozen dataclass ``obj`` in place (from its ``__post_init__``).

    Each field becomes ``check(name, value)`` (:func:`check_finite`, :func:`check_positive`, ...), in the order
    given; the first bad one raises its ``ValueError``, naming the field.
    """
    for name in names:
        object.__setattr__(obj, name, check(name, getattr(obj, name)))


def check_sequence(name: str, values, check, items: str, item: str, allowed: str = "") -> tuple:
    """``values`` as a non-empty tuple, each element ``check(name, value)``; else ``ValueError`` naming ``name``.

    Parameters
    ----------
    name : str
        The parameter as the user typed it.
    values : iterable
        Its value.
    check : callable
        ``check(name, value)`` of one element (:func:`check_finite`, ...).
    items, item : str
        What the elements are, in the plural (``"angles in deg"``) and in the singular (``"angle"``).
    allowed : str, default ""
        Appended to the message of an empty sequence (``"; allowed range: [0, inf)"``).
    """
    try:
        seq = tuple(values)
    except TypeError:
        raise ValueError(f"{name} must be a sequence of {items} (got {values!r})") from None
    if not seq:
        raise ValueError(f"{name} must hold at least one {item} (got an empty sequence){allowed}")
    return tuple(check(name, v) for v in seq)


def forwarded(owner: str, name: str) -> property:
    """A read-only property that returns ``self.<owner>.<name>`` (a result's view of a field of what it holds)."""
    return property(lambda self: getattr(getattr(self, owner), name), doc=f"``{owner}.{name}``.")


def _checked(name: str, value) -> float:
    """``value`` checked against the declared range of run parameter ``name`` (:mod:`sam.core.runspec`)."""
    return parameter(name).check(value)


@dataclass(frozen=True)
class SAMParams:
    """Physical parameters of the pulley-less SAM.

    Parameters
    ----------
    mu : float
        Mass ratio ``M/m`` (counterweight over swinging mass), ``mu > 0``.
    g : float
        Gravitational acceleration in m/s^2, ``g > 0``. The paper uses 9.8.
    """

    mu: float
    g: float = G

    def __post_init__(self):
        object.__setattr__(self, "mu", _checked("mu", self.mu))
        object.__setattr__(self, "g", _checked("g", self.g))


@dataclass(frozen=True)
class InitialState:
    """Initial state ``[r0, rdot0, theta0, thetadot0]`` (SI units, radians).

    ``r0 > 0``; the other components are any finite numbers. The state is
    integrated as given: the paper's sign flip of the angles belongs to the
    figure layer (:func:`sam.core.figures.paper_figure`).
    """

    r0: float = parameter("r0").default
    rdot0: float = parameter("rdot0").default
    theta0: float = 0.0
    thetadot0: float = parameter("thetadot0").default

    def __post_init__(self):
        for name in ("r0", "rdot0", "theta0", "thetadot0"):
            object.__setattr__(self, name, _checked(name, getattr(self, name)))
        check_angle("theta0", self.theta0)

    def as_tuple(self):
        return (self.r0, self.rdot0, self.theta0, self.thetadot0)


@dataclass(frozen=True)
class RunConfig:
    """Algorithmic parameters of the paper's fixed-step RK4.

    Parameters
    ----------
    t_max : float
        Maximum time in s, ``t_max > 0``. The grid has ``int(t_max / dt)``
        points ``t_i = i * dt``, exactly as in the paper's Program 1.
    dt : float
        Step size in s, ``0 < dt < t_max``.
    threshold : float
        Singularity threshold as a fraction of ``r0``, ``0 <= threshold < 1``:
        the run stops before a step when ``r <= threshold * r0``.
    """

    t_max: float = T_MAX
    dt: float = DT
    threshold: float = THRESHOLD

    def __post_init__(self):
        t_max = _checked("t_max", self.t_max)
        dt = _checked("dt", self.dt)
        if dt >= t_max:
            raise ValueError(
                f"dt must be < t_max (got dt={self.dt!r}, t_max={self.t_max!r}); allowed range: 0 < dt < t_max"
            )
        threshold = _checked("threshold", self.threshold)
        ratio = t_max / dt  # inf for a subnormal dt (5e-324): refused here, not by int(inf) in a caller
        if not (math.isfinite(ratio) and int(ratio) <= MAX_POINTS):
            count = f"{int(ratio):,}" if ratio < 1e15 else f"about {ratio:.3g}"
            raise ValueError(
                f"t_max/dt gives {count} grid points, more than the cap of {MAX_POINTS:,} "
                f"(sam.core.params.MAX_POINTS); use a larger dt (at least {t_max / MAX_POINTS:.3g} s) "
                f"or a shorter t_max"
            )
        object.__setattr__(self, "t_max", t_max)
        object.__setattr__(self, "dt", dt)
        object.__setattr__(self, "threshold", threshold)

    @property
    def n_points(self) -> int:
        """Number of grid points, ``int(t_max / dt)`` as in the paper."""
        return int(self.t_max / self.dt)


def one_mass_run(theta0, r0, rdot0, thetadot0, t_max, dt, threshold) -> tuple[InitialState, RunConfig]:
    """The initial state and the grid of a run of a one-mass model (the SAM, the damped SAM, the pulleys).

    Parameters
    ----------
    theta0, r0, rdot0, thetadot0 : float
        The initial state, as :class:`InitialState` (rad, m, m/s, rad/s).
    t_max, dt, threshold : float
        The grid and the threshold, as :class:`RunConfig` (s, s, fraction of ``r0``).

    Returns
    -------
    tuple
        ``(InitialState, RunConfig)``, validated in that order (``ValueError`` naming the first bad parameter).
    """
    return (
        InitialState(r0=r0, rdot0=rdot0, theta0=theta0, thetadot0=thetadot0),
        RunConfig(t_max=t_max, dt=dt, threshold=threshold),
    )


@dataclass(frozen=True, kw_only=True)
class RunSpec:
    """One SAM run's parameters, validated, in API units (SI, radians).

    The fields are the run parameters of :mod:`sam.core.runspec` in the order of
    the dataclasses below (``SAMParams``, ``InitialState``, ``RunConfig``), with
    their defaults; ``mu`` and ``theta0`` are required. Construction
    validates every value in that order (``ValueError`` naming the first bad
    parameter and its allowed range).

    >>> spec = RunSpec.from_degrees(mu=2.394, theta0=90.0, t_max=80.0)
    >>> sorted(spec.to_simulate_kwargs())[:3]
    ['dt', 'g', 'r0']
    """

    mu: float
    g: float = G
    r0: float = parameter("r0").default
    rdot0: float = parameter("rdot0").default
    theta0: float
    thetadot0: float = parameter("thetadot0").default
    t_max: float = T_MAX
    dt: float = DT
    threshold: float = THRESHOLD

    def __post_init__(self):
        params, initial, config = self.build()
        for part in (params, initial, config):
            for f in fields(part):
                object.__setattr__(self, f.name, getattr(part, f.name))

    @classmethod
    def from_degrees(cls, **values) -> RunSpec:
        """A run from parameters in display units (``theta0`` in degrees,
        ``thetadot0`` in degrees/s), as the command line, the notebook templates
        and the catalogue give them; missing ones take their defaults."""
        unknown = sorted(set(values) - set(NAMES))
        if unknown:  # as Python says it of any function's keyword, not a KeyError
            raise TypeError(
                f"RunSpec.from_degrees() got an unexpected keyword argument {unknown[0]!r}; known: {', '.join(NAMES)}"
            )
        return cls(**{name: parameter(name).to_si(v) for name, v in values.items()})

    def build(self):
        """``(SAMParams, InitialState, RunConfig)`` of this run."""
        return SAMParams(mu=self.mu, g=self.g), *one_mass_run(
            self.theta0, self.r0, self.rdot0, self.thetadot0, self.t_max, self.dt, self.threshold
        )

    def to_simulate_kwargs(self) -> dict:
        """Keyword arguments of ``sam.simulate`` (every parameter but ``mu``):
        ``sam.simulate(spec.mu, **spec.to_simulate_kwargs())``."""
        return {name: getattr(self, name) for name in NAMES if name != "mu"}
