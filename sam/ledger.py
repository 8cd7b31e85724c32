"""The claims ledger: every checkable claim, its check, the numbers, a verdict.

Each claim is a function that *computes* its numbers and decides its verdict
from them by a stated criterion (never typed in). :func:`build_ledger` runs
them all; :func:`write_ledger` writes ``book/generated/ledger.json``::

    {"claims": [{"id", "claim", "source", "check", "measured": {name: number},
                 "verdict", "evidence"}]}

``verdict`` is one of :data:`VERDICTS`; ``evidence`` is the name of the book
page (``book/generated/<evidence>``) that shows the computation. Numbers that
are undefined are written as ``null``.

The claims are items 1-10 of Wikipedia's claims in the project's physics
notes (ids ``wiki-1`` ... ``wiki-10``) and the seed paper's checkable
statements (ids ``paper-...``).
"""
from __future__ import annotations

import json
import math
import warnings
from dataclasses import asdict, dataclass, field
from pathlib import Path

import numpy as np

from . import model
from .catalogue import REPO_ROOT, load_catalogue
from .classify import CHAOS_THRESHOLD, LYAP_MIN_TIME, PERIODIC_TOL, SINGULAR_FRACTION, chaos_verdict, classify
from .collision import collision_peak, collision_return, invariant_drift
from .diagnostics import SURVEY, _integrate_to, lyapunov, section_survey
from .integrate import EquilibriumWarning, simulate
from .periodic import find_periodic_orbit, state_distance

__all__ = [
    "VERDICTS",
    "Claim",
    "LedgerContext",
    "build_ledger",
    "write_ledger",
    "ledger_dict",
    "verdict_from_counts",
    "lagrangian",
    "euler_lagrange_residual",
    "claimed_hamiltonian",
    "hamilton_residual",
    "CHAOTIC_EXAMPLE",
    "PERIODIC_CHECKS",
    "LEDGER_PATH",
    "WIKI_CLAIMS",
    "SECTION_MUS",
    "SURVEY_FILE",
    "survey_summary",
    "write_survey",
    "load_survey",
]

VERDICTS = ("reproduced", "partly", "not reproduced")
LEDGER_PATH = REPO_ROOT / "book" / "generated" / "ledger.json"

#: A chaotic orbit from rest found by a scan of the Lyapunov exponent
#: (mu, theta0 in degrees, integration time in s): used as the chaotic
#: example by the ledger and the Lyapunov chapter.
CHAOTIC_EXAMPLE = {"mu": 8.0, "theta0_deg": 170.0, "t_max": 200.0}

#: The paper's "periodic" figures and its "a nice one" (catalogue id or
#: (mu, theta0 in degrees)), checked with the periodic-orbit finder.
PERIODIC_CHECKS = (
    ("wiki-mu1.173", None),
    ("wiki-mu1.555", None),
    ("wiki-mu1.667", None),
    ("wiki-mu2.394", None),
    ("code-mu4.177", (4.177, -90.0)),
)

#: The mass ratios of the Poincare-section chaos check (claim wiki-10).
SECTION_MUS = (1.5, 2.0, 3.0, 6.0, 15.0)

#: Launch angles (degrees) of the collision-orbit checks (claims wiki-8, wiki-9).
COLLISION_ANGLES = (15.0, 30.0, 60.0, 90.0, 120.0, 150.0)

#: Wikipedia claims of the physics notes, items 1-10 (short wording).
WIKI_CLAIMS = {
    "wiki-1": "Two coupled second-order ODEs govern the motion; Lagrangian and Hamiltonian derivations agree.",
    "wiki-2": "Canonical momenta p_r = (M+m) r', p_theta = m r^2 theta' and H = p_r^2/(2(M+m)) + p_theta^2/(2 m r^2) + g r (M - m cos theta); four first-order Hamilton equations.",
    "wiki-3": "(rebuilt wording) theta = theta' = 0 reduces to the ordinary Atwood machine, which runs away unless M = m.",
    "wiki-4": "The SAM with M > m has motions that are terminating or non-terminating, periodic, quasiperiodic or chaotic, bounded or unbounded, singular or non-singular.",
    "wiki-5": "Non-singular orbits: the mass never reaches the pulley.",
    "wiki-6": "Periodic orbits exist; the simplest is the pendulum-like 'smile' (Type A); various loops are periodic too.",
    "wiki-7": "Singular orbits pass through r = 0; by time reversal they can be launched from the pivot.",
    "wiki-8": "Collision orbits at mu = 3 return symmetrically to the pivot (Type B: teardrop, heart, rabbit-ear).",
    "wiki-9": "(rebuilt wording) At a collision the string tension becomes infinite.",
    "wiki-10": "(rebuilt wording) The SAM is integrable at mu = 3 (Tufillaro's integral) and non-integrable otherwise.",
}
WIKI_SOURCE = "Wikipedia, 'Swinging Atwood's machine' (physics notes, Wikipedia's claims, item {n})"
PAPER_SOURCE = "Seed paper, {where}"


def verdict_from_counts(n_ok: int, n_total: int) -> str:
    """``reproduced`` if all ``n_total > 0`` checks pass, ``not reproduced`` if none, else ``partly``."""
    if n_total <= 0:
        raise ValueError(f"n_total must be > 0 (got {n_total!r})")
    if n_ok == n_total:
        return "reproduced"
    if n_ok == 0:
        return "not reproduced"
    return "partly"


@dataclass(frozen=True)
class Claim:
    """One ledger row (see the module docstring)."""

    id: str
    claim: str
    source: str
    check: str
    measured: dict
    verdict: str
    evidence: str

    def __post_init__(self):
        if self.verdict not in VERDICTS:
            raise ValueError(f"verdict must be one of {VERDICTS} (got {self.verdict!r})")
        for k, v in self.measured.items():
            if isinstance(v, bool) or not isinstance(v, (int, float)):
                raise ValueError(f"claim {self.id}: measured {k!r} must be a number (got {v!r})")


# ----------------------------------------------------------------------------
# numeric mechanics checks (independent of sam.model's formulas)
# ----------------------------------------------------------------------------
def lagrangian(y, mu, g):
    """The Lagrangian per unit swinging mass, as Wikipedia and the notes state it:
    ``L = 1/2 (1+mu) r'^2 + 1/2 r^2 theta'^2 - g r (mu - cos theta)``."""
    r, rd, th, thd = y
    return 0.5 * (1 + mu) * rd**2 + 0.5 * r**2 * thd**2 - g * r * (mu - math.cos(th))


def claimed_hamiltonian(q, p, mu, g):
    """The Hamiltonian per unit swinging mass as claimed,
    ``H = p_r^2/(2(1+mu)) + p_theta^2/(2 r^2) + g r (mu - cos theta)``, in ``(r, theta), (p_r, p_theta)``."""
    r, th = q
    pr, pt = p
    return pr**2 / (2 * (1 + mu)) + pt**2 / (2 * r**2) + g * r * (mu - math.cos(th))


def _shift(x, i, d):
    z = list(x)
    z[i] += d
    return z


def _partial(fun, x, i, h):
    """Fourth-order central difference of ``fun`` in argument ``i``."""
    return (8 * (fun(_shift(x, i, h)) - fun(_shift(x, i, -h))) - (fun(_shift(x, i, 2 * h)) - fun(_shift(x, i, -2 * h)))) / (12 * h)


def _along(fun, y, f, h):
    """Fourth-order derivative of ``fun`` along the velocity field ``f`` at ``y``."""
    return (8 * (fun(y + h * f) - fun(y - h * f)) - (fun(y + 2 * h * f) - fun(y - 2 * h * f))) / (12 * h)


def euler_lagrange_residual(states, mu, g, *, h=1e-3, flow=None):
    """Largest relative Euler-Lagrange residual of :func:`lagrangian` on the flow of ``sam``.

    At each state ``y`` with ``sam``'s velocity field ``f(y)`` (:func:`sam.model.accel`),
    ``d/dt dL/dq' - dL/dq`` is evaluated by fourth-order central differences:
    ``dL/dq'`` and ``dL/dq`` with step ``h`` in the argument, ``d/dt`` as the
    derivative along ``f`` (step ``h`` in time). ``flow`` (default
    :func:`sam.model.accel`) is the velocity field under test. Relative to
    ``|d/dt dL/dq'| + |dL/dq|``. Returns ``(residual_r, residual_theta)``.
    """
    flow = flow or model.accel
    L = lambda y: lagrangian(y, mu, g)
    worst = [0.0, 0.0]
    for y in np.asarray(states, dtype=float).T:
        f = np.array(flow(y[0], y[1], y[2], y[3], mu, g))
        for k, (iq, iv) in enumerate(((0, 1), (2, 3))):
            P = lambda z: _partial(L, z, iv, h)
            dP = _along(P, y, f, h)
            dq = _partial(L, y, iq, h)
            worst[k] = max(worst[k], abs(dP - dq) / (abs(dP) + abs(dq)))
    return tuple(worst)


def hamilton_residual(states, mu, g, *, h=1e-3, flow=None):
    """Check the claimed momenta and Hamiltonian against :func:`lagrangian` and ``sam``'s flow.

    Returns a dict of largest relative errors over the states:
    ``momenta`` (``dL/dq'`` by central differences against ``(1+mu) r'``,
    ``r^2 theta'``), ``legendre`` (``p q' - L`` against the claimed ``H``),
    ``hamilton`` (the four Hamilton equations of the claimed ``H``, by
    central differences, against ``sam``'s flow, ``p'`` as the derivative of
    the momenta along the flow). ``flow``: as in :func:`euler_lagrange_residual`.
    """
    flow = flow or model.accel
    L = lambda y: lagrangian(y, mu, g)
    mom = lambda y: ((1 + mu) * y[1], y[0] ** 2 * y[3])
    e_mom = e_leg = e_ham = 0.0
    for y in np.asarray(states, dtype=float).T:
        f = np.array(flow(y[0], y[1], y[2], y[3], mu, g))
        pr, pt = mom(y)
        p_num = (_partial(L, y, 1, h), _partial(L, y, 3, h))
        e_mom = max(e_mom, abs(p_num[0] - pr) / abs(pr or 1), abs(p_num[1] - pt) / abs(pt or 1))
        Hc = claimed_hamiltonian((y[0], y[2]), (pr, pt), mu, g)
        H_leg = pr * y[1] + pt * y[3] - L(y)
        e_leg = max(e_leg, abs(H_leg - Hc) / abs(Hc))
        z = [y[0], y[2], pr, pt]
        Hz = lambda v: claimed_hamiltonian((v[0], v[1]), (v[2], v[3]), mu, g)
        qdot = (_partial(Hz, z, 2, h), _partial(Hz, z, 3, h))
        pdot = (-_partial(Hz, z, 0, h), -_partial(Hz, z, 1, h))
        pdot_flow = (_along(lambda z: mom(z)[0], y, f, h), _along(lambda z: mom(z)[1], y, f, h))
        for a, b in ((qdot[0], f[0]), (qdot[1], f[2]), (pdot[0], pdot_flow[0]), (pdot[1], pdot_flow[1])):
            e_ham = max(e_ham, abs(a - b) / max(abs(a) + abs(b), 1e-300))
    return {"momenta": e_mom, "legendre": e_leg, "hamilton": e_ham}


# ----------------------------------------------------------------------------
# context: the computations several claims share
# ----------------------------------------------------------------------------
@dataclass
class LedgerContext:
    """Catalogue trajectories and their classifications, computed once."""

    entries: list = field(default_factory=list)
    trajs: dict = field(default_factory=dict)
    classes: dict = field(default_factory=dict)
    periodic: dict = field(default_factory=dict)
    outdir: object = None
    _survey: dict | None = None

    @classmethod
    def build(cls, catalogue=None, outdir=None):
        """Simulate and classify every catalogue entry.

        ``outdir``: where the Poincare chapter wrote :data:`SURVEY_FILE`
        (read if present and made with the current :data:`sam.diagnostics.SURVEY`
        settings; otherwise the survey is computed here).
        """
        ctx = cls(entries=list(catalogue if catalogue is not None else load_catalogue()), outdir=outdir)
        for e in ctx.entries:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore", EquilibriumWarning)
                t = e.simulate()
            ctx.trajs[e.id] = t
            ctx.classes[e.id] = classify(t)
        return ctx

    def survey(self) -> dict:
        """The Poincare-section survey summary (:func:`survey_summary`)."""
        if self._survey is None:
            self._survey = load_survey(self.outdir) if self.outdir is not None else None
            if self._survey is None:
                self._survey = survey_summary([section_survey(mu) for mu in SECTION_MUS])
        return self._survey

    def group(self, gid):
        return [e for e in self.entries if e.group == gid]

    def periodic_orbit(self, key, spec):
        """Finder result for one of :data:`PERIODIC_CHECKS` (cached)."""
        if key not in self.periodic:
            if spec is None:
                e = next(x for x in self.entries if x.id == key)
                mu, th = e.mu, math.radians(e.theta0)
                traj = self.trajs[key]
            else:
                mu, th = spec[0], math.radians(spec[1])
                traj = simulate(mu, theta0=th, t_max=80.0)
            d, t_ret = _closest_return(traj)
            max_period = min(1.1 * t_ret, 40.0) if math.isfinite(t_ret) else 40.0
            self.periodic[key] = (mu, th, d, t_ret, find_periodic_orbit(mu, theta0=th, max_period=max_period))
        return self.periodic[key]


SURVEY_FILE = "poincare.json"


def survey_summary(sections) -> dict:
    """Per section: ``mu``, orbits, chaotic orbits (:func:`sam.classify.chaos_verdict`),
    crossings, largest energy error and the largest exponent among regular orbits."""
    rows = []
    for sec in sections:
        verdicts = [chaos_verdict(res) for res in sec.lyapunov]
        regular = [v[0] for v, st in zip(verdicts, sec.status) if not v[2] and st == "completed" and math.isfinite(v[0])]
        rows.append({
            "mu": float(sec.mu),
            "energy": float(sec.energy),
            "n_orbits": len(sec.lyapunov),
            "n_chaotic": int(sum(v[2] for v in verdicts)),
            "n_points": int(sec.n_points),
            "energy_error": float(sec.energy_error),
            "largest_regular_exponent": float(max(regular)) if regular else None,
            "largest_exponent": float(max((v[0] for v in verdicts if math.isfinite(v[0])), default=math.nan)),
        })
    return {"survey": dict(SURVEY), "sections": rows}


def write_survey(sections, outdir=".") -> Path:
    """Write :func:`survey_summary` to ``<outdir>/poincare.json`` (the Poincare chapter does)."""
    path = Path(outdir) / SURVEY_FILE
    path.write_text(json.dumps(survey_summary(sections), indent=1) + "\n", encoding="utf-8")
    return path


def load_survey(outdir):
    """The survey summary written by the Poincare chapter, or ``None`` if absent or stale."""
    path = Path(outdir) / SURVEY_FILE
    if not path.exists():
        return None
    data = json.loads(path.read_text(encoding="utf-8"))
    mus = tuple(row["mu"] for row in data.get("sections", []))
    if data.get("survey") != dict(SURVEY) or mus != tuple(float(m) for m in SECTION_MUS):
        return None
    return data


def _closest_return(traj):
    from .diagnostics import return_distance

    return return_distance(traj)


# ----------------------------------------------------------------------------
# the claims
# ----------------------------------------------------------------------------
def _mech_states(ctx):
    """States along a computed orbit (gallery mu = 2, every 400th point)."""
    e = next(x for x in ctx.entries if x.id == "gallery-mu2")
    return ctx.trajs[e.id].state[:, ::400], e.mu, e.g


def claim_equations(ctx, cid, claim, source):
    states, mu, g = _mech_states(ctx)
    res_r, res_th = euler_lagrange_residual(states, mu, g)
    tol = 1e-6
    n_ok = int(res_r < tol) + int(res_th < tol)
    return Claim(
        cid, claim, source,
        f"Euler-Lagrange residual of the stated Lagrangian on sam's equations of motion (fourth-order central differences, "
        f"{states.shape[1]} states along the mu = {mu:g} gallery orbit), each equation below {tol:g} relative; "
        "the symbolic derivation is in the derivation appendix.",
        {"residual_r": res_r, "residual_theta": res_th, "tolerance": tol},
        verdict_from_counts(n_ok, 2),
        "derivation" if (REPO_ROOT / "notebooks" / "derivation.ipynb").exists() else "ledger",
    )


def claim_hamiltonian(ctx, cid, claim, source):
    states, mu, g = _mech_states(ctx)
    err = hamilton_residual(states, mu, g)
    tol = 1e-6
    n_ok = sum(int(v < tol) for v in err.values())
    return Claim(
        cid, claim, source,
        "Momenta dL/dq' by fourth-order central differences against the stated ones; the Legendre transform p q' - L against the "
        "stated H; the four Hamilton equations of the stated H (central differences) against sam's flow; each "
        f"below {tol:g} relative.",
        {"momenta_error": err["momenta"], "legendre_error": err["legendre"], "hamilton_error": err["hamilton"],
         "tolerance": tol},
        verdict_from_counts(n_ok, 3),
        "derivation" if (REPO_ROOT / "notebooks" / "derivation.ipynb").exists() else "ledger",
    )


def claim_atwood(ctx, cid, claim, source):
    g, r0, t_max = 9.8, 1.0, 0.2
    measured = {}
    ok = 0
    for mu in (0.5, 1.0, 2.0):
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", EquilibriumWarning)
            tr = simulate(mu, theta0=0.0, r0=r0, t_max=t_max, threshold=0.0)
        a_closed = -g * (mu - 1) / (mu + 1)
        a_meas = 2 * (tr.r[-1] - r0) / tr.t[-1] ** 2
        key = f"mu{mu:g}"
        measured[f"accel_{key}"] = float(a_meas)
        measured[f"accel_closed_{key}"] = float(a_closed)
        err = abs(a_meas - a_closed) if mu == 1.0 else abs(a_meas - a_closed) / abs(a_closed)
        measured[f"error_{key}"] = float(err)
        theta_max = float(np.max(np.abs(tr.theta)))
        ok += int(err < 1e-9 and theta_max == 0.0)
    return Claim(
        cid, claim, source,
        "From theta = theta' = 0 at rest, the measured constant acceleration 2 (r(t) - r0)/t^2 over 0.2 s against "
        "the plain Atwood value -g (mu - 1)/(mu + 1) for mu = 0.5, 1, 2 (agreement below 1e-9, relative for mu != 1; "
        "theta stays exactly 0): zero only at mu = 1, so the machine runs away unless M = m.",
        measured, verdict_from_counts(ok, 3), "ledger",
    )


def _types_found(classes):
    return {
        "singular": sum(c.singular for c in classes),
        "nonsingular": sum(not c.singular for c in classes),
        "bounded": sum(c.bounded is True for c in classes),
        "unbounded": sum(c.unbounded for c in classes),
        "periodic": sum(c.motion == "periodic" for c in classes),
        "quasiperiodic": sum(c.motion == "quasiperiodic" for c in classes),
        "chaotic": sum(c.chaotic for c in classes),
    }


def _chaotic_example():
    ex = CHAOTIC_EXAMPLE
    return lyapunov(ex["mu"], theta0=math.radians(ex["theta0_deg"]), t_max=ex["t_max"])


def claim_motion_types(ctx, cid, claim, source):
    classes = [ctx.classes[e.id] for e in ctx.entries if e.mu > 1]
    found = _types_found(classes)
    lam, _, chaotic = chaos_verdict(_chaotic_example())
    found["chaotic"] += int(chaotic)
    n_ok = sum(int(v > 0) for v in found.values())
    measured = {f"n_{k}": int(v) for k, v in found.items()}
    measured["chaotic_example_lyapunov"] = lam
    return Claim(
        cid, claim, source,
        f"Classify every catalogue orbit with mu > 1 (plus the chaotic example mu = {CHAOTIC_EXAMPLE['mu']:g} from rest "
        f"at {CHAOTIC_EXAMPLE['theta0_deg']:g} deg) by the analysis criteria and count each kind; the claim holds for "
        "the kinds found at least once (terminating = singular). For mu > 1 energy bounds r, so no unbounded orbit can exist.",
        measured, verdict_from_counts(n_ok, len(found)), "analysis",
    )


def claim_nonsingular(ctx, cid, claim, source):
    ns = [(e.id, ctx.classes[e.id]) for e in ctx.entries if not ctx.classes[e.id].singular]
    ratio = min(c.r_min / c.size for _, c in ns) if ns else math.nan
    ok = int(len(ns) > 0 and ratio >= SINGULAR_FRACTION)
    return Claim(
        cid, claim, source,
        f"Count the catalogue orbits classified non-singular (r_min at least {SINGULAR_FRACTION:g} of the orbit's size "
        "through the whole run) and report the smallest r_min/size among them. 'Complex harmonic motion' is not a "
        "checkable statement.",
        {"n_nonsingular": len(ns), "smallest_rmin_over_size": ratio},
        verdict_from_counts(ok, 1), "analysis",
    )


def claim_periodic(ctx, cid, claim, source):
    # the smile: a small-amplitude pendulum-like orbit near mu = 1 + theta0^2/4
    th = math.radians(20.0)
    smile = find_periodic_orbit(1 + th**2 / 4, theta0=th, max_period=3.0, half_width=0.005)
    measured = {
        "smile_mu": smile.mu, "smile_period": smile.period, "smile_turning_points": smile.turning_points,
        "smile_return_residual": smile.return_residual,
    }
    tol = 1e-6
    ok = int(smile.found and smile.turning_points == 2 and smile.return_residual < tol)
    n_loops = 0
    for key, spec in PERIODIC_CHECKS[:4]:
        mu, _, _, _, p = ctx.periodic_orbit(key, spec)
        n_loops += int(p.found and p.turning_points > 2 and p.return_residual < tol)
    measured["n_loop_orbits"] = n_loops
    return Claim(
        cid, claim, source,
        "Periodic-orbit finder: a smile from rest at 20 deg (exactly 2 angular turning points per period) and the "
        "orbits with loops (more than 2 turning points) near the paper's four periodic-looking figures, each "
        f"re-integrated for one period back to its start within {tol:g}.",
        measured, verdict_from_counts(ok + n_loops, 5), "analysis",
    )


def claim_singular_reversal(ctx, cid, claim, source):
    e = next(x for x in ctx.entries if x.id == "paper-mu10")
    t = ctx.trajs[e.id]
    # forward to the threshold and back, at a tenth of the figure's step
    dt = e.dt / 10
    y = _integrate_to(e.r0, e.rdot0, math.radians(e.theta0), math.radians(e.thetadot0), e.mu, e.g, dt, t.t_end)
    back = _integrate_to(y[0], -y[1], y[2], -y[3], e.mu, e.g, dt, t.t_end)
    d = state_distance((back[0], -back[1], back[2], -back[3]), t.initial.as_tuple(), e.r0, e.g)
    n_sing = sum(ctx.classes[x.id].singular for x in ctx.entries)
    n_pivot = sum(ctx.classes[x.id].singular for x in ctx.group("pivot"))
    tol = 1e-6
    ok = int(d < tol) + int(n_pivot == len(ctx.group("pivot")) and n_pivot > 0)
    return Claim(
        cid, claim, source,
        f"Integrate the singular orbit mu = {e.mu:g} from rest to the threshold r = {e.threshold:g} r0, reverse the "
        f"velocities and integrate back (RK4, dt = {dt:g} s): it must return to its start within {tol:g}; and every "
        "orbit launched from the pivot (catalogue group 'pivot') is classified singular.",
        {"reversal_distance": d, "t_threshold": float(t.t_end), "n_singular_catalogue": int(n_sing),
         "n_pivot_singular": int(n_pivot), "n_pivot": len(ctx.group("pivot"))},
        verdict_from_counts(ok, 2), "paper-mu10",
    )


def _pivot_launch(ctx):
    e = next(x for x in ctx.entries if x.id == "pivot-mu3-teardrop")
    return dict(speed=e.rdot0, eps=e.r0, dt=e.dt, threshold=e.threshold, g=e.g)


def claim_collision_symmetric(ctx, cid, claim, source):
    kw = _pivot_launch(ctx)
    asym, asym_half, times = [], [], []
    for a in COLLISION_ANGLES:
        c = collision_return(math.radians(a), mu=3.0, **kw)
        c2 = collision_return(math.radians(a), mu=3.0, **{**kw, "eps": kw["eps"] / 2})
        asym.append(abs(c.asymmetry) if c.returned else math.inf)
        asym_half.append(abs(c2.asymmetry) if c2.returned else math.inf)
        times.append(c.return_time * kw["g"] / kw["speed"])
    ratios = [b / a if a > 0 else math.nan for a, b in zip(asym, asym_half)]
    # symmetric in the limit eps -> 0: the asymmetry is small and halves with eps
    ok = sum(int(a < 0.05 and 0.35 < q < 0.65) for a, q in zip(asym, ratios))
    return Claim(
        cid, claim, source,
        f"Launch at mu = 3 from r = eps = {kw['eps']:g} m outward at {kw['speed']:g} m/s at {len(COLLISION_ANGLES)} "
        "angles (15-150 deg); the return angle must be minus the launch angle: |asymmetry| below 0.05 rad, and "
        "halving eps must halve it (ratio 0.35-0.65), i.e. exactly symmetric as eps -> 0.",
        {"max_asymmetry_deg": math.degrees(max(asym)), "max_asymmetry_half_eps_deg": math.degrees(max(asym_half)),
         "min_halving_ratio": min(ratios), "max_halving_ratio": max(ratios),
         "return_time_g_over_v_min": min(times), "return_time_g_over_v_max": max(times)},
        verdict_from_counts(ok, len(COLLISION_ANGLES)), "collisions",
    )


def claim_tension(ctx, cid, claim, source):
    kw = _pivot_launch(ctx)
    eps = [kw["eps"] * f for f in (4.0, 2.0, 1.0, 0.5)]
    peaks = [collision_peak(math.radians(30.0), speed=kw["speed"], eps=e, g=kw["g"]).tension_peak for e in eps]
    slope = float(np.polyfit(np.log(eps), np.log(peaks), 1)[0])
    monotone = all(b > a for a, b in zip(peaks, peaks[1:]))
    ok = int(monotone and slope < -1.0)
    return Claim(
        cid, claim, source,
        "Follow mu = 3 launches (30 deg) from r = eps through the near-collision on return (DOP853, closest approach by "
        "an event) for eps = 4, 2, 1, 0.5 x the catalogue's launch radius: the peak string tension must grow "
        "monotonically as eps shrinks, faster than 1/eps (log-log slope below -1), so it is unbounded at the collision.",
        {"tension_peak_largest_eps": peaks[0], "tension_peak_smallest_eps": peaks[-1], "loglog_slope": slope},
        verdict_from_counts(ok, 1), "collisions",
    )


def claim_integrable(ctx, cid, claim, source):
    d3 = invariant_drift(3.0, theta0=math.pi / 2)
    others = [invariant_drift(mu, theta0=math.pi / 2) for mu in (2.0, 4.0)]
    rate_err = max(abs(d.measured_rate - d.closed_form_rate) / abs(d.closed_form_rate) for d in others)
    survey = ctx.survey()
    n_chaotic = {row["mu"]: row["n_chaotic"] for row in survey["sections"]}
    n_orbits = {row["mu"]: row["n_orbits"] for row in survey["sections"]}
    ok = int(d3.max_relative_change < 1e-6) + int(rate_err < 1e-4) + int(n_chaotic[3.0] == 0)
    ok += sum(int(n_chaotic[mu] > 0) for mu in SECTION_MUS if mu != 3.0)
    measured = {"invariant_change_mu3": d3.max_relative_change, "rate_vs_closed_form_error": rate_err}
    measured.update({f"n_chaotic_mu{mu:g}": int(n) for mu, n in n_chaotic.items()})
    return Claim(
        cid, claim, source,
        "Tufillaro's invariant on the mu = 3 orbit from rest at 90 deg must stay constant (relative change below 1e-6); "
        f"at mu = 2 and 4 its change must match the closed-form rate (below 1e-4); among the {n_orbits[3.0]} orbits of the "
        "Poincare-section survey (one energy) "
        f"for each mu in {', '.join(f'{m:g}' for m in SECTION_MUS)}, none may be chaotic at mu = 3 and at least "
        f"one must be chaotic (Lyapunov exponent over {SURVEY['t_max']:g} s above {CHAOS_THRESHOLD:g} 1/s) at every other mu.",
        measured, verdict_from_counts(ok, 3 + len(SECTION_MUS) - 1), "poincare",
    )


# --- the paper's statements ---------------------------------------------------
def claim_paper_types(ctx, cid, claim, source):
    classes = [ctx.classes[e.id] for e in ctx.entries if e.group in ("wikipedia-comparison", "paper-own")]
    found = _types_found(classes)
    kinds = ("nonsingular", "singular", "bounded", "unbounded", "periodic", "chaotic")
    n_ok = sum(int(found[k] > 0) for k in kinds)
    return Claim(
        cid, claim, source,
        "Classify the paper's twelve figures by the analysis criteria and count each of the six kinds claimed; the claim "
        "holds for the kinds found at least once.",
        {f"n_{k}": int(found[k]) for k in kinds}, verdict_from_counts(n_ok, len(kinds)), "analysis",
    )


def claim_first_set(ctx, cid, claim, source):
    es = ctx.group("wikipedia-comparison")
    cs = [ctx.classes[e.id] for e in es]
    ok = sum(int((not c.singular) and c.bounded is True and c.motion == "periodic") for c in cs)
    return Claim(
        cid, claim, source,
        "Each of the six comparison figures must be non-singular, bounded (r_max within the energy bound) and periodic "
        f"(closest return to the initial state below {PERIODIC_TOL:g}) by the analysis criteria.",
        {"n_figures": len(cs), "n_nonsingular": sum(not c.singular for c in cs),
         "n_bounded": sum(c.bounded is True for c in cs), "n_periodic": sum(c.motion == "periodic" for c in cs),
         "largest_return_distance": max(c.return_distance for c in cs)},
        verdict_from_counts(ok, len(cs)), "analysis",
    )


def claim_radius(ctx, cid, claim, source):
    tol = 1e-3
    es = [e for e in ctx.entries if e.group in ("wikipedia-comparison", "paper-own")
          and ctx.classes[e.id].bounded is True and not ctx.classes[e.id].singular]
    ratios = {e.id: ctx.classes[e.id].r_max / e.r0 for e in es}
    ok = sum(int(v <= 1 + tol) for v in ratios.values())
    worst = max(ratios, key=ratios.get)
    return Claim(
        cid, claim, source,
        f"For every bounded, non-singular figure of the paper, r_max/r0 must not exceed 1 (+{tol:g} for plotting "
        "resolution).",
        {"n_bounded_figures": len(ratios), "n_within_one": ok, "largest_rmax_over_r0": ratios[worst],
         "energy_bound_of_largest": ctx.classes[worst].energy_bound / next(e.r0 for e in es if e.id == worst)},
        verdict_from_counts(ok, len(ratios)), worst,
    )


def _latter_set(ctx):
    return [e for e in ctx.group("paper-own") if e.id != "paper-mu0.9"]


def claim_latter_singular(ctx, cid, claim, source):
    es = _latter_set(ctx)
    cs = [ctx.classes[e.id] for e in es]
    ok = sum(int(c.singular) for c in cs)
    return Claim(
        cid, claim, source,
        "Read as the paper's own figures before the last (mu = 10, 25, 8.3, 8.6, 8.9): each must be singular (stopped "
        f"at the threshold, or r_min below {SINGULAR_FRACTION:g} of the orbit's size).",
        {"n_figures": len(cs), "n_singular": ok, "n_stopped_at_threshold": sum(c.status == "singular" for c in cs),
         "largest_rmin_over_r0": max(c.r_min / e.r0 for c, e in zip(cs, es))},
        verdict_from_counts(ok, len(cs)), "analysis",
    )


def claim_chaotic(ctx, cid, claim, source):
    es = ctx.group("paper-own")
    cs = [ctx.classes[e.id] for e in es]
    n = sum(int(c.chaotic) for c in cs)
    lams = [c.lyapunov for c in cs if math.isfinite(c.lyapunov) and c.lyapunov_t >= LYAP_MIN_TIME]
    return Claim(
        cid, claim, source,
        f"At least one of the paper's own figures must be chaotic: Lyapunov exponent above {CHAOS_THRESHOLD:g} 1/s and "
        "not decaying, measured over at least 20 s before the orbit reaches the threshold.",
        {"n_figures": len(cs), "n_chaotic": n, "n_usable_exponent": len(lams),
         "largest_lyapunov": max(lams) if lams else math.nan},
        verdict_from_counts(int(n > 0), 1), "analysis",
    )


def claim_last_unbounded(ctx, cid, claim, source):
    c = ctx.classes["paper-mu0.9"]
    e = next(x for x in ctx.entries if x.id == "paper-mu0.9")
    return Claim(
        cid, claim, source,
        "The last figure (mu = 0.9 < 1) must be unbounded: r_max above 10 r0 and r still growing over the last tenth "
        "of the run.",
        {"mu": e.mu, "rmax_over_r0": c.r_max / e.r0, "t_max": e.t_max},
        verdict_from_counts(int(c.unbounded), 1), "paper-mu0.9",
    )


def claim_images(ctx, cid, claim, source):
    es = ctx.group("wikipedia-comparison")
    tol = 0.01
    ok, worst = 0, 0.0
    for e in es:
        t = ctx.trajs[e.id]
        fine = simulate(e.mu, **{**e.simulate_kwargs(), "dt": e.dt / 10})
        n = min(len(t.t), (len(fine.t) + 9) // 10)
        dr = np.max(np.abs(t.r[:n] - fine.r[::10][:n])) / e.r0
        dth = np.max(np.abs(t.theta[:n] - fine.theta[::10][:n]))
        err = max(float(dr), float(dth))
        worst = max(worst, err)
        ok += int(err < tol and t.status == fine.status)
    return Claim(
        cid, claim, source,
        "Wikipedia's images cannot be compared pixel by pixel offline; what computation can check is that each of the "
        "paper's six comparison curves is the converged solution for its stated parameters: the paper's RK4 at dt and "
        f"at dt/10 agree to {tol:g} (r/r0 and theta in rad) over the whole t_max.",
        {"n_figures": len(es), "n_converged": ok, "largest_difference": worst},
        verdict_from_counts(ok, len(es)), "analysis",
    )


def claim_paper_periodic(ctx, cid, claim, source, keys):
    measured = {}
    ok = 0
    for key, spec in keys:
        mu, _, d, t_ret, p = ctx.periodic_orbit(key, spec)
        tag = key.split("-")[-1]
        measured[f"{tag}_mu_star"] = p.mu
        measured[f"{tag}_period"] = p.period
        measured[f"{tag}_residual"] = p.return_residual
        within = p.found and abs(p.mu - mu) <= 5e-4 and p.return_residual < 1e-6
        ok += int(within)
    return Claim(
        cid, claim, source,
        "Periodic-orbit finder (root finding on mu, period capped at 1.1 x the figure's closest return): the exactly "
        "periodic orbit must lie within the rounding of the printed mu (|mu* - mu| <= 0.0005) and return to its start "
        "within 1e-6 after one period.",
        measured, verdict_from_counts(ok, len(keys)), "analysis",
    )


CLAIMS = [
    ("wiki-1", claim_equations, WIKI_CLAIMS["wiki-1"], WIKI_SOURCE.format(n=1)),
    ("wiki-2", claim_hamiltonian, WIKI_CLAIMS["wiki-2"], WIKI_SOURCE.format(n=2)),
    ("wiki-3", claim_atwood, WIKI_CLAIMS["wiki-3"], WIKI_SOURCE.format(n=3)),
    ("wiki-4", claim_motion_types, WIKI_CLAIMS["wiki-4"], WIKI_SOURCE.format(n=4)),
    ("wiki-5", claim_nonsingular, WIKI_CLAIMS["wiki-5"], WIKI_SOURCE.format(n=5)),
    ("wiki-6", claim_periodic, WIKI_CLAIMS["wiki-6"], WIKI_SOURCE.format(n=6)),
    ("wiki-7", claim_singular_reversal, WIKI_CLAIMS["wiki-7"], WIKI_SOURCE.format(n=7)),
    ("wiki-8", claim_collision_symmetric, WIKI_CLAIMS["wiki-8"], WIKI_SOURCE.format(n=8)),
    ("wiki-9", claim_tension, WIKI_CLAIMS["wiki-9"], WIKI_SOURCE.format(n=9)),
    ("wiki-10", claim_integrable, WIKI_CLAIMS["wiki-10"], WIKI_SOURCE.format(n=10)),
    ("paper-equations", claim_equations,
     "There are two coupled ordinary differential equations, eqs. (1)-(2), and the Wikipedia article was correct in "
     "their derivation.", PAPER_SOURCE.format(where="II. Methods, I. Equations of Motion")),
    ("paper-types", claim_paper_types,
     "Trajectories can be non-singular, singular, bounded, unbounded, periodic, and chaotic; our results validated "
     "these assertions.", PAPER_SOURCE.format(where="I.IV The Prime Directive and IV. Conclusions")),
    ("paper-first-set", claim_first_set,
     "The first set of comparison images exhibit non-singular, bounded and periodic motion.",
     PAPER_SOURCE.format(where="III. Analysis")),
    ("paper-radius", claim_radius,
     "For bounded cases we see that the radius is equal to or less than one radius unit.",
     PAPER_SOURCE.format(where="III. Analysis")),
    ("paper-latter-singular", claim_latter_singular,
     "The latter set of comparison images exhibit singular motion.", PAPER_SOURCE.format(where="III. Analysis")),
    ("paper-chaotic", claim_chaotic,
     "There appear to be some very chaotic trajectories, as evidenced by some of the images at the end.",
     PAPER_SOURCE.format(where="III. Analysis")),
    ("paper-last-unbounded", claim_last_unbounded,
     "The last image is unbounded as well.", PAPER_SOURCE.format(where="III. Analysis")),
    ("paper-images", claim_images,
     "The comparison images are almost exactly identical; we were able to fully reproduce all of these trajectories.",
     PAPER_SOURCE.format(where="III. Analysis and IV. Conclusions")),
    ("paper-periodic", lambda c, *a: claim_paper_periodic(c, *a, keys=PERIODIC_CHECKS[:4]),
     "The comparison images at mu = 1.173, 1.555, 1.667, 2.394 are periodic ('the periodicity is evident by the "
     "repetitive motion').", PAPER_SOURCE.format(where="III. Analysis")),
    ("paper-nice-4.177", lambda c, *a: claim_paper_periodic(c, *a, keys=PERIODIC_CHECKS[4:]),
     "mu = 4.177 (from rest at theta0 = -90 deg, the code's default) 'is a nice one', read as: a periodic orbit.",
     PAPER_SOURCE.format(where="Program 1, comment on mu")),
]


def build_ledger(ctx: LedgerContext | None = None, outdir=None) -> list[Claim]:
    """Run every claim's check; returns the claims in ledger order."""
    ctx = ctx or LedgerContext.build(outdir=outdir)
    return [fn(ctx, cid, text, src) for cid, fn, text, src in CLAIMS]


def _clean(v):
    if isinstance(v, (int, np.integer)) and not isinstance(v, bool):
        return int(v)
    v = float(v)
    return v if math.isfinite(v) else None


def ledger_dict(claims) -> dict:
    """The JSON-ready form ``{"claims": [...]}`` (``nan``/``inf`` as ``null``)."""
    out = []
    for c in claims:
        d = asdict(c)
        d["measured"] = {k: _clean(v) for k, v in c.measured.items()}
        out.append(d)
    return {"claims": out}


def write_ledger(claims, path=None) -> Path:
    """Write :func:`ledger_dict` to ``path`` (default ``book/generated/ledger.json``)."""
    path = Path(path or LEDGER_PATH)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(ledger_dict(claims), indent=1, allow_nan=False) + "\n", encoding="utf-8")
    return path
