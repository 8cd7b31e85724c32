"""The claims ledger: every claim, quoted, read, checked, and judged by a fixed rule.

The claims are data: ``book/claims.yml`` holds each claim's source, the
sentence (quoted, or the project's summary where no quotation is possible),
its readings with their reasons, the name of its check and its rule
(:data:`RULES`). :mod:`sam.book.ledger.checks` holds the checks (:data:`CHECKS`), each of which
*computes* the cases of every reading, and :mod:`sam.book.ledger.rules` the rules that turn cases into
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
from dataclasses import asdict
from pathlib import Path

import numpy as np

from sam.book import yamlfile
from sam.book.catalogue import CLAIMS_PATH, REPO_ROOT
from sam.book.ledger.checks import CHECKS
from sam.book.ledger.rules import (
    QUESTIONS,
    RULES,
    Claim,
    LedgerContext,
    Outcome,
    Reading,
)
from sam.core import atomicio

__all__ = [
    "load_claims",
    "validate_claims",
    "CLAIMS_SCHEMA_PATH",
    "build_ledger",
    "write_ledger",
    "ledger_dict",
    "LEDGER_FILE",
    "LEDGER_PATH",
    "CLAIMS_PATH",
]
#: The ledger's file name in a build's output directory (read by the conclusions and the drift gate).
LEDGER_FILE = "ledger.json"
LEDGER_PATH = REPO_ROOT / "book" / "generated" / LEDGER_FILE
#: The declared schema of ``book/claims.yml`` (JSON Schema 2020-12), applied by :func:`load_claims`; its figure
#: selectors name the roles of the catalogue's schema (:data:`sam.book.catalogue.SCHEMA_PATH`).
CLAIMS_SCHEMA_PATH = Path(__file__).resolve().parent.parent / "claims.schema.json"


def load_claims(path=None) -> dict:
    """``book/claims.yml`` as ``{"sources": {...}, "claims": [...]}``, checked for the keys every claim needs."""
    path = Path(path or CLAIMS_PATH)
    data = yamlfile.read_yaml(path)  # within a size and alias budget
    if (
        not isinstance(data, dict)
        or not isinstance(data.get("claims"), list)
        or not isinstance(data.get("sources"), dict)
    ):
        raise ValueError(f"{path}: needs 'sources:' (a mapping) and 'claims:' (a list)")
    need = ("id", "source", "where", "wording", "text", "readings", "check", "rule")
    seen = set()
    for i, c in enumerate(data["claims"]):
        if not isinstance(c, dict):  # a string or a list would fail below on c.get / c["id"]
            raise ValueError(
                f"{path}: claims[{i}] must be a mapping with keys {', '.join(need)} "
                f"(got {c!r:.80}, a {type(c).__name__})"
            )
        for k in ("id", "source", "check", "rule"):
            if k in c and not isinstance(c[k], str):
                raise ValueError(
                    f"{path}: claims[{i}] ({c.get('id', '?')!s:.40}): {k} must be a text "
                    f"(got {c[k]!r:.80}, a {type(c[k]).__name__})"
                )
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
        if not isinstance(c["readings"], list) or not all(
            isinstance(r, dict) and r.get("reading") and r.get("reason") for r in c["readings"]
        ):
            raise ValueError(f"{path}: claim {c['id']}: every reading needs 'reading' and 'reason'")
        for r in c["readings"]:
            if "question" in r and r["question"] not in QUESTIONS:
                raise ValueError(
                    f"{path}: claim {c['id']}: question {r['question']!r} is not one of {', '.join(QUESTIONS)}"
                )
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
    errors = sorted(
        validator.iter_errors(data),
        key=lambda e: [(0, x) if isinstance(x, int) else (1, str(x)) for x in e.absolute_path],
    )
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


def _make_claim(spec, sources, outcome: Outcome) -> Claim:
    texts = spec["readings"]
    if len(texts) != len(outcome.readings):
        raise ValueError(
            f"claim {spec['id']}: claims.yml has {len(texts)} readings, check "
            f"{spec['check']!r} judged {len(outcome.readings)}"
        )
    readings = tuple(
        Reading(t["reading"], t["reason"], tuple(parts), question=QUESTIONS.get(t.get("question"), ""))
        for t, parts in zip(texts, outcome.readings, strict=True)
    )
    return Claim(
        id=spec["id"],
        source=spec["source"],
        cite=sources[spec["source"]].get("short", spec["source"]),
        where=spec["where"],
        wording=spec["wording"],
        claim=" ".join(str(spec["text"]).split()),
        rule=spec["rule"],
        check=outcome.check,
        readings=readings,
        measured=dict(outcome.measured),
        evidence=outcome.evidence,
    )


def build_ledger(ctx: LedgerContext | None = None, outdir=None, claims_path=None) -> list[Claim]:
    """Run every claim's check (in the order of ``book/claims.yml``); returns the claims."""
    data = load_claims(claims_path)
    ctx = ctx or LedgerContext.build(outdir=outdir)
    ctx.titles.update({c["id"]: c.get("title", c["id"]) for c in data["claims"]})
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
