"""One interface for the package's models: what the integrators, the CSV writer and the book need of each.

A :class:`Model` names a model's state, its parameters' packing for the
compiled code, its pure right-hand side ``fun(t, y)`` for ``scipy``, its
compiled right-hand side and threshold lengths for :mod:`sam.core.rk4`, its
compiled RK4 kernel, its energy, its trajectory class and how to draw a run.
:meth:`Model.simulate` (the paper's RK4) and :meth:`Model.reference` (DOP853
on the same grid, :func:`dop853_on_grid`) are then the same code for every
model. The package's models: ``sam.core.integrate.SAM`` (the paper's machine),
``sam.core.damped.DAMPED`` (the SAM with linear damping on the string),
``sam.core.pulleys.PULLEYS`` (massive pulleys) and ``sam.core.twoswing.TWOSWING`` (two
swinging masses), by name in :data:`REGISTRY` (:func:`get_model`).

A new model needs, in its own module: a parameters dataclass (with its
validation), an initial-state dataclass with ``as_tuple()`` (or
:class:`sam.core.params.InitialState`), the compiled right-hand side on tuples
``f(y, p)``, its threshold lengths ``lengths(y, p)`` (or
:func:`sam.core.rk4.first_length`), a one-line kernel
``@numba.njit(cache=True, error_model="numpy") def kernel(y0, p, dt, n, stops):
return rk4_loop(f, lengths, y0, p, dt, n, stops)``, a
:class:`sam.core.trajectory.GridTrajectory` subclass naming its arrays, and a
:class:`Model` that ties them together. For the compiled DOP853
(``Model.reference(..., engine="compiled")``, :meth:`Model.reference_summary`)
it also gives :attr:`Model.accurate`, the same kind of one-line kernel calling
:func:`sam.core.dop853.dop853_loop`. It adds its line to :data:`REGISTRY`.

A model whose parameters are ``mu``, ``g`` and extras (:attr:`Model.extra`,
built by :attr:`Model.parameters`, packed with ``mu`` first) and whose state
is ``r, rdot, theta, thetadot`` also adds its name to :data:`MU_MODELS` and
gives its keyword API (:attr:`Model.api`, ``simulate_x(mu, **extra, **run)``):
then the catalogue's ``model:`` key, the figure template, the drift gate's
ensemble, :func:`sam.analysis.classify.classify`, the sweeps, the Lyapunov
run and the robustness study run it (:func:`simulate_model`; the compiled
analyses step its :attr:`Model.f`), with nothing else to edit. The damped SAM
(:mod:`sam.core.damped`) is the example.
"""

from __future__ import annotations

import importlib
import inspect
import math
from collections.abc import Callable
from dataclasses import dataclass, fields

import numpy as np

from sam.core.params import InitialState, RunConfig, SAMParams
from sam.core.rk4 import STATUSES, first_length

__all__ = [
    "Model",
    "REGISTRY",
    "MU_MODELS",
    "get_model",
    "model_names",
    "model_of",
    "simulate_model",
    "simulate_model_reference",
    "extra_of",
    "initial_r0",
    "Keywords",
    "REQUIRED",
    "dataclass_defaults",
    "GRID_KEYWORDS",
    "SAM_KEYWORDS",
    "dop853_on_grid",
    "check_tolerance",
    "ENGINES",
    "check_engine",
]

#: The DOP853 implementations of :meth:`Model.reference`: ``scipy``'s ``solve_ivp`` (the default) and
#: the compiled one of :mod:`sam.core.dop853` (the same algorithm, agreeing to round-off).
ENGINES = ("scipy", "compiled")

#: The default of a :class:`Keywords` parameter that must be given.
REQUIRED = inspect.Parameter.empty


#: Every model of the package by name, as ``"module:attribute"`` (imported on demand by :func:`get_model`,
#: so that this module imports no model). A new model adds its line here.
REGISTRY = {
    "sam": "sam.core.integrate:SAM",
    "damped": "sam.core.damped:DAMPED",
    "pulleys": "sam.core.pulleys:PULLEYS",
    "twoswing": "sam.core.twoswing:TWOSWING",
}

#: The models whose parameters are ``mu``, ``g`` and the :attr:`Model.extra` ones, with one swinging mass
#: (state ``r, rdot, theta, thetadot``): what the catalogue's ``model:`` key, the figure template, the
#: classification and the sweeps accept.
MU_MODELS = ("sam", "damped")


def model_names(names=None) -> tuple:
    """The registered names (``names``: a subset, e.g. :data:`MU_MODELS`)."""
    return tuple(REGISTRY) if names is None else tuple(names)


def get_model(model, *, allowed=MU_MODELS, name: str = "model") -> Model:
    """The :class:`Model` named ``model`` (a registered name) or ``model`` itself; ``ValueError`` naming
    ``name`` and the allowed models otherwise (``allowed``: the names accepted, default :data:`MU_MODELS`)."""
    if isinstance(model, Model):
        if model.name not in allowed:
            raise ValueError(f"{name} must be one of {', '.join(allowed)} (got the model {model.name!r})")
        return model
    if not (isinstance(model, str) and model in allowed and model in REGISTRY):
        raise ValueError(f"{name} must be one of {', '.join(allowed)} (got {model!r})")
    module, attr = REGISTRY[model].split(":")
    return getattr(importlib.import_module(module), attr)


def model_of(traj) -> Model:
    """The model of :data:`MU_MODELS` whose trajectory class is exactly ``type(traj)`` (the SAM's
    :class:`sam.core.trajectory.Trajectory`, the damped SAM's subclass of it); ``ValueError`` otherwise."""
    for name in MU_MODELS:
        m = get_model(name)
        if type(traj) is m.trajectory:
            return m
    raise ValueError(
        f"traj must be a trajectory of one of the models {', '.join(MU_MODELS)} (got a {type(traj).__name__})"
    )


def extra_of(model: Model, params) -> dict:
    """``{name: value}`` of ``model``'s extra parameters (:attr:`Model.extra`) in ``params``."""
    return {k: getattr(params, k) for k, _ in model.extra}


def _api(model, which: int, extra):
    m = get_model(model)
    if not m.api:
        raise ValueError(f"the model {m.name!r} has no keyword API")
    known = dict(m.extra)
    for k in extra or {}:
        if k not in known:
            raise ValueError(
                f"the model {m.name!r} has no parameter {k!r} (its extra parameters: {', '.join(known) or 'none'})"
            )
    module, name = m.api[which].split(":")
    return getattr(importlib.import_module(module), name)


def simulate_model(model, mu, extra=None, **run):
    """The paper's RK4 run of ``model`` (a name of :data:`MU_MODELS` or a :class:`Model`) through its keyword
    API (:attr:`Model.api`; the SAM's is :func:`sam.simulate`, so its runs are exactly ``sam.simulate``'s):
    ``mu``, the model's extra parameters ``extra`` (a dict) and :func:`sam.simulate`'s keywords ``run``."""
    return _api(model, 0, extra)(mu, **(extra or {}), **run)


def simulate_model_reference(model, mu, extra=None, **run):
    """The DOP853 run of :func:`simulate_model` (the SAM's :func:`sam.simulate_reference`); ``run`` may hold
    ``rtol``, ``atol`` and ``engine``."""
    return _api(model, 1, extra)(mu, **(extra or {}), **run)


def dataclass_defaults(cls, *names) -> tuple:
    """``(name, default)`` of the named fields of dataclass ``cls`` (the defaults' one home)."""
    given = {f.name: f.default for f in fields(cls)}
    return tuple((name, given[name]) for name in names)


@dataclass(frozen=True)
class Keywords:
    """Keyword parameters that several entry points share, with their defaults, in one place.

    ``items`` are ``(name, default)`` pairs (``REQUIRED``: no default). As a
    decorator it shows the keywords in a function's signature in place of its
    ``**run`` (``inspect.signature``, ``help``); the function's body calls
    :meth:`bind` on ``run``. Used by :func:`sam.simulate`,
    :func:`sam.simulate_reference`, :func:`sam.core.pulleys.simulate_pulleys`,
    :func:`sam.sweep`, :func:`sam.analysis.sweeps.run_to_directory` and their
    siblings (with other defaults, :meth:`with_defaults`: the robustness study's,
    the Lyapunov exponent's), so the paper's defaults (``r0 = 1`` m, ``g = 9.8``,
    ``t_max = 20`` s, ``dt = 1`` ms, ``threshold = 0.01``) are not typed in
    every signature.
    """

    items: tuple

    def __add__(self, other: Keywords) -> Keywords:
        return Keywords(self.items + other.items)

    def with_defaults(self, **defaults) -> Keywords:
        """The same keywords in the same order, with other defaults for some of them.

        Parameters
        ----------
        **defaults
            ``name=default`` for names of :attr:`items` (``REQUIRED``: the keyword has no default).

        Returns
        -------
        Keywords

        Raises
        ------
        ValueError
            A name that is not one of :attr:`items`.
        """
        names = [name for name, _ in self.items]
        unknown = [name for name in defaults if name not in names]
        if unknown:
            raise ValueError(f"with_defaults: no keyword {unknown[0]!r} among {names}")
        return Keywords(tuple((name, defaults.get(name, default)) for name, default in self.items))

    def bind(self, where: str, given: dict) -> dict:
        """``given`` completed with the defaults, in :attr:`items` order.

        Raises ``TypeError`` as Python does for an unexpected or a missing
        keyword argument of ``where()``.
        """
        names = [name for name, _ in self.items]
        for name in given:
            if name not in names:
                raise TypeError(f"{where}() got an unexpected keyword argument {name!r}")
        missing = [name for name, default in self.items if default is REQUIRED and name not in given]
        if missing:
            listed = " and ".join(repr(m) for m in missing)
            plural = "s" if len(missing) > 1 else ""
            raise TypeError(f"{where}() missing {len(missing)} required keyword-only argument{plural}: {listed}")
        return {name: given.get(name, default) for name, default in self.items}

    def __call__(self, fn):
        sig = inspect.signature(fn)
        kinds = inspect.Parameter
        own = [p for p in sig.parameters.values() if p.kind is not kinds.VAR_KEYWORD]
        extra = [kinds(name, kinds.KEYWORD_ONLY, default=default) for name, default in self.items]
        first = [p for p in own if p.kind is not kinds.KEYWORD_ONLY]
        fn.__signature__ = sig.replace(parameters=first + extra + [p for p in own if p.kind is kinds.KEYWORD_ONLY])
        return fn


#: Gravity and the grid: ``g`` (m/s^2), ``t_max`` (s), ``dt`` (s), ``threshold`` (fraction), every model's.
GRID_KEYWORDS = Keywords(dataclass_defaults(SAMParams, "g") + dataclass_defaults(RunConfig, "t_max", "dt", "threshold"))

#: A run of one swinging mass (the SAM, massive pulleys): ``theta0`` (rad, required), ``r0`` (m),
#: ``rdot0`` (m/s), ``thetadot0`` (rad/s), then :data:`GRID_KEYWORDS`.
SAM_KEYWORDS = (
    Keywords((("theta0", REQUIRED),) + dataclass_defaults(InitialState, "r0", "rdot0", "thetadot0")) + GRID_KEYWORDS
)


def check_tolerance(name, tol) -> float:
    """``rtol`` / ``atol`` of a DOP853 reference: a number in ``(0, 1)``, else ``ValueError`` naming it."""
    if not (isinstance(tol, (int, float)) and math.isfinite(tol) and 0 < tol < 1):
        raise ValueError(f"{name} must be in (0, 1) (got {tol!r})")
    return tol


def check_engine(engine) -> str:
    """``engine`` of a DOP853 reference: one of :data:`ENGINES`, else ``ValueError`` naming it."""
    if not (isinstance(engine, str) and engine in ENGINES):
        raise ValueError(f"engine must be 'scipy' or 'compiled' (got {engine!r})")
    return engine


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
        sol = solve_ivp(
            fun, (0.0, grid[-1]), y0, method="DOP853", t_eval=grid, rtol=rtol, atol=atol, events=r_stop_event
        )
    if sol.status == 1:
        return sol.t, sol.y, "singular", float(sol.t_events[0][0])
    if sol.status == 0:
        return sol.t, sol.y, "completed", float(grid[-1])
    return sol.t, sol.y, "overflow", float(sol.t[-1]) if len(sol.t) else 0.0


def initial_r0(initial) -> tuple:
    """``(r0,)``: the initial length of a model with one swinging mass (:class:`sam.core.params.InitialState`)."""
    return (initial.r0,)


@dataclass(frozen=True)
class Model:
    """What the integrators need to know about one model.

    The last three fields default to a model with one swinging mass whose
    threshold applies to ``r`` (the SAM, massive pulleys).

    Attributes
    ----------
    name : str
        Short name (``"sam"``, ``"pulleys"``, ``"twoswing"``).
    f : numba function
        Compiled right-hand side ``f(y, p)`` on the state tuple ``y`` and the
        parameter tuple ``p`` (:mod:`sam.core.rk4`).
    kernel : numba function
        ``kernel(y0, p, dt, n, stops) -> (states[k, n], m, code)``: the
        model's cached call of :func:`sam.core.rk4.rk4_loop` on ``f`` and ``lengths``.
    pack : callable
        ``pack(params)``: the parameter tuple ``p`` of ``f`` and ``lengths``.
    rhs : callable
        The pure right-hand side ``rhs(t, y, params)`` (``scipy``'s convention
        once ``params`` is bound).
    energy : callable
        ``energy(y, params)`` for a state (k,) or states (k, n).
    trajectory : type
        The :class:`sam.core.trajectory.GridTrajectory` subclass of a run; its
        ``_ARRAYS`` name the state (:attr:`state_names`).
    method : str
        The trajectory's ``method`` for an RK4 run.
    lengths : numba function, default :func:`sam.core.rk4.first_length`
        ``lengths(y, p)``: the lengths the singularity threshold applies to.
    initial_lengths : callable, default :func:`initial_r0`
        ``initial_lengths(initial)``: the initial value of each length; the
        threshold stops a run at ``threshold`` times it.
    draw : str, default ``"sam.core.figures:paper_figure"``
        ``"module:function"`` that draws one trajectory (imported on demand by
        :meth:`drawer`, so that integrating never imports matplotlib).
    accurate : numba function, optional
        ``accurate(y0, p, n, dt, stops, rtol, atol, store, times)``: the
        model's cached call of :func:`sam.core.dop853.dop853_loop` on ``f``
        and ``lengths`` (the compiled DOP853 of ``engine="compiled"`` and
        :meth:`reference_summary`); None when the model has none.
    parameters : type, optional
        The model's frozen parameters dataclass, built by :meth:`params` (a model of
        :data:`MU_MODELS`: fields ``mu``, ``g`` and the :attr:`extra` ones).
    extra : tuple, default ()
        ``(name, default)`` of the parameters beyond ``mu`` and ``g`` (the damped SAM's ``gamma``).
    api : tuple, default ()
        ``("module:simulate", "module:reference")``: the model's keyword functions ``f(mu, **extra, **run)``
        (the SAM's :func:`sam.simulate` and :func:`sam.simulate_reference`), used by :func:`simulate_model`.
    dissipates : callable, optional
        ``dissipates(params) -> bool``: whether the model's own equations take energy out of a run with these
        parameters (the damped SAM with ``gamma > 0``); None for a conservative model. A dissipating run is
        classified *damped* (:func:`sam.analysis.classify.classify`), never periodic or quasiperiodic.
    """

    name: str
    f: Callable
    kernel: Callable
    pack: Callable
    rhs: Callable
    energy: Callable
    trajectory: type
    method: str
    lengths: Callable = first_length
    initial_lengths: Callable = initial_r0
    draw: str = "sam.core.figures:paper_figure"
    accurate: Callable | None = None
    parameters: type | None = None
    extra: tuple = ()
    api: tuple = ()
    dissipates: Callable | None = None

    def __post_init__(self):
        from sam.core.trajectory import GridTrajectory

        if not (isinstance(self.trajectory, type) and issubclass(self.trajectory, GridTrajectory)):
            raise ValueError(
                f"trajectory must be a sam.core.trajectory.GridTrajectory subclass (got {self.trajectory!r})"
            )
        if len(self.trajectory._ARRAYS) < 2 or self.trajectory._ARRAYS[0] != "t":
            raise ValueError(
                f"{self.trajectory.__name__}._ARRAYS must be 't' then the state names (got {self.trajectory._ARRAYS!r})"
            )
        if not (isinstance(self.draw, str) and self.draw.count(":") == 1):
            raise ValueError(f"draw must be 'module:function' (got {self.draw!r})")

    def dissipating(self, params) -> bool:
        """Whether this model's equations take energy out of a run with ``params`` (:attr:`dissipates`; False for
        a conservative model)."""
        return self.dissipates is not None and bool(self.dissipates(params))

    def params(self, mu, g, **extra):
        """The validated parameters ``parameters(mu=mu, g=g, **extra)``; an extra parameter not given takes
        its default (:attr:`extra`), one the model does not have is a ``TypeError``."""
        if self.parameters is None:
            raise ValueError(f"the model {self.name!r} has no parameters dataclass")
        known = dict(self.extra)
        for k in extra:
            if k not in known:
                raise TypeError(
                    f"the model {self.name!r} has no parameter {k!r} (its extra parameters: "
                    f"{', '.join(known) or 'none'})"
                )
        return self.parameters(mu=mu, g=g, **{**known, **extra})

    @property
    def state_names(self) -> tuple:
        """The state coordinates in order, as the trajectory's array attributes."""
        return tuple(self.trajectory._ARRAYS[1:])

    def stops(self, initial, config: RunConfig) -> tuple:
        """``threshold * L0`` for every length: the run stops before a step when a length is at or below it."""
        return tuple(config.threshold * x for x in self.initial_lengths(initial))

    def simulate(self, params, initial, config: RunConfig):
        """The paper's RK4 on validated parameters (:func:`sam.core.rk4.rk4_loop`); a :attr:`trajectory`."""
        n = config.n_points
        out, m, code = self.kernel(
            tuple(initial.as_tuple()), self.pack(params), config.dt, n, self.stops(initial, config)
        )
        return self.as_trajectory(out, m, code, params, initial, config)

    def as_trajectory(self, out, m, code, params, initial, config: RunConfig):
        """A run of an RK4 loop of this model (``out``, ``m``, ``code`` as :func:`sam.core.rk4.rk4_loop` returns
        them) as a :attr:`trajectory`: its first ``m`` grid points, stopped at ``t = (m - 1) dt``."""
        if m < config.n_points:
            out = out[:, :m].copy()
        return self.trajectory(
            np.arange(m) * config.dt,
            *out,
            status=STATUSES[code],
            t_end=(m - 1) * config.dt,
            params=params,
            initial=initial,
            config=config,
            method=self.method,
        )

    def reference(self, params, initial, config: RunConfig, rtol, atol, engine: str = "scipy"):
        """The same problem with DOP853 on the same grid; a :attr:`trajectory`.

        ``engine="scipy"`` (the default): scipy's ``solve_ivp``
        (:func:`dop853_on_grid`); the threshold is a terminal event on the
        smallest ``length - stop`` (evaluated by the plain-Python body of
        :attr:`lengths`). ``engine="compiled"``: the same algorithm compiled
        (:mod:`sam.core.dop853`, the kernel :attr:`accurate`), the same
        contract, agreeing with scipy's to round-off; ``method`` is then
        ``"dop853-compiled"``.
        """
        check_engine(engine)
        check_tolerance("rtol", rtol)
        check_tolerance("atol", atol)
        stops = self.stops(initial, config)
        p = self.pack(params)
        if engine == "compiled":
            from sam.core.dop853 import run_on_grid

            t, y, status, t_end = run_on_grid(
                self._accurate_kernel(), initial.as_tuple(), p, config.n_points, config.dt, stops, rtol, atol
            )
            method = "dop853-compiled"
        else:
            lengths = self.lengths.py_func

            def fun(t, y):
                return self.rhs(t, y, params)

            def hit(t, y):
                return min(ell - s for ell, s in zip(lengths(y, p), stops, strict=True))

            t, y, status, t_end = dop853_on_grid(fun, initial.as_tuple(), config, hit, rtol, atol)
            method = "dop853"
        return self.trajectory(
            t, *y, status=status, t_end=t_end, params=params, initial=initial, config=config, method=method
        )

    def reference_summary(self, params, initial, config: RunConfig, rtol, atol, times=()):
        """The compiled DOP853 run of :meth:`reference` (``engine="compiled"``) without its samples.

        For sweeps: stores nothing per step and returns a
        :class:`sam.core.dop853.ReferenceSummary` (status, ``t_end``, ``r_min``
        and ``r_max`` of the first threshold length over the grid samples, and
        the states at the requested ``times``, in s, in ``[0, (n - 1) dt]``).
        """
        from sam.core.dop853 import run_summary

        check_tolerance("rtol", rtol)
        check_tolerance("atol", atol)
        return run_summary(
            self._accurate_kernel(),
            initial.as_tuple(),
            self.pack(params),
            config.n_points,
            config.dt,
            self.stops(initial, config),
            rtol,
            atol,
            times,
        )

    def _accurate_kernel(self):
        if self.accurate is None:
            raise ValueError(
                f"engine='compiled' is not available for the model {self.name!r} (it has no compiled DOP853)"
            )
        return self.accurate

    def drawer(self) -> Callable:
        """The function named by :attr:`draw` (imports its module)."""
        module, name = self.draw.split(":")
        return getattr(importlib.import_module(module), name)
