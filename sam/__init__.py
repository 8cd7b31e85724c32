"""The swinging Atwood's machine (SAM): the seed paper's RK4, fast and faithful.

Public API::

    sam.simulate(mu, *, theta0, r0=1.0, rdot0=0.0, thetadot0=0.0, g=9.8,
                 t_max=20.0, dt=0.001, threshold=0.01) -> sam.Trajectory
    sam.simulate_reference(...)   # DOP853 cross-check, same signature (+ rtol, atol)
    sam.rhs(t, y, params)         # pure right-hand side, params = sam.SAMParams(mu, g)
    sam.energy(y, params), sam.tufillaro_invariant(y, params)
    sam.paper_figure(traj)        # the paper's polar figure
"""
from . import _jit  # noqa: F401  (first: keys numba's cache by the package sources)
from .integrate import EquilibriumWarning, simulate, simulate_reference
from .model import (
    energy,
    energy_bound,
    rhs,
    string_tension,
    tufillaro_invariant,
    tufillaro_invariant_rate,
)
from .params import MAX_POINTS, InitialState, RunConfig, SAMParams
from .trajectory import STATUSES, Trajectory
from .sweeps import sweep

__version__ = "0.1.0"

__all__ = [
    "simulate",
    "simulate_reference",
    "Trajectory",
    "STATUSES",
    "SAMParams",
    "InitialState",
    "RunConfig",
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
    # Lazy: importing matplotlib is not needed to integrate.
    if name == "paper_figure":
        from .figures import paper_figure

        return paper_figure
    raise AttributeError(f"module 'sam' has no attribute {name!r}")
