"""Classification of a trajectory by stated numerical criteria.

Every verdict comes with the number it was decided from. The criteria (the
module constants below are their one home):

* **singular**: the paper's own definition: the run stopped at the
  singularity threshold (``r <= threshold * r0``, the paper's 0.01 by
  default) or overflowed. An orbit that comes close to the pivot but not
  within the threshold (the paper's mu = 8.9 figure reaches
  ``r_min = 0.0106 r0``) is not singular. ``size = max(r0, r_max)`` for
  ``mu > 1`` (``r0`` for ``mu <= 1``) is reported beside ``r_min`` as a
  measure of how close the orbit came, not as a criterion. Orbits launched
  from next to the pivot are recognised by integrating them backwards
  (:func:`sam.book.ledger.claims`'s check of Wikipedia's time-reversal claim), not here.
* **within one radius unit** (the paper's "the radius is equal to or less
  than one radius unit"): :func:`within_radius`, ``r_max <= r0 (1 +
  RADIUS_SLACK)``, the one definition used by the ledger and the atlas;
  ``RADIUS_SLACK`` allows round-off only.
* **bounded**: for ``mu > 1`` energy bounds ``r`` (:func:`sam.energy_bound`);
  the verdict is bounded when the measured ``r_max`` does not exceed the bound
  (relative slack ``BOUND_SLACK`` for round-off). **unbounded**: ``mu <= 1``,
  ``r_max > UNBOUNDED_FACTOR * r0`` and ``r`` still growing at the end
  (``rdot > 0`` over the last ``GROWING_TAIL`` of the run). Otherwise, for
  ``mu <= 1``, undetermined within the run.
* **chaotic**: the largest Lyapunov exponent (Benettin, over
  ``LYAP_HORIZON`` s from the same initial state, :func:`sam.analysis.diagnostics.lyapunov`)
  exceeds ``CHAOS_THRESHOLD`` and is not decaying (``lambda(T) >=
  CHAOS_RATIO * lambda(T/2)``; a regular orbit's finite-time estimate decays
  like ``ln(t)/t``), measured over at least ``LYAP_MIN_TIME`` s (a run that
  reaches the threshold earlier has no usable exponent). The exponent is also
  computed for singular orbits, up to the threshold, and reported alongside;
  their motion is ``singular``.
* **periodic**: not chaotic, the run completed, and the closest return to
  the initial state (:func:`sam.analysis.diagnostics.return_distance`, dimensionless)
  is below ``PERIODIC_TOL``. **quasiperiodic**: completed, regular (not
  chaotic) and not periodic, over a run of at least ``RETURN_MIN_TIME`` s
  (a shorter run can end before a periodic orbit comes back, so "no return"
  from it is no evidence). A return found in a shorter run still makes it
  periodic: that is positive evidence.
* **damped**: the model's own equations take energy out of the run
  (:attr:`sam.core.models.Model.dissipates`, the damped SAM with
  ``gamma > 0``), the run completed and it is not chaotic. Its energy falls
  (:func:`energy_loss`, the fraction lost over the run), so its orbit can neither
  repeat itself nor fill a torus: it is never periodic or quasiperiodic,
  whatever its closest return.

Each criterion states the shortest run it needs (a named constant beside its
reason): the exponent ``LYAP_MIN_TIME``, the closest return
``RETURN_MIN_TIME``; a run without them, an orbit that never leaves its initial
state (an equilibrium, or a run of one grid point: no return can be measured)
gets the motion ``undetermined`` and a ``reason`` saying which data is
missing, never a verdict.

The motion (:data:`MOTIONS`) is one of ``chaotic``, ``periodic``,
``quasiperiodic``, ``damped`` (a dissipating model's completed, regular
run); ``escaping`` for an unbounded orbit; ``undetermined`` (with
its ``reason``) for a run stopped at the threshold, one whose Lyapunov run
reached the threshold before ``LYAP_MIN_TIME`` (no usable exponent, so regular
and chaotic cannot be told apart), an equilibrium or a run of one grid point
(no return to measure), or a run shorter than ``RETURN_MIN_TIME`` that found
no return. Singular and
bounded are separate verdicts: a chaotic orbit usually also comes close to
the pivot.

Beyond the threshold the exponent is undefined (the flow is singular at
``r = 0``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from sam.analysis.diagnostics import LYAP_RENORM, lyapunov, return_distance

__all__ = [
    "Classification",
    "classify",
    "chaos_verdict",
    "RADIUS_SLACK",
    "within_radius",
    "BOUND_SLACK",
    "UNBOUNDED_FACTOR",
    "GROWING_TAIL",
    "CHAOS_THRESHOLD",
    "CHAOS_RATIO",
    "LYAP_HORIZON",
    "LYAP_MIN_TIME",
    "PERIODIC_TOL",
    "RETURN_MIN_TIME",
    "LYAP_MIN_HORIZON",
    "MOTIONS",
    "energy_loss",
    "SURVEY_KINDS",
    "survey_kind",
    "section_kinds",
    "check_lyap_horizon",
]

#: Relative slack of :func:`within_radius`: round-off only (an orbit released
#: from rest at r0 starts at r_max = r0 exactly).
RADIUS_SLACK = 1e-9
BOUND_SLACK = 1e-6
UNBOUNDED_FACTOR = 10.0
GROWING_TAIL = 0.1
#: 1/s, for the paper's units (g = 9.8 m/s^2, r0 = 1 m); measured regular
#: orbits give at most about 0.05 1/s at T = 200 s, chaotic ones 0.1-0.3 1/s.
CHAOS_THRESHOLD = 0.08
CHAOS_RATIO = 0.8
LYAP_HORIZON = 200.0
#: s: the shortest Lyapunov run whose exponent tells regular from chaotic (a
#: regular orbit's finite-time estimate decays like ln(t)/t; before 20 s it is
#: still above CHAOS_THRESHOLD for regular orbits of the book's catalogue).
LYAP_MIN_TIME = 20.0
PERIODIC_TOL = 0.01
#: s: the shortest run (its ``t_max``) from which "no return below
#: PERIODIC_TOL" is evidence of quasiperiodic motion. The periodic orbits the
#: book looks for have minimal periods up to 15 s (the brake-orbit scan's
#: ``max_period``); a run of the paper's listing length, 20 s (the API's and
#: command line's default ``t_max``), sees every one of them come back at
#: least once. A shorter run that finds no return is undetermined.
RETURN_MIN_TIME = 20.0
#: s: the shortest ``lyap_horizon`` accepted: two renormalisation intervals of the Lyapunov run
#: (:data:`sam.analysis.diagnostics.LYAP_RENORM`), the fewest that give an exponent and its T/2 value.
LYAP_MIN_HORIZON = 2 * LYAP_RENORM
MOTIONS = ("chaotic", "periodic", "quasiperiodic", "damped", "escaping", "undetermined")


@dataclass(frozen=True)
class Classification:
    """Verdicts on one trajectory, each beside its measured number.

    Attributes
    ----------
    singular : bool
        See the module docstring; ``r_min`` (m), ``status`` and ``t_end`` (s)
        are the measured numbers.
    bounded : bool or None
        ``None`` when undetermined (``mu <= 1`` without measured escape).
    r_max, energy_bound : float
        Measured largest radius and the energy bound (m; ``inf`` for mu <= 1).
    size : float
        The orbit's size used by the singular criterion, m.
    unbounded : bool
        The escape criterion for ``mu <= 1``.
    lyapunov, lyapunov_half : float
        Exponent at ``T`` and ``T/2`` (1/s); ``nan`` when not computed
        (unbounded runs). When the longer Lyapunov run itself reached the
        threshold after the figure's ``t_max``, the finite-time estimate up
        to then (``T = lyapunov_t``).
    lyapunov_status : str
        Status of the Lyapunov run (``""`` if not run).
    lyapunov_t : float
        Time the Lyapunov run reached, s.
    return_distance, return_time : float
        Closest return to the initial state (dimensionless) and its time (s).
    motion : str
        One of :data:`MOTIONS`.
    periodic, chaotic : bool
        The two criteria (``motion`` combines them).
    reason : str
        Why ``motion`` is ``undetermined`` (which data the verdict lacks);
        ``""`` when it is determined.
    """

    status: str
    t_end: float
    r_min: float
    r_max: float
    energy_bound: float
    size: float
    singular: bool
    bounded: bool | None
    unbounded: bool
    lyapunov: float
    lyapunov_half: float
    lyapunov_status: str
    lyapunov_t: float
    chaotic: bool
    return_distance: float
    return_time: float
    periodic: bool
    reason: str
    motion: str

    def as_dict(self) -> dict:
        return {k: getattr(self, k) for k in self.__dataclass_fields__}


def within_radius(r_max, r0):
    """Whether ``r_max`` is "equal to or less than one radius unit" ``r0``.

    ``r_max <= r0 * (1 + RADIUS_SLACK)``; works element-wise on arrays. The
    one home of this criterion (the claims ledger and the atlas use it).
    """
    return np.asarray(r_max) <= np.asarray(r0) * (1 + RADIUS_SLACK)


def chaos_verdict(res):
    """``(lambda, lambda_half, chaotic)`` from a :class:`sam.analysis.diagnostics.LyapunovResult`.

    The estimate at the last renormalisation is used (up to the threshold
    when the run reached it: an orbit, often a chaotic one, may wander into
    the pivot); runs that ended by overflow, or shorter than
    ``LYAP_MIN_TIME``, are never called chaotic.
    """
    if not len(res.estimates):
        return math.nan, math.nan, False
    lam = float(res.estimates[-1])
    j = min(int(np.searchsorted(res.times, res.t_reached / 2)), len(res.times) - 1)
    lam_half = float(res.estimates[j])
    chaotic = bool(
        res.status != "overflow"
        and res.t_reached >= LYAP_MIN_TIME
        and lam > CHAOS_THRESHOLD
        and lam >= CHAOS_RATIO * lam_half
    )
    return lam, lam_half, chaotic


#: What one orbit of a Poincaré-section survey is (:func:`survey_kind`), in the order the book counts them.
SURVEY_KINDS = ("chaotic", "regular", "reaches the pivot", "stopped")


def survey_kind(res, status: str) -> str:
    """One orbit of a section survey (:func:`sam.analysis.diagnostics.poincare_section`) from its Lyapunov run
    ``res`` and the status of its run: ``"chaotic"`` by :func:`chaos_verdict` (whatever its status: a chaotic
    orbit may wander into the pivot after ``LYAP_MIN_TIME``), else ``"regular"`` when the run completed,
    ``"reaches the pivot"`` when it stopped at the threshold (its exponent is undefined there, so it is neither
    regular nor chaotic), ``"stopped"`` when it overflowed or left the energy surface."""
    if chaos_verdict(res)[2]:
        return "chaotic"
    if status == "completed":
        return "regular"
    return "reaches the pivot" if status == "singular" else "stopped"


def section_kinds(sec) -> list:
    """:func:`survey_kind` of each orbit of a :class:`sam.analysis.diagnostics.PoincareSection`, in order."""
    return [survey_kind(res, st) for res, st in zip(sec.lyapunov, sec.status, strict=True)]


def _growing(traj) -> bool:
    n = len(traj.t)
    tail = traj.rdot[int((1 - GROWING_TAIL) * n) :]
    return bool(len(tail) and np.all(tail > 0))


def check_lyap_horizon(lyap_horizon, dt=None) -> float:
    """``lyap_horizon`` (s) as a float: a real number (not a bool or a string), finite, ``> 0`` and,
    at step ``dt``, at most :data:`sam.core.params.MAX_POINTS` steps; else ``ValueError`` naming
    ``lyap_horizon`` (not the ``t_max`` or ``dt`` of the run it is given to)."""
    from sam.core.params import MAX_POINTS
    from sam.core.runspec import check_finite

    h = check_finite("lyap_horizon", lyap_horizon)
    if not h > 0:
        raise ValueError(f"lyap_horizon must be > 0 s (got {lyap_horizon!r}); allowed range: (0, inf)")
    if h < LYAP_MIN_HORIZON:  # the Lyapunov run's own check would blame its renorm, which nobody gave
        raise ValueError(
            f"lyap_horizon must be >= {LYAP_MIN_HORIZON:g} s, two renormalisation intervals of the "
            f"Lyapunov run (got {lyap_horizon!r}); allowed range: [{LYAP_MIN_HORIZON:g}, inf) (an "
            f"exponent measured over less than LYAP_MIN_TIME = {LYAP_MIN_TIME:g} s makes the motion "
            f"undetermined)"
        )
    if dt is not None and h / dt > MAX_POINTS:
        raise ValueError(
            f"lyap_horizon must be at most {MAX_POINTS * dt:g} s at an RK4 step of {dt:g} s "
            f"(got {lyap_horizon!r}: about {h / dt:.3g} steps, more than the cap of {MAX_POINTS:,}, "
            f"sam.core.params.MAX_POINTS); allowed range: (0, {MAX_POINTS * dt:g}]"
        )
    return h


def _undetermined_reason(traj, unbounded, chaotic, lam_t, d_ret, periodic) -> str:
    """Why the trajectory's motion cannot be decided from its data (``""`` if it can)."""
    if unbounded or chaotic:
        return ""
    if traj.status != "completed":
        return (
            f"the run stopped ({traj.status}) at t = {float(traj.t_end):.6g} s, before its t_max: "
            f"no closest return and no regular motion can be measured past the threshold"
        )
    if not lam_t >= LYAP_MIN_TIME:
        return (
            f"the Lyapunov run reached the threshold at t = {lam_t:.6g} s, before LYAP_MIN_TIME = "
            f"{LYAP_MIN_TIME:g} s: regular and chaotic cannot be told apart"
        )
    if len(traj.t) < 2:
        return (
            f"the run has {len(traj.t)} grid point (t_max = {traj.config.t_max:g} s at dt = "
            f"{traj.config.dt:g} s): there is no orbit to measure a return on"
        )
    if not math.isfinite(d_ret):
        moved = any(np.ptp(a) > 0 for a in (traj.r, traj.rdot, traj.theta, traj.thetadot))
        what = (
            "the state did not change over the run: the initial state is an equilibrium"
            if not moved
            else "the orbit never left the neighbourhood of its initial state"
        )
        return f"{what}, so no return to it can be measured (return distance undefined)"
    if not periodic and traj.config.t_max < RETURN_MIN_TIME:
        return (
            f"no return below PERIODIC_TOL = {PERIODIC_TOL:g} within t_max = {traj.config.t_max:g} s, "
            f"shorter than RETURN_MIN_TIME = {RETURN_MIN_TIME:g} s (a periodic orbit may not have come "
            f"back yet); integrate at least {RETURN_MIN_TIME:g} s"
        )
    return ""


def classify(traj, *, lyap_horizon=LYAP_HORIZON, model=None) -> Classification:
    """Classify a :class:`sam.Trajectory` (see the module docstring), or a run of another model of
    :data:`sam.core.models.MU_MODELS` (the damped SAM's :class:`sam.core.damped.DampedTrajectory`).

    ``model`` (a name or a :class:`sam.core.models.Model`) is the model whose RK4 the Lyapunov run steps; by
    default the trajectory's own (:func:`sam.core.models.model_of`), so a SAM run is classified exactly as
    before models were a parameter.

    The Lyapunov exponent is computed from the trajectory's own initial
    state, parameters, step and threshold over ``lyap_horizon`` seconds
    (at least the trajectory's ``t_max``; :func:`check_lyap_horizon`: a
    bad value raises ``ValueError`` naming ``lyap_horizon`` before any work).
    A motion without the data for it is ``undetermined``, with the
    ``reason``.
    """
    from sam.core.models import extra_of, get_model, model_of

    the_model = model_of(traj) if model is None else get_model(model)
    horizon = check_lyap_horizon(lyap_horizon, traj.config.dt)
    r0 = traj.initial.r0
    r_min = float(np.min(traj.r))
    r_max = float(np.max(traj.r))
    bound = float(traj.energy_bound())
    size = max(r0, r_max) if traj.mu > 1 else r0
    singular = traj.status != "completed"
    if traj.mu > 1:
        bounded = r_max <= bound * (1 + BOUND_SLACK)
        unbounded = False
    else:
        unbounded = r_max > UNBOUNDED_FACTOR * r0 and _growing(traj)
        bounded = False if unbounded else None
    lam = lam_half = lam_t = math.nan
    lam_status = ""
    chaotic = False
    d_ret = t_ret = math.nan
    periodic = False
    if not unbounded:
        kw = dict(
            theta0=traj.initial.theta0,
            r0=r0,
            rdot0=traj.initial.rdot0,
            thetadot0=traj.initial.thetadot0,
            g=traj.g,
            dt=traj.config.dt,
            threshold=traj.config.threshold,
        )
        res = lyapunov(
            traj.mu,
            t_max=max(horizon, traj.config.t_max),
            model=the_model,
            extra=extra_of(the_model, traj.params),
            **kw,
        )
        lam_status, lam_t = res.status, res.t_reached
        lam, lam_half, chaotic = chaos_verdict(res)
    dissipating = the_model.dissipating(traj.params)
    if traj.status == "completed" and not unbounded:
        d_ret, t_ret = return_distance(traj)
        periodic = bool(not chaotic and not dissipating and math.isfinite(d_ret) and d_ret < PERIODIC_TOL)
    reason = _undetermined_reason(traj, unbounded, chaotic, lam_t, d_ret, periodic)
    if unbounded:
        motion = "escaping"
    elif chaotic:
        motion = "chaotic"
    elif dissipating and traj.status == "completed":
        motion, reason = "damped", ""
    elif reason:
        motion = "undetermined"
    else:
        motion = "periodic" if periodic else "quasiperiodic"
    return Classification(
        status=traj.status,
        t_end=float(traj.t_end),
        r_min=r_min,
        r_max=r_max,
        energy_bound=bound,
        size=float(size),
        singular=bool(singular),
        bounded=bounded,
        unbounded=bool(unbounded),
        lyapunov=lam,
        lyapunov_half=lam_half,
        lyapunov_status=lam_status,
        lyapunov_t=lam_t,
        chaotic=chaotic,
        return_distance=d_ret,
        return_time=t_ret,
        periodic=periodic,
        reason=reason,
        motion=motion,
    )


def energy_loss(traj) -> float:
    """The fraction of its energy a run lost, ``(E(0) - E(t_end)) / |E(0)|`` (the number a *damped* motion is
    told by); ``nan`` when ``E(0) = 0``. For a conservative model it is round-off
    (:meth:`sam.Trajectory.energy_drift` is the largest such change)."""
    e = traj.energy()
    return float((e[0] - e[-1]) / abs(e[0])) if len(e) and e[0] != 0 else math.nan
