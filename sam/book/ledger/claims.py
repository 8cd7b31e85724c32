"""The claims ledger: every claim, quoted, read, checked, and judged by a fixed rule.

The claims are data: ``book/claims.yml`` holds each claim's source, the
sentence (quoted, or the project's summary where no quotation is possible),
its readings with their reasons, the name of its check and its rule
(:data:`RULES`). This module holds the checks (:data:`CHECKS`), each of which
*computes* the cases of every reading, and the rules that turn cases into
verdicts (:func:`universal`, :func:`existential`, :func:`untestable`,
:func:`combine`): no verdict is typed in.

The verdicts (:data:`VERDICTS`), in the spirit of ReScience's [Re] / [not Re]:

* **reproduced**: what the claim says is what the computation finds;
* **refuted**: a counterexample (named, with its numbers and its page)
  contradicts a universal statement, or a theorem that the book checks
  excludes what an existential one asserts;
* **partly**: only for a conjunction of separable parts, some reproduced and
  some not; each part's own verdict is shown;
* **not testable by computation**: with the reason (no data to compare with,
  a statement over a continuum that no finite computation decides, a word
  that names no property, an existence claim whose finite search found none).

A claim's verdict is that of its first reading (the one its text supports
best); every other plausible reading is judged and shown too.

:func:`build_ledger` runs them all; :func:`write_ledger` writes
``book/generated/ledger.json``::

    {"sources": {key: citation}, "claims": [{"id", "source", "cite", "where", "wording", "claim",
      "rule", "check", "readings": [{"reading", "reason", "verdict",
      "parts": [{"statement", "rule", "criterion", "verdict", "counterexample", "reason",
                 "cases": [{"name", "ok", "detail", "evidence"}]}]}],
      "measured": {name: number}, "verdict", "evidence"}]}

``evidence`` names a book page (``book/generated/<evidence>``); undefined
numbers are written as ``null``. ``measured`` holds only numbers that round-off
cannot change (the drift gate compares them with its baseline to 1e-6, on any
machine): quantities at round-off level (residuals, reversal distances,
extrapolated zeros) or measured on a chaotic orbit past its predictability
horizon (its Lyapunov exponent, its r range) appear in the cases' text only.
"""
from __future__ import annotations

import json
import math
import warnings
from dataclasses import asdict, dataclass, field
from pathlib import Path

from types import SimpleNamespace

import numpy as np

from sam.book import yamlfile

from sam.core import atomicio
from sam.book.catalogue import REPO_ROOT, count_words, load_catalogue, with_role
from sam.analysis.classify import CHAOS_THRESHOLD, LYAP_MIN_TIME, PERIODIC_TOL, chaos_verdict, classify, within_radius
from sam.analysis.collision import collision_peak, invariant_drift
from sam.analysis.diagnostics import integrate_to, lyapunov, section_survey
from sam.core.integrate import EquilibriumWarning, simulate
from sam.analysis.periodic import find_periodic_orbit, state_distance
from sam.analysis.residuals import claimed_hamiltonian, euler_lagrange_residual, hamilton_residual, lagrangian
from sam.book.chapters.periodic_orbits import SCAN_FILE
from sam.book.chapters.collisions import COLLISION_ANGLES
from sam.book.chapters.lyapunov import CHAOTIC_EXAMPLE
from sam.book.chapters.poincare import SECTION_MUS, SURVEY_FILE, load_survey, survey_summary, write_survey
from sam.analysis import robustness as RB
from sam.analysis.vocabulary import PERIOD_CAP, PRINTED_ROUNDING, launched_from_pivot
from sam.book.pages.report import fmt

__all__ = [
    "VERDICTS",
    "REPRODUCED",
    "REFUTED",
    "PARTLY",
    "UNTESTABLE",
    "REPRODUCED_TESTABLE",
    "REFUTED_TESTABLE",
    "RULES",
    "Case",
    "Part",
    "Reading",
    "Claim",
    "LedgerContext",
    "universal",
    "existential",
    "untestable",
    "combine",
    "load_claims",
    "build_ledger",
    "write_ledger",
    "ledger_dict",
    "lagrangian",
    "euler_lagrange_residual",
    "claimed_hamiltonian",
    "hamilton_residual",
    "CHAOTIC_EXAMPLE",
    "LEDGER_FILE",
    "LEDGER_PATH",
    "CLAIMS_PATH",
    "CHECKS",
    "SECTION_MUS",
    "SURVEY_FILE",
    "BRAKE_SCAN",
    "brake_rows",
    "load_brake_orbits",
    "survey_summary",
    "write_survey",
    "load_survey",
    "MU_ROUNDING",
    "PERIOD_CAP",
]

REPRODUCED, REFUTED, PARTLY, UNTESTABLE = (
    "reproduced", "refuted", "partly", "not testable by computation")
#: A conjunction whose testable parts all agree and whose other parts are not testable: said as such, not as
#: "partly" (which would make an untestable part read as partly false).
REPRODUCED_TESTABLE, REFUTED_TESTABLE = "reproduced where testable", "refuted where testable"
VERDICTS = (REPRODUCED, REFUTED, PARTLY, REPRODUCED_TESTABLE, REFUTED_TESTABLE, UNTESTABLE)
RULES = ("universal", "existential", "conjunction", "untestable")
#: The ledger's file name in a build's output directory (read by the conclusions and the drift gate).
LEDGER_FILE = "ledger.json"
LEDGER_PATH = REPO_ROOT / "book" / "generated" / LEDGER_FILE
CLAIMS_PATH = REPO_ROOT / "book" / "claims.yml"
#: The declared schema of ``book/claims.yml`` (JSON Schema 2020-12), applied by :func:`load_claims`; its figure
#: selectors name the roles of the catalogue's schema (:data:`sam.book.catalogue.SCHEMA_PATH`).
CLAIMS_SCHEMA_PATH = Path(__file__).resolve().parent.parent / "claims.schema.json"

#: The captions print mu with three decimals: a printed value stands for any
#: mu within half a unit of its last digit.
MU_ROUNDING = PRINTED_ROUNDING
#: The two questions a reading of an outcome claim judges (``question:`` in claims.yml):
#: the paper's program (its RK4 at its step) or the orbit (the converged answer, sam.analysis.robustness).
QUESTIONS = {"program": RB.PROGRAM, "orbit": RB.ORBIT}
#: Tolerances, each with its reason.
TOL_RESIDUAL = 1e-6          # relative residual of an exact identity evaluated by 4th-order differences
TOL_RETURN = 1e-6            # dimensionless distance of a re-integrated orbit from its start
TOL_SYMMETRY = 1e-3          # rad: return angle + launch angle, extrapolated to a launch from r = 0
TOL_LAW = 5e-4               # T g / v against 4: four significant digits
TOL_PUJOL = 5e-6
#: The reversal check integrates at the figure's step divided by this, so that
#: the RK4 truncation error (amplified by the orbit's instability) stays far
#: below TOL_RETURN and the check measures reversibility, not the step.
REVERSAL_REFINE = 100             # the published launch radius has five decimals (m), which sets the energy


# ----------------------------------------------------------------------------
# the rules: from computed cases to a verdict
# ----------------------------------------------------------------------------
@dataclass(frozen=True)
class Case:
    """One computed case of a statement: a figure, a launch angle, a state set.

    ``detail`` gives the case's numbers in words; ``evidence`` is the book
    page that shows it.
    """

    name: str
    ok: bool
    detail: str
    evidence: str = "ledger"

    def __post_init__(self):
        if not isinstance(self.ok, (bool, np.bool_)):
            raise ValueError(f"case {self.name!r}: ok must be a bool (got {self.ok!r})")
        object.__setattr__(self, "ok", bool(self.ok))


@dataclass(frozen=True)
class Part:
    """One separable statement of a reading, its criterion, cases and verdict."""

    statement: str
    rule: str
    criterion: str
    verdict: str
    cases: tuple = ()
    counterexample: str = ""
    reason: str = ""

    def __post_init__(self):
        if self.verdict not in VERDICTS:
            raise ValueError(f"verdict must be one of {VERDICTS} (got {self.verdict!r})")
        if self.rule not in RULES:
            raise ValueError(f"rule must be one of {RULES} (got {self.rule!r})")


def _describe(case: Case) -> str:
    return f"{case.name}: {case.detail} (page: {case.evidence})"


def universal(statement: str, criterion: str, cases) -> Part:
    """"Every case satisfies the criterion": reproduced if all do, refuted by the first that does not.

    Raises ``ValueError`` for an empty list (a universal statement over no
    case is not a check).
    """
    cases = tuple(cases)
    if not cases:
        raise ValueError(f"universal statement {statement!r} has no case to check")
    bad = [c for c in cases if not c.ok]
    if bad:
        head = f"{len(bad)} of {len(cases)} cases fail: " if len(bad) > 1 else ""
        return Part(statement, "universal", criterion, REFUTED, cases, head + "; ".join(_describe(c) for c in bad))
    return Part(statement, "universal", criterion, REPRODUCED, cases)


def existential(statement: str, criterion: str, cases, *, excluded_by: str = "") -> Part:
    """"Some case satisfies the criterion".

    Reproduced if a case does. If none does: refuted when ``excluded_by``
    names a result the book checks that rules every instance out (e.g. the
    energy bound); otherwise not testable by computation, because a finite
    search that finds no instance does not show that none exists.
    """
    cases = tuple(cases)
    if any(c.ok for c in cases):
        return Part(statement, "existential", criterion, REPRODUCED, cases)
    if excluded_by:
        return Part(statement, "existential", criterion, REFUTED, cases, excluded_by)
    return Part(statement, "existential", criterion, UNTESTABLE, cases,
                reason=f"none of the {len(cases)} cases searched is an instance; a finite search cannot show that "
                       "none exists")


def untestable(statement: str, reason: str, cases=()) -> Part:
    """A statement no computation of this book can decide (``reason`` says why; ``cases`` are context)."""
    if not reason:
        raise ValueError("an untestable statement needs its reason")
    return Part(statement, "untestable", "", UNTESTABLE, tuple(cases), reason=reason)


def combine(verdicts) -> str:
    """The verdict of a conjunction from its parts' verdicts.

    All reproduced: reproduced; all refuted: refuted; all not testable: not
    testable by computation; reproduced and not testable parts only:
    reproduced where testable; refuted and not testable only: refuted where
    testable; any other mixture (a reproduced and a refuted part): partly.
    """
    verdicts = tuple(verdicts)
    if not verdicts:
        raise ValueError("a conjunction needs at least one part")
    for v in verdicts:
        if v not in VERDICTS:
            raise ValueError(f"verdict must be one of {VERDICTS} (got {v!r})")
    # a part that is itself a conjunction (a claim judged from other claims) counts as what it is made of
    made_of = {PARTLY: {REPRODUCED, REFUTED}, REPRODUCED_TESTABLE: {REPRODUCED, UNTESTABLE},
               REFUTED_TESTABLE: {REFUTED, UNTESTABLE}}
    kinds = set().union(*(made_of.get(v, {v}) for v in verdicts))
    if len(kinds) == 1:
        return kinds.pop()
    if kinds == {REPRODUCED, UNTESTABLE}:
        return REPRODUCED_TESTABLE
    if kinds == {REFUTED, UNTESTABLE}:
        return REFUTED_TESTABLE
    return PARTLY


@dataclass(frozen=True)
class Reading:
    """One reading of a claim, the reason the text gives for it, its parts and verdict."""

    reading: str
    reason: str
    parts: tuple
    verdict: str = ""
    question: str = ""

    def __post_init__(self):
        if self.question not in ("", *QUESTIONS.values()):
            raise ValueError(f"reading {self.reading!r}: question must be one of {tuple(QUESTIONS.values())} "
                             f"(got {self.question!r})")
        if not self.parts:
            raise ValueError(f"reading {self.reading!r} has no part")
        object.__setattr__(self, "verdict", combine(p.verdict for p in self.parts))


@dataclass(frozen=True)
class Claim:
    """One ledger row (see the module docstring)."""

    id: str
    source: str
    cite: str
    where: str
    wording: str
    claim: str
    rule: str
    check: str
    readings: tuple
    measured: dict
    evidence: str
    verdict: str = ""

    def __post_init__(self):
        if self.rule not in RULES:
            raise ValueError(f"claim {self.id}: rule must be one of {RULES} (got {self.rule!r})")
        if self.wording not in ("quotation", "summary"):
            raise ValueError(f"claim {self.id}: wording must be 'quotation' or 'summary' (got {self.wording!r})")
        if not self.readings:
            raise ValueError(f"claim {self.id}: no reading")
        for r in self.readings:
            kinds = {p.rule for p in r.parts}
            if self.rule == "conjunction":
                if len(r.parts) < 2:
                    raise ValueError(f"claim {self.id}: a conjunction needs at least two parts")
            elif len(r.parts) != 1 or kinds != {self.rule}:
                raise ValueError(f"claim {self.id}: rule {self.rule!r} needs exactly one {self.rule} part per reading")
        for k, v in self.measured.items():
            if isinstance(v, bool) or not isinstance(v, (int, float)):
                raise ValueError(f"claim {self.id}: measured {k!r} must be a number (got {v!r})")
        object.__setattr__(self, "verdict", self.readings[0].verdict)

    @property
    def counterexamples(self) -> list:
        """``(statement, counterexample)`` of every refuted part of the first reading."""
        return [(p.statement, p.counterexample) for p in self.readings[0].parts if p.verdict == REFUTED]


def load_claims(path=None) -> dict:
    """``book/claims.yml`` as ``{"sources": {...}, "claims": [...]}``, checked for the keys every claim needs."""
    path = Path(path or CLAIMS_PATH)
    data = yamlfile.read_yaml(path)  # within a size and alias budget
    if not isinstance(data, dict) or not isinstance(data.get("claims"), list) or not isinstance(data.get("sources"), dict):
        raise ValueError(f"{path}: needs 'sources:' (a mapping) and 'claims:' (a list)")
    need = ("id", "source", "where", "wording", "text", "readings", "check", "rule")
    seen = set()
    for i, c in enumerate(data["claims"]):
        if not isinstance(c, dict):  # a string or a list would fail below on c.get / c["id"]
            raise ValueError(f"{path}: claims[{i}] must be a mapping with keys {', '.join(need)} "
                             f"(got {c!r:.80}, a {type(c).__name__})")
        for k in ("id", "source", "check", "rule"):
            if k in c and not isinstance(c[k], str):
                raise ValueError(f"{path}: claims[{i}] ({c.get('id', '?')!s:.40}): {k} must be a text "
                                 f"(got {c[k]!r:.80}, a {type(c[k]).__name__})")
        missing = [k for k in need if k not in (c or {})]
        if missing:
            raise ValueError(f"{path}: claim {i} ({(c or {}).get('id', '?')}) lacks {', '.join(missing)}")
        if c["id"] in seen:
            raise ValueError(f"{path}: claim id {c['id']!r} appears twice")
        seen.add(c["id"])
        if c["source"] not in data["sources"]:
            raise ValueError(f"{path}: claim {c['id']}: source {c['source']!r} is not in 'sources:'")
        if c["check"] not in CHECKS:
            raise ValueError(f"{path}: claim {c['id']}: check {c['check']!r} is not one of {sorted(CHECKS)}")
        if c["rule"] not in RULES:
            raise ValueError(f"{path}: claim {c['id']}: rule {c['rule']!r} is not one of {RULES}")
        if not isinstance(c["readings"], list) or not all(isinstance(r, dict) and r.get("reading") and r.get("reason")
                                                          for r in c["readings"]):
            raise ValueError(f"{path}: claim {c['id']}: every reading needs 'reading' and 'reason'")
        for r in c["readings"]:
            if "question" in r and r["question"] not in QUESTIONS:
                raise ValueError(f"{path}: claim {c['id']}: question {r['question']!r} is not one of "
                                 f"{', '.join(QUESTIONS)}")
    validate_claims(data, path)
    return data


def validate_claims(data, path="claims.yml") -> None:
    """Check claims data against :data:`CLAIMS_SCHEMA_PATH`; ``ValueError``, one line naming the file, the claim
    (or source), the key, what was given and what is allowed, for the first problem in document order."""
    import jsonschema
    from referencing import Registry, Resource

    from sam.book.catalogue import SCHEMA_PATH

    figures = json.loads(SCHEMA_PATH.read_text(encoding="utf-8"))
    schema = json.loads(CLAIMS_SCHEMA_PATH.read_text(encoding="utf-8"))
    registry = Registry().with_resource(figures["$id"], Resource.from_contents(figures))
    validator = jsonschema.Draft202012Validator(schema, registry=registry)
    errors = sorted(validator.iter_errors(data), key=lambda e: [(0, x) if isinstance(x, int) else (1, str(x))
                                                                 for x in e.absolute_path])
    if errors:
        raise ValueError(f"{path}: {_claims_error(data, errors[0])}")


def _claims_error(data, err) -> str:
    p = list(err.absolute_path)
    where, rest = "top level", p
    if len(p) > 1 and p[0] == "claims" and isinstance(p[1], int):
        cid = data["claims"][p[1]].get("id") if isinstance(data["claims"][p[1]], dict) else None
        where, rest = (f"claim {cid!r} (claims[{p[1]}])" if isinstance(cid, str) else f"claims[{p[1]}]"), p[2:]
    elif len(p) > 1 and p[0] == "sources":
        where, rest = f"source {p[1]!r}", p[2:]
    if err.validator == "anyOf" and err.context:  # a role or a list of roles: say what the one given misses
        err = next((e for e in err.context if e.validator == "enum"), err.context[0])
    key = ".".join(str(x) for x in rest) or "the entry"
    schema = err.schema if isinstance(err.schema, dict) else {}
    if err.validator == "enum":
        allowed = "one of " + ", ".join(map(str, err.validator_value))
    elif err.validator == "additionalProperties":
        extra = sorted(set(err.instance) - set(schema.get("properties", {})))
        return f"{where}: {key}: unknown key {extra[0]!r}; allowed keys: {', '.join(schema.get('properties', {}))}"
    elif err.validator == "required":
        missing = [k for k in err.validator_value if k not in err.instance]
        return f"{where}: {key}: missing key {missing[0]!r}"
    else:
        allowed = schema.get("description") or err.message
    return f"{where}: {key}: got {err.instance!r:.80}; allowed: {allowed}"

# ----------------------------------------------------------------------------
# context: the computations several claims share
# ----------------------------------------------------------------------------
@dataclass
class LedgerContext:
    """Catalogue trajectories and their classifications, and the shared scans, computed once."""

    entries: list = field(default_factory=list)
    trajs: dict = field(default_factory=dict)
    classes: dict = field(default_factory=dict)
    studies: dict = field(default_factory=dict)
    pivot: dict = field(default_factory=dict)
    periodic: dict = field(default_factory=dict)
    outdir: object = None
    done: dict = field(default_factory=dict)
    _survey: dict | None = None
    _brake: object = None
    _collisions: dict | None = None
    _pujol: object = None

    @classmethod
    def build(cls, catalogue=None, outdir=None):
        """Simulate and classify every catalogue entry.

        ``outdir``: where the Poincare chapter wrote :data:`SURVEY_FILE`
        (read if present and made with the current :data:`sam.analysis.diagnostics.SURVEY`
        settings; otherwise the survey is computed here).
        """
        from sam.book.chapters.robustness import studies_for

        ctx = cls(entries=list(catalogue if catalogue is not None else load_catalogue()), outdir=outdir)
        for e in ctx.entries:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore", EquilibriumWarning)
                t = e.simulate()
            ctx.trajs[e.id] = t
            ctx.classes[e.id] = classify(t)
            ctx.pivot[e.id] = launched_from_pivot(e.mu, **e.simulate_kwargs())
        # each figure's robustness study, as its page computed it (or computed here without a build)
        ctx.studies = studies_for(ctx.entries, outdir)
        return ctx

    def sam_entries(self) -> list:
        """The figures of the SAM (no catalogue key ``model:``, or ``model: sam``): the claims are the SAM's, so a
        figure of another model (the damped SAM's) is classified with the rest but is no instance of a claim."""
        return [e for e in self.entries if getattr(e, "model", "sam") == "sam"]

    def entry(self, eid):
        return next(e for e in self.entries if e.id == eid)

    def survey(self) -> dict:
        """The Poincare-section survey summary (:func:`survey_summary`)."""
        if self._survey is None:
            self._survey = load_survey(self.outdir) if self.outdir is not None else None
            if self._survey is None:
                self._survey = survey_summary([section_survey(mu) for mu in SECTION_MUS])
        return self._survey

    def figures(self, spec, name) -> list:
        """The figures the claim ``spec`` selects under ``figures: {name: selector}`` (:func:`select_figures`)."""
        sel = (spec.get("figures") or {}).get(name)
        if sel is None:
            raise ValueError(f"claim {spec['id']}: figures: needs {name!r} (a selector by role) for check {spec['check']!r}")
        return select_figures(self.entries, sel, f"claim {spec['id']}: figures: {name}")

    def figure(self, spec, name):
        """The one figure the claim ``spec`` selects under ``figures: {name: selector}``."""
        es = self.figures(spec, name)
        if len(es) != 1:
            raise ValueError(f"claim {spec['id']}: figures: {name} selects {len(es)} figures "
                             f"({', '.join(e.id for e in es) or 'none'}); allowed: exactly one")
        return es[0]

    def periodic_orbit(self, key, spec):
        """Finder result for one of :data:`sam.book.chapters.analysis.PERIODIC_CHECKS` (cached)."""
        if key not in self.periodic:
            if spec is None:
                e = self.entry(key)
                mu, th = e.mu, math.radians(e.theta0)
                traj = self.trajs[key]
            else:
                mu, th = spec[0], math.radians(spec[1])
                traj = simulate(mu, theta0=th, t_max=80.0)
            d, t_ret = _closest_return(traj)
            max_period = min(1.1 * t_ret, 40.0) if math.isfinite(t_ret) else 40.0
            self.periodic[key] = (mu, th, d, t_ret, find_periodic_orbit(mu, theta0=th, max_period=max_period))
        return self.periodic[key]

    def brake_orbits(self):
        """The exactly periodic orbits of :data:`BRAKE_SCAN` (read from the periodic-orbits chapter's
        scan file when it holds this scan, else computed), as :func:`brake_rows`."""
        if self._brake is None:
            self._brake = load_brake_orbits(self.outdir) if self.outdir is not None else None
            if self._brake is None:
                from sam.analysis.periodic import scan_brake_orbits

                self._brake = brake_rows(scan_brake_orbits(**BRAKE_SCAN))
        return self._brake

    def collision_limits(self, e) -> dict:
        """``{launch angle in degrees: sam.analysis.collision.collision_limit(...)}`` for :data:`COLLISION_ANGLES`,
        with the launch settings of the catalogue figure ``e`` (the claims' ``collision-launch``)."""
        if self._collisions is None:
            from sam.analysis.collision import LIMITS_FILE, collision_limit, read_limits

            settings = dict(speed=e.rdot0, g=e.g, eps0=e.r0, threshold=e.threshold)
            # the collisions chapter's limits when it computed these (same settings), else computed here
            if self.outdir is not None:
                self._collisions = read_limits(Path(self.outdir) / LIMITS_FILE, settings, COLLISION_ANGLES)
            if self._collisions is None:
                self._collisions = {a: collision_limit(math.radians(a), **settings) for a in COLLISION_ANGLES}
        return self._collisions

    def pujol(self):
        """The comparison with Pujol et al. (2010) (:func:`sam.analysis.pujol.pujol_comparison`)."""
        if self._pujol is None:
            from sam.analysis.pujol import pujol_comparison

            # the fixed points and the inertia need no long escape scan: one light setting
            self._pujol = pujol_comparison(escape_settings=((50, 1e-3),))
        return self._pujol


def select_figures(entries, selector, where="figures") -> list:
    """The catalogue entries a claim's selector picks: ``{role: R or [R, ...]}`` (the figures with one of the
    roles, :data:`sam.book.catalogue.ROLES`, in catalogue order), optionally ``first: n`` or ``last: n`` (the
    first or last ``n`` of those in the paper's order, ``paper: position``). Never by id or group."""
    roles = selector["role"]
    es = with_role(entries, *([roles] if isinstance(roles, str) else roles))
    if "first" in selector or "last" in selector:
        if not all(e.paper for e in es):
            raise ValueError(f"{where}: first/last order figures by their place in the paper; "
                             f"{next(e.id for e in es if not e.paper)!r} has no paper: position")
        es = sorted(es, key=lambda e: e.paper["position"])
        es = es[:selector["first"]] if "first" in selector else es[len(es) - selector["last"]:]
    return es


def select_claims(done: dict, selector) -> list:
    """The claims judged so far (``done``, in claims.yml order) that a selector picks: ``{ids: [...]}`` (in that
    order, each required) or ``{source: key}`` (every claim of that source)."""
    if "ids" in selector:
        return [done.get(cid) for cid in selector["ids"]]
    return [c for c in done.values() if c.source == selector["source"]]


def _closest_return(traj):
    from sam.analysis.diagnostics import return_distance

    return return_distance(traj)


@dataclass(frozen=True)
class Outcome:
    """What a check returns: its description, the parts of each reading, the numbers, the evidence page."""

    check: str
    readings: tuple
    measured: dict
    evidence: str


#: The brake-orbit scan the claims use (:func:`sam.analysis.periodic.scan_brake_orbits` keywords, the rest at
#: their defaults): from rest at 90 deg, 1 < mu <= 25, periods up to PERIOD_CAP. The periodic-orbits
#: chapter runs it with the same settings and writes sam.book.chapters.periodic_orbits.SCAN_FILE, which the ledger reads
#: instead of scanning again.
BRAKE_SCAN = {"mu_min": 1.0, "mu_max": 25.0, "theta0": math.pi / 2, "max_period": PERIOD_CAP}
_ORBIT_FIELDS = ("mu", "period", "turning_points", "return_residual", "turns", "encircles")


def brake_rows(scan) -> list:
    """The fields of each orbit of a :class:`sam.analysis.periodic.BrakeOrbitScan` that the claims use."""
    return [{"mu": float(o.mu), "period": float(o.period), "turning_points": int(o.orbit.turning_points),
             "return_residual": float(o.orbit.return_residual), "turns": float(o.turns),
             "encircles": bool(o.encircles)} for o in scan.orbits]


def _brake_settings() -> dict:
    import inspect

    from sam.analysis.periodic import scan_brake_orbits

    sig = inspect.signature(scan_brake_orbits)
    out = {k: v.default for k, v in sig.parameters.items() if v.default is not inspect.Parameter.empty}
    out.update(BRAKE_SCAN)
    return out


def load_brake_orbits(outdir):
    """The orbits of the periodic-orbits chapter's scan file (:data:`sam.book.chapters.periodic_orbits.SCAN_FILE` in ``outdir``),
    or ``None`` if it is absent or was made with settings other than :data:`BRAKE_SCAN`."""
    path = Path(outdir) / SCAN_FILE
    if not path.exists():
        return None
    data = json.loads(path.read_text(encoding="utf-8"))
    want = _brake_settings()
    if any(k in data and data[k] != v for k, v in want.items()) or any(
            k not in data for k in ("mu_min", "mu_max", "theta0", "max_period", "mu_step", "dt")):
        return None
    return [{k: row[k] for k in _ORBIT_FIELDS} for row in data["orbits"]]


# ----------------------------------------------------------------------------
# the checks (one per `check:` name of book/claims.yml)
# ----------------------------------------------------------------------------
def _g(x, spec=".4g"):
    return fmt(x, spec)


def _label(e):
    return f"mu = {e.mu:g} at {e.theta0:+g} deg"


def _mech_states(ctx, spec):
    """States along a computed orbit (the claim's ``states`` figure: gallery mu = 2, every 400th point)."""
    e = ctx.figure(spec, "states")
    return ctx.trajs[e.id].state[:, ::400], e.mu, e.g


def _derivation_page():
    return "derivation" if (REPO_ROOT / "notebooks" / "derivation.ipynb").exists() else "ledger"


#: Mass ratios at which the identities of wiki-1, wiki-2 and paper-equations are evaluated (a
#: formula whose mu-dependence is wrong can agree at one mu by accident).
IDENTITY_MUS = (0.9, 2.0, 21.0)


def check_equations(ctx, spec):
    states, _, g = _mech_states(ctx, spec)
    page = _derivation_page()
    crit = f"largest relative Euler-Lagrange residual below {TOL_RESIDUAL:g} (fourth-order central differences)"
    n = states.shape[1]
    res = {mu: euler_lagrange_residual(states, mu, g) for mu in IDENTITY_MUS}
    parts = [
        universal(stmt, crit, [Case(f"{n} states of the mu = 2 orbit, evaluated at mu = {mu:g}", r[k] < TOL_RESIDUAL,
                                    f"residual {r[k]:.2e}", page) for mu, r in res.items()])
        for k, stmt in enumerate(("the radial equation $(1 + \\mu)\\ddot r = r\\dot\\theta^2 + g\\cos\\theta - \\mu g$",
                                  "the angular equation $r\\ddot\\theta = -g\\sin\\theta - 2\\dot r\\dot\\theta$"))]
    if spec.get("with_hamiltonian"):  # the article's claim names the Hamiltonian derivation too
        ham = {mu: hamilton_residual(states, mu, g)["hamilton"] for mu in IDENTITY_MUS}
        parts.append(universal("the Hamiltonian derivation gives the same motion (Hamilton's equations of H are "
                               "the flow of the two equations)", f"largest relative error below {TOL_RESIDUAL:g}",
                               [Case(f"{n} states, mu = {mu:g}", e < TOL_RESIDUAL, f"error {e:.2e}", page)
                                for mu, e in ham.items()]))
    return Outcome(
        f"Euler-Lagrange residual of the stated Lagrangian on sam's equations of motion at {n} states along the "
        f"mu = 2 gallery orbit, evaluated at mu = {', '.join(f'{m:g}' for m in IDENTITY_MUS)}; the symbolic "
        "derivation is in the derivation appendix.",
        (tuple(parts),), {"tolerance": TOL_RESIDUAL, "n_states": n, "n_mass_ratios": len(IDENTITY_MUS)}, page)


def check_hamiltonian(ctx, spec):
    states, _, g = _mech_states(ctx, spec)
    errs = {mu: hamilton_residual(states, mu, g) for mu in IDENTITY_MUS}
    page = _derivation_page()
    crit = f"largest relative error below {TOL_RESIDUAL:g}"
    n = states.shape[1]
    what = {"momenta": "the momenta are dL/dq'", "legendre": "H is the Legendre transform p q' - L",
            "hamilton": "Hamilton's four equations of H are the flow of the equations of motion"}
    parts = tuple(universal(what[k], crit, [Case(f"{n} states, mu = {mu:g}", err[k] < TOL_RESIDUAL,
                                                 f"error {err[k]:.2e}", page) for mu, err in errs.items()])
                  for k in ("momenta", "legendre", "hamilton"))
    return Outcome(
        "Momenta dL/dq' by fourth-order central differences against the stated ones; p q' - L against the stated H; "
        "the four Hamilton equations of the stated H against sam's flow.",
        (parts,), {"tolerance": TOL_RESIDUAL, "n_states": n}, page)


def check_atwood(ctx, spec):
    g, r0, t_max = 9.8, 1.0, 0.2
    measured, cases = {}, []
    for mu in (0.5, 1.0, 2.0):
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", EquilibriumWarning)
            tr = simulate(mu, theta0=0.0, r0=r0, t_max=t_max, threshold=0.0)
        a_closed = -g * (mu - 1) / (mu + 1)
        a_meas = 2 * (tr.r[-1] - r0) / tr.t[-1] ** 2
        err = abs(a_meas - a_closed) if mu == 1.0 else abs(a_meas - a_closed) / abs(a_closed)
        theta_max = float(np.max(np.abs(tr.theta)))
        key = f"mu{mu:g}"
        measured.update({f"accel_{key}": float(a_meas), f"accel_closed_{key}": float(a_closed)})
        cases.append(Case(f"mu = {mu:g}", err < 1e-9 and theta_max == 0.0,
                          f"$\\ddot r$ = {a_meas + 0.0:.10g} m/s$^2$ against {a_closed + 0.0:.10g} (error {err:.1e}); $\\theta$ stays {theta_max + 0.0:g}"))
    part = universal("from $\\theta = \\dot\\theta = 0$ at rest, $r$ accelerates at $-g(\\mu - 1)/(\\mu + 1)$ and $\\theta$ stays 0",
                     "agreement below $10^{-9}$ (relative for $\\mu \\ne 1$), $\\theta$ exactly 0", cases)
    return Outcome("The measured constant acceleration $2 (r(t) - r_0)/t^2$ over 0.2 s from rest on the vertical for "
                   "$\\mu$ = 0.5, 1, 2: zero only at $\\mu = 1$, so the machine runs away unless $M = m$.",
                   ((part,),), measured, "ledger")


def _chaotic_example():
    ex = CHAOTIC_EXAMPLE
    return lyapunov(ex["mu"], theta0=math.radians(ex["theta0_deg"]), t_max=ex["t_max"])


def _orbits(ctx):
    return tuple(SimpleNamespace(**o) for o in ctx.brake_orbits())


def _questions(spec) -> list:
    """The question of each reading of a claim (:data:`QUESTIONS`; the orbit's when none is given)."""
    return [QUESTIONS[r.get("question", "orbit")] for r in spec["readings"]]


def _orbit_case(ctx, e, kind):
    """``(ok, detail)`` of "singular" / "nonsingular" for the orbit: the converged answer of the figure's study."""
    from sam.book.chapters.robustness import orbit_text, program_text

    d = ctx.studies[e.id]
    conv = d["converged"]
    want = RB.SINGULAR if kind == "singular" else RB.NONSINGULAR
    ok = conv == want
    detail = (f"the orbit: {orbit_text(d)} (the paper's program: {program_text(d)}; {d['verdict']})")
    return ok, detail


def _kind_cases(ctx, entries, kind, question=RB.PROGRAM):
    """Cases of one kind of motion among catalogue entries.

    ``singular`` and ``nonsingular`` answer ``question``: the paper's program (its run at its step stops at the
    threshold, or not) or the orbit (the converged answer of the figure's robustness study). An orbit launched from
    the pivot (:func:`sam.analysis.vocabulary.launched_from_pivot`) is singular by construction and never a
    non-singular instance.
    """
    out = []
    for e in entries:
        c = ctx.classes[e.id]
        pivot = ctx.pivot.get(e.id, False)
        if kind in ("singular", "nonsingular") and pivot:
            ok = kind == "singular"
            d = (f"launched from the pivot: singular by construction, not a non-singular instance (its {e.t_max:g}-s "
                 f"run: {c.status} at t = {c.t_end:.3f} s)")
        elif kind in ("singular", "nonsingular") and question == RB.ORBIT:
            ok, d = _orbit_case(ctx, e, kind)
        elif kind == "singular":
            ok = c.status == "singular"
            d = f"{c.status} at t = {c.t_end:.3f} s (threshold {e.threshold:g} r0; r_min = {c.r_min / e.r0:.4f} r0)"
        elif kind == "nonsingular":
            ok = c.status == "completed"
            d = f"{c.status} at t = {c.t_end:.3f} s (threshold {e.threshold:g} r0), r_min = {c.r_min / e.r0:.4f} r0"
        elif kind == "bounded":
            ok = c.bounded is True
            d = f"r_max = {c.r_max / e.r0:.4f} r0, energy bound {c.energy_bound / e.r0:.4g} r0"
        elif kind == "unbounded":
            ok, d = bool(c.unbounded), f"r_max = {c.r_max / e.r0:.4g} r0 at t = {c.t_end:.3f} s, " + ("still growing" if c.unbounded else "no longer growing")
        elif kind == "chaotic" and question == RB.ORBIT:
            from sam.analysis.exponents import CHAOTIC

            x = ctx.studies[e.id]["exponent"]
            ok = x["verdict"] == CHAOTIC
            reached = x.get("reached_span")
            over = f"{reached:.4g} s" if reached is not None else "no run"
            d = (f"Lyapunov exponent, RK4 estimate over the orbit before its threshold crossing ({over}): {x['text']} "
                 f"over three steps, two separations and two renormalisation times: {x['verdict']}")
        elif kind == "chaotic":
            ok = bool(c.chaotic)
            d = f"Lyapunov exponent {_g(c.lyapunov, '.3f')} 1/s over {_g(c.lyapunov_t, '.0f')} s ({c.motion})"
        elif kind == "quasiperiodic":
            ok = c.motion == "quasiperiodic"
            d = (f"{c.motion}: exponent {_g(c.lyapunov, '.3f')} 1/s over {_g(c.lyapunov_t, '.0f')} s, closest return "
                 f"{_g(c.return_distance, '.3f')}")
        elif kind == "periodic":
            ok, d = _figure_periodic(ctx, e)
        else:
            raise ValueError(kind)
        out.append(Case(_label(e), ok, d, e.id))
    return out


def _figure_periodic(ctx, e):
    """The criterion for "this figure exhibits periodic motion" (fixed before the results were looked at).

    The figure closes on itself (closest return to its start below
    ``PERIODIC_TOL``) **and** an exactly periodic orbit from rest at the same
    ``|theta0|`` with period at most :data:`PERIOD_CAP` lies within the
    rounding of the printed mu (:data:`MU_ROUNDING`).
    """
    c = ctx.classes[e.id]
    closes = c.status == "completed" and math.isfinite(c.return_distance) and c.return_distance < PERIODIC_TOL
    if abs(abs(e.theta0) - 90.0) > 1e-12 or e.r0 != 1.0 or e.rdot0 != 0.0 or e.thetadot0 != 0.0:
        near = []
    else:
        near = sorted(_orbits(ctx), key=lambda o: abs(o.mu - e.mu))
    best = near[0] if near else None
    exact = best is not None and abs(best.mu - e.mu) <= MU_ROUNDING
    d = (f"closest return {_g(c.return_distance, '.2g')}; nearest exactly periodic mu* = "
         + (f"{best.mu:.6f} (T = {best.period:.4f} s), {abs(best.mu - e.mu):.2g} away" if best else "none scanned"))
    return bool(closes and exact), d


def _types_parts(ctx, entries, kinds, *, unbounded_excluded=False, question=RB.PROGRAM):
    asked = ("the paper's program: its run at the figure's step" if question == RB.PROGRAM else
             "the orbit: the converged answer of DOP853 at four tolerances (robustness study)")
    crit = {
        "singular": f"{asked} stops at $r \\le$ threshold $\\cdot\\, r_0$ (the paper's definition, with each figure's threshold); an "
                    "orbit launched from the pivot is singular by construction",
        "nonsingular": f"{asked} reaches $t_{{\\max}}$ without $r \\le$ threshold $\\cdot\\, r_0$ (the paper's definition, each figure's "
                       "threshold); orbits launched from the pivot are not instances",
        "bounded": "$\\mu > 1$ and $r_{\\max}$ within the energy bound $r_0 (\\mu - \\cos\\theta_0)/(\\mu - 1)$",
        "unbounded": "$r_{\\max}$ above $10\\, r_0$ and $r$ still growing over the last tenth of the run",
        "periodic": f"closest return below {PERIODIC_TOL:g} and an exactly periodic orbit (period at most {PERIOD_CAP:g} s) "
                    f"within {MU_ROUNDING:g} of the printed $\\mu$",
        "quasiperiodic": f"completed, not chaotic by an exponent measured over at least {LYAP_MIN_TIME:g} s, closest "
                         "return above the periodic tolerance",
        "chaotic": (f"Lyapunov exponent above {CHAOS_THRESHOLD:g} 1/s, not decaying, over at least {LYAP_MIN_TIME:g} s"
                    + (" of the orbit before its converged threshold crossing, for every step, separation and "
                       "renormalisation time, the spread below the value" if question == RB.ORBIT
                       else ", with the paper's RK4 at 1 ms over up to 200 s")),
    }
    parts = []
    for k in kinds:
        excl = ""
        if k == "unbounded" and unbounded_excluded:
            excl = ("energy bounds every orbit with $M > m$: $E \\ge g r (\\mu - 1)$ gives $r \\le E / (g (\\mu - 1))$, and every "
                    "computed orbit with $\\mu > 1$ stays inside its bound (analysis and atlas chapters)")
        parts.append(existential(f"{k} motion occurs", crit[k], _kind_cases(ctx, entries, k, question),
                                 excluded_by=excl))
    return parts


def check_motion_types(ctx, spec):
    above = [e for e in ctx.sam_entries() if e.mu > 1]
    lam, _, chaotic = chaos_verdict(_chaotic_example())
    ex = CHAOTIC_EXAMPLE
    ex_case = Case(f"mu = {ex['mu']:g} from rest at {ex['theta0_deg']:g} deg", chaotic,
                   f"Lyapunov exponent {lam:.3f} 1/s over {ex['t_max']:g} s", "lyapunov")
    orbits = _orbits(ctx)

    def parts_for(unbounded_entries, excluded, question):
        ps = []
        for p in _types_parts(ctx, above, ("singular", "nonsingular", "quasiperiodic", "bounded"), question=question):
            ps.append(p)
        ps.append(existential("periodic motion occurs", "an exactly periodic orbit from rest (brake-orbit scan at 90 deg, "
                              f"$1 < \\mu \\le 25$, periods up to {PERIOD_CAP:g} s) that returns to its start",
                              [Case(f"mu* = {o.mu:.6f}", o.return_residual < TOL_RETURN,
                                    f"period {o.period:.4f} s, residual {o.return_residual:.1e}", "periodic_orbits")
                               for o in orbits]))
        chaos = _types_parts(ctx, above, ("chaotic",))[0]
        ps.append(existential(chaos.statement, chaos.criterion, (*chaos.cases, ex_case)))
        ub = _types_parts(ctx, unbounded_entries, ("unbounded",), unbounded_excluded=excluded)[0]
        ps.append(ub)
        return tuple(ps)

    q1, q2 = _questions(spec)
    r1 = parts_for(above, True, q1)
    r2 = parts_for([e for e in ctx.sam_entries() if e.mu <= 1], False, q2)
    measured = {f"n_{p.statement.split()[0]}": sum(c.ok for c in p.cases) for p in r1}
    measured["n_unbounded_mu_le_1"] = sum(c.ok for c in r2[-1].cases)
    return Outcome("Classify every catalogue orbit by the analysis criteria (terminating = singular: stopped at the "
                   "threshold; non-terminating = completed), plus the chaotic example and the brake-orbit scan; each "
                   "kind is a separate part.", (r1, r2), measured, "analysis")


def check_nonsingular(ctx, spec):
    above = [e for e in ctx.sam_entries() if e.mu > 1]
    readings = tuple((_types_parts(ctx, above, ("nonsingular",), question=q)[0],) for q in _questions(spec))
    ok = [e for e, c in zip(above, readings[0][0].cases) if c.ok]
    return Outcome("Among the catalogue orbits with mu > 1, those that run their whole t_max without coming within the "
                   "paper's threshold of the pivot, for the question each reading asks; orbits launched from the pivot "
                   "are not instances.", readings,
                   {"n_nonsingular": len(ok),
                    "largest_rmin_over_r0": max((ctx.classes[e.id].r_min / e.r0 for e in ok), default=math.nan)},
                   "analysis")


def check_periodic_kinds(ctx, spec):
    th = math.radians(20.0)
    smile = find_periodic_orbit(1 + th**2 / 4, theta0=th, max_period=3.0, half_width=0.005)
    orbits = _orbits(ctx)
    smile_cases = [Case(f"from rest at 20 deg: mu* = {smile.mu:.6f}",
                        smile.found and smile.turning_points == 2 and smile.return_residual < TOL_RETURN,
                        f"period {smile.period:.4f} s, {smile.turning_points} turning points, residual "
                        f"{smile.return_residual:.1e}", "analysis")]
    smile_cases += [Case(f"from rest at 90 deg: mu* = {o.mu:.6f}", o.turning_points == 2 and o.return_residual < TOL_RETURN,
                         f"period {o.period:.4f} s, {o.turning_points} turning points", "periodic_orbits") for o in orbits]
    loops = [Case(f"from rest at 90 deg: mu* = {o.mu:.6f}", o.turning_points > 2 and o.return_residual < TOL_RETURN,
                  f"period {o.period:.4f} s, {o.turning_points} turning points", "periodic_orbits") for o in orbits]
    parts = (
        existential("a smile: an exactly periodic pendulum-like orbit", "two angular turning points per minimal period, "
                    f"back at its start within {TOL_RETURN:g} after one period", smile_cases),
        existential("exactly periodic orbits with loops (read as: more than two angular turning points per period)",
                    "more than two angular turning points per minimal period, "
                    f"back at its start within {TOL_RETURN:g}", loops),
    )
    return Outcome("Periodic-orbit finder (root finding on mu, minimal period) near the small-angle smile, and the "
                   "brake-orbit scan from rest at 90 deg.", (parts,),
                   {"smile_mu": smile.mu, "smile_period": smile.period, "smile_turning_points": smile.turning_points,
                    "n_scanned_orbits": len(orbits), "n_loop_orbits": sum(c.ok for c in loops),
                    "n_smiles_at_90deg": sum(c.ok for c in smile_cases[1:])}, "periodic_orbits")


def check_singular_reversal(ctx, spec):
    rev = []
    measured = {}
    for e in ctx.figures(spec, "reversed"):
        eid = e.id
        t = ctx.trajs[eid]
        dt = e.dt / REVERSAL_REFINE
        y = integrate_to(e.r0, e.rdot0, math.radians(e.theta0), math.radians(e.thetadot0), e.mu, e.g, dt, t.t_end)
        back = integrate_to(y[0], -y[1], y[2], -y[3], e.mu, e.g, dt, t.t_end)
        d = state_distance((back[0], -back[1], back[2], -back[3]), t.initial.as_tuple(), e.r0, e.g)
        rev.append(Case(_label(e), d < TOL_RETURN, f"to the threshold at {t.t_end:.3f} s and back (RK4, dt = {dt:g} s): "
                        f"{d:.1e} from the start", eid))
    piv = []
    for e in ctx.figures(spec, "pivot"):
        horizon = 2 * e.r0 / abs(e.rdot0)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", EquilibriumWarning)
            b = simulate(e.mu, theta0=math.radians(e.theta0), r0=e.r0, rdot0=-e.rdot0,
                         thetadot0=-math.radians(e.thetadot0), g=e.g, t_max=horizon, dt=horizon / 20000, threshold=0.01)
        piv.append(Case(e.id, b.status == "singular",
                        f"run backwards from $r_0$ = {e.r0:g} m it reaches $r \\le 0.01\\, r_0$ after {b.t_end * 1e3:.3f} ms "
                        f"({b.status})", e.id))
        measured[f"backward_time_ms_{e.id}"] = float(b.t_end * 1e3)
    parts = (
        universal("time reversal: a singular orbit run backwards from the threshold retraces itself to its start "
                  "(a numerical check of the equations' reversibility along the orbit)",
                  f"back at the start within {TOL_RETURN:g} (dimensionless state distance)", rev),
        universal("an orbit launched outward from next to the pivot continues backwards into the pivot (so it is "
                  "the time reverse of an orbit that reaches $r = 0$)",
                  "the time-reversed run reaches $r \\le 0.01\\, r_0$ within $2 r_0 / |\\dot r_0|$", piv),
    )
    return Outcome("Reverse the velocities of the paper's two shortest singular orbits at the threshold and integrate "
                   "back; run every catalogue orbit launched from the pivot backwards.", (parts,), measured,
                   ctx.figures(spec, "reversed")[0].id)


def check_collision_symmetric(ctx, spec):
    lims = ctx.collision_limits(ctx.figure(spec, "launch"))
    cases = [Case(f"launch at {a:g} deg", all(L.returned) and abs(L.asymmetry_limit) + L.asymmetry_error <= TOL_SYMMETRY,
                  f"return angle + launch angle extrapolated to $\\varepsilon \\to 0$: {L.asymmetry_limit:+.2e} rad "
                  f"(error estimate {L.asymmetry_error:.1e}; at $\\varepsilon$ = {L.eps[0]:g} m: {L.asymmetry[0]:+.2e} rad)",
                  "collisions") for a, L in lims.items()]
    part = universal("the orbit returns to the pivot at minus its launch angle",
                     f"every launch of the halving sequence returns, and the extrapolated return angle plus the launch angle, "
                     f"in absolute value, plus its error estimate is at most {TOL_SYMMETRY:g} rad", cases)
    return Outcome("Launch at $\\mu = 3$ from $r = \\varepsilon$ with the energy of a launch from the pivot, halve $\\varepsilon$ "
                   "repeatedly and extrapolate the return angle to $\\varepsilon \\to 0$ (Richardson).", ((part,),),
                   {"n_launches": len(lims), "n_returned_all": sum(all(L.returned) for L in lims.values())}, "collisions")


def check_collision_time(ctx, spec):
    lims = ctx.collision_limits(ctx.figure(spec, "launch"))
    cases = [Case(f"launch at {a:g} deg", all(L.returned) and abs(L.tg_over_v_limit - 4.0) + L.tg_over_v_error <= TOL_LAW,
                  f"$T g / v$ extrapolated to $\\varepsilon \\to 0$: {L.tg_over_v_limit:.7f} (error estimate {L.tg_over_v_error:.1e}, "
                  f"observed order {L.order_time:.3f}; at $\\varepsilon$ = {L.eps[0]:g} m: {L.tg_over_v[0]:.6f})", "collisions")
             for a, L in lims.items()]
    part = universal("$T g / v = 4$ in the limit of a launch from the pivot",
                     f"$|T g / v - 4|$ extrapolated, plus its error estimate, at most {TOL_LAW:g}", cases)
    return Outcome("The same launches as wiki-8: return time over $v / g$, extrapolated to $\\varepsilon \\to 0$.", ((part,),),
                   {f"tg_over_v_limit_{a:g}deg": L.tg_over_v_limit for a, L in lims.items()}, "collisions")


def check_tension(ctx, spec):
    e = ctx.figure(spec, "launch")
    eps = [e.r0 * f for f in (4.0, 2.0, 1.0, 0.5)]
    peaks = [collision_peak(math.radians(30.0), speed=e.rdot0, eps=x, g=e.g).tension_peak for x in eps]
    slope = float(np.polyfit(np.log(eps), np.log(peaks), 1)[0])
    monotone = all(b > a for a, b in zip(peaks, peaks[1:]))
    part = universal("the peak tension grows without bound as the closest approach shrinks",
                     "grows monotonically as eps halves, faster than 1/eps (log-log slope below -1)",
                     [Case("mu = 3 launches at 30 deg, eps = 4, 2, 1, 0.5 x 0.01 m", monotone and slope < -1.0,
                           f"peak tension {peaks[0]:.4g} → {peaks[-1]:.4g} (per unit mass, m/s$^2$), slope {slope:.2f}",
                           "collisions")])
    return Outcome("Follow mu = 3 launches from r = eps through the near-collision on return (DOP853, closest approach by "
                   "an event).", ((part,),),
                   {"tension_peak_largest_eps": peaks[0], "tension_peak_smallest_eps": peaks[-1], "loglog_slope": slope},
                   "collisions")


def check_integrable(ctx, spec):
    d3 = invariant_drift(3.0, theta0=math.pi / 2)
    others = {mu: invariant_drift(mu, theta0=math.pi / 2) for mu in (2.0, 4.0)}
    survey = ctx.survey()
    rows = {row["mu"]: row for row in survey["sections"]}
    s3 = rows[3.0]
    cases = [Case("mu = 3 from rest at 90 deg", d3.max_relative_change < 1e-6,
                  f"Tufillaro's quantity changes by {d3.max_relative_change:.1e} (relative)", "collisions")]
    cases += [Case(f"mu = {mu:g}: its change follows the closed-form rate", abs(d.measured_rate - d.closed_form_rate)
                   <= 1e-4 * abs(d.closed_form_rate),
                   f"measured {d.measured_rate:.6g}, closed form {d.closed_form_rate:.6g}", "collisions")
              for mu, d in others.items()]
    cases.append(Case(f"mu = 3 Poincare survey ({s3['n_orbits']} orbits)", s3["n_chaotic"] == 0,
                      f"{s3['n_chaotic']} chaotic", "poincare"))
    context = [Case(f"mu = {mu:g} Poincare survey ({row['n_orbits']} orbits)", row["n_chaotic"] > 0,
                    f"{row['n_chaotic']} chaotic", "poincare") for mu, row in rows.items() if mu != 3.0]
    parts = (
        universal("at mu = 3 Tufillaro's second integral is conserved (the motion is integrable)",
                  "relative change below 1e-6 at mu = 3, the closed-form rate elsewhere to 1e-4, no chaotic orbit at mu = 3",
                  cases),
        untestable("for every other mu the SAM is non-integrable",
                   "a statement over a continuum of mu proved by Casasayas, Nunes and Tufillaro (1990) and Pujol et al. "
                   "(2010, Theorem 7.6); chaotic orbits at some mu are consistent with it, regular orbits in a finite "
                   "survey do not contradict it, and no finite computation proves it", context),
    )
    measured = {}
    measured.update({f"n_chaotic_mu{mu:g}": int(row["n_chaotic"]) for mu, row in rows.items()})
    return Outcome("Tufillaro's invariant along orbits at mu = 2, 3, 4 and the Poincare-section survey at "
                   f"mu = {', '.join(f'{m:g}' for m in SECTION_MUS)}.", (parts,), measured, "poincare")


# --- the paper's statements ---------------------------------------------------
def check_paper_types(ctx, spec):
    es = ctx.figures(spec, "set")
    kinds = ("nonsingular", "singular", "bounded", "unbounded", "periodic", "chaotic")
    readings = tuple(tuple(_types_parts(ctx, es, kinds, question=q)) for q in _questions(spec))
    measured = {f"n_{p.statement.split()[0]}": sum(c.ok for c in p.cases) for p in readings[0]}
    return Outcome(f"Each of the paper's {count_words(len(es))} figures judged for each kind by the analysis criteria, singular and "
                   "non-singular for the question each reading asks.", readings, measured, "analysis")


def check_first_set(ctx, spec):
    es = ctx.figures(spec, "set")
    parts = tuple(universal(f"each is {k.replace('nonsingular', 'non-singular')}", p.criterion, p.cases)
                  for k, p in zip(("nonsingular", "bounded", "periodic"),
                                  _types_parts(ctx, es, ("nonsingular", "bounded", "periodic"),
                                               question=_questions(spec)[0])))
    measured = {f"n_{k}": sum(c.ok for c in p.cases) for k, p in zip(("nonsingular", "bounded", "periodic"), parts)}
    measured["largest_return_distance"] = max(ctx.classes[e.id].return_distance for e in es)
    repeats = universal("each repeats itself within the figure", f"the run completes and comes back within "
                        f"{PERIODIC_TOL:g} of its start (dimensionless state distance) during its {es[0].t_max:g} s",
                        [Case(_label(e), ctx.classes[e.id].status == "completed"
                              and ctx.classes[e.id].return_distance < PERIODIC_TOL,
                              f"closest return {_g(ctx.classes[e.id].return_distance, '.2g')} at "
                              f"{_g(ctx.classes[e.id].return_time, '.2f')} s", e.id) for e in es])
    return Outcome("The four comparison figures at +90 deg, each judged non-singular, bounded and periodic; the second "
                   "reading takes 'periodic' as what the figure shows, a motion that repeats itself.",
                   (parts, (parts[0], parts[1], repeats)), measured, "analysis")


def check_first_few(ctx, spec):
    es = ctx.figures(spec, "set")
    p = _types_parts(ctx, es, ("nonsingular",), question=_questions(spec)[0])[0]
    part = universal("each is non-singular", p.criterion, p.cases)
    return Outcome("The four comparison figures at +90 deg.", ((part,),),
                   {"smallest_rmin_over_r0": min(ctx.classes[e.id].r_min / e.r0 for e in es)}, "analysis")


def _radius_part(ctx, es):
    cases = [Case(_label(e), bool(within_radius(ctx.classes[e.id].r_max, e.r0)),
                  f"$r_{{\\max}}$ = {ctx.classes[e.id].r_max / e.r0:.4f} $r_0$ (energy bound {ctx.classes[e.id].energy_bound / e.r0:.4f} $r_0$)",
                  e.id) for e in es]
    return universal("$r_{\\max} \\le r_0$", "$r_{\\max} \\le r_0 (1 + 10^{-9})$: a slack for round-off only", cases)


def check_radius(ctx, spec):
    first = ctx.figures(spec, "first")
    bounded = [e for e in ctx.figures(spec, "paper")
               if ctx.classes[e.id].bounded is True]
    pa, pb = _radius_part(ctx, first), _radius_part(ctx, bounded)
    worst = max(bounded, key=lambda e: ctx.classes[e.id].r_max / e.r0)
    measured = {"n_first_set_within": sum(c.ok for c in pa.cases), "n_first_set": len(pa.cases),
                "n_bounded_within": sum(c.ok for c in pb.cases), "n_bounded_figures": len(pb.cases),
                "largest_rmax_over_r0": ctx.classes[worst.id].r_max / worst.r0,
                "energy_bound_of_largest": ctx.classes[worst.id].energy_bound / worst.r0}
    return Outcome("r_max / r0 of each figure in the set the reading names (every figure with mu > 1 is bounded by "
                   "energy).", ((pa,), (pb,)), measured, worst.id)


def check_latter_singular(ctx, spec):
    es = ctx.figures(spec, "set")
    q1, q2, q3 = _questions(spec)
    p = _types_parts(ctx, es, ("singular",), question=q1)[0]
    part = universal("each is singular", p.criterion, p.cases)
    cs = [ctx.classes[e.id] for e in es]
    nxt = ctx.figures(spec, "next")
    p2 = _types_parts(ctx, nxt, ("singular",), question=q2)[0]
    p3 = _types_parts(ctx, es, ("singular",), question=q3)[0]
    return Outcome("The figures the reading names, by the paper's own test (its program exits before t_max), and by "
                   "the converged orbit.",
                   ((part,), (universal("each is singular", p2.criterion, p2.cases),),
                    (universal("each is singular", p3.criterion, p3.cases),)),
                   {"n_figures": len(es), "n_stopped_at_threshold": sum(c.status == "singular" for c in cs),
                    "smallest_rmin_over_r0": min(c.r_min / e.r0 for c, e in zip(cs, es))}, es[0].id)


def check_chaotic(ctx, spec):
    es = ctx.figures(spec, "set")
    readings = tuple((_types_parts(ctx, es, ("chaotic",), question=q)[0],) for q in _questions(spec))
    cs = [ctx.classes[e.id] for e in es]
    lams = [c.lyapunov for c in cs if math.isfinite(c.lyapunov) and c.lyapunov_t >= LYAP_MIN_TIME]
    return Outcome(f"The paper's own {count_words(len(es))} figures, Lyapunov exponent from each figure's initial state, for the question "
                   "each reading asks.", readings,
                   {"n_chaotic": sum(c.ok for c in readings[0][0].cases), "n_usable_exponent": len(lams)},
                   "lyapunov")


def check_last_unbounded(ctx, spec):
    e = ctx.figure(spec, "set")
    p = _types_parts(ctx, [e], ("unbounded",))[0]
    part = universal("it escapes", p.criterion, p.cases)
    return Outcome("The last figure, mu = 0.9 < 1, over its 20 s.", ((part,),),
                   {"rmax_over_r0": ctx.classes[e.id].r_max / e.r0}, e.id)


def check_images(ctx, spec):
    es = ctx.figures(spec, "set")
    cases = []
    for e in es:
        t = ctx.trajs[e.id]
        fine = simulate(e.mu, **{**e.simulate_kwargs(), "dt": e.dt / 10})
        n = min(len(t.t), (len(fine.t) + 9) // 10)
        err = max(float(np.max(np.abs(t.r[:n] - fine.r[::10][:n])) / e.r0),
                  float(np.max(np.abs(t.theta[:n] - fine.theta[::10][:n]))))
        cases.append(Case(_label(e), err < 0.01, f"the paper's RK4 at dt and dt/10 differ by up to {err:.2g} over "
                          f"{e.t_max:g} s", e.id))
    part = untestable("the paper's comparison images match Wikipedia's",
                      "Wikipedia's images are not available to this build (it runs offline and the article's revision "
                      "is not recorded), so no pixel or curve comparison with them is possible; shown for context: how "
                      "much each of the paper's curves changes when its step is divided by 10 (a change of step size "
                      "cannot explain a difference where the curve is converged)", cases)
    return Outcome("Not computable; context: convergence of each comparison curve in the step size.", ((part,),),
                   {"n_figures": len(es)}, "analysis")


def inspect_default(fn, name):
    """The default value of parameter ``name`` of ``fn`` (the one home of a published input)."""
    import inspect

    return inspect.signature(fn).parameters[name].default


def _claims_as_parts(claims):
    parts = []
    for c in claims:
        case = Case(c.id, c.verdict == REPRODUCED, f"its own verdict is {c.verdict}", "ledger")
        if c.verdict in (REPRODUCED, REFUTED):
            parts.append(universal(f"{c.id}: {c.claim}", "the claim's own verdict", [case]))
        elif c.verdict == UNTESTABLE:
            parts.append(untestable(f"{c.id}: {c.claim}", "the claim is not testable by computation", [case]))
        elif c.verdict in (REPRODUCED_TESTABLE, REFUTED_TESTABLE):
            rest = [f"{p.statement} ({p.reason})" for p in c.readings[0].parts if p.verdict == UNTESTABLE]
            parts.append(Part(f"{c.id}: {c.claim}", "conjunction", "the claim's own verdict", c.verdict, (case,),
                              reason="not testable by computation: " + "; ".join(rest)))
        else:  # partly: a conjunction with parts of different verdicts; say which parts fail
            off = [f"{p.statement} ({p.verdict}{': ' + (p.counterexample or p.reason) if p.counterexample or p.reason else ''})"
                   for p in c.readings[0].parts if p.verdict != REPRODUCED]
            parts.append(Part(f"{c.id}: {c.claim}", "conjunction", "the claim's own verdict", PARTLY, (case,),
                              "partly; not reproduced: " + "; ".join(off)))
    return tuple(parts)


def check_wikipedia_accurate(ctx, spec):
    sel = spec.get("claims") or {}
    if "own" not in sel or "article" not in sel:
        raise ValueError(f"claim {spec['id']}: claims: needs 'own' and 'article' (selectors of claims)")
    wiki = select_claims(ctx.done, sel["article"])
    own = select_claims(ctx.done, sel["own"])
    if not wiki or not all(own):
        raise ValueError(f"{spec['id']} needs the claims its 'claims:' selectors name judged first (claims.yml order)")
    measured = {f"n_{v.replace(' ', '_')}": sum(c.verdict == v for c in wiki) for v in VERDICTS}
    return Outcome("The verdicts of the claims the reading names (judged above).",
                   (_claims_as_parts(own), _claims_as_parts(wiki)), measured, "ledger")


def check_complex_periodicity(ctx, spec):
    es = ctx.figures(spec, "set")
    orbits = _orbits(ctx)
    near = [(e, min(orbits, key=lambda o: abs(o.mu - e.mu))) for e in es]
    # only a figure that is periodic in paper-first-set's sense (an exactly periodic orbit within the printed
    # rounding, period at most PERIOD_CAP) can show complex or pendulum-like periodicity
    crit = (f"the exactly periodic orbit within {MU_ROUNDING:g} of the figure's mu, period at most {PERIOD_CAP:g} s "
            "(brake-orbit scan; a figure without one is not periodic): angular turning points per period")

    def case(e, o, want):
        within = abs(o.mu - e.mu) <= MU_ROUNDING
        if not within:
            return Case(_label(e), False, f"no exactly periodic orbit within the printed rounding (nearest mu* = "
                        f"{o.mu:.6f}, {abs(o.mu - e.mu):.2g} away): not periodic, so neither kind", "periodic_orbits")
        return Case(_label(e), want(o.turning_points), f"mu* = {o.mu:.6f} ({abs(o.mu - e.mu):.2g} away), "
                    f"{o.turning_points} turning points, period {o.period:.4f} s", "periodic_orbits")

    cases = lambda want: [case(e, o, want) for e, o in near]
    # "some cases" of a set the reading names, every member checked: a search that finds none is exhaustive
    whole = (f"the reading's cases are the {len(es)} figures of the first set, every one checked: none is an instance")
    parts = (existential("in some cases the periodicity is complex", crit + ": more than two", cases(lambda k: k > 2),
                         excluded_by=whole),
             existential("in others it is a pendulum-like swing", crit + ": two (the smile)", cases(lambda k: k == 2),
                         excluded_by=whole))
    return Outcome("For each figure of the first set, the exactly periodic orbit from rest at the same angle within the "
                   "printed rounding, when there is one.",
                   (parts,), {"n_complex": sum(c.ok for c in parts[0].cases), "n_pendulum": sum(c.ok for c in parts[1].cases)},
                   "periodic_orbits")


def check_nice(ctx, spec):
    mu, th, d, t_ret, p = ctx.periodic_orbit("code-mu4.177", (4.177, -90.0))
    part = untestable("mu = 4.177 is a nice one", "'nice' names no property of the orbit; shown for context: the "
                      "nearest exactly periodic orbit",
                      [Case("mu = 4.177 at -90 deg", bool(p.found), f"nearest mu* = {_g(p.mu, '.6f')}, period "
                            f"{_g(p.period, '.4f')} s; closest return of the 80-s run {_g(d, '.2g')}", "analysis")])
    return Outcome("Not computable.", ((part,),), {"mu_star": p.mu, "period": p.period}, "analysis")


def check_pujol(ctx, spec):
    rows = [r for r in ctx.pujol() if r.quantity.startswith("fixed point")]
    cases = [Case(f"{r.case}: {r.quantity}", abs(r.ours - r.published) <= TOL_PUJOL,
                  f"published {r.published:.6f}, ours {r.ours:.6f} ({r.digits} digits agree)", "pulleys") for r in rows]
    part = universal("the fixed point agrees with the published value", f"$|$ours $-$ published$|$ at most {TOL_PUJOL:g} in the "
                     "published unit", cases)
    measured = {}
    for i, r in enumerate(rows):
        measured[f"ours_{i}"] = r.ours
        measured[f"published_{i}"] = r.published
    return Outcome("Their apparatus and release, the Poincare map's fixed point by root finding.", ((part,),), measured,
                   "pulleys")


def check_pujol_inertia(ctx, spec):
    row = next(r for r in ctx.pujol() if r.quantity.startswith("relative uncertainty of I_p"))
    ip = next(r for r in ctx.pujol() if r.quantity.startswith("I_p from their"))
    from sam.analysis.pujol import fall_time_for, ip_from_fall

    fall = fall_time_for(float(ip.printed))
    printed_fall = inspect_default(ip_from_fall, "fall_time")
    part = universal("the propagated uncertainty is about the stated 1 %", "computed relative uncertainty at most twice "
                     "the stated one", [Case(row.quantity, row.ours <= 2 * row.published,
                                             f"the uncertainty their formula propagates from their 0.01 s timing error is "
                                             f"{row.ours:.3f} ({row.ours:.1%}), against the stated {row.published:.0%}; "
                                             f"(context, not the criterion: I_p itself is consistent, since a fall time of "
                                             f"{fall:.3f} s, {abs(fall - printed_fall):.3f} s from their "
                                             f"{printed_fall:g} s, gives the printed {ip.printed} kg m$^2$)",
                                             "pulleys")])
    return Outcome("Their fall-time formula with their data and its stated timing error, propagated.", ((part,),),
                   {"relative_uncertainty": row.ours, "stated": row.published, "inertia": ip.ours}, "pulleys")


CHECKS = {
    "equations": check_equations,
    "hamiltonian": check_hamiltonian,
    "atwood": check_atwood,
    "motion_types": check_motion_types,
    "nonsingular": check_nonsingular,
    "periodic_kinds": check_periodic_kinds,
    "singular_reversal": check_singular_reversal,
    "collision_symmetric": check_collision_symmetric,
    "collision_time": check_collision_time,
    "tension": check_tension,
    "integrable": check_integrable,
    "paper_types": check_paper_types,
    "first_set": check_first_set,
    "first_few": check_first_few,
    "radius": check_radius,
    "latter_singular": check_latter_singular,
    "chaotic": check_chaotic,
    "last_unbounded": check_last_unbounded,
    "images": check_images,
    "wikipedia_accurate": check_wikipedia_accurate,
    "complex_periodicity": check_complex_periodicity,
    "nice": check_nice,
    "pujol": check_pujol,
    "pujol_inertia": check_pujol_inertia,
}


def _make_claim(spec, sources, outcome: Outcome) -> Claim:
    texts = spec["readings"]
    if len(texts) != len(outcome.readings):
        raise ValueError(f"claim {spec['id']}: claims.yml has {len(texts)} readings, check "
                         f"{spec['check']!r} judged {len(outcome.readings)}")
    readings = tuple(Reading(t["reading"], t["reason"], tuple(parts), question=QUESTIONS.get(t.get("question"), ""))
                     for t, parts in zip(texts, outcome.readings))
    return Claim(
        id=spec["id"], source=spec["source"], cite=sources[spec["source"]].get("short", spec["source"]),
        where=spec["where"], wording=spec["wording"], claim=" ".join(str(spec["text"]).split()), rule=spec["rule"],
        check=outcome.check, readings=readings, measured=dict(outcome.measured), evidence=outcome.evidence,
    )


def build_ledger(ctx: LedgerContext | None = None, outdir=None, claims_path=None) -> list[Claim]:
    """Run every claim's check (in the order of ``book/claims.yml``); returns the claims."""
    data = load_claims(claims_path)
    ctx = ctx or LedgerContext.build(outdir=outdir)
    out = []
    for spec in data["claims"]:
        claim = _make_claim(spec, data["sources"], CHECKS[spec["check"]](ctx, spec))
        ctx.done[claim.id] = claim
        out.append(claim)
    return out


def _clean(v):
    if isinstance(v, (int, np.integer)) and not isinstance(v, bool):
        return int(v)
    v = float(v)
    return v if math.isfinite(v) else None


def ledger_dict(claims, claims_path=None) -> dict:
    """The JSON-ready form (``nan``/``inf`` as ``null``), with the sources' citations."""
    sources = load_claims(claims_path)["sources"]
    out = []
    for c in claims:
        d = asdict(c)
        d["measured"] = {k: _clean(v) for k, v in c.measured.items()}
        for r in d["readings"]:
            for p in r["parts"]:
                p["cases"] = [dict(cs) for cs in p["cases"]]
        out.append(d)
    return {"sources": {k: " ".join(v["cite"].split()) for k, v in sources.items()}, "claims": out}


def write_ledger(claims, path=None) -> Path:
    """Write :func:`ledger_dict` to ``path`` (default ``book/generated/ledger.json``), whole or not at all."""
    path = Path(path or LEDGER_PATH)
    path.parent.mkdir(parents=True, exist_ok=True)
    return atomicio.write_text(path, json.dumps(ledger_dict(claims), indent=1, allow_nan=False) + "\n")
