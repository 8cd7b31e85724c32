"""The figure catalogue ``book/figures.yml``: the one home of figure parameters.

>>> from sam.book.catalogue import load_catalogue
>>> entry = load_catalogue()[0]
>>> traj = entry.simulate()
"""

from __future__ import annotations

from dataclasses import asdict, dataclass
from pathlib import Path

import yaml

from sam.book import yamlfile
from sam.core import runspec
from sam.core.params import RunSpec
from sam.core.paths import REPO_ROOT

__all__ = [
    "select_figures",
    "CATALOGUE_PATH",
    "SCHEMA_PATH",
    "REPO_ROOT",
    "CatalogueError",
    "RESERVED_IDS",
    "reserved_ids",
    "FigureEntry",
    "Group",
    "validate_catalogue",
    "load_catalogue",
    "load_groups",
    "get_entry",
    "ROLES",
    "PAPER_ROLES",
    "with_role",
    "paper_figures",
    "count_words",
]

CATALOGUE_PATH = REPO_ROOT / "book" / "figures.yml"
#: The claims the ledger judges (read by :func:`sam.book.ledger.claims.load_claims`, which validates them).
CLAIMS_PATH = REPO_ROOT / "book" / "claims.yml"
#: Names a figure id may not take: the book build writes ``<id>.ipynb``, ``<id>.json``, ``<id>.npz`` and
#: ``<id>.drift.png`` for a figure, next to the chapters' notebooks and the files they write (the claims
#: ledger's ``ledger.json``, the robustness chapter's ``robustness.json``, ...), the gallery page and the
#: build's provenance. The chapter templates' names (``notebooks/*.ipynb``) are reserved as well
#: (:func:`reserved_ids`). The ``writes`` of ``book/chapters.yml`` (:func:`sam.book.build.plan.chapter_writes`)
#: list the chapters' files; a test checks that each is reserved here.
RESERVED_IDS = frozenset(
    {"collisions", "ledger", "paper_code", "periodic_orbits", "poincare", "robustness", "provenance", "gallery"}
)

#: Parameters of an entry, in the notebook template's units and order (:data:`sam.core.runspec.TEMPLATE_ORDER`).
PARAMETERS = runspec.TEMPLATE_ORDER

#: The model of an entry without a ``model:`` key: the paper's SAM.
DEFAULT_MODEL = "sam"


def model_extras(model: str) -> tuple:
    """``(name, default)`` of the extra parameters of the catalogue model ``model`` (a name of
    :data:`sam.core.models.MU_MODELS`; :attr:`sam.core.models.Model.extra`)."""
    from sam.core.models import get_model

    return get_model(model).extra


def _all_extras() -> set:
    from sam.core.models import MU_MODELS

    return {name for m in MU_MODELS for name, _ in model_extras(m)}


@dataclass(frozen=True)
class Group:
    id: str
    title: str
    source: str


@dataclass(frozen=True)
class FigureEntry:
    """One catalogue figure. Angles in degrees (thetadot0 in degrees/s)."""

    id: str
    group: str
    title: str
    source: str
    mu: float
    theta0: float
    r0: float
    rdot0: float
    thetadot0: float
    t_max: float
    dt: float
    threshold: float
    g: float
    #: Where the seed paper shows the figure (``position``, ``caption``, ``says``), or None (not a paper figure).
    paper: dict | None = None
    #: The model integrated (the key ``model:``), a name of :data:`sam.core.models.MU_MODELS`.
    model: str = DEFAULT_MODEL
    #: The model's extra parameters (e.g. the damped SAM's ``gamma``), ``(name, value)`` pairs in the
    #: model's order (:attr:`sam.core.models.Model.extra`); empty for the SAM.
    extra: tuple = ()

    def extra_params(self) -> dict:
        """The model's extra parameters, ``{name: value}`` (``{}`` for the SAM)."""
        return dict(self.extra)

    #: The roles the figure plays (:data:`ROLES`): claims and chapters select figures by role, never by id or group.
    roles: tuple = ()

    def parameters(self) -> dict:
        """The papermill parameters of this entry (template units) plus ``figure_id``; for a model other than the
        SAM also ``model`` and its extra parameters (a SAM figure's parameters are the same as before models)."""
        d = {k: getattr(self, k) for k in PARAMETERS}
        d["figure_id"] = self.id
        if self.model != DEFAULT_MODEL:
            d["model"] = self.model
            d.update(self.extra)
        return d

    def simulate_kwargs(self) -> dict:
        """Keyword arguments of ``sam.simulate`` (SI units, radians; :func:`sam.core.runspec.si_kwargs`)."""
        return runspec.si_kwargs(self)

    def run_spec(self) -> RunSpec:
        """The validated run of this entry (:class:`sam.core.params.RunSpec`)."""
        return RunSpec(mu=self.mu, **self.simulate_kwargs())

    def simulate(self):
        """The paper's RK4 run of this entry's model (:func:`sam.simulate` for the SAM)."""
        from sam.core.models import simulate_model

        return simulate_model(self.model, self.mu, self.extra_params(), **self.simulate_kwargs())

    def simulate_reference(self, **kw):
        """The DOP853 run of this entry's model (:func:`sam.simulate_reference` for the SAM)."""
        from sam.core.models import simulate_model_reference

        return simulate_model_reference(self.model, self.mu, self.extra_params(), **self.simulate_kwargs(), **kw)

    def as_dict(self) -> dict:
        return asdict(self)


class CatalogueError(ValueError):
    """The catalogue is not valid; the message is one line naming the file, the
    figure id (or ``defaults``), the key and the allowed values."""


#: The declared schema of the catalogue (JSON Schema 2020-12), used by
#: :func:`validate_catalogue`; it documents every key and its allowed values.
#: It lives in the package, next to the code that applies it (a copy of
#: ``sam/`` with any catalogue validates it the same way).
SCHEMA_PATH = Path(__file__).resolve().parent / "figures.schema.json"


def _display(path) -> str:
    p = Path(path)
    try:
        return str(p.resolve().relative_to(Path.cwd().resolve()))
    except ValueError:
        return str(p)


def _kind(value) -> str:
    names = {
        bool: "a boolean",
        str: "a string",
        list: "a list",
        dict: "a mapping",
        type(None): "empty (null)",
        int: "an integer",
        float: "a number",
    }
    return names.get(type(value), type(value).__name__)


def _where(data, path) -> str:
    """``defaults``, ``figure 'id'`` (``figures[i]`` without a usable id), ``group 'g'`` or the key."""
    path = list(path)
    if not path:
        return "top level"
    head = path[0]
    if head == "figures" and len(path) > 1 and isinstance(path[1], int):
        raw = data["figures"][path[1]]
        fid = raw.get("id") if isinstance(raw, dict) else None
        return f"figure {fid!r} (figures[{path[1]}])" if isinstance(fid, str) else f"figures[{path[1]}]"
    if head == "groups" and len(path) > 1:
        return f"group {path[1]!r}"
    return str(head)


def _error_message(data, err) -> str:
    """One line for a ``jsonschema.ValidationError``: where, the key, what was given, what is allowed."""
    path = list(err.absolute_path)
    where = _where(data, path)
    depth = 2 if path and path[0] in ("figures", "groups") else 1
    key = path[depth] if len(path) > depth else None
    schema = err.schema if isinstance(err.schema, dict) else {}
    allowed = schema.get("description", "")
    if err.validator == "required":
        missing = [k for k in err.validator_value if k not in err.instance]
        props = schema.get("properties", {})
        sub = props.get(missing[0], {})
        desc = sub.get("description") or _ref_description(sub.get("$ref", "").rsplit("/", 1)[-1] or missing[0])
        return f"{where}: missing key {missing[0]!r}" + (f"; allowed: {desc}" if desc else "")
    if err.validator == "additionalProperties":
        extra = sorted(set(err.instance) - set(schema.get("properties", {})))
        known = ", ".join(schema.get("properties", {}))
        return f"{where}: unknown key {extra[0]!r}; allowed keys: {known}"
    if err.validator == "enum":
        name = key if key is not None else (path[-1] if path else "value")
        return f"{where}: {name}: got {err.instance!r}; allowed: one of {', '.join(map(str, err.validator_value))}"
    if err.validator == "uniqueItems":
        return f"{where}: {key}: a value appears twice in {err.instance!r}; allowed: each once"
    if err.validator == "propertyNames":
        return f"{where}: the name is not allowed; allowed: {err.validator_value.get('description', '')}"
    if key is None:
        if err.validator == "type":
            return f"{where}: got {_kind(err.instance)}; allowed: {allowed or err.validator_value}"
        if err.validator == "minItems":
            return f"{where}: empty; allowed: at least one figure"
        if err.validator == "minProperties":
            return f"{where}: empty; allowed: at least one entry"
        return f"{where}: {err.message}"
    return f"{where}: {key}: got {err.instance!r} ({_kind(err.instance)}); allowed: {allowed or err.message}"


def _ref_description(name: str) -> str:
    return _schema().get("$defs", {}).get(name, {}).get("description", "")


def _schema() -> dict:
    import json

    return json.loads(SCHEMA_PATH.read_text(encoding="utf-8"))


def _read(path=None) -> dict:
    """The catalogue as data, checked against :data:`SCHEMA_PATH` (``CatalogueError`` otherwise)."""
    path = Path(path or CATALOGUE_PATH)
    shown = _display(path)
    try:
        text = yamlfile.read_text(path, shown)  # a regular file within the size budget, checked before reading
    except yamlfile.YAMLBudgetError as exc:
        raise CatalogueError(str(exc)) from None
    except FileNotFoundError:
        raise CatalogueError(f"{shown}: no such catalogue file") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise CatalogueError(f"{shown}: cannot read the catalogue ({exc})") from None
    try:
        data = yamlfile.safe_load(text, shown)  # within a size and alias budget
    except yaml.MarkedYAMLError as exc:
        mark = exc.problem_mark or exc.context_mark
        where = f"{shown}:{mark.line + 1}:{mark.column + 1}" if mark else shown
        what = " ".join(str(exc.problem or exc.context or "").split())
        raise CatalogueError(f"{where}: YAML syntax error: {what}") from None
    except yamlfile.YAMLBudgetError as exc:
        raise CatalogueError(str(exc)) from None
    except yaml.YAMLError as exc:
        raise CatalogueError(f"{shown}: YAML error: {' '.join(str(exc).split())}") from None
    if data is None:
        raise CatalogueError(
            f"{shown}: the catalogue is empty; it needs 'groups:' and 'figures:' (see {_display(SCHEMA_PATH)})"
        )
    validate_catalogue(data, shown)
    return data


def _roles() -> tuple:
    return tuple(_schema()["$defs"]["role"]["enum"])


#: The roles a figure may play (``roles:`` of ``book/figures.yml``), declared with their meaning in the
#: schema :data:`SCHEMA_PATH` (``$defs/role``).
ROLES = _roles()
#: The roles of the seed paper's own images (its reproductions of Wikipedia's figures and its own trajectories):
#: "the paper's figures" are the catalogue's figures with one of these roles, counted, never typed in.
PAPER_ROLES = ("paper-comparison", "paper-own")


def with_role(entries, *roles) -> list:
    """The entries that play one of ``roles`` (:data:`ROLES`), in catalogue order."""
    unknown = [r for r in roles if r not in ROLES]
    if unknown or not roles:
        raise ValueError(
            f"roles: got {unknown[0] if unknown else 'none'!r}; allowed: one or more of {', '.join(ROLES)}"
        )
    return [e for e in entries if any(r in e.roles for r in roles)]


def paper_figures(entries) -> list:
    """The seed paper's figures among ``entries`` (those with one of :data:`PAPER_ROLES`), in catalogue order."""
    return with_role(entries, *PAPER_ROLES)


_WORDS = (
    "zero",
    "one",
    "two",
    "three",
    "four",
    "five",
    "six",
    "seven",
    "eight",
    "nine",
    "ten",
    "eleven",
    "twelve",
    "thirteen",
    "fourteen",
    "fifteen",
    "sixteen",
    "seventeen",
    "eighteen",
    "nineteen",
    "twenty",
)


def count_words(n: int) -> str:
    """A count as a sentence writes it: ``"twelve"`` for 12 (words up to twenty, digits above)."""
    return _WORDS[n] if 0 <= n < len(_WORDS) else str(n)


def reserved_ids(notebooks=None) -> frozenset:
    """:data:`RESERVED_IDS` and the names of the chapter templates ``notebooks/*.ipynb`` (not the figure template)."""
    folder = Path(notebooks) if notebooks is not None else REPO_ROOT / "notebooks"
    return RESERVED_IDS | {p.stem for p in folder.glob("*.ipynb") if p.stem != "trajectory"}


def validate_catalogue(data, name: str = "catalogue") -> None:
    """Check catalogue data against the declared schema, then what a schema cannot
    say (unique ids, declared groups, every parameter given). Raises
    :class:`CatalogueError` with the first problem in document order."""
    import jsonschema

    if not isinstance(data, dict):
        raise CatalogueError(
            f"{name}: got {_kind(data)}; allowed: a mapping with 'groups:' and 'figures:' (see {_display(SCHEMA_PATH)})"
        )
    validator = jsonschema.Draft202012Validator(_schema())
    order = {k: i for i, k in enumerate(data)}

    def key(err):
        p = list(err.absolute_path)
        return ([order.get(p[0], -1)] if p else [-1]) + [(0, x) if isinstance(x, int) else (1, str(x)) for x in p[1:]]

    errors = sorted(validator.iter_errors(data), key=key)
    if errors:
        raise CatalogueError(f"{name}: {_error_message(data, errors[0])}")
    defaults = data.get("defaults") or {}
    seen = set()
    reserved = reserved_ids()
    for i, raw in enumerate(data["figures"]):
        where = f"figure {raw['id']!r} (figures[{i}])"
        if raw["id"] in seen:
            raise CatalogueError(f"{name}: {where}: id: duplicate id {raw['id']!r}; allowed: an id used once")
        if raw["id"] in reserved:
            raise CatalogueError(
                f"{name}: {where}: id: {raw['id']!r} is reserved (the book build writes a chapter's or "
                f"page's file under that name); allowed: any other id, not one of "
                f"{', '.join(sorted(reserved))}"
            )
        seen.add(raw["id"])
        from sam.core.models import MU_MODELS

        model = raw.get("model", DEFAULT_MODEL)
        if model not in MU_MODELS:
            raise CatalogueError(
                f"{name}: {where}: model: got {model!r}; allowed: one of the registered models "
                f"{', '.join(MU_MODELS)} (sam.core.models.MU_MODELS; default {DEFAULT_MODEL})"
            )
        own = {k for k, _ in model_extras(model)}
        for k in sorted(_all_extras() - own):
            if k in raw:
                raise CatalogueError(
                    f"{name}: {where}: {k}: the model {model!r} has no parameter {k!r}; allowed "
                    f"with model {model!r}: {', '.join(sorted(own)) or 'no extra parameter'}"
                )
        if raw["group"] not in data["groups"]:
            raise CatalogueError(
                f"{name}: {where}: group: got {raw['group']!r}; allowed: one of the groups "
                f"declared under 'groups:' ({', '.join(data['groups'])})"
            )
        for k in PARAMETERS:
            if k not in raw and k not in defaults:
                raise CatalogueError(
                    f"{name}: {where}: missing key {k!r} (and no {k!r} in defaults); allowed: {_ref_description(k)}"
                )


def load_groups(path=None) -> dict[str, Group]:
    data = _read(path)
    return {gid: Group(id=gid, title=g["title"], source=g["source"]) for gid, g in data["groups"].items()}


def load_catalogue(path=None) -> list[FigureEntry]:
    """All entries, in catalogue order, defaults filled in, validated before any work.

    Raises :class:`CatalogueError` (a ``ValueError``) with a one-line message
    naming the file, the figure id (or ``defaults``), the key and the allowed
    values: a YAML syntax error (with line and column), a key or value the
    schema :data:`SCHEMA_PATH` does not allow, a duplicate id, an undeclared
    group, or a value outside the physics ranges of :mod:`sam.core.params`.
    """
    data = _read(path)
    shown = _display(path or CATALOGUE_PATH)
    defaults = data.get("defaults") or {}
    groups = {gid: Group(id=gid, title=g["title"], source=g["source"]) for gid, g in data["groups"].items()}
    entries = []
    for i, raw in enumerate(data["figures"]):
        merged = {**defaults, **raw}
        entry = FigureEntry(
            id=raw["id"],
            group=raw["group"],
            title=raw["title"],
            source=groups[raw["group"]].source,
            **{k: float(merged[k]) for k in PARAMETERS},
            paper=raw.get("paper"),
            model=raw.get("model", DEFAULT_MODEL),
            extra=tuple(
                (k, float(raw.get(k, default))) for k, default in model_extras(raw.get("model", DEFAULT_MODEL))
            ),
            roles=tuple(raw.get("roles", ())),
        )
        try:  # the physics ranges, so a bad catalogue fails before any notebook runs
            entry.run_spec()
            from sam.core.models import get_model

            get_model(entry.model).params(entry.mu, entry.g, **entry.extra_params())
        except ValueError as exc:
            raise CatalogueError(f"{shown}: figure {entry.id!r} (figures[{i}]): {exc}") from None
        entries.append(entry)
    return entries


class UnknownFigureError(KeyError, ValueError):
    """No catalogue entry of that id: a ``KeyError`` (a lookup) that every door reports as a
    bad value (a ``ValueError``), its message one plain line."""

    def __str__(self) -> str:
        return str(self.args[0]) if self.args else ""


def get_entry(figure_id: str, path=None, *, name: str = "figure_id") -> FigureEntry:
    """The catalogue entry ``figure_id``; else :class:`UnknownFigureError` naming ``name`` (the
    parameter as the caller's user typed it) and the known ids."""
    if not isinstance(figure_id, str):
        raise ValueError(f"{name} must be a figure id, a text (got {figure_id!r}, a {type(figure_id).__name__})")
    entries = load_catalogue(path)
    for e in entries:
        if e.id == figure_id:
            return e
    ids = [e.id for e in entries]
    shown = ", ".join(ids[:12]) + (f", ... ({len(ids)} in all)" if len(ids) > 12 else "")
    raise UnknownFigureError(f"{name}: no figure {figure_id!r} in {path or CATALOGUE_PATH}; known: {shown}")


def select_figures(entries, selector, where="figures") -> list:
    """The catalogue entries a claim's selector picks: ``{role: R or [R, ...]}`` (the figures with one of the
    roles, :data:`sam.book.catalogue.ROLES`, in catalogue order), optionally ``first: n`` or ``last: n`` (the
    first or last ``n`` of those in the paper's order, ``paper: position``). Never by id or group."""
    roles = selector["role"]
    es = with_role(entries, *([roles] if isinstance(roles, str) else roles))
    if "first" in selector or "last" in selector:
        if not all(e.paper for e in es):
            raise ValueError(
                f"{where}: first/last order figures by their place in the paper; "
                f"{next(e.id for e in es if not e.paper)!r} has no paper: position"
            )
        es = sorted(es, key=lambda e: e.paper["position"])
        es = es[: selector["first"]] if "first" in selector else es[len(es) - selector["last"] :]
    return es
