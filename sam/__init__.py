"""The swinging Atwood's machine (SAM): the seed paper's RK4, fast and faithful.

Public API::

    sam.simulate(mu, *, theta0, r0=1.0, rdot0=0.0, thetadot0=0.0, g=9.8,
                 t_max=20.0, dt=0.001, threshold=0.01) -> sam.Trajectory
    sam.simulate_reference(...)   # DOP853 cross-check, same signature (+ rtol, atol)
    sam.rhs(t, y, params)         # pure right-hand side, params = sam.SAMParams(mu, g)
    sam.energy(y, params), sam.tufillaro_invariant(y, params)
    sam.paper_figure(traj)        # the paper's polar figure
    sam.RunSpec.from_degrees(mu=..., theta0=...)   # one validated run (sam.runspec: the parameters)

``import sam`` loads only the parameters (:mod:`sam.params`, :mod:`sam.runspec`);
the integrators (numba), the trajectories, the sweeps and the figures
(matplotlib) are imported on first use of their names (PEP 562).
"""
from __future__ import annotations

import importlib

from . import _jit  # noqa: F401  (first: keys numba's cache by the package sources)
from .params import MAX_POINTS, InitialState, RunConfig, RunSpec, SAMParams

__version__ = "0.1.0"

#: Public names defined in the heavier modules, imported on first access.
_LAZY = {
    "simulate": "integrate",
    "simulate_reference": "integrate",
    "EquilibriumWarning": "integrate",
    "Trajectory": "trajectory",
    "STATUSES": "trajectory",
    "rhs": "model",
    "energy": "model",
    "energy_bound": "model",
    "string_tension": "model",
    "tufillaro_invariant": "model",
    "tufillaro_invariant_rate": "model",
    "paper_figure": "figures",
    "sweep": "sweeps",
}

__all__ = [
    "simulate",
    "simulate_reference",
    "Trajectory",
    "STATUSES",
    "SAMParams",
    "InitialState",
    "RunConfig",
    "RunSpec",
    "MAX_POINTS",
    "EquilibriumWarning",
    "rhs",
    "energy",
    "energy_bound",
    "string_tension",
    "tufillaro_invariant",
    "tufillaro_invariant_rate",
    "paper_figure",
    "sweep",
]


def __getattr__(name):
    module = _LAZY.get(name)
    if module is None:
        raise AttributeError(f"module 'sam' has no attribute {name!r}")
    value = getattr(importlib.import_module(f".{module}", __name__), name)
    globals()[name] = value  # later look-ups skip __getattr__
    return value


def __dir__():
    return sorted(set(globals()) | set(_LAZY))
